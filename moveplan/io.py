"""Files: atomic writes, JSON documents, path files and command-line number parsing."""

from __future__ import annotations

import json
import math
import os
import sys
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from moveplan.errors import InputError

__all__ = [
    "atomic_path",
    "atomic_write",
    "read_json",
    "write_json",
    "to_jsonable",
    "parse_point",
    "parse_path",
    "read_path_file",
]


@contextmanager
def atomic_path(path: str | os.PathLike, suffix: str = ".tmp", exists: bool = True):
    """Yield a temporary path beside ``path``; move it over ``path`` only on success.

    For writers that want a file name rather than a handle (GIF writers, sqlite). With
    ``exists=False`` the temporary file is removed before the writer runs, for writers that must
    create it themselves. A failure part-way leaves any previous file untouched and no partial
    file behind.
    """
    target = Path(path)
    directory = target.parent if str(target.parent) else Path(".")
    directory.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(prefix=f".{target.name}.", suffix=suffix,
                                         dir=directory)
    os.close(handle)
    os.chmod(temporary, 0o666 & ~_umask())  # mkstemp makes 0600; give the usual mode
    if not exists:
        os.unlink(temporary)
    try:
        yield temporary
        os.replace(temporary, target)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise


@contextmanager
def atomic_write(path: str | os.PathLike, mode: str = "w"):
    """Open a temporary file beside ``path`` and move it over ``path`` only on success.

    A failure part-way leaves any previous file untouched and no partial file behind.
    """
    with atomic_path(path) as temporary:
        with open(temporary, mode, **({} if "b" in mode else {"encoding": "utf-8"})) as out:
            yield out
            out.flush()
            os.fsync(out.fileno())


def read_json(path: str | os.PathLike, what: str, error: type[Exception] = InputError):
    """Parse a JSON file, raising ``error`` with a one-line reason when it cannot."""
    try:
        with open(path, encoding="utf-8") as handle:
            return json.load(handle)
    except (OSError, UnicodeDecodeError) as reason:
        raise error(f"cannot read {what} {os.fspath(path)!r}: {reason}") from None
    except json.JSONDecodeError as reason:
        raise error(f"{what} {os.fspath(path)!r} is not valid JSON: {reason}") from None


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def to_jsonable(value: Any) -> Any:
    """Convert numpy values, tuples and non-finite floats into plain JSON values (NaN -> None)."""
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, (np.bool_, bool)):
        return bool(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        number = float(value)
        return number if math.isfinite(number) else None
    return value


def write_json(path: str | os.PathLike, document: Any) -> None:
    """Write one JSON document to ``path`` atomically, or to stdout when ``path`` is ``-``."""
    text = json.dumps(to_jsonable(document), indent=2, allow_nan=False)
    if str(path) == "-":
        sys.stdout.write(text + "\n")
        sys.stdout.flush()
        return
    try:
        with atomic_write(path) as out:
            out.write(text + "\n")
    except OSError as error:  # a path the user gave: bad input, not an internal error
        raise InputError(f"cannot write {str(path)!r}: {error}") from None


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


def parse_point(text: str, dim: int, what: str = "point") -> np.ndarray:
    """Parse ``"x,y"`` (or ``"x,y,phi"``; angles may be written ``30deg``) into a (dim,) array."""
    parts = [p for p in str(text).split(",")]
    if len(parts) != dim or any(not p.strip() for p in parts):
        names = "x,y" if dim == 2 else "x,y,phi" if dim == 3 else ",".join(["v"] * dim)
        raise InputError(f"{what} must be {dim} comma-separated numbers ({names}); got {text!r}")
    return np.array([_parse_number(p, what) for p in parts])


def parse_path(text: str, dim: int) -> np.ndarray:
    """Parse space-separated points ``"x,y x,y ..."`` into an (N, dim) array."""
    tokens = str(text).split()
    if not tokens:
        raise InputError("the path is empty: give at least one point, e.g. --path \"4,6 5,6\"")
    return np.stack([parse_point(t, dim, f"path point {i + 1}") for i, t in enumerate(tokens)])


def read_path_file(path: str | os.PathLike, dim: int) -> np.ndarray:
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
        rows.append(parse_point(text, dim, f"{path}:{number}"))
    if not rows:
        raise InputError(f"path file {str(path)!r} holds no point")
    return np.stack(rows)


def aspect_polygons(aspect_map, plain: bool = False) -> list[tuple[object, object]]:
    """Shapely (multi)polygons of the 2-D W-aspects: [(aspect, geometry), ...].

    Each aspect is the union of its inside leaves and of the boundary leaves it owns.
    """
    import shapely

    from moveplan.errors import InputError
    from moveplan.regions import BOUNDARY, INSIDE

    tree = aspect_map.w_tree
    if tree.n != 2:
        raise InputError("GeoJSON polygons are for 2-D workspaces only")
    boxes = tree.leaf_boxes()
    # snapping to half the finest cell nodes the T-junctions of the quadtree exactly
    grid = 0.5 * float(np.min(boxes[:, :, 1] - boxes[:, :, 0]))
    offset = len(aspect_map.charts) if plain else 0
    out = []
    for aspect in aspect_map.plain_aspects if plain else aspect_map.aspects:
        channel = offset + aspect.chart
        comps = aspect_map.components(channel)
        cls = tree.leaf_class(channel)
        members = np.flatnonzero(((cls == INSIDE) & (comps.labels == aspect.component)) |
                                 ((cls == BOUNDARY) & (comps.boundary_owner == aspect.component)))
        cells = shapely.box(boxes[members, 0, 0], boxes[members, 1, 0], boxes[members, 0, 1],
                            boxes[members, 1, 1])
        out.append((aspect, shapely.union_all(cells, grid_size=grid)))
    return out


def write_geojson(path, aspect_map) -> None:
    """Write the free W-aspects of a 2-D aspect map as a GeoJSON FeatureCollection."""
    import shapely

    features = [{"type": "Feature", "geometry": json.loads(shapely.to_geojson(geometry)),
                 "properties": aspect.to_json()}
                for aspect, geometry in aspect_polygons(aspect_map)]
    write_json(path, {"type": "FeatureCollection", "features": features})
