"""Command-line text to numbers: points ``x,y``, paths ``"x,y x,y ..."`` and CSV path files.

Numbers are radians unless suffixed ``deg``.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from moveplan.errors import InputError

__all__ = ["parse_point", "parse_path", "read_path_file"]


def _parse_number(token: str, what: str) -> float:
    text = token.strip()
    scale = 1.0
    if text.lower().endswith("deg"):
        text, scale = text[:-3], math.pi / 180.0
    try:
        value = float(text) * scale
    except ValueError:
        raise InputError(f"{what}: {token!r} is not a number (write e.g. 1.5 or 30deg)") from None
    if not math.isfinite(value):
        raise InputError(f"{what}: {token!r} is not a finite number")
    return value


def parse_point(text: str, dim: int, what: str = "point",
                names: tuple[str, ...] | None = None) -> np.ndarray:
    """Parse ``"x,y"`` (or ``"x,y,phi"``, ``"x,y,z"``; angles may be written ``30deg``) into a
    (dim,) array; ``names`` (the robot's pose names) word the error message."""
    parts = [p for p in str(text).split(",")]
    if len(parts) != dim or any(not p.strip() for p in parts):
        if names is not None and len(names) == dim:
            names = ",".join(names)
        else:
            names = "x,y" if dim == 2 else "x,y,phi" if dim == 3 else ",".join(["v"] * dim)
        raise InputError(f"{what} must be {dim} comma-separated numbers ({names}); got {text!r}")
    return np.array([_parse_number(p, what) for p in parts])


def parse_path(text: str, dim: int, names: tuple[str, ...] | None = None) -> np.ndarray:
    """Parse space-separated points ``"x,y x,y ..."`` into an (N, dim) array."""
    tokens = str(text).split()
    if not tokens:
        raise InputError("the path is empty: give at least one point, e.g. --path \"4,6 5,6\"")
    return np.stack([parse_point(t, dim, f"path point {i + 1}", names)
                     for i, t in enumerate(tokens)])


def read_path_file(path: str | os.PathLike, dim: int,
                   names: tuple[str, ...] | None = None) -> np.ndarray:
    """Read a CSV path file: one point per line, ``dim`` columns; ``#`` comments and a header
    line of names are allowed."""
    try:
        lines = Path(path).read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(f"cannot read path file {str(path)!r}: {error}") from None
    rows = []
    for number, line in enumerate(lines, start=1):
        text = line.split("#", 1)[0].strip()
        if not text:
            continue
        if not rows and any(c.isalpha() for c in text.replace("deg", "")):
            continue  # a header line
        rows.append(parse_point(text, dim, f"{path}:{number}", names))
    if not rows:
        raise InputError(f"path file {str(path)!r} holds no point")
    return np.stack(rows)
