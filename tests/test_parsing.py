"""Command-line text to numbers (moveplan.parsing): path files are read as numbers, a
header is only a first line holding no number, and ``deg`` is refused on lengths.

Tolerance: values are compared exactly (``np.array_equal``) where the text holds the same decimal
number; ``DEG = 1e-15`` (relative) for conversions from degrees.
"""

from __future__ import annotations

import io
import math

import numpy as np
import pytest

from moveplan.cli import main
from moveplan.errors import InputError
from moveplan.parsing import parse_path, parse_point, read_path_file
from moveplan.robots import load_robot

DEG = 1e-15
FIVEBAR = load_robot("fivebar")
RPR3 = load_robot("rpr3")
POINTS = np.array([[4.0, -6.0], [4.0, 6.0], [10.0, 4.0]])


def _file(tmp_path, text: str, name: str = "path.csv"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize("text", [
    "4e0,-6\n4,6\n10,4\n",  # a letter in the first point is not a header (issue 12.1)
    "x,y\n4e0,-6\n4,6\n10,4\n",
    "# AB, CD\nx, y\n4, -6\n  4 , 6 \n10,4  # the last one\n",
    "+4,-6.0\n+4.,+6\n1e1,.4e1\n",
    "4\t-6\n4\t6\n10\t4\n",
    "  4   -6\n4 6\n\n10 4\n",
    "x y\n4.000000000000000000e+00 -6.000000000000000000e+00\n4 6\n10 4\n",
    "\ufeffx,y\r\n4,-6\r\n4,6\r\n10,4\r\n",
])
def test_path_files_are_read_as_numbers(tmp_path, text):
    assert np.array_equal(read_path_file(_file(tmp_path, text), FIVEBAR), POINTS)


@pytest.mark.parametrize("options", [{}, {"delimiter": ","}, {"delimiter": "\t"},
                                     {"header": "x y", "fmt": "%.6g"}])
def test_numpy_savetxt_output_is_a_path_file(tmp_path, options):
    buffer = io.StringIO()
    np.savetxt(buffer, POINTS, **options)
    assert np.array_equal(read_path_file(_file(tmp_path, buffer.getvalue()), FIVEBAR), POINTS)


def test_a_path_file_point_with_an_exponent_is_certified(tmp_path):
    """The file's first point 4e0,-6 is below the base: with it the path is infeasible; read as
    a header (the old behaviour), the remaining C -> D path was certified feasible."""
    path = _file(tmp_path, "4e0,-6\n4,6\n10,4\n")
    out = tmp_path / "answer.json"
    assert main(["certify", "fivebar", "--path-file", str(path), "--json", str(out)]) == 0
    import json

    document = json.loads(out.read_text())
    assert len(document["path"]) == 3
    assert document["feasible"] is False


@pytest.mark.parametrize("text, message", [
    ("x,y\nu,v\n4,6\n", "not a number"),  # only the first line may be a header
    ("4,6\nx,y\n", "not a number"),
    ("4,6\n4,,6\n", "must be 2 numbers"),
    ("4,6\n4 6 7\n", "must be 2 numbers"),
    ("4,6\n1_000,6\n", "not a number"),
    ("4,6\n0x10,6\n", "not a number"),
    ("4,6\n1e999,6\n", "too large"),
    ("4,6\nnan,6\n", "not a finite number"),
    ("4,6\n10deg,6\n", "length"),
])
def test_bad_path_files_say_which_line(tmp_path, text, message):
    path = _file(tmp_path, text)
    with pytest.raises(InputError, match=message) as caught:
        read_path_file(path, FIVEBAR)
    assert f"{path}:" in str(caught.value)


def test_degrees_only_on_angles():
    assert parse_point("1,2,90deg", RPR3)[2] == pytest.approx(math.pi / 2, rel=DEG)
    assert parse_point("1,2,90DEG", RPR3)[2] == pytest.approx(math.pi / 2, rel=DEG)
    for text in ("10deg,2,0", "1,2deg,0"):
        with pytest.raises(InputError, match="is a length"):
            parse_point(text, RPR3)
    with pytest.raises(InputError, match=r"'10deg' is in degrees, but x is a length"):
        parse_point("10deg,6", FIVEBAR, "--X")
    with pytest.raises(InputError, match="is a length"):
        parse_path("4,6 5deg,6", FIVEBAR)


def test_every_robot_says_which_pose_coordinates_are_angles():
    from moveplan.robots import ROBOT_TYPES

    for kind in ROBOT_TYPES:
        robot = load_robot(kind)
        assert len(robot.pose_angles) == robot.dof
        assert len(robot.joint_angles) == robot.dof
    assert FIVEBAR.pose_angles == (False, False) and FIVEBAR.joint_angles == (True, True)
    assert RPR3.pose_angles == (False, False, True) and RPR3.joint_angles == (False,) * 3
    # revolute joints stay angles when limits make them non-periodic (the Delta's always are)
    from moveplan.robots import FiveBar

    limited = FiveBar(joint_limits=((-1.0, 1.0), (-1.0, 1.0)))
    assert limited.joint_periodic == (False, False) and limited.joint_angles == (True, True)
    assert load_robot("delta").joint_angles == (True, True, True)


def test_figure_units_follow_the_robots_angle_flags():
    from moveplan.plot._style import coordinate_units

    delta = load_robot("delta")
    assert coordinate_units(delta) == ("m",) * 3
    assert coordinate_units(delta, joints=True) == ("rad",) * 3
    assert coordinate_units(RPR3) == ("length", "length", "rad")
    assert coordinate_units(RPR3, joints=True) == ("length",) * 3


def test_degrees_on_a_length_exit_2_from_the_command_line(capsys):
    assert main(["pose", "fivebar", "--X", "10deg,6"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert len(captured.err.splitlines()) == 1 and "length" in captured.err


@pytest.mark.parametrize("argv, message", [
    (["aspects", "rpr3", "--depth", "1_0"], "'1_0' is not a whole number"),  # int() says 10
    (["aspects", "fivebar", "--depth", "\u0663"], "is not a whole number"),  # an Arabic 3
    (["plan", "fivebar", "--start", "4,6", "--goal", "10,4", "--time", "1_0"], "not a number"),
    (["plan", "fivebar", "--start", "4,6", "--goal", "10,4", "--time", "inf"], "not a finite"),
    (["bench", "fivebar", "--runs", "2.0"], "not a whole number"),
])
def test_option_numbers_are_written_as_programs_print_them(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and message in err


def test_option_numbers_accept_signs_and_blanks():
    from moveplan.parsing import real_number, whole_number

    assert whole_number(" +3 ") == 3 and whole_number("-1") == -1
    assert real_number("1e-3") == 1e-3 and real_number("+.5") == 0.5
