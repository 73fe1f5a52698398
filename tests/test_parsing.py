"""Command-line text to numbers (moveplan.core.parsing): path files are read as numbers, a
header is only a first line of names (no digit), any other line that is not a point is an
error naming it, and ``deg`` is refused on lengths.

Tolerance: values are compared exactly (``np.array_equal``) where the text holds the same decimal
number; ``DEG = 1e-15`` (relative) for conversions from degrees.
"""

from __future__ import annotations

import io
import math

import numpy as np
import pytest

from moveplan.cli import main
from moveplan.core.parsing import parse_path, parse_point, read_path_file
from moveplan.errors import InputError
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
    ("4,6\n4,,6\n", "3 fields"),
    ("4,6\n4, ,6\n", "3 fields"),
    ("4,6\n4,\n", "an empty field"),
    ("4,6\n4 6 7\n", "3 fields"),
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


@pytest.mark.parametrize("first", ["(3,5)", "4;6", "[3, 5]", "3", "3,5,", "x1,y1", "x;y",
                                   "nan,nan", "x,y,z", "path", "\u0663,5", "3:5"])
def test_a_first_line_that_is_not_a_point_nor_a_header_is_an_error(tmp_path, first, capsys):
    """Issue 27.1: '(3,5)' or '4;6' first, then 6,5 and 10,4, was skipped as a header and the
    EFG path called FEASIBLE on its two remaining points. A line is a header only when it is
    one (names, no digit); anything else names its line and says what a line may hold."""
    path = _file(tmp_path, f"{first}\n6,5\n10,4\n")
    with pytest.raises(InputError) as caught:
        read_path_file(path, FIVEBAR)
    message = str(caught.value)
    assert message.startswith(f"{path}:1: ") and "is not a point" in message
    assert "header" in message and "comment" in message  # what is allowed
    out = tmp_path / "answer.json"
    assert main(["certify", "fivebar", "--path-file", str(path), "--json", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.splitlines() == [f"moveplan: error: {message}"]
    assert not out.exists()


@pytest.mark.parametrize("header", ["x,y", "x y", "X\tY", '"x","y"', "x [m], y [m]",
                                    "pos_x,pos_y", "x (m) , y (m)"])
def test_a_header_is_skipped_and_said(tmp_path, header, capsys):
    """A header of names is not a point: skipped, and the skip is said (the library returns it,
    the command line prints it on stderr)."""
    from moveplan.core.parsing import load_path_file

    path = _file(tmp_path, f"# EFG\n\n{header}\n3,5\n6,5\n10,4\n")
    read = load_path_file(path, FIVEBAR)
    assert read.header == (3, header.strip()) and read.source == str(path)
    assert np.array_equal(read.points, [[3, 5], [6, 5], [10, 4]])
    out = tmp_path / "answer.json"
    assert main(["certify", "fivebar", "--path-file", str(path), "--json", str(out)]) == 0
    captured = capsys.readouterr()
    assert captured.err.splitlines() == [
        f"moveplan: note: {path}:3: skipped the header {header.strip()!r} (column names, "
        "not a point)"]
    import json

    assert json.loads(out.read_text())["path"] == [[3, 5], [6, 5], [10, 4]]
    assert "INFEASIBLE" in captured.out  # EFG, all three points


def test_a_file_without_a_header_says_nothing_on_stderr(tmp_path, capsys):
    path = _file(tmp_path, "# EFG\n3,5\n6,5\n10,4\n")
    assert main(["certify", "fivebar", "--path-file", str(path)]) == 0
    assert capsys.readouterr().err == ""


def test_path_file_from_stdin(monkeypatch, capsys):
    """``--path-file -`` reads the standard input (UTF-8, a byte-order mark allowed); its lines
    are named <stdin>:N."""
    import sys

    class Stdin(io.TextIOWrapper):
        pass

    raw = io.BytesIO("\ufeffx,y\n3,5\n6,5\n10,4\n".encode())
    monkeypatch.setattr(sys, "stdin", Stdin(raw, encoding="utf-8"))
    assert main(["certify", "fivebar", "--path-file", "-", "--json", "-"]) == 0
    captured = capsys.readouterr()
    import json

    assert json.loads(captured.out)["path"] == [[3, 5], [6, 5], [10, 4]]
    assert captured.err.startswith("moveplan: note: <stdin>:1: skipped the header 'x,y'")
    monkeypatch.setattr(sys, "stdin", io.StringIO("4,6\n4;6\n"))
    assert main(["certify", "fivebar", "--path-file", "-"]) == 2
    assert capsys.readouterr().err.startswith("moveplan: error: <stdin>:2: '4;6' is not a point")


def test_path_file_argument_types():
    from moveplan.core.parsing import load_path_file

    for bad in (None, 3, ["a.csv"]):
        with pytest.raises(InputError, match="a path file is a file path"):
            load_path_file(bad, FIVEBAR)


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


def test_a_bounded_angle_out_of_its_range_is_refused():
    """The hexapod's pitch lies in [-90, 90] deg (beyond, its Euler angles repeat poses)."""
    gough = load_robot("gough")
    assert parse_point("0,0,1,0,89.9deg,0", gough)[4] == pytest.approx(math.radians(89.9))
    with pytest.raises(InputError, match=r"--goal: pitch = 100 deg is out of range: this "
                                         r"robot's pitch lies in \[-90, 90\] deg"):
        parse_point("0,0,1,0,100deg,0", gough, "--goal")


def test_every_robot_says_which_pose_coordinates_are_angles():
    from moveplan.robots import PRESETS

    for kind in PRESETS:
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
    from moveplan.core.parsing import real_number, whole_number

    assert whole_number(" +3 ") == 3 and whole_number("-1") == -1
    assert real_number("1e-3") == 1e-3 and real_number("+.5") == 0.5
