"""Command-line text to numbers: points ``x,y``, paths ``"x,y x,y ..."`` and path files.

Numbers are decimal numbers as any program prints them (``4``, ``-0.5``, ``+1.5``, ``4e0``,
``4.000000000000000000e+00``). Angles are radians unless suffixed ``deg``; only the robot's
angle coordinates (``robot.pose_angles``, e.g. the 3-RPR's phi) take ``deg``.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from moveplan.errors import InputError

__all__ = ["PathFile", "check_angles", "load_path_file", "parse_coordinate", "parse_path",
           "parse_path_lines", "parse_point", "read_path_file", "real_number", "whole_number"]

_NUMBER = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?", re.ASCII)
_WHOLE = re.compile(r"[+-]?\d+", re.ASCII)
_NON_FINITE = re.compile(r"[+-]?(?:nan|inf|infinity)", re.IGNORECASE)


def _split_degrees(text: str) -> tuple[str, bool]:
    if text[-3:].lower() == "deg":
        return text[:-3], True
    return text, False


def _is_number(field: str) -> bool:
    """Whether ``field`` is written as a number (finite or not, in radians or degrees)."""
    text, _ = _split_degrees(field.strip())
    return bool(_NUMBER.fullmatch(text) or _NON_FINITE.fullmatch(text))


def _parse_number(token: str, what: str, angle: bool, name: str) -> float:
    text, degrees = _split_degrees(token.strip())
    if _NON_FINITE.fullmatch(text):
        raise InputError(f"{what}: {token.strip()!r} is not a finite number")
    if not _NUMBER.fullmatch(text):
        raise InputError(f"{what}: {token.strip()!r} is not a number (write e.g. 1.5, -2, 4e-1"
                         + (" or 30deg" if angle else "") + ")")
    if degrees and not angle:
        raise InputError(f"{what}: {token.strip()!r} is in degrees, but {name} is a length: "
                         "only angle coordinates take 'deg'")
    value = float(text) * (math.pi / 180.0 if degrees else 1.0)
    if not math.isfinite(value):
        raise InputError(f"{what}: {token.strip()!r} is too large to be a finite number")
    return value


def whole_number(text: str) -> int:
    """argparse type: a whole number in decimal digits (``6``, ``-1``, ``+3``).

    Python's ``int`` would also take ``1_0`` (ten) and non-ASCII digits; a command line takes
    numbers as programs print them.
    """
    if not _WHOLE.fullmatch(str(text).strip()):
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number (write e.g. 6)")
    return int(text)


def real_number(text: str) -> float:
    """argparse type: a finite decimal number (``2``, ``0.5``, ``1e-3``), as paths take them."""
    value = str(text).strip()
    if _NON_FINITE.fullmatch(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    if not _NUMBER.fullmatch(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not a number (write e.g. 0.5 or 2)")
    number = float(value)
    if not math.isfinite(number):
        raise argparse.ArgumentTypeError(f"{text!r} is too large to be a finite number")
    return number


def _coordinates(robot) -> tuple[tuple[str, ...], tuple[bool, ...]]:
    names = tuple(robot.pose_names)
    angles = tuple(bool(a) for a in robot.pose_angles)
    return names, angles


def _point(fields: list[str], robot, what: str, text: str) -> np.ndarray:
    names, angles = _coordinates(robot)
    if len(fields) != len(names) or any(not f.strip() for f in fields):
        raise InputError(f"{what} must be {len(names)} numbers ({','.join(names)}); "
                         f"got {text!r}")
    point = np.array([_parse_number(f, what, a, n) for f, a, n in zip(fields, angles, names)])
    check_angles(point, robot, what)
    return point


def check_angles(point: np.ndarray, robot, what: str) -> None:
    """InputError when a bounded (not periodic) angle coordinate of ``point`` lies outside the
    robot's range for it (the spatial platform's pitch beyond +-90 deg, roll or yaw beyond
    +-180 deg)."""
    angles = tuple(bool(a) for a in robot.pose_angles)
    periodic = tuple(bool(p) for p in robot.pose_periodic)
    if not any(a and not p for a, p in zip(angles, periodic)):
        return
    bounds = robot.workspace_bounds
    for k, name in enumerate(robot.pose_names):
        if angles[k] and not periodic[k] and not bounds[k, 0] <= point[k] <= bounds[k, 1]:
            raise InputError(f"{what}: {name} = {math.degrees(point[k]):.6g} deg is out of "
                             f"range: this robot's {name} lies in "
                             f"[{math.degrees(bounds[k, 0]):.6g}, "
                             f"{math.degrees(bounds[k, 1]):.6g}] deg")


def parse_coordinate(text: str, robot, name: str, what: str) -> float:
    """One number of pose coordinate ``name`` (``30deg`` on an angle coordinate); InputError
    naming ``what`` otherwise, or when ``name`` is not one of the robot's coordinates."""
    names, angles = _coordinates(robot)
    if name not in names:
        raise InputError(f"{what}: {name!r} is not a coordinate of this robot (its coordinates: "
                         f"{', '.join(names)})")
    return _parse_number(str(text), what, angles[names.index(name)], name)


def parse_point(text: str, robot, what: str = "point") -> np.ndarray:
    """Parse ``"x,y"`` (``"x,y,phi"``; angles may be written ``30deg``) into a (dof,) array.

    ``robot`` gives the coordinates: their number, names and which are angles.
    """
    return _point(str(text).split(","), robot, what, str(text))


def parse_path(text: str, robot) -> np.ndarray:
    """Parse space-separated points ``"x,y x,y ..."`` into an (N, dof) array."""
    tokens = str(text).split()
    if not tokens:
        raise InputError("the path is empty: give at least one point, e.g. --path \"4,6 5,6\"")
    return np.stack([parse_point(t, robot, f"path point {i + 1}") for i, t in enumerate(tokens)])


def _fields(line: str) -> list[str]:
    """The fields of one path-file line: comma-separated, or else separated by blanks."""
    if "," in line:
        return line.split(",")
    return line.split()


#: a column name of a header: a letter or ``_`` first, then letters, ``_``, blanks and the
#: marks of units (``x [m]``, ``phi (rad)``), no digit anywhere; optionally in double quotes
_NAME = re.compile(r'(?P<q>"?)[^\W\d](?:[^\W\d]|[ .()\[\]/-])*(?P=q)')


def _is_header(fields: list[str], dof: int) -> bool:
    """Whether the fields of a first line are a header: exactly ``dof`` names, no digit and no
    number word (``nan``, ``inf``) among them."""
    if len(fields) != dof:
        return False
    names = [f.strip() for f in fields]
    return all(_NAME.fullmatch(n) and not any(c.isdigit() for c in n) and not _is_number(n)
               for n in names)


@dataclass(frozen=True)
class PathFile:
    """What :func:`load_path_file` read.

    Attributes
    ----------
    points:
        (N, dof) array, one row per point line, in file order.
    source:
        The name lines are reported under: the path, or ``<stdin>``.
    header:
        ``(line number, text)`` of the header line that was skipped (column names, not a
        point), or None. Comments and blank lines are the only other lines skipped.
    """

    points: np.ndarray
    source: str
    header: tuple[int, str] | None = None


def _allowed(robot) -> str:
    """What a path-file line may hold, in one clause (for error messages)."""
    names, _ = _coordinates(robot)
    example = ",".join(str(v) for v in ((4, 6, 0) if len(names) <= 3 else
                                        (0, 0, 1, 0, 0, "10deg") + (0,) * (len(names) - 6)
                                        )[: len(names)])
    return (f"a line holds one point, {len(names)} numbers {','.join(names)} separated by "
            f"commas or blanks (e.g. {example}), '#' starts a comment, and the first line may "
            f"be a header of {len(names)} names ({','.join(names)})")


def _line_point(fields: list[str], robot, where: str, content: str) -> np.ndarray:
    """The point of one path-file line; InputError naming the line and what it may hold."""
    names, angles = _coordinates(robot)
    if len(fields) != len(names):
        reason = f"{len(fields)} field{'' if len(fields) == 1 else 's'}"
    elif any(not f.strip() for f in fields):
        reason = "an empty field"
    else:
        try:
            point = np.array([_parse_number(f, "", a, n) for f, a, n in zip(fields, angles, names)])
            check_angles(point, robot, "")
            return point
        except InputError as error:
            reason = str(error).removeprefix(": ")
    shown = content if len(content) <= 60 else content[:57] + "..."
    raise InputError(f"{where}: {shown!r} is not a point ({reason}); {_allowed(robot)}")


def parse_path_lines(text: str, robot, source: str = "<text>") -> PathFile:
    """Parse the text of a path file (the rules of :func:`read_path_file`) into a
    :class:`PathFile`; errors name lines ``source:line``."""
    rows = []
    header = None
    first = True
    for number, line in enumerate(text.removeprefix("\ufeff").splitlines(), start=1):
        content = line.split("#", 1)[0].strip()
        if not content:
            continue
        fields = _fields(content)
        if first and _is_header(fields, robot.dof):
            header = (number, content)
            first = False
            continue
        first = False
        rows.append(_line_point(fields, robot, f"{source}:{number}", content))
    if not rows:
        raise InputError(f"path file {source!r} holds no point; {_allowed(robot)}")
    return PathFile(np.stack(rows), source, header)


def load_path_file(path: str | os.PathLike, robot) -> PathFile:
    """Read a path file into a :class:`PathFile`: the points and the header it skipped.

    ``path`` ``-`` reads the standard input. The rules are those of :func:`read_path_file`.

    Raises
    ------
    InputError
        The file cannot be read (or is not UTF-8), holds no point, or has a line that is
        neither a point, a comment, a blank line nor (first) a header: the error names the
        line as ``file:line`` and says what a line may hold.
    """
    if isinstance(path, bytes):
        path = os.fsdecode(path)
    if not isinstance(path, (str, os.PathLike)):
        raise InputError(f"a path file is a file path (or '-' for stdin); got "
                         f"{type(path).__name__} {str(path)[:40]!r}")
    if os.fspath(path) == "-":
        return parse_path_lines(_read_stdin(), robot, "<stdin>")
    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(f"cannot read path file {str(path)!r}: {error}") from None
    return parse_path_lines(text, robot, str(path))


def _read_stdin() -> str:
    """The standard input as text, UTF-8 (a byte-order mark allowed)."""
    buffer = getattr(sys.stdin, "buffer", None)
    try:
        if buffer is None:  # a text stream put in place of stdin (tests, notebooks)
            return sys.stdin.read()
        return buffer.read().decode("utf-8-sig")
    except (OSError, UnicodeDecodeError, ValueError) as error:
        raise InputError(f"cannot read the path file from standard input: {error}") from None


def read_path_file(path: str | os.PathLike, robot) -> np.ndarray:
    """Read a path file: one point per line, (N, dof) array.

    Fields are separated by commas or by spaces and tabs (CSV, ``numpy.savetxt`` with any
    delimiter); ``#`` starts a comment; blank lines and a UTF-8 byte-order mark are skipped.
    The first line may be a header: exactly ``dof`` column names (letters, ``_``, blanks and
    unit marks such as ``x [m]``; no digit), such as ``x,y``. Every other line must be a point:
    a line such as ``(3,5)`` or ``4;6`` is an error naming it (``file:line``), never skipped.
    ``path`` ``-`` reads the standard input.

    The header, when there is one, is not a point and is skipped; :func:`load_path_file` says
    which line it was (the command line prints it on stderr).
    """
    return load_path_file(path, robot).points
