"""Fuzzing the public API and the command line (in process): every input, valid or not, ends
with an answer, or with a MoveplanError (command line: exit 2 and exactly one stderr line);
never another exception, exit 1, a hang, or a partial output file.

Inputs are drawn from valid and invalid spaces: robot files (valid and broken JSON, unknown
keys, wrong types, NaN, huge numbers), paths and path files, poses, options (numbers, units,
seeds, depths, times) and aspect-map files (corrupt, truncated, empty, wrong metadata). Work is
kept small (depths <= 5, planner time limits <= 0.05 s) so that no example hangs.

Two hypothesis profiles: ``fuzz`` (the default, bounded and derandomized, a few seconds in the
normal test run) and ``long`` (on demand, random, many more examples)::

    HYPOTHESIS_PROFILE=long python -m pytest tests/test_fuzz.py
"""

from __future__ import annotations

import io
import json
import math
import os
import tempfile
import warnings
import zipfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from moveplan.cli import main
from moveplan.errors import MoveplanError

_CHECKS = [HealthCheck.too_slow, HealthCheck.function_scoped_fixture,
           HealthCheck.data_too_large, HealthCheck.filter_too_much]
settings.register_profile("fuzz", max_examples=12, deadline=None, derandomize=True,
                          database=None, suppress_health_check=_CHECKS)
settings.register_profile("long", max_examples=400, deadline=None,
                          suppress_health_check=_CHECKS)
PROFILE = settings.get_profile("long" if os.environ.get("HYPOTHESIS_PROFILE") == "long"
                               else "fuzz")


# ------------------------------------------------------------------------------ strategies
HUGE = st.sampled_from([1e308, -1e308, 1e300, 5e-324, 10**400, -(10**400), 2**63, 2**64])
NUMBERS = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                    st.integers(min_value=-10**6, max_value=10**6), HUGE)
JUNK = st.one_of(st.none(), st.booleans(), NUMBERS, st.text(max_size=8),
                 st.lists(NUMBERS, max_size=4), st.dictionaries(st.text(max_size=4), NUMBERS,
                                                                max_size=2))


def sometimes(valid, other=JUNK, one_in: int = 8):
    """``valid``, or ``other`` about once in ``one_in`` draws."""
    return st.integers(0, one_in - 1).flatmap(lambda k: other if k == 0 else valid)


LENGTH = sometimes(st.floats(min_value=2, max_value=10))
COORDINATE = sometimes(st.floats(-15, 15))
POINT = sometimes(st.lists(COORDINATE, min_size=2, max_size=2))
CIRCLE = st.fixed_dictionaries({"type": st.just("circle"), "center": POINT,
                                "radius": sometimes(st.floats(0.1, 3))},
                               optional={"name": sometimes(st.text(min_size=1, max_size=6))})
POLYGON = st.fixed_dictionaries({"type": st.just("polygon"),
                                 "points": sometimes(st.lists(POINT, min_size=3, max_size=5))})
OBSTACLES = sometimes(st.lists(sometimes(st.one_of(CIRCLE, POLYGON)), max_size=2))
ANGLE_LIMITS = sometimes(st.lists(sometimes(st.lists(st.floats(-3.2, 3.2), min_size=2,
                                                     max_size=2).map(sorted)),
                                  min_size=2, max_size=2))
FIVEBAR = st.fixed_dictionaries(
    {"type": st.just("fivebar"), "L0": sometimes(st.floats(1, 12)), "L1": LENGTH, "L2": LENGTH,
     "L3": LENGTH, "L4": LENGTH},
    optional={"link_radius": sometimes(st.floats(0, 0.5)),
              "platform_radius": sometimes(st.floats(0, 0.5)), "joint_limits": ANGLE_LIMITS,
              "obstacles": OBSTACLES, "thickness": sometimes(st.floats(0, 1)),
              "layers": sometimes(st.dictionaries(st.sampled_from(
                  ["base", "leg1.proximal", "platform", "nose"]), sometimes(st.floats(-1, 1)),
                  max_size=2))})
TRIANGLE = sometimes(st.lists(POINT, min_size=3, max_size=3))
RPR3 = st.fixed_dictionaries(
    {"type": st.just("rpr3")},
    optional={"base": TRIANGLE, "platform": TRIANGLE,
              "joint_limits": sometimes(st.lists(sometimes(st.lists(
                  st.floats(0, 40), min_size=2, max_size=2).map(sorted)),
                  min_size=3, max_size=3)),
              "link_radius": sometimes(st.floats(0, 0.5)), "obstacles": OBSTACLES})


# leg-library descriptions (issue 23.5): a platform, one leg per degree of freedom of a kind
# that fits it, each field sometimes junk, a leg sometimes of the wrong kind or missing
PLATFORM_DOF = {"point": 2, "planar": 3, "translation": 3, "spatial": 6}
PLANAR_LEGS, SPATIAL_LEGS = ("RR", "RP", "PR"), ("RUS", "PUS", "UPS")


def _vector(dim: int, low: float = -2, high: float = 2):
    return sometimes(st.lists(st.floats(low, high), min_size=dim, max_size=dim), JUNK, 30)


def _unit(dim: int):
    """A unit vector, or (rarely) a zero or non-unit one."""
    direction = st.lists(st.floats(-1, 1), min_size=dim, max_size=dim).filter(
        lambda v: sum(c * c for c in v) > 0.1).map(
        lambda v: [c / sum(x * x for x in v) ** 0.5 for c in v])
    return sometimes(direction, st.one_of(st.just([0.0] * dim), _vector(dim)), 10)


def _limits(low: float, high: float):
    return sometimes(st.lists(st.floats(low, high), min_size=2, max_size=2).map(sorted), JUNK,
                     30)


@st.composite
def leg_dicts(draw, kind: str, platform: str):
    dim = 2 if kind in PLANAR_LEGS else 3
    attach = 2 if platform in ("point", "planar") else 3
    length = sometimes(st.floats(0.2, 3), JUNK, 30)
    leg = {"kind": kind, "base": draw(_vector(dim))}
    if platform != "point":
        leg["attach"] = draw(_vector(attach, -0.5, 0.5))
    if kind == "RR":
        leg.update(proximal=draw(length), distal=draw(length))
    elif kind in ("RP", "UPS"):
        leg["limits"] = draw(_limits(0.1, 4))
    elif kind in ("PR", "PUS"):
        leg.update(axis=draw(_unit(dim)), limits=draw(_limits(-2, 2)))
        leg["distal" if kind == "PR" else "rod"] = draw(length)
    else:  # RUS: the zero direction perpendicular to the axis, sometimes not
        axis = draw(_unit(3))
        a = axis if isinstance(axis, list) and len(axis) == 3 and all(
            isinstance(c, float) for c in axis) else [0.0, 0.0, 1.0]
        zero = [a[1], -a[0], 0.0] if abs(a[2]) < 0.9 else [0.0, a[2], -a[1]]
        norm = sum(c * c for c in zero) ** 0.5 or 1.0
        leg.update(axis=axis, zero=draw(sometimes(st.just([c / norm for c in zero]),
                                                  _unit(3), 6)),
                   arm=draw(length), rod=draw(length))
    if draw(st.integers(0, 7)) == 0:
        leg["radius"] = draw(sometimes(st.floats(0, 0.1)))
    return leg


@st.composite
def parallel_dicts(draw):
    platform = draw(sometimes(st.sampled_from(sorted(PLATFORM_DOF)), JUNK, 12))
    dof = PLATFORM_DOF.get(platform, 2) if isinstance(platform, str) else 2
    dof += draw(sometimes(st.just(0), st.sampled_from([-1, 1]), 10))  # a leg too few or many
    kinds = PLANAR_LEGS if platform in ("point", "planar") else SPATIAL_LEGS
    legs = [draw(sometimes(leg_dicts(draw(st.sampled_from(kinds)), platform
                                     if isinstance(platform, str) else "point"), JUNK, 16))
            for _ in range(max(dof, 0))]
    data = {"type": "parallel", "platform": platform, "legs": legs}
    if draw(st.booleans()):
        data["link_radius"] = draw(sometimes(st.floats(0, 0.05)))
    return data


@st.composite
def robot_dicts(draw):
    """A robot description, mostly well formed, sometimes with an unknown or missing key or
    a type that is not a robot."""
    data = dict(draw(st.one_of(FIVEBAR, RPR3, parallel_dicts())))
    change = draw(sometimes(st.just("none"), st.sampled_from(["unknown", "drop", "type"]), 4))
    if change == "unknown":
        data[draw(st.text(min_size=1, max_size=6))] = draw(JUNK)
    elif change == "drop" and len(data) > 1:
        data.pop(draw(st.sampled_from(sorted(k for k in data if k != "type"))), None)
    elif change == "type":
        data["type"] = draw(JUNK)
    return data


@st.composite
def robot_file_bytes(draw):
    """The bytes of a robot file: JSON of a robot dict (NaN allowed), or broken JSON."""
    text = json.dumps(draw(robot_dicts()), allow_nan=True)
    damage = draw(sometimes(st.just("none"), st.sampled_from(["truncate", "garbage", "binary",
                                                             "empty"]), 3))
    if damage == "truncate":
        text = text[: draw(st.integers(0, max(len(text) - 1, 0)))]
    elif damage == "garbage":
        at = draw(st.integers(0, len(text)))
        text = text[:at] + draw(st.text(max_size=5)) + text[at:]
    data = text.encode("utf-8")
    if damage == "binary":
        data = draw(st.binary(max_size=40))
    elif damage == "empty":
        data = b""
    return data


WEIRD_TEXT = st.one_of(st.sampled_from(
    ["nan", "inf", "-inf", "1e999", "0x10", "1_0", "", " ", "4,", "e3", "deg", "1e-320", "--1",
     "\u0663", "1e13", "10deg"]), st.text(alphabet="0123456789.eE+-deg ,", max_size=6))


def number_text(low: float, high: float, angle: bool = False):
    """Text of a number in [low, high] as people and programs write it, or odd text."""
    plain = st.floats(low, high)
    written = st.one_of(plain.map(repr), plain.map(lambda v: f"{v:.3e}"),
                        plain.map(lambda v: f"{v:+.2f}"), st.integers(int(low), int(high)).map(
                            str))
    if angle:
        written = st.one_of(written, st.floats(-180, 180).map(lambda v: f"{v:.1f}deg"))
    return sometimes(written, WEIRD_TEXT, 6)


@st.composite
def point_text(draw, dim: int = 2):
    """``x,y`` (``x,y,phi``) text, sometimes with the wrong number of coordinates."""
    count = draw(sometimes(st.just(dim), st.sampled_from([1, dim + 1]), 8))
    fields = [draw(number_text(-15, 15, angle=i == 2)) for i in range(count)]
    return ",".join(fields)


# --------------------------------------------------------------------------------- helpers
def _run(argv: list[str], capfd, out_dir: Path, expect_json: bool = True,
         notes: bool = False) -> int:
    """Run the command line in process and check the contract around its exit status
    (``notes``: an answer may say on stderr what it skipped, ``moveplan: note: ...`` lines)."""
    answer = out_dir / "answer.json"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")  # a warning would be printed: one more stderr line
        status = main([*argv, "--json", str(answer)])
    captured = capfd.readouterr()
    noise = [f"{w.category.__name__}: {w.message} ({w.filename}:{w.lineno})" for w in caught]
    assert noise == [], (argv, noise)
    assert status in (0, 2), (argv, status, captured.err)
    event(f"exit {status}")
    if status == 2:
        lines = captured.err.splitlines()
        assert len(lines) == 1 and lines[0].startswith(("moveplan: error: ", "moveplan ")), (
            argv, captured.err)
        assert not answer.exists(), argv
    else:
        said = [line for line in captured.err.splitlines()
                if not (notes and line.startswith("moveplan: note: "))]
        assert said == [], (argv, captured.err)  # an answer says nothing else on stderr
        if expect_json:
            assert isinstance(json.loads(answer.read_text(encoding="utf-8")), dict)
    leftovers = [p.name for p in out_dir.rglob(".*") if p.is_file()]
    assert leftovers == [], (argv, leftovers)  # no temporary (partial) file is left behind
    return status


def _api(call):
    """Call ``call()``; a MoveplanError is an answer too. Returns the result or the error."""
    try:
        result = call()
    except MoveplanError as error:
        assert str(error).strip() and "\n" not in str(error).strip()
        event(f"{type(error).__name__}")
        return error
    event("answer")
    return result


@pytest.fixture(scope="module")
def small_map(tmp_path_factory):
    """A coarse five-bar aspect map (W only) and its file."""
    from moveplan.aspects import free_aspects
    from moveplan.robots import load_robot

    amap = free_aspects(load_robot("fivebar"), depth=5, joint_space=False)
    path = tmp_path_factory.mktemp("fuzz_map") / "fivebar.npz"
    amap.save(path)
    return amap, path


# ------------------------------------------------------------------------------ robot files
@PROFILE
@given(data=robot_dicts())
def test_load_robot_of_any_dict(data):
    from moveplan.robots import ParallelManipulator, fingerprint, load_robot

    robot = _api(lambda: load_robot(data))
    if isinstance(robot, ParallelManipulator):
        assert len(fingerprint(robot)) == 64
        again = load_robot(json.loads(json.dumps(robot.to_json())))
        assert fingerprint(again) == fingerprint(robot)  # the robot file round-trips


@PROFILE
@given(content=robot_file_bytes(),
       pose=st.sampled_from(["4,6", "4,6,0", "1,2,30deg", "0,0,1", "0,0,1,0,0,5deg", "x"]))
def test_cli_pose_with_any_robot_file(content, pose, capfd):
    with tempfile.TemporaryDirectory() as scratch:
        robot = Path(scratch) / "robot.json"
        robot.write_bytes(content)
        _run(["pose", str(robot), "--X", pose], capfd, Path(scratch))


# ------------------------------------------------------------------------- poses and paths
def _pose_arrays(dim: int):
    """Poses as the API takes them: mostly (n,) or (N, n) numbers, sometimes anything."""
    coordinate = st.floats(-15, 15) if dim == 2 else st.floats(-30, 30)
    rows = st.lists(coordinate, min_size=dim, max_size=dim)
    odd = st.one_of(st.lists(NUMBERS, max_size=4),
                    st.lists(st.lists(NUMBERS, min_size=1, max_size=4), max_size=3),
                    JUNK, st.text(max_size=10))
    return sometimes(st.one_of(rows, st.lists(rows, min_size=1, max_size=6)), odd, 4)


def _certify(kind, value, collisions, max_step):
    from moveplan.certify import Certificate, certify_path
    from moveplan.robots import load_robot

    robot = load_robot(kind)
    result = _api(lambda: certify_path(robot, value, collisions=collisions, max_step=max_step))
    if isinstance(result, Certificate):
        assert isinstance(json.loads(json.dumps(result.to_json())), dict)
        assert isinstance(result.summary(), str)


@PROFILE
@given(data=st.data(), kind=st.sampled_from(["fivebar", "rpr3"]), collisions=st.booleans(),
       max_step=sometimes(st.one_of(st.none(), st.floats(0.05, 100)),
                          st.sampled_from([0.0, -1.0, math.nan, math.inf]), 4))
def test_certify_path_with_any_path(data, kind, collisions, max_step):
    value = data.draw(_pose_arrays(2 if kind == "fivebar" else 3))
    _certify(kind, value, collisions, max_step)


@PROFILE
@given(max_step=st.sampled_from([5e-324, 2.220446049250313e-16, 1e-12, 10**400, 2**64, "0.1"]))
def test_certify_path_with_extreme_max_steps(max_step):
    _certify("fivebar", [[0.0, 0.0], [0.0, 1.0]], False, max_step)


@PROFILE
@given(data=st.data(), kind=st.sampled_from(["fivebar", "rpr3"]))
def test_poses_through_the_api(data, kind, small_map):
    from moveplan.geometry.pose import configurations_at
    from moveplan.robots import load_robot

    robot = load_robot(kind)
    value = data.draw(_pose_arrays(robot.dof))
    _api(lambda: [c.to_json() for c in configurations_at(robot, value)])
    _api(lambda: robot.check_poses(value))
    if kind == "fivebar":
        amap, _ = small_map
        _api(lambda: amap.locate(value))
        _api(lambda: amap.aspect_ids(value))


@PROFILE
@given(data=st.data(), kind=st.sampled_from(["fivebar", "rpr3"]),
       extra=st.sampled_from([[], ["--ignore-collisions"], ["--trajectory"]]))
def test_cli_certify_with_any_path_text(data, kind, extra, capfd):
    points = data.draw(st.lists(point_text(2 if kind == "fivebar" else 3), max_size=4))
    with tempfile.TemporaryDirectory() as scratch:
        _run(["certify", kind, "--path", " ".join(points), *extra], capfd, Path(scratch))


def path_lines(dim: int):
    """Lines of a path file: points separated by commas, spaces or tabs, sometimes comments,
    headers, blank lines or anything."""
    point = st.tuples(point_text(dim), st.sampled_from([",", " ", "\t", ", "])).map(
        lambda pair: pair[0].replace(",", pair[1]))
    other = st.one_of(st.sampled_from(["x,y", "x y phi", "# a comment", "", "   ",
                                       "4,6 # a point", "\x00", "é"]), st.text(max_size=12))
    return sometimes(point, other, 5)


@PROFILE
@given(data=st.data(), kind=st.sampled_from(["fivebar", "rpr3"]),
       encoding=sometimes(st.just("utf-8"), st.sampled_from(["utf-16", "latin-1"]), 6))
def test_cli_certify_with_any_path_file(data, kind, encoding, capfd):
    lines = data.draw(st.lists(path_lines(2 if kind == "fivebar" else 3), max_size=6))
    with tempfile.TemporaryDirectory() as scratch:
        path = Path(scratch) / "path.csv"
        path.write_bytes("\n".join(lines).encode(encoding, errors="replace"))
        _run(["certify", kind, "--path-file", str(path)], capfd, Path(scratch), notes=True)


@PROFILE
@given(path=st.lists(st.lists(st.floats(-15, 15), min_size=2, max_size=2), min_size=1,
                     max_size=6),
       delimiter=st.sampled_from([",", " ", "\t", ", "]), header=st.booleans(),
       fmt=st.sampled_from(["%.18e", "%.6g", "%+.3f", "%r"]))
def test_path_files_round_trip(path, delimiter, header, fmt):
    """Any numbers written by numpy.savetxt read back as the same path."""
    from moveplan.core.parsing import read_path_file
    from moveplan.robots import load_robot

    array = np.array(path)
    with tempfile.TemporaryDirectory() as scratch:
        file = Path(scratch) / "path.txt"
        buffer = io.StringIO()
        if fmt == "%r":
            buffer.write(("x,y\n" if header else "") + "\n".join(
                delimiter.join(repr(float(v)) for v in row) for row in array) + "\n")
        else:
            np.savetxt(buffer, array, fmt=fmt, delimiter=delimiter,
                       header="x y" if header else "")
        file.write_text(buffer.getvalue())
        back = read_path_file(file, load_robot("fivebar"))
    tolerance = {"%.18e": 0.0, "%r": 0.0, "%.6g": 1e-5, "%+.3f": 5e-4}[fmt]
    np.testing.assert_allclose(back, array, rtol=tolerance, atol=tolerance)


#: lines of a path file that are neither a point nor a header: the file must be refused, the
#: line named (issue 27.1: the first two were once skipped as a header)
MALFORMED = {2: ["(3,5)", "4;6", "[4, 6]", "4,6,", "4,,6", "3", "4 6 7", "x1,y1", "x;y", "4,6)",
                 "p1: 4,6", "4.0.0,1", "1,2deg", "nan,1", "0x10,4", "1_000,2", "\u0663,4",
                 "x,y,z", "path", "4:6", "- 4,6"],
             3: ["(3,5,0)", "4;6;0", "1,2", "1,2,3,4", "x1,y1,phi1", "x,y", "1,2,0,", "1,2;0",
                 "0x1,2,3", "1,2,nan"]}
HEADERS = {2: ["x,y", "x y", "X\tY", '"x","y"', "x [m], y [m]", "pos_x,pos_y"],
           3: ["x,y,phi", "x y phi", '"x","y","phi"', "x [m],y [m],phi (rad)"]}
COMMENTS = ["# a comment", "# 4,6 is C", "#", "  # (3,5) commented out"]


@st.composite
def path_files(draw, dim: int):
    """A path file as (lines, kinds, values): each line's text, what it is ('point', 'header',
    'comment', 'blank', 'bad') and, for points, the values its numbers stand for."""
    lines, kinds, values = [], [], []
    for _ in range(draw(st.integers(0, 7))):
        kind = draw(st.sampled_from(["point"] * 4 + ["header", "comment", "blank", "bad"]))
        value = None
        if kind == "point":
            value = draw(st.lists(st.floats(-15, 15, allow_subnormal=False), min_size=dim,
                                  max_size=dim))
            fmt = draw(st.sampled_from([repr, "{:.6e}".format, "{:+.3f}".format, "{:g}".format]))
            texts = [fmt(v) for v in value]
            value = [float(t) for t in texts]  # what the text says, exactly
            text = draw(st.sampled_from([",", " ", "\t", ", ", " , "])).join(texts)
            text += draw(st.sampled_from(["", "", " # a point", "\t#7,7"]))
        elif kind == "header":
            text = draw(st.sampled_from(HEADERS[dim]))
        elif kind == "comment":
            text = draw(st.sampled_from(COMMENTS))
        elif kind == "blank":
            text = draw(st.sampled_from(["", "   ", "\t"]))
        else:
            text = draw(st.sampled_from(MALFORMED[dim]))
        text = draw(st.sampled_from(["", "  "])) + text  # leading blanks
        lines.append(text)
        kinds.append(kind)
        values.append(value)
    return lines, kinds, values


def _expected(kinds: list[str]) -> int | None:
    """The 1-based number of the first line the file must be refused for (a malformed line, or
    a header that is not the first line holding anything), or None when it must be read."""
    first = True
    for number, kind in enumerate(kinds, start=1):
        if kind in ("comment", "blank"):
            continue
        if kind == "bad" or (kind == "header" and not first):
            return number
        first = False
    return None


@PROFILE
@given(data=st.data(), kind=st.sampled_from(["fivebar", "rpr3"]), bom=st.booleans(),
       newline=st.sampled_from(["\n", "\r\n"]))
def test_no_path_file_line_is_lost(data, kind, bom, newline, capfd):
    """Every point line of a path file is in the path, in order, or the file is refused with an
    error naming a line that is not a point; a header is only ever the first line holding
    anything, and its skip is said (issue 27.1)."""
    from moveplan.core.parsing import load_path_file
    from moveplan.errors import InputError
    from moveplan.robots import load_robot

    robot = load_robot(kind)
    lines, kinds, values = data.draw(path_files(robot.dof))
    text = ("\ufeff" if bom else "") + newline.join(lines) + newline
    points = [v for k, v in zip(kinds, values) if k == "point"]
    refused_at = _expected(kinds)
    event(f"refused at line {refused_at}" if refused_at else f"{len(points)} points")
    with tempfile.TemporaryDirectory() as scratch:
        file = Path(scratch) / "path.csv"
        file.write_bytes(text.encode("utf-8"))
        try:
            read = load_path_file(file, robot)
        except InputError as error:
            message = str(error)
            if refused_at is None:  # no bad line: only an empty file may be refused
                assert not points and "holds no point" in message, (lines, message)
            else:
                assert message.startswith(f"{file}:{refused_at}: "), (lines, message)
                assert "is not a point" in message and "header" in message
        else:
            assert refused_at is None and points, (lines, kinds)
            np.testing.assert_array_equal(read.points, np.array(points))  # exact, in order
            header = [n for n, k in enumerate(kinds, start=1) if k == "header"]
            assert read.header == (None if not header else (header[0], lines[header[0] - 1]
                                                             .strip())), (lines, read.header)
            # the independent count: every line with a digit outside its comment is a point
            digits = [line for line in text.removeprefix("\ufeff").splitlines()
                      if any(c.isdigit() for c in line.split("#", 1)[0])]
            assert len(read.points) == len(digits), lines
        # the command line: the same verdict, the header said on stderr, nothing else
        answer = Path(scratch) / "answer.json"
        status = main(["certify", kind, "--path-file", str(file), "--json", str(answer),
                       "--ignore-collisions"])
        err = capfd.readouterr().err.splitlines()
        if refused_at is None and points:
            assert status == 0, err
            document = json.loads(answer.read_text(encoding="utf-8"))
            assert len(document["path"]) == len(points)
            header = [n for n, k in enumerate(kinds, start=1) if k == "header"]
            assert err == [f"moveplan: note: {file}:{n}: skipped the header "
                           f"{lines[n - 1].strip()!r} (column names, not a point)"
                           for n in header], err
        else:
            assert status == 2 and len(err) == 1 and err[0].startswith("moveplan: error: ")
            assert not answer.exists()


# --------------------------------------------------------------------------------- options
def option_text(valid):
    """Command-line text of an option value: ``valid`` mostly, sometimes odd numbers or text."""
    odd = st.one_of(WEIRD_TEXT, st.sampled_from(["18446744073709551616", "4294967296", "0",
                                                 "-1", "1.5", "1e-9", "+3", " 4"]))
    return sometimes(valid, odd, 4)


@pytest.mark.slow
@PROFILE
@given(kind=sometimes(st.just("fivebar"), st.just("rpr3"), 3),
       depth=option_text(st.integers(2, 5).map(str)),
       min_depth=st.one_of(st.none(), option_text(st.integers(1, 4).map(str))),
       q_depth=st.one_of(st.none(), option_text(st.integers(1, 4).map(str))),
       out=st.booleans())
def test_cli_aspects_with_any_depths(kind, depth, min_depth, q_depth, out, capfd):
    # keep maps small (this tests the options, not the machine): valid depths above the
    # limit, as the command line reads them, become the limit
    limit = 3 if kind == "rpr3" else 5
    depth, q_depth = (str(min(_whole(d), limit)) if _whole(d) is not None else d
                      for d in (depth, q_depth))
    argv = ["aspects", kind, "--depth", depth, "--quiet"]
    argv += [] if min_depth is None else ["--min-depth", min_depth]
    argv += [] if q_depth is None else ["--q-depth", q_depth]
    with tempfile.TemporaryDirectory() as scratch:
        argv += ["--out", str(Path(scratch) / "maps")] if out else []
        _run(argv, capfd, Path(scratch))


def _whole(text):
    """The whole number the command line reads from ``text``, or None."""
    from moveplan.core.parsing import whole_number

    try:
        return None if text is None else whole_number(text)
    except Exception:  # argparse.ArgumentTypeError: not a whole number
        return None


#: poses of the coarse five-bar map: in free aspects, and one in none (below the base)
POSES = st.sampled_from(["4,6", "1,6", "10,4", "11,-2", "5,6", "4,-6", "4,0"])
SMALL_TIME = st.sampled_from(["0.02", "0.05", "0.01"])


@PROFILE
@given(start=sometimes(POSES, point_text(2), 4), goal=sometimes(POSES, point_text(2), 4),
       via=st.lists(sometimes(POSES, point_text(2), 4), max_size=2),
       planner=sometimes(st.sampled_from(["RRTConnect", "RRT", "PRM", "KPIECE1", "BITstar"]),
                         st.sampled_from(["NoSuchPlanner", "", "rrt"]), 6),
       space=sometimes(st.sampled_from(["projected", "atlas", "tangent"]),
                       st.sampled_from(["curved", ""]), 6),
       time_limit=option_text(SMALL_TIME).filter(lambda t: _small_positive(t)),
       seed=st.one_of(st.none(), option_text(st.integers(1, 2**32 - 1).map(str))),
       ignore=st.booleans())
@pytest.mark.slow  # (a fuzz run: CI's profile)
def test_cli_plan_with_any_options(small_map, start, goal, via, planner, space, time_limit,
                                   seed, ignore, capfd):
    _, map_file = small_map
    argv = ["plan", "fivebar", "--start", start, "--goal", goal, "--planner", planner,
            "--space", space, "--time", time_limit, "--aspects", str(map_file)]
    for point in via:
        argv += ["--via", point]
    argv += [] if seed is None else ["--seed", seed]
    argv += ["--ignore-collisions"] if ignore else []
    with tempfile.TemporaryDirectory() as scratch:
        _run(argv, capfd, Path(scratch))


def _small_positive(text: str) -> bool:
    """Planner time limits that keep an example short (or are not a number at all)."""
    try:
        value = float(text)
    except ValueError:
        return True
    return not (math.isfinite(value) and value > 0.05)


API_POSES = st.sampled_from([(4.0, 6.0), (1.0, 6.0), (10.0, 4.0), (11.0, -2.0), (4.0, -6.0)])
BAD_TIMES = st.one_of(st.sampled_from([0.0, -1.0, math.nan, math.inf, True, 10**400, "0.1"]),
                      JUNK.filter(lambda v: not isinstance(v, (int, float))
                                  or isinstance(v, bool) or not v > 0.05))


@PROFILE
@given(start=sometimes(API_POSES, _pose_arrays(2), 4),
       goal=sometimes(API_POSES, _pose_arrays(2), 4),
       via=sometimes(st.lists(API_POSES, max_size=2), JUNK, 6),
       time_limit=sometimes(st.sampled_from([0.02, 0.05, 0.01]), BAD_TIMES, 4),
       seed=st.one_of(st.none(), sometimes(st.integers(1, 2**32 - 1),
                                           st.one_of(st.integers(-5, 2**65), JUNK), 4)),
       attempts=sometimes(st.sampled_from([1, 2]), st.sampled_from([0, -1, 1.5, True, None]),
                          4),
       space=sometimes(st.sampled_from(["projected", "atlas", "tangent"]), JUNK, 8),
       planner=sometimes(st.sampled_from(["RRTConnect", "RRT", "PRM"]), JUNK, 8),
       collisions=st.booleans())
def test_plan_with_any_arguments(small_map, start, goal, via, time_limit, seed, attempts,
                                 space, planner, collisions):
    from moveplan.planning import PlanResult, plan

    amap, _ = small_map
    result = _api(lambda: plan(amap.robot, start, goal, via=via, aspect_map=amap,
                               time=time_limit, seed=seed, attempts=attempts, space=space,
                               planner=planner, collisions=collisions))
    if isinstance(result, PlanResult):
        from moveplan.planning.motion import STATUSES

        assert result.status in STATUSES  # the documented ones, not_found included
        from moveplan.core.files import to_jsonable

        json.dumps(to_jsonable(result.to_json()), allow_nan=False)  # as the CLI writes it
        assert isinstance(result.summary(), str)


# ------------------------------------------------------------------------------- map files
@st.composite
def damaged_maps(draw, original: bytes, metadata: dict, arrays: dict):
    kind = draw(st.sampled_from(["truncate", "flip", "metadata", "drop", "empty_npz", "zero",
                                 "random"]))
    if kind == "truncate":
        return original[: draw(st.integers(0, len(original) - 1))]
    if kind == "flip":
        data = bytearray(original)
        for _ in range(draw(st.integers(1, 8))):
            at = draw(st.integers(0, len(data) - 1))
            data[at] ^= draw(st.integers(1, 255))
        return bytes(data)
    buffer = io.BytesIO()
    if kind == "empty_npz":
        np.savez(buffer)
        return buffer.getvalue()
    if kind == "zero":
        return b""
    if kind == "random":
        return draw(st.binary(max_size=200))
    kept = dict(arrays)
    meta = json.loads(json.dumps(metadata))
    if kind == "drop":
        kept.pop(draw(st.sampled_from(sorted(kept))))
    else:
        key = draw(st.sampled_from([*sorted(meta), "robot.type", "charts.0", "aspects.0"]))
        head, _, tail = key.partition(".")
        value = draw(JUNK)
        if tail and isinstance(meta.get(head), (list, dict)) and meta[head]:
            container = meta[head]
            if isinstance(container, list):
                container[0] = value
            else:
                container[tail] = value
        elif draw(st.booleans()):
            meta[head] = value
        else:
            meta.pop(head, None)
        kept["metadata"] = np.array(json.dumps(meta, allow_nan=True))
    np.savez(buffer, **kept)
    return buffer.getvalue()


@pytest.fixture(scope="module")
def map_parts(small_map):
    _, path = small_map
    original = path.read_bytes()
    with np.load(path, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    metadata = json.loads(str(arrays["metadata"]))
    with zipfile.ZipFile(path) as archive:
        assert "metadata.npy" in archive.namelist()
    return original, metadata, arrays


@PROFILE
@given(data=st.data())
def test_load_any_damaged_map_file(map_parts, data):
    from moveplan.aspects import AspectMap

    original, metadata, arrays = map_parts
    content = data.draw(damaged_maps(original, metadata, arrays))
    with tempfile.TemporaryDirectory() as scratch:
        path = Path(scratch) / "map.npz"
        path.write_bytes(content)
        loaded = _api(lambda: AspectMap.load(path))
        if isinstance(loaded, AspectMap):
            _api(lambda: loaded.locate(np.array([[4.0, 6.0]])))


@PROFILE
@given(data=st.data(), command=st.sampled_from(["certify", "plan"]))
def test_cli_with_any_damaged_map_file(map_parts, data, command, capfd):
    original, metadata, arrays = map_parts
    content = data.draw(damaged_maps(original, metadata, arrays))
    with tempfile.TemporaryDirectory() as scratch:
        path = Path(scratch) / "map.npz"
        path.write_bytes(content)
        task = (["--path", "4,6 10,4"] if command == "certify"
                else ["--start", "4,6", "--goal", "10,4", "--time", "0.02"])
        _run([command, "fivebar", *task, "--aspects", str(path)], capfd, Path(scratch))
