"""``moveplan pose`` (docs/design.md section 4): the JSON contract, the human table, bad input, and
``python -m moveplan`` against the ``moveplan`` console script.

Tolerance: ``CLOSE = 1e-9`` for values read back from the JSON document (written with full
float precision by json.dumps, so they round-trip exactly; the slack covers recomputation).
"""

from __future__ import annotations

import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from cli_run import run_in_process

from moveplan.geometry.collision import CollisionChecker
from moveplan.geometry.pose import configurations_at
from moveplan.robots import FiveBar

CLOSE = 1e-9
REQUIRED = {"q", "working_mode", "det_A", "det_sign", "collision_free", "collisions"}
ALL_MODES = {(1, 1), (1, -1), (-1, 1), (-1, -1)}
CONSOLE_SCRIPT = Path(sys.executable).parent / "moveplan"
DESIGN_FILE = {
    "type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 5, "L4": 5,
    "link_radius": 0.0, "platform_radius": 0.0,
    "joint_limits": [[-3.14159, 3.14159], [-3.14159, 3.14159]],
    "obstacles": [{"type": "circle", "center": [4.5, 0.0], "radius": 1.0},
                  {"type": "polygon", "points": [[10, 2], [12, 2], [12, 4]]}],
}


def run(*args: str, program=None, cwd=None) -> subprocess.CompletedProcess:
    """``moveplan ARGS``: in this process, or as ``program`` in a fresh one (the console
    script and ``python -m moveplan`` are compared in fresh processes, below)."""
    if program is None:
        return run_in_process(*args, cwd=cwd)
    command = list(program) if isinstance(program, tuple) else [str(program)]
    return subprocess.run([*command, *args], capture_output=True, text=True, timeout=60,
                          cwd=cwd)


def run_many(arg_lists, program=None) -> list[subprocess.CompletedProcess]:
    if program is None:
        return [run(*args) for args in arg_lists]
    with ThreadPoolExecutor(max_workers=4) as pool:
        return list(pool.map(lambda args: run(*args, program=program), arg_lists))


def one_document(text: str) -> dict:
    """Parse stdout that must hold exactly one JSON document (json.loads rejects extra data)."""
    document = json.loads(text)
    assert isinstance(document, dict)
    return document


def assert_bad_input(result: subprocess.CompletedProcess) -> str:
    assert result.returncode == 2, (result.returncode, result.stdout, result.stderr)
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].strip(), result.stderr
    assert "Traceback" not in result.stderr
    assert result.stdout == ""
    return lines[0]


@pytest.fixture(scope="module")
def robot_file(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("robot") / "design.json"
    path.write_text(json.dumps(DESIGN_FILE))
    return path


@pytest.fixture(scope="module")
def pose_46():
    return run("pose", "fivebar", "--X", "4,6", "--json", "-")


# ---------------------------------------------------------------------------- JSON contract
def test_pose_json_has_the_contract_keys(pose_46):
    assert pose_46.returncode == 0 and pose_46.stderr == ""
    document = one_document(pose_46.stdout)
    configurations = document["configurations"]
    assert len(configurations) == 4
    robot = FiveBar.preset()
    names = set(CollisionChecker(robot).pairs)
    modes = set()
    for entry in configurations:
        assert REQUIRED <= set(entry)
        q = np.array(entry["q"], dtype=float)
        assert q.shape == (2,)
        mode = tuple(entry["working_mode"])
        assert mode in ALL_MODES
        modes.add(mode)
        X = np.array([[4.0, 6.0]])
        assert np.max(np.abs(robot.constraint(X, q[None]))) < CLOSE
        assert tuple(robot.working_mode_of(X, q[None])[0]) == mode
        assert abs(entry["det_A"] - robot.det_A(X, q[None])[0]) < CLOSE
        assert entry["det_sign"] == int(np.sign(entry["det_A"])) and entry["det_sign"] in (1, -1)
        assert isinstance(entry["collision_free"], bool)
        assert entry["collision_free"] == (entry["collisions"] == [])
        for pair in entry["collisions"]:
            assert len(pair) == 2 and tuple(pair) in names
    assert modes == ALL_MODES


def test_pose_json_matches_the_api(pose_46):
    document = one_document(pose_46.stdout)
    api = configurations_at(FiveBar.preset(), [4.0, 6.0])
    by_mode = {tuple(c["working_mode"]): c for c in document["configurations"]}
    assert len(api) == len(by_mode) == 4
    for c in api:
        entry = by_mode[c.working_mode]
        np.testing.assert_allclose(entry["q"], c.q, rtol=0, atol=CLOSE)
        assert entry["collisions"] == [list(p) for p in c.collisions]
    # (4, 6) in mode (-,+) has leg 1's distal link across the base and across leg 2
    assert ["base", "leg1.distal"] in by_mode[(-1, 1)]["collisions"]
    assert by_mode[(1, 1)]["collision_free"]


def test_unreachable_pose_gives_an_empty_list():
    for result in run_many([("pose", "fivebar", "--X", "40,6", "--json", "-"),
                            ("pose", "fivebar", "--X", "0,0", "--json", "-")]):
        assert result.returncode == 0 and result.stderr == ""
        assert one_document(result.stdout)["configurations"] == []


def test_json_file_is_written(tmp_path, pose_46):
    out = tmp_path / "sub" / "pose.json"
    result = run("pose", "fivebar", "--X", "4,6", "--json", str(out))
    assert result.returncode == 0 and result.stderr == ""
    document = one_document(out.read_text())
    assert document == one_document(pose_46.stdout)
    assert "4 configuration(s)" in result.stdout  # the table still goes to stdout
    assert not list(out.parent.glob(".*.tmp"))  # no temporary file left behind


def test_human_table_mentions_every_working_mode():
    result = run("pose", "fivebar", "--X", "4,6")
    assert result.returncode == 0 and result.stderr == ""
    for mode in ["(+,+)", "(+,-)", "(-,+)", "(-,-)"]:
        assert mode in result.stdout
    assert "4 configuration(s)" in result.stdout
    assert "base/leg1.distal" in result.stdout  # collisions are named
    with pytest.raises(json.JSONDecodeError):
        json.loads(result.stdout)


def test_a_robot_file_works_as_robot(robot_file):
    result = run("pose", str(robot_file), "--X", "4,6", "--json", "-")
    assert result.returncode == 0, result.stderr
    document = one_document(result.stdout)
    assert document["robot"]["type"] == "fivebar"
    assert len(document["robot"]["obstacles"]) == 2
    configurations = document["configurations"]
    assert {tuple(c["working_mode"]) for c in configurations} == ALL_MODES
    # the circle at (4.5, 0) of radius 1 lies across the base: the fixed base itself is not a
    # collision, but proximal links that pass through the circle are; (+,-) stays clear of it
    by_mode = {tuple(c["working_mode"]): c for c in configurations}
    for entry in configurations:
        assert all("base" not in pair or "obstacle1" not in pair for pair in entry["collisions"])
    assert ["leg2.proximal", "obstacle1"] in by_mode[(1, 1)]["collisions"]
    assert by_mode[(1, -1)]["collision_free"] is True


def test_negative_coordinates_are_points_not_options():
    result = run("pose", "fivebar", "--X", "-1,-3", "--json", "-")
    assert result.returncode == 0, result.stderr
    document = one_document(result.stdout)
    assert document["X"] == [-1.0, -3.0] and len(document["configurations"]) == 4


# ------------------------------------------------------------------------------ bad input
BAD_ARGUMENTS = {
    "one number": ["pose", "fivebar", "--X", "4"],
    "three numbers": ["pose", "fivebar", "--X", "4,6,1"],
    "letters": ["pose", "fivebar", "--X", "a,b"],
    "nan": ["pose", "fivebar", "--X", "nan,1"],
    "inf": ["pose", "fivebar", "--X", "4,inf"],
    "empty coordinate": ["pose", "fivebar", "--X", "4,"],
    "missing --X": ["pose", "fivebar"],
    "missing value": ["pose", "fivebar", "--X"],
    "missing robot": ["pose", "--X", "4,6"],
    "unknown option": ["pose", "fivebar", "--X", "4,6", "--colour"],
    "unknown subcommand": ["frobnicate", "fivebar"],
    # bare 'moveplan' is no error: it prints the help, exit 0 (tests/test_cli_help.py)
    "unknown preset": ["pose", "sixbar", "--X", "4,6"],
    "unwritable --json": ["pose", "fivebar", "--X", "4,6", "--json", "/dev/null/out.json"],
}


@pytest.fixture(scope="module")
def bad_runs():
    return dict(zip(BAD_ARGUMENTS, run_many(BAD_ARGUMENTS.values())))


@pytest.mark.parametrize("case", sorted(BAD_ARGUMENTS))
def test_bad_input_exits_2_with_one_line(case, bad_runs):
    line = assert_bad_input(bad_runs[case])
    assert line.startswith("moveplan")


def test_bad_pose_messages_say_what_is_wrong(bad_runs):
    assert "--X" in bad_runs["one number"].stderr and "x,y" in bad_runs["one number"].stderr
    assert "'a'" in bad_runs["letters"].stderr
    assert "finite" in bad_runs["nan"].stderr
    assert "frobnicate" in bad_runs["unknown subcommand"].stderr
    assert "pose" in bad_runs["unknown subcommand"].stderr  # the allowed choices


# ---------------------------------------------------------------- python -m vs console script
SAME_ARGUMENTS = [
    ["pose", "fivebar", "--X", "4,6", "--json", "-"],
    ["pose", "fivebar", "--X", "4,6"],
    ["pose", "fivebar", "--X", "40,6"],
    ["pose", "fivebar", "--X", "a,b"],
    ["frobnicate"],
    ["--version"],
]


@pytest.mark.slow
def test_python_m_and_the_console_script_behave_the_same():
    assert CONSOLE_SCRIPT.exists()
    module = run_many(SAME_ARGUMENTS, program=(sys.executable, "-m", "moveplan"))
    script = run_many(SAME_ARGUMENTS, program=CONSOLE_SCRIPT)
    for args, a, b in zip(SAME_ARGUMENTS, module, script):
        assert (a.returncode, a.stdout, a.stderr) == (b.returncode, b.stdout, b.stderr), args
    assert [r.returncode for r in module] == [0, 0, 0, 2, 2, 0]
