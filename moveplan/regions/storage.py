"""A :class:`~moveplan.regions.tree.RegionTree` as a dict of numpy arrays (the ``w_*`` and
``q<i>_*`` members of a map file), and back, with every array checked."""

from __future__ import annotations

import numpy as np

from moveplan.errors import FileFormatError, InputError
from moveplan.regions.lattice import check_box, check_depths, check_periodic

__all__ = ["from_arrays", "to_arrays"]

_ARRAY_FIELDS = tuple(
    "box min_depth max_depth periodic evaluations certified level coords inside outside "
    "counts samples".split()
)


def to_arrays(tree) -> dict[str, np.ndarray]:
    """A dict of numpy arrays (copies) from which :func:`from_arrays` rebuilds ``tree``."""
    out = {
        "box": tree.box.copy(),
        "min_depth": np.array(tree.min_depth, dtype=np.int64),
        "max_depth": np.array(tree.max_depth, dtype=np.int64),
        "periodic": tree.periodic.copy(),
        "evaluations": np.array(tree.evaluations, dtype=np.int64),
        "certified": np.array(tree.certified),
        "level": tree.level.copy(),
        "coords": tree.coords.copy(),
        "inside": tree.inside.copy(),
        "outside": tree.outside.copy(),
        "counts": tree.counts.copy(),
        "samples": np.array(tree.samples, dtype=np.int64),
    }
    if tree.directions is not None:
        out["directions"] = tree.directions.copy()
    return out


def from_arrays(d: dict[str, np.ndarray]) -> dict:
    """The keyword arguments of :class:`~moveplan.regions.tree.RegionTree` held by the output
    of :func:`to_arrays` (e.g. a loaded npz file), checked: FileFormatError names what is
    missing or inconsistent."""
    missing = [k for k in _ARRAY_FIELDS if k not in d]
    if missing:
        raise FileFormatError(f"region tree arrays lack {missing}; expected {_ARRAY_FIELDS}")
    try:
        b = check_box(d["box"])
        n = b.shape[0]
        min_depth, max_depth = check_depths(int(d["min_depth"]), int(d["max_depth"]), n)
        per = check_periodic(np.asarray(d["periodic"]), n)
        evaluations, samples = int(d["evaluations"]), int(d["samples"])
        certified = bool(np.asarray(d["certified"]))
    except (InputError, TypeError, ValueError) as exc:
        raise FileFormatError(f"invalid region tree arrays: {exc}") from None
    # copies: the tree keeps its arrays, and the caller's dict stays the caller's
    level, coords = np.array(d["level"]), np.array(d["coords"])
    inside, outside = np.array(d["inside"]), np.array(d["outside"])
    counts = np.array(d["counts"])
    directions = d.get("directions")
    directions = None if directions is None else np.array(directions)
    L = level.shape[0] if level.ndim == 1 else -1
    shapes_ok = (L >= 1 and coords.shape == (L, n) and inside.shape == (L,)
                 and outside.shape == (L,) and counts.ndim == 2 and counts.shape[0] == L
                 and samples == 1 << n
                 and (directions is None or np.shape(directions) == counts.shape))
    arrays = [level, coords, inside, outside, counts] + (
        [] if directions is None else [np.asarray(directions)])
    if not shapes_ok or any(a.dtype.kind not in "iu" for a in arrays):
        raise FileFormatError(
            f"region tree arrays need level (L,), coords (L, {n}), inside and outside "
            f"(L,), counts (L, C) integer arrays and samples = {1 << n}; got shapes "
            f"{level.shape}, {coords.shape}, {inside.shape}, {outside.shape}, "
            f"{counts.shape}"
        )
    lev = level.astype(np.int64)
    bad_coords = coords.min() < 0 or np.any(coords >= np.left_shift(1, lev)[:, None])
    if lev.min() < min_depth or lev.max() > max_depth or bad_coords:
        raise FileFormatError(
            "region tree arrays have levels outside [min_depth, max_depth] or coords "
            "outside 0..2^level - 1"
        )
    if np.any(inside & outside) or counts.max() > samples:
        raise FileFormatError("region tree arrays are inconsistent (a leaf both inside and "
                              "outside a channel, or more samples than taken)")
    return dict(box=b, min_depth=min_depth, max_depth=max_depth, periodic=per, level=level,
                coords=coords, inside=inside, outside=outside, counts=counts, samples=samples,
                directions=directions, evaluations=evaluations, certified=certified)
