"""Bad input is refused with a MoveplanError (CLI: exit 2, one stderr line), at the shared
validation: robot parameters, poses and paths, seeds, maps made for another robot.

Tolerances: ``PI_ROUNDING = 1e-4`` rad, the documented slack for a printed rounding of pi.
"""

from __future__ import annotations

import json

import pytest

from moveplan.cli import main

TINY_LIMITS = {"type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 5, "L4": 5,
               "joint_limits": [[0, 1e-6], [3, 3.000001]]}


def _one_line_error(capsys) -> str:
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("moveplan: error: "), captured.err
    return lines[0]


def test_a_workspace_of_zero_measure_is_a_clear_error(tmp_path, capsys):
    """Joint limits this narrow leave W too thin for the tree: the summary divided by |W| = 0
    after writing --json; now nothing is written and the message says what is wrong."""
    robot = tmp_path / "thin.json"
    robot.write_text(json.dumps(TINY_LIMITS))
    answer = tmp_path / "answer.json"
    assert main(["aspects", str(robot), "--depth", "6", "--quiet", "--json", str(answer)]) == 2
    assert "zero measure" in _one_line_error(capsys)
    assert not answer.exists()


# ------------------------------------------------------------- a map made for another robot
@pytest.fixture(scope="module")
def fivebar_map(tmp_path_factory):
    from moveplan.aspects import free_aspects
    from moveplan.robots import load_robot

    path = tmp_path_factory.mktemp("map") / "fivebar.npz"
    free_aspects(load_robot("fivebar"), depth=6, joint_space=False).save(path)
    return path


def _robot_file(tmp_path, **changes):
    data = {"type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 5, "L4": 5, **changes}
    path = tmp_path / "robot.json"
    path.write_text(json.dumps(data))
    return str(path)


def test_fingerprint_is_the_robots_type_and_parameters():
    from moveplan.robots import fingerprint, load_robot

    preset = fingerprint(load_robot("fivebar"))
    same = load_robot({"type": "fivebar", "L0": 8.0, "L1": 7, "L2": 7, "L3": 5, "L4": 5})
    assert fingerprint(same) == preset and len(preset) == 64
    for change in ({"L2": 7.000001}, {"link_radius": 0.1},
                   {"obstacles": [{"type": "circle", "center": [4.5, 0], "radius": 1}]},
                   {"joint_limits": [[-3, 3], [-3, 3]]}):
        other = load_robot({"type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 5, "L4": 5,
                            **change})
        assert fingerprint(other) != preset, change
    assert fingerprint(load_robot("rpr3")) != preset


@pytest.mark.parametrize("command", [
    ["certify", "{robot}", "--path", "4,6 10,4"],
    ["plan", "{robot}", "--start", "4,6", "--goal", "10,4", "--time", "0.2"],
])
@pytest.mark.parametrize("robot, expected", [
    ({"L2": 7.5}, "L2: 7.0 vs 7.5"),
    ({"obstacles": [{"type": "circle", "center": [4.5, 0], "radius": 1}]}, "obstacles"),
    ("rpr3", "type"),
])
def test_a_map_for_another_robot_is_refused(tmp_path, capsys, fivebar_map, command, robot,
                                            expected):
    name = robot if isinstance(robot, str) else _robot_file(tmp_path, **robot)
    argv = [a.format(robot=name) for a in command]
    if name == "rpr3":
        argv = [a.replace("4,6 10,4", "4,6,0 10,4,0") for a in argv]
        argv = [{"4,6": "4,6,0", "10,4": "10,4,0"}.get(a, a) for a in argv]
    answer = tmp_path / "answer.json"
    assert main([*argv, "--aspects", str(fivebar_map), "--json", str(answer)]) == 2
    line = _one_line_error(capsys)
    assert "another robot" in line and expected in line
    assert not answer.exists()


def test_a_map_for_the_same_robot_is_used(tmp_path, capsys, fivebar_map):
    robot = _robot_file(tmp_path)  # the preset's parameters, written as integers
    assert main(["certify", robot, "--path", "4,6 10,4", "--aspects", str(fivebar_map)]) == 0
    assert capsys.readouterr().err == ""
