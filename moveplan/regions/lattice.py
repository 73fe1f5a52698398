"""The lattice of a 2^n-tree: cell keys and bounds, leaf order, and the checks of a tree's box,
depths and periodic axes (shared by the builders and the file reader).

Cell coordinates are integers at the cell's own level; corner ``k`` of a cell is offset by
bit ``i`` of ``k`` along axis ``i``. Leaves are stored sorted by the key
``offset(level) + sum_i coords[i] * 2^(level * i)``. Volumes are in the box's own units.
"""

from __future__ import annotations

import numpy as np

from moveplan.errors import InputError

MAX_DIMENSION = 7  # a leaf's 2^n samples per channel are counted in a uint8


def level_offset(level: int, n: int) -> int:
    """Number of cells of all levels coarser than ``level``: sum_{k<level} 2^(k n)."""
    return ((1 << (level * n)) - 1) // ((1 << n) - 1)


def is_int(v: object) -> bool:
    return isinstance(v, (int, np.integer)) and not isinstance(v, bool)


def check_depths(min_depth: object, max_depth: object, n: int) -> tuple[int, int]:
    for name, v in (("min_depth", min_depth), ("max_depth", max_depth)):
        if not is_int(v):
            raise InputError(f"{name} must be an integer, got {v!r}")
    min_depth, max_depth = int(min_depth), int(max_depth)
    if not 0 <= min_depth <= max_depth:
        raise InputError(
            f"depths must satisfy 0 <= min_depth <= max_depth, got min_depth="
            f"{min_depth}, max_depth={max_depth}"
        )
    if (2**max_depth + 1) ** n >= 2**62 or level_offset(max_depth + 1, n) >= 2**62:
        raise InputError(
            f"max_depth={max_depth} is too deep for n={n} dimensions: lattice keys "
            f"must fit in int64, which needs (2^max_depth + 1)^n < 2^62"
        )
    return min_depth, max_depth


def check_box(box: object) -> np.ndarray:
    try:
        b = np.array(box, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"box must be an (n, 2) array of [lower, upper] numbers: {exc}") from None
    if b.ndim != 2 or b.shape[1] != 2 or not 1 <= b.shape[0] <= MAX_DIMENSION:
        raise InputError(
            f"box must have shape (n, 2) with 1 <= n <= {MAX_DIMENSION} rows [lower, upper] "
            f"(a leaf counts its 2^n sample points in a byte), got shape {b.shape}"
        )
    if not np.all(np.isfinite(b)) or not np.all(b[:, 0] < b[:, 1]):
        raise InputError(f"box rows must be finite with lower < upper, got {b.tolist()}")
    return b


def check_periodic(periodic: object, n: int) -> np.ndarray:
    if periodic is None:
        return np.zeros(n, dtype=bool)
    p = np.asarray(periodic)
    if p.shape != (n,) or p.dtype.kind not in "bi" or not np.all((p == 0) | (p == 1)):
        raise InputError(
            f"periodic must be None or {n} booleans (one per box axis), got {periodic!r}"
        )
    return p.astype(bool)


def level_offsets(max_depth: int, n: int) -> np.ndarray:
    """The first key of every level (keys run level by level)."""
    return np.array([level_offset(k, n) for k in range(max_depth + 1)], dtype=np.int64)


def leaf_keys(offsets: np.ndarray, level, coords: np.ndarray) -> np.ndarray:
    """(L,) int64 key of each leaf: its level's offset plus its coordinates in base 2^level
    (``level`` (L,), or one level for all)."""
    level = np.asarray(level, dtype=np.int64)
    return offsets[level] + (coords << (level[..., None] * np.arange(coords.shape[1]))).sum(
        axis=1)


def sorted_leaves(max_depth: int, arrays: list) -> list:
    """The leaf arrays [level, coords, ...] in key order, one array at a time (each unsorted
    one is freed as its sorted copy is made): the order the tree keeps them in."""
    level, coords = arrays[0], arrays[1]
    order = np.argsort(leaf_keys(level_offsets(max_depth, coords.shape[1]), level, coords),
                       kind="stable")
    out = []
    while arrays:
        a = arrays.pop(0)
        out.append(None if a is None else a[order])
        del a
    return out


def joined(parts: list) -> np.ndarray:
    """np.concatenate(parts), emptying the list: its pieces are freed as soon as they are
    copied, so that a tree's leaf arrays never sit in memory twice."""
    out = np.concatenate(parts)
    parts.clear()
    return out


def cell_bounds(box: np.ndarray, coords: np.ndarray, level) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper corners (N, n) of cells at integer ``coords`` of ``level`` (scalar or
    (N,)). Exact in binary: the box corners plus dyadic fractions of its width."""
    lo, width = box[:, 0], box[:, 1] - box[:, 0]
    scale = np.ldexp(1.0, -np.asarray(level, dtype=np.int64))
    scale = scale[:, None] if np.ndim(scale) else scale
    lower = lo + width * (coords * scale)
    upper = lo + width * ((coords + 1) * scale)
    # the last cell along an axis ends exactly on the box
    last = (coords + 1) * scale >= 1.0
    upper = np.where(last, box[:, 1], upper)
    return lower, upper
