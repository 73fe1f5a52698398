"""The paths a sweep certifies in every design, from a file or a mapping.

A paths file is JSON, an object of named point lists (optionally under a ``"paths"`` key)::

    {"EFG": [[3, 5], [6, 5], [10, 4]], "CD": [[4, 6], [10, 4]]}

or text, one named path a line, points written as on the command line (``#`` starts a
comment; angles may be written ``30deg``)::

    EFG: 3,5 6,5 10,4
    CD:  4,6 10,4

Each path is a polyline followed vertex to vertex; names become table columns, so they must be
identifiers (letters, digits, ``_``) that no other column has.
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from moveplan.core.parsing import parse_path
from moveplan.errors import InputError

__all__ = ["read_paths"]

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def read_paths(source, robot) -> dict[str, np.ndarray]:
    """Named paths, each an (N, dof) array, from a paths file or a {name: points} mapping;
    ``robot`` gives the coordinates (their number, and which are angles that take ``deg``)."""
    dof = robot.dof
    if source is None:
        return {}
    if isinstance(source, Mapping):
        raw = dict(source)
        where = "paths"
    else:
        where = f"paths file {os.fspath(source)!r}"
        raw = _read_file(Path(source), where, robot)
    if not raw:
        raise InputError(f"{where} holds no path")
    out = {}
    for name, points in raw.items():
        if not isinstance(name, str) or not _NAME.match(name):
            raise InputError(f"{where}: path name {name!r} must be an identifier (letters, "
                             "digits and _, not starting with a digit): it names table columns")
        try:
            array = np.asarray(points, dtype=float)
        except (TypeError, ValueError):
            raise InputError(f"{where}: path {name!r} must be a list of points") from None
        if array.ndim != 2 or array.shape[1] != dof or len(array) == 0:
            raise InputError(f"{where}: path {name!r} must hold points of {dof} coordinates; "
                             f"got shape {array.shape}")
        if not np.all(np.isfinite(array)):
            raise InputError(f"{where}: path {name!r} holds a non-finite coordinate")
        out[name] = array
    return out


def _read_file(path: Path, where: str, robot) -> dict:
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(f"cannot read {where}: {error}") from None
    if text.lstrip().startswith("{"):
        try:
            data = json.loads(text)
        except json.JSONDecodeError as error:
            raise InputError(f"{where} is not valid JSON: {error}") from None
        if isinstance(data, dict) and set(data) == {"paths"}:
            data = data["paths"]
        if not isinstance(data, dict):
            raise InputError(f"{where}: JSON must be an object {{name: [[x, y], ...]}}")
        return data
    out: dict = {}
    for number, line in enumerate(text.splitlines(), start=1):
        body = line.split("#", 1)[0].strip()
        if not body:
            continue
        name, sep, points = body.partition(":")
        name = name.strip()
        if not sep or not points.strip():
            raise InputError(f"{where}:{number}: write NAME: x,y x,y ...; got {line.strip()!r}")
        if name in out:
            raise InputError(f"{where}:{number}: path {name!r} is given twice")
        out[name] = parse_path(points, robot).tolist()
    return out
