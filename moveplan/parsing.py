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
from pathlib import Path

import numpy as np

from moveplan.errors import InputError

__all__ = ["parse_point", "parse_path", "read_path_file", "real_number", "whole_number"]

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
    return np.array([_parse_number(f, what, a, n) for f, a, n in zip(fields, angles, names)])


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


def read_path_file(path: str | os.PathLike, robot) -> np.ndarray:
    """Read a path file: one point per line, (N, dof) array.

    Fields are separated by commas or by spaces and tabs (CSV, ``numpy.savetxt`` with any
    delimiter); ``#`` starts a comment; blank lines are skipped. The first line may be a header
    of names (``x,y``), recognised by holding no number at all; any other line must be a point.
    """
    try:
        lines = Path(path).read_text(encoding="utf-8-sig").splitlines()
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(f"cannot read path file {str(path)!r}: {error}") from None
    rows = []
    first = True
    for number, line in enumerate(lines, start=1):
        text = line.split("#", 1)[0].strip()
        if not text:
            continue
        fields = _fields(text)
        if first and not any(_is_number(f) for f in fields):
            first = False
            continue  # a header of names
        first = False
        rows.append(_point(fields, robot, f"{path}:{number}", text))
    if not rows:
        raise InputError(f"path file {str(path)!r} holds no point")
    return np.stack(rows)
