"""Design parameters as ranges (issue 26): the design box, the interval robot, and verdicts for
every design, checked against point designs certified one by one and against a plain-numpy
model of the five-bar written apart from the library."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pytest
from cli_run import run_in_process
from enclosure_check import check_enclosures

from moveplan.certify import certify_path
from moveplan.certify.tolerance import certify_designs, largest_tolerance
from moveplan.errors import InputError, RobotDefinitionError
from moveplan.geometry.charts import ChartFunctions
from moveplan.robots import fingerprint, load_robot
from moveplan.robots.designs import find_ranges

CD = np.array([[4.0, 6.0], [10.0, 4.0]])
EFG = np.array([[3.0, 5.0], [6.0, 5.0], [10.0, 4.0]])
#: P crosses the base segment A1 A2: infeasible in every chart (the paper)
THROUGH_BASE = np.array([[4.0, 1.0], [4.0, -1.0]])
NOMINAL = {"L1": 7.0, "L2": 7.0, "L3": 5.0, "L4": 5.0}


def fivebar(tol: float, **extra) -> dict:
    data = {"type": "fivebar", "L0": 8}
    data.update({k: {"nominal": v, "tol": tol} for k, v in NOMINAL.items()})
    data.update(extra)
    return data


# ------------------------------------------------------------------ an independent five-bar
def _segment_distance(a, b, c, d):
    """Distance between planar segments ab and cd, (N,) (plain numpy, apart from moveplan)."""
    def cross(u, v):
        return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]

    def point_segment(p, s, e):
        t = np.clip(np.einsum("ij,ij->i", p - s, e - s)
                    / np.maximum(np.einsum("ij,ij->i", e - s, e - s), 1e-300), 0, 1)
        return np.linalg.norm(p - (s + t[:, None] * (e - s)), axis=1)

    d1, d2 = cross(b - a, c - a), cross(b - a, d - a)
    d3, d4 = cross(d - c, a - c), cross(d - c, b - c)
    crossing = (d1 * d2 < 0) & (d3 * d4 < 0)
    out = np.minimum.reduce([point_segment(a, c, d), point_segment(b, c, d),
                             point_segment(c, a, b), point_segment(d, a, b)])
    return np.where(crossing, 0.0, out)


def independent_margin(lengths, P, mode, det_sign) -> float:
    """The smallest margin of the five-bar chart ``(mode, det_sign)`` at poses P (N, 2): > 0
    exactly when every pose is in the chart (see :func:`independent_margins`)."""
    return float(np.min(independent_margins(lengths, P, mode, det_sign)))


def independent_margins(lengths, P, mode, det_sign, collisions: bool = True) -> np.ndarray:
    """The margin (N,) of the five-bar chart ``(mode, det_sign)`` at each pose of P (N, 2): the
    reach, sign det A and (with ``collisions``) the clearance of the pairs that share no joint,
    in plain numpy from the paper's model (docs/design.md section 1). > 0 exactly when the
    pose is in the chart."""
    L0, L1, L2, L3, L4 = lengths
    A = np.array([[0.0, 0.0], [L0, 0.0]])
    margins, B = [], []
    for i, (l, d) in enumerate(((L1, L2), (L3, L4))):
        w = P - A[i]
        r = np.linalg.norm(w, axis=1)
        margins += [r - abs(l - d), l + d - r]
        cos_alpha = np.clip((l * l + r * r - d * d) / (2 * l * r), -1, 1)
        theta = np.arctan2(w[:, 1], w[:, 0]) + mode[i] * np.arccos(cos_alpha)
        B.append(A[i] + l * np.stack([np.cos(theta), np.sin(theta)], axis=1))
    v1, v2 = P - B[0], P - B[1]
    margins.append(det_sign * 4 * (v1[:, 0] * v2[:, 1] - v1[:, 1] * v2[:, 0]))
    if not collisions:
        return np.min(np.stack(margins), axis=0)
    A1, A2 = (np.broadcast_to(a, P.shape) for a in A)
    pairs = [(A1, B[0], A2, B[1]), (A1, B[0], B[1], P), (B[0], P, A2, B[1]),
             (A1, A2, B[0], P), (A1, A2, B[1], P)]
    margins += [_segment_distance(*pair) for pair in pairs]
    # a proximal link meets the base away from its own joint: its elbow on the base segment
    for b in B:
        margins.append(_segment_distance(b, b, A1, A2))
    return np.min(np.stack(margins), axis=0)


def dense(path: np.ndarray, count: int = 2001) -> np.ndarray:
    """``count`` poses per segment of the polyline."""
    t = np.linspace(0, 1, count)[:, None]
    return np.concatenate([a + t * (b - a) for a, b in itertools.pairwise(path)])


# ------------------------------------------------------------------------------ the design box
def test_a_file_without_ranges_reads_as_before():
    data = {"type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 5, "L4": 5,
            "obstacles": [{"type": "circle", "center": [4.5, 0], "radius": 1}]}
    nominal, ranges = find_ranges(data)
    assert ranges == () and nominal == data
    robot = load_robot(data)
    assert robot.design_box is None
    preset = load_robot("fivebar")
    assert (certify_path(load_robot(data | {"obstacles": []}), EFG).to_json()
            == certify_path(preset, EFG).to_json())
    assert fingerprint(load_robot("fivebar")) == fingerprint(load_robot(fivebar(0.0) | {
        "L1": 7, "L2": 7, "L3": 5, "L4": 5}))


def test_the_box_gives_its_designs():
    robot = load_robot(fivebar(0.05, L0=[7.9, 8.1]))
    box = robot.design_box
    assert box.names == ("L0", "L1", "L2", "L3", "L4")
    # {"nominal", "tol"} is rounded outward: the box holds nominal +- tol exactly
    assert box.lower[1] <= 7 - 0.05 and box.upper[1] >= 7 + 0.05
    assert box.upper[1] - box.lower[1] < 0.1 + 1e-12
    assert fingerprint(robot) == fingerprint(load_robot("fivebar"))  # the nominal design
    assert fingerprint(box.design()) == fingerprint(load_robot("fivebar"))
    corner = box.design(box.corner(0b00011))
    assert (corner.L0, corner.L1, corner.L2) == (box.upper[0], box.upper[1], box.lower[2])
    assert box.design({"L3": 5.01}).L3 == 5.01
    with pytest.raises(InputError, match="outside its range"):
        box.design({"L3": 5.2})
    with pytest.raises(InputError, match="no ranged parameter"):
        box.design({"L9": 1})
    samples = box.sample(50, np.random.default_rng(1))
    assert np.all((samples >= box.lower) & (samples <= box.upper))


def test_ranges_on_legs_points_and_obstacles():
    data = {"type": "parallel", "platform": "point",
            "legs": [{"kind": "RR", "base": [0, [-0.1, 0.1]], "proximal": [6.9, 7.1],
                      "distal": 7, "radius": {"proximal": [0, 0.05], "distal": 0}},
                     {"kind": "RR", "base": [8, 0], "proximal": 5, "distal": 5}],
            "obstacles": [{"type": "circle", "center": [{"nominal": 4, "tol": 0.1}, 9],
                           "radius": [0.4, 0.5]}]}
    box = load_robot(data).design_box
    assert box.names == ("legs[0].proximal", "legs[0].base[1]", "legs[0].radius.proximal",
                         "obstacles[0].center[0]", "obstacles[0].radius")
    assert [p.role for p in box.parameters] == ["kinematic", "kinematic", "collision",
                                                "collision", "collision"]
    outer = box.interval_robot("outer").point.obstacles[0]
    inner = box.interval_robot("inner").point.obstacles[0]
    # every design's circle lies in the outer one and holds the inner one (plain geometry)
    for cx in (box.lower[3], box.upper[3]):
        for r in (box.lower[4], box.upper[4]):
            assert np.hypot(cx - outer.center[0], 9 - outer.center[1]) + r <= outer.radius
            assert np.hypot(cx - inner.center[0], 9 - inner.center[1]) + inner.radius <= r
    legs = box.interval_robot("outer").point.legs
    assert legs[0].radii["proximal"] == 0.05
    assert box.interval_robot("inner").point.legs[0].radii["proximal"] == 0.0


@pytest.mark.parametrize("change, message", [
    ({"L1": [7.1, 7.0]}, "needs lo <= hi"),
    ({"L1": {"nominal": 7, "tol": -0.1}}, "tol must be >= 0"),
    ({"L1": {"nominal": 7, "tol": float("inf")}}, "finite"),
    ({"L1": {"nominal": 7}}, "a range is"),
    ({"L1": [True, 7]}, "L1 must be a number"),
    ({"joint_limits": {"nominal": 1, "tol": 0.1}}, "a range is allowed only"),
    ({"L0": [8, 30]}, "cannot be built, at L0 = 30"),
    ({"L1": [-1, 7]}, "cannot be built"),
])
def test_bad_ranges_are_one_line(change, message):
    with pytest.raises(RobotDefinitionError, match=message):
        load_robot({"type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 5, "L4": 5} | change)


def test_a_leg_that_is_not_an_object_is_named_even_beside_ranges():
    legs = [5, {"kind": "RR", "base": [8, 0], "proximal": [4.9, 5.1], "distal": 5}]
    with pytest.raises(RobotDefinitionError, match="legs\\[0\\] must be an object with a 'kind'"):
        load_robot({"type": "parallel", "platform": "point", "legs": legs})


def test_ranges_on_counts_flags_and_names_are_refused():
    legs = [{"kind": "RR", "base": [0, 0], "proximal": 7, "distal": 7},
            {"kind": "RR", "base": [8, 0], "proximal": 5, "distal": 5}]
    for key, value in (("aspect_depth", {"nominal": 6, "tol": 1}),
                       ("name", {"nominal": "a", "tol": 0}),
                       ("base_body", {"nominal": 1, "tol": 1})):
        with pytest.raises(RobotDefinitionError, match="a range is allowed only"):
            load_robot({"type": "parallel", "platform": "point", "legs": legs, key: value})


# ---------------------------------------------------------------------- the interval robot
def test_enclosures_hold_every_design_and_pose():
    """The interval robot's enclosures on pose boxes hold the watched functions of point
    designs drawn from the box at poses drawn from the pose box (both floating point, with a
    relative slack of 1e-9 for their rounding)."""
    robot = load_robot(fivebar(0.05, L0=[7.95, 8.05], link_radius=[0.0, 0.1],
                               obstacles=[{"type": "circle", "center": [4, [8.5, 9.5]],
                                           "radius": 0.5}]))
    box = robot.design_box
    functions = ChartFunctions(box.interval_robot("outer"))
    rng = np.random.default_rng(7)
    corners = rng.uniform([2.0, 1.0], [10.0, 8.0], (60, 2))
    lower, upper = corners, corners + rng.uniform(0.0, 0.3, (60, 2))
    upper[:10] = lower[:10]  # poses: boxes of width zero
    # designs at the box's corners (each range at an end) and inside it
    designs = np.vstack([box.corner(0), box.corner((1 << len(box)) - 1), box.sample(10, rng)])
    assert box.names[5:] == ("link_radius", "obstacles[0].center[1]")
    designs[:, 5] = box.upper[5]  # radius: the outer bodies are those of the largest radius
    designs[:, 6] = box.nominal[6]  # the obstacle at the centre of its box
    points = [ChartFunctions(box.design(values)) for values in designs]
    _, apart_checked = check_enclosures(functions, points, lower, upper, range(4), rng)
    assert apart_checked > 1000


# ---------------------------------------------------------------- verdicts for every design
@pytest.mark.slow
def test_cd_is_feasible_for_every_design_and_each_design_agrees():
    robot = load_robot(fivebar(0.05))
    cert = certify_designs(robot, CD)
    assert cert.verdict == "feasible" and cert.proof
    doc = cert.to_json()
    assert doc["designs"][0]["name"] == "L1" and doc["witnesses"] == []
    chart = cert.every_design.candidates[cert.every_design.chart_index]
    box = robot.design_box
    for values in np.vstack([box.corners(), box.sample(24, np.random.default_rng(3))]):
        design = box.design(values)
        single = certify_path(design, CD)
        assert single.feasible and single.proof
        lengths = (8.0, *values)
        assert independent_margin(lengths, dense(CD), chart.working_mode, chart.det_sign) > 0


def test_a_path_through_the_base_is_infeasible_for_every_design():
    robot = load_robot(fivebar(0.05))
    cert = certify_designs(robot, THROUGH_BASE)
    assert cert.verdict == "infeasible" and cert.proof
    box = robot.design_box
    charts = [(mode, sign) for sign in (1, -1) for mode in ((1, 1), (1, -1), (-1, 1), (-1, -1))]
    for values in box.sample(12, np.random.default_rng(4)):
        single = certify_path(box.design(values), THROUGH_BASE)
        assert not single.feasible and single.proof
        for mode, sign in charts:  # no chart holds it in plain numpy either
            assert independent_margin((8.0, *values), dense(THROUGH_BASE), mode, sign) <= 0


def test_efg_depends_and_its_witnesses_recertify():
    """EFG is infeasible for the nominal design, where the elbow B2 = (3, 0) touches the base
    at E = (3, 5) in chart (+,+) det+; shorter links clear it: the verdict depends."""
    robot = load_robot(fivebar(0.05))
    cert = certify_designs(robot, EFG)
    assert cert.verdict == "depends" and cert.proof
    feasible, infeasible = cert.witnesses
    assert feasible.feasible and not infeasible.feasible
    box = robot.design_box
    for witness in (feasible, infeasible):
        again = certify_path(box.design(witness.design), EFG)
        assert (again.feasible, again.proof) == (witness.feasible, True)
    chosen = feasible.certificate.candidates[feasible.certificate.chart_index]
    lengths = (8.0, *(feasible.design[k] for k in ("L1", "L2", "L3", "L4")))
    assert independent_margin(lengths, dense(EFG), chosen.working_mode, chosen.det_sign) > 0
    nominal = (8.0, 7.0, 7.0, 5.0, 5.0)
    assert independent_margin(nominal, EFG[:1], (1, 1), 1) == pytest.approx(0, abs=1e-12)


def test_the_largest_tolerance_is_proven_where_it_says():
    search = largest_tolerance({"type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 5,
                                "L4": 5}, CD, ["L1", "L3"], high=0.1, steps=1, samples=0,
                               boxes=1)
    assert search.proven >= 0.1
    assert [v for t, v in search.steps if t == search.proven] == ["feasible"]
    with pytest.raises(InputError, match="cannot give a tolerance to 'L9': the robot file has "
                                         "no key 'L9'"):
        largest_tolerance({"type": "fivebar"}, CD, ["L9"])


def test_an_upper_bound_is_searched_for_when_the_bisection_met_no_proven_failure():
    """At +-0.6 the box of CD is undecided (neither verdict proven), at +-0.3 feasible: no
    tolerance tried refuted it, so boxes above are searched for a design proven infeasible,
    found at 1.5 x 0.6 (a proven upper bound)."""
    search = largest_tolerance({"type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 5,
                                "L4": 5}, CD, ["L1", "L3"], high=0.6, steps=1, samples=0,
                               boxes=1)
    assert search.steps[:2] == [(0.6, "undecided"), (0.3, "feasible")]
    assert search.proven == 0.3 and search.failed == 0.6
    assert search.refuted == pytest.approx(0.9)
    assert search.steps[2] == (search.refuted, "a design proven infeasible")


def test_a_tolerance_on_nested_numbers_is_refuted_where_a_design_fails():
    """Parameters named by their addresses in a description (a hexapod's base joint and attach
    point): the 90 deg turn at home height fails for every design (strokes), so no tolerance is
    proven and the first one tried is refuted."""
    gough = load_robot("gough").to_json()
    turn = np.array([[0, 0, 1.0, 0, 0, 0], [0, 0, 1.0, 0, 0, 0.5 * np.pi]])
    names = ["legs[0].base[0]", "legs[1].attach[1]"]
    search = largest_tolerance(gough, turn, names, high=0.01, steps=1, samples=0, boxes=1)
    assert search.parameters == tuple(names) and search.proven == 0
    assert [v for _, v in search.steps] == ["infeasible", "infeasible"]
    assert search.refuted == 0.005
    with pytest.raises(InputError, match=r"cannot give a tolerance to 'legs\[9\].base\[0\]': "
                                         r"legs has 6 entries \(0..5\)"):
        largest_tolerance(gough, turn, ["legs[9].base[0]"])


@pytest.mark.slow
def test_the_largest_tolerance_on_parameters_named_by_their_addresses():
    """A description's nested numbers (a hexapod's base joint and attach point): the proven
    tolerance holds when a design at its corner is certified alone."""
    gough = load_robot("gough").to_json()
    path = np.array([[0, 0, 1.0, 0, 0, 0], [0, 0, 1.05, 0, 0, 0.2]])
    names = ["legs[0].base[0]", "legs[1].attach[1]"]
    search = largest_tolerance(gough, path, names, high=0.5, steps=1, samples=0, boxes=1)
    assert search.proven == 0.25 and search.parameters == tuple(names)
    assert search.refuted is not None and search.refuted <= 0.75  # (a proven upper bound)
    corner = json.loads(json.dumps(gough))
    corner["legs"][0]["base"][0] += search.proven
    corner["legs"][1]["attach"][1] -= search.proven
    assert certify_path(load_robot(corner), path).feasible


def test_certify_command_under_tolerance(tmp_path):
    robot = tmp_path / "fivebar_tol.json"
    robot.write_text(json.dumps(fivebar(0.05)))
    out = tmp_path / "answer.json"
    run = run_in_process("certify", str(robot), "--path", "3,5 6,5 10,4", "--json", str(out))
    assert run.returncode == 0, run.stderr
    doc = json.loads(out.read_text())
    assert doc["verdict"] == "depends" and len(doc["witnesses"]) == 2
    assert {w["feasible"] for w in doc["witnesses"]} == {True, False}
    assert "found by a search" in doc["witness_search"]["found"]
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(fivebar(0.05) | {"L1": [7.2, 7.1]}))
    run = run_in_process("certify", str(bad), "--path", "4,6 10,4")
    assert run.returncode == 2 and run.stderr.count("\n") == 1 and "lo <= hi" in run.stderr


def test_a_box_proven_by_its_sub_boxes():
    """L1 in [6, 8]: no one chart is proven for the whole box at once, but each half is; the
    halves cover the box, and designs drawn from it are each feasible, in plain numpy too."""
    robot = load_robot({"type": "fivebar", "L0": 8, "L1": [6.0, 8.0], "L2": 7, "L3": 5,
                        "L4": 5})
    cert = certify_designs(robot, CD, samples=4, boxes=8)
    assert cert.verdict == "feasible" and cert.proof
    leaves = cert.design_boxes
    assert len(leaves) >= 2 and {leaf["verdict"] for leaf in leaves} == {"feasible"}
    ends = sorted((leaf["designs"][0]["low"], leaf["designs"][0]["high"]) for leaf in leaves)
    assert ends[0][0] == 6.0 and ends[-1][1] == 8.0
    assert all(a[1] == b[0] for a, b in itertools.pairwise(ends))
    box = robot.design_box
    for values in box.sample(10, np.random.default_rng(5)):
        # the chart its sub-box names holds the path for this design
        (leaf,) = [leaf for leaf in leaves if leaf["designs"][0]["low"] <= values[0]
                   < leaf["designs"][0]["high"]]
        chart = (tuple(leaf["chart"]["working_mode"]), leaf["chart"]["det_sign"])
        single = certify_path(box.design(values), CD, charts=[chart])
        assert single.feasible and single.proof, (values, chart)
        assert independent_margin((8.0, values[0], 7.0, 5.0, 5.0), dense(CD), *chart) > 0


@pytest.mark.slow  # (every line also run by the fast tests)
def test_an_upper_bound_is_a_design_proven_infeasible():
    """At +-0.75 on every link a corner of the box (L1 = 6.25, L3 = 5.75, L4 = 4.25) cannot
    follow CD; at +-0.05 none can fail (the box is proven feasible)."""
    from moveplan.certify.tolerance import _infeasible_design

    assert _infeasible_design(fivebar(0.75), CD, 0, {})
    assert not _infeasible_design(fivebar(0.05), CD, 0, {})
    corner = load_robot({"type": "fivebar", "L0": 8, "L1": 6.25, "L2": 6.25, "L3": 5.75,
                         "L4": 4.25})
    single = certify_path(corner, CD)
    assert not single.feasible and single.proof


def test_the_docstring_example_runs():
    import doctest

    from moveplan.certify import tolerance

    tests = doctest.DocTestFinder(recurse=False).find(tolerance.certify_designs,
                                                      "certify_designs", globs={})
    runner = doctest.DocTestRunner()
    for test in tests:
        runner.run(test)
    failed, attempted = runner.summarize(verbose=False)
    assert attempted >= 2 and failed == 0


def test_polygon_points_build_point_designs():
    """(Their bounds for every design: tests/test_tolerance_obstacles.py.)"""
    data = {"type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 5, "L4": 5,
            "obstacles": [{"type": "polygon",
                           "points": [[10, [1.9, 2.1]], [12, 2], [12, 4]]}]}
    box = load_robot(data).design_box
    assert box.names == ("obstacles[0].points[0][1]",)
    assert box.design([2.1]).obstacles[0].points[0] == (10.0, 2.1)


def test_the_interval_robot_s_workspace_holds_every_design_s():
    box = load_robot(fivebar(0.3, L0=[7.5, 8.5])).design_box
    bounds = box.interval_robot().workspace_bounds
    for values in box.sample(40, np.random.default_rng(6)):
        inner = box.design(values).workspace_bounds
        assert np.all(bounds[:, 0] <= inner[:, 0]) and np.all(inner[:, 1] <= bounds[:, 1])
    nominal = load_robot("fivebar").workspace_bounds
    assert np.all(bounds[:, 0] < nominal[:, 0]) and np.all(nominal[:, 1] < bounds[:, 1])


def test_a_box_of_one_design_answers_as_that_design():
    """tol = 0: the interval robot's parameters are points, and EFG, whose infeasibility on
    the paper's design rests on a touch at E, is proven infeasible as for the point robot."""
    for path, verdict in ((EFG, "infeasible"), (CD, "feasible")):
        cert = certify_designs(fivebar(0.0), path, samples=0, boxes=1)
        assert cert.verdict == verdict and cert.proof
        single = certify_path(load_robot("fivebar"), path)
        assert [c.feasible for c in cert.every_design.candidates] == [
            c.feasible for c in single.candidates]


@pytest.mark.parametrize("argv", [["pose", "--X", "4,6"]])
def test_commands_for_one_design_say_they_answer_for_the_nominal(argv):
    """A robot file with ranges given to a command that answers for one design: the answer is
    the nominal design's, and stderr says so in one line (never silently)."""
    from cli_run import run_in_process

    robot = str(Path(__file__).parent.parent / "examples" / "fivebar_tol.json")
    ranged = run_in_process(argv[0], robot, *argv[1:])
    nominal = run_in_process(argv[0], "fivebar", *argv[1:])
    assert ranged.returncode == nominal.returncode == 0, ranged.stderr
    assert ranged.stderr.splitlines() == [
        f"moveplan: note: {robot} gives design ranges (L1, L2, L3, L4); '{argv[0]}' answers "
        "for the nominal design only ('moveplan certify', 'verify', 'plan' and 'aspects' prove "
        "for every design)"]
    assert nominal.stderr == ""
    untimed = [[line for line in run.stdout.splitlines() if " s" not in line]
               for run in (ranged, nominal)]  # (timings differ)
    assert untimed[0] == untimed[1] and untimed[0]


@pytest.mark.slow
def test_a_violation_whose_place_moves_with_the_design_is_proven_further_on():
    """L1 in [5, 5.2], L3 in [6.5, 6.7]: EFG leaves every chart, but where it first leaves one
    moves with the design, so the pose just past the nominal crossing is no proof for every
    design (a contact); a pose deeper in the violation is (the search's deep probes). The
    verdict is infeasible for every design, and plain numpy finds every chart left at corner
    and random designs."""
    data = {"type": "fivebar", "L0": 8, "L1": [5.0, 5.2], "L2": 7, "L3": [6.5, 6.7], "L4": 5}
    cert = certify_designs(data, EFG, samples=0, boxes=1)
    assert cert.verdict == "infeasible" and cert.proof
    every = cert.every_design
    assert any(c.violation.contact for c in every.candidates)  # the case the probes decide
    assert all(c.proof and not c.feasible for c in every.candidates)
    box = load_robot(data).design_box
    poses = dense(EFG, 4001)
    for values in itertools.chain(box.corners(), box.sample(6, np.random.default_rng(2))):
        lengths = (8.0, values[0], 7.0, values[1], 5.0)
        for c in every.candidates:
            assert independent_margin(lengths, poses, c.working_mode, c.det_sign) <= 0, values


def test_a_sweep_of_a_file_with_ranges_says_it_sweeps_the_nominal(tmp_path):
    """Never silently: the plain sweep of a robot file with ranges sweeps its nominal design and
    says so on stderr; the certified atlas refuses it (its ranges come from --param)."""
    from cli_run import run_in_process

    robot = str(Path(__file__).parent.parent / "examples" / "fivebar_tol.json")
    run = run_in_process("sweep", robot, "--param", "L1=7", "--depth", "3", "--min-depth",
                         "3", "--no-joint-space", "--no-atlas", "--quiet", "--out",
                         str(tmp_path / "s"))
    assert run.returncode == 0, run.stderr
    assert run.stderr.splitlines() == [
        f"moveplan: note: {robot} gives design ranges (L1, L2, L3, L4); 'sweep' answers "
        "for the nominal design only ('moveplan certify', 'verify', 'plan' and 'aspects' prove "
        "for every design)"]
    paths = tmp_path / "efg.txt"
    paths.write_text("EFG: 3,5 6,5 10,4\n")
    refused = run_in_process("sweep", robot, "--param", "L1=6:8", "--paths", str(paths),
                             "--certified", "--out", str(tmp_path / "c"))
    assert refused.returncode == 2 and "without ranges" in refused.stderr


def test_the_workspace_box_of_many_ranges_holds_every_corner_design_s():
    """Ten ranged parameters (2^10 corners, more than the hull is taken over directly): the
    interval robot's workspace box still holds the workspace box of every corner design (the
    designs with L1 = L2 = 7.5 reach x = 15, which one-at-a-time designs miss)."""
    data = {"type": "fivebar", **{k: {"nominal": v, "tol": 0.5} for k, v in
                                  (("L0", 8), ("L1", 7), ("L2", 7), ("L3", 5), ("L4", 5))},
            "link_radius": [0, 0.01], "platform_radius": [0, 0.01],
            "obstacles": [{"type": "circle", "center": [[-30, -29.9], [-30, -29.9]],
                           "radius": [0.1, 0.2]}]}
    box = load_robot(data).design_box
    assert len(box) == 10
    bounds = box.interval_robot("outer").workspace_bounds
    for values in box.corners():
        corner = box.design(values).workspace_bounds
        assert np.all(bounds[:, 0] <= corner[:, 0]) and np.all(corner[:, 1] <= bounds[:, 1])
    assert bounds[0, 1] >= 15.0
