"""Bad input is refused with a MoveplanError (CLI: exit 2, one stderr line), at the shared
validation: robot parameters, poses and paths, seeds, maps made for another robot.

Tolerances: ``PI_ROUNDING = 1e-4`` rad, the documented slack for a printed rounding of pi.
"""

from __future__ import annotations

import json
import math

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


@pytest.mark.parametrize("call", ["plan", "certify_path"])
def test_the_library_refuses_a_map_for_another_robot(fivebar_map, call):
    # the check lives in plan() and certify_path(), not only on the command line: a map of
    # the preset would otherwise answer, and call proven, questions about another five-bar
    import numpy as np

    from moveplan.aspects import AspectMap
    from moveplan.certify import certify_path
    from moveplan.errors import InputError
    from moveplan.planning import plan
    from moveplan.robots import FiveBar

    amap = AspectMap.load(fivebar_map)
    other = FiveBar(L2=7.5)
    with pytest.raises(InputError, match=r"another robot .*L2: 7.0 vs 7.5"):
        if call == "plan":
            plan(other, (4, 6), (10, 4), aspect_map=amap, time=0.1)
        else:
            certify_path(other, np.array([[4.0, 6.0], [10.0, 4.0]]), aspect_map=amap)
    # the same robot passes the check
    assert certify_path(FiveBar(), np.array([[4.0, 6.0], [10.0, 4.0]]),
                        aspect_map=amap).feasible


def test_a_map_for_the_same_robot_is_used(tmp_path, capsys, fivebar_map):
    robot = _robot_file(tmp_path)  # the preset's parameters, written as integers
    assert main(["certify", robot, "--path", "4,6 10,4", "--aspects", str(fivebar_map)]) == 0
    assert capsys.readouterr().err == ""


# ------------------------------------------------------------------- the shared validation
@pytest.mark.parametrize("call", ["certify_path", "plan", "locate", "inverse_check"])
@pytest.mark.parametrize("value", ["4,6 10,4", "4,6", b"4,6", [["4", "6"]], [[4, 6], [3]],
                                   [1j, 2], [True, False], [10**400, 1], {"x": 4}, None])
def test_poses_that_are_not_numbers_raise_moveplan_errors(call, value):
    from moveplan.aspects import free_aspects
    from moveplan.certify import certify_path
    from moveplan.errors import InputError
    from moveplan.planning import plan
    from moveplan.robots import load_robot

    robot = load_robot("fivebar")
    calls = {
        "certify_path": lambda: certify_path(robot, value),
        "plan": lambda: plan(robot, value, (10, 4), aspect_map=_small_map()),
        "locate": lambda: _small_map().locate(value),
        "inverse_check": lambda: robot.check_poses(value),
    }
    with pytest.raises(InputError):
        calls[call]()
    del free_aspects


_MAP = []


def _small_map():
    from moveplan.aspects import free_aspects
    from moveplan.robots import load_robot

    if not _MAP:
        _MAP.append(free_aspects(load_robot("fivebar"), depth=5, joint_space=False))
    return _MAP[0]


@pytest.mark.parametrize("spec", [None, 3, 2.5, ["fivebar"], b"fivebar", object()])
def test_load_robot_of_a_non_robot_raises_a_moveplan_error(spec):
    from moveplan.errors import RobotDefinitionError
    from moveplan.robots import load_robot

    with pytest.raises(RobotDefinitionError, match="preset name"):
        load_robot(spec)


@pytest.mark.parametrize("lengths, message", [
    ((24, 7, 7, 5, 5), "single point"),  # L0 = L1 + L2 + L3 + L4: the legs touch stretched
    ((24.0000000001, 7, 7, 5, 5), "single point"),  # a printed rounding of the same
    ((5, 7, 1, 0.5, 0.5), "single point"),  # leg 2 only touches leg 1's inner circle
    ((5, 0.5, 0.5, 7, 1), "single point"),  # and the other way round
    ((25, 7, 7, 5, 5), "cannot close"),
])
def test_a_single_point_workspace_is_refused_with_the_reason(lengths, message, capsys,
                                                             tmp_path):
    from moveplan.errors import RobotDefinitionError
    from moveplan.robots import FiveBar

    with pytest.raises(RobotDefinitionError, match=message):
        FiveBar(*lengths)
    robot = tmp_path / "robot.json"
    robot.write_text(json.dumps({"type": "fivebar",
                                 **dict(zip(("L0", "L1", "L2", "L3", "L4"), lengths))}))
    assert main(["aspects", str(robot), "--depth", "4", "--quiet"]) == 2
    assert message in _one_line_error(capsys)


def test_a_five_bar_whose_legs_overlap_a_little_is_accepted():
    from moveplan.robots import FiveBar

    robot = FiveBar(23.9, 7, 7, 5, 5)
    assert robot.workspace_bounds[0, 1] - robot.workspace_bounds[0, 0] > 0


PI_ROUNDING = 1e-4


@pytest.mark.parametrize("printed", [3.14159, 3.1416, 3.141593, 3.14159265, math.pi])
def test_joint_limits_at_a_printed_pi_are_taken_as_pi(printed):
    from moveplan.robots import FiveBar, load_robot

    robot = FiveBar(joint_limits=[[-printed, printed], [-printed, 0.5]])
    assert robot.joint_limits.tolist() == [[-math.pi, math.pi], [-math.pi, 0.5]]
    data = {"type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 5, "L4": 5,
            "joint_limits": [[-printed, printed], [-printed, printed]]}
    # both joints over the full circle: no limit at all (periodic joints)
    assert load_robot(data).joint_limits is None


@pytest.mark.parametrize("limits", [
    [[-math.pi - 2 * PI_ROUNDING, 3.0], [-3, 3]],
    [[-3, math.pi + 2 * PI_ROUNDING], [-3, 3]],
    [[3.14159, 3.1416], [-3, 3]],  # both are pi: an empty range
])
def test_joint_limits_beyond_pi_are_refused(limits):
    from moveplan.errors import RobotDefinitionError
    from moveplan.robots import FiveBar

    with pytest.raises(RobotDefinitionError):
        FiveBar(joint_limits=limits)


# ------------------------------------------------------------ found by tests/test_fuzz.py
@pytest.mark.parametrize("data, message", [
    ({"type": []}, "unknown robot type"),  # was: TypeError, unhashable list
    ({"type": "fivebar", "L0": 10**400, "L1": 7, "L2": 7, "L3": 5, "L4": 5}, "finite"),
    ({"type": "fivebar", "L0": 1e300, "L1": 1e300, "L2": 7, "L3": 5, "L4": 5}, "between"),
    ({"type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 5, "L4": 1e-300}, "between"),
    ({"type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 5, "L4": 5,
      "obstacles": [{"type": "circle", "center": [1e300, 0], "radius": 1}]}, "at most"),
    ({"type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 5, "L4": 5,
      "obstacles": [{"type": "circle", "center": [10**400, 0], "radius": 1}]}, "finite"),
    ({"type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 5, "L4": 5,
      "joint_limits": [[0, 10**400], [0, 1]]}, "joint_limits"),
    ({"type": "rpr3", "base": [[0, 0], [10**400, 0], [0, 10]]}, "base"),
    ({"type": "rpr3", "joint_limits": [[1, 1e300]] * 3}, "at most"),
])
def test_robot_files_with_odd_values_raise_robot_definition_errors(data, message):
    from moveplan.errors import RobotDefinitionError
    from moveplan.robots import load_robot

    with pytest.raises(RobotDefinitionError, match=message):
        load_robot(data)


def test_poses_too_large_for_the_arithmetic_are_refused(capsys):
    from moveplan.certify import certify_path
    from moveplan.errors import InputError
    from moveplan.robots import load_robot

    with pytest.raises(InputError, match="at most 1e\\+12"):
        certify_path(load_robot("fivebar"), [[1e300, 0.0], [4.0, 6.0]])  # was: OverflowError
    assert main(["certify", "fivebar", "--path", "1e300,0 4,6"]) == 2
    assert "at most" in _one_line_error(capsys)


@pytest.mark.parametrize("options, message", [
    ({"time": 10**400}, "time must be a number of seconds in"),  # was: TypeError in np.isfinite
    ({"attempts": 0}, "attempts must be a whole number"),
    ({"attempts": 1.5}, "attempts must be a whole number"),
    ({"via": 5}, "via must be a sequence of poses"),  # was: TypeError, int is not iterable
    ({"via": "5,6"}, "via must be a sequence of poses"),
])
def test_plan_options_are_checked(options, message):
    from moveplan.errors import InputError
    from moveplan.planning import plan

    amap = _small_map()
    with pytest.raises(InputError, match=message):
        plan(amap.robot, (4, 6), (10, 4), aspect_map=amap, **options)


def test_plan_takes_no_via_points_as_none():
    from moveplan.planning import plan

    amap = _small_map()
    assert plan(amap.robot, (4, 6), (10, 4), aspect_map=amap, via=None, seed=1).solved


def test_huge_coordinates_give_one_line_and_no_numpy_warning(tmp_path):
    """Coordinates of 1e308 overflowed in the 3-RPR's triangle check: two RuntimeWarnings on
    stderr before the error line."""
    import subprocess
    import sys

    robot = tmp_path / "huge.json"
    robot.write_text(json.dumps({"type": "rpr3", "base": [[0, 0], [1e308, 0], [0, 1e308]]}))
    done = subprocess.run([sys.executable, "-m", "moveplan", "pose", str(robot), "--X", "1,2,3"],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    assert len(done.stderr.splitlines()) == 1 and "at most 1e+12" in done.stderr


@pytest.mark.parametrize("width", [1e-300, 1e-12, 5e-10])
def test_joint_ranges_thinner_than_the_minimum_are_refused(width):
    """A joint range of 1e-300 rad was accepted: the joint box's measure underflowed to 0 and
    summaries divided by it. The range must be at least MIN_LIMIT_WIDTH (the error says so)."""
    from moveplan.errors import RobotDefinitionError
    from moveplan.robots import FiveBar
    from moveplan.robots.params import MIN_LIMIT_WIDTH

    with pytest.raises(RobotDefinitionError, match="at least 1e-09"):
        FiveBar(joint_limits=[[0.0, width], [-1.0, 1.0]])
    assert FiveBar(joint_limits=[[0.0, MIN_LIMIT_WIDTH], [-1.0, 1.0]]).joint_limits is not None


def test_an_internal_error_is_one_line_and_exit_status_1(monkeypatch, capsys):
    """A bug inside a command (here a TypeError raised by the pose command) reaches the user as
    one line naming it, with exit status 1 (2 is for bad input), never a traceback."""
    from moveplan.cli import pose

    def broken(args):
        raise TypeError("a bug")

    monkeypatch.setattr(pose, "run", broken)
    assert main(["pose", "fivebar", "--X", "4,6"]) == 1
    captured = capsys.readouterr()
    assert captured.err == "moveplan: internal error: TypeError: a bug\n"
    assert captured.out == ""
