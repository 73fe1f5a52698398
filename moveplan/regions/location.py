"""Point location in a :class:`RegionTree`: the one leaf of a lattice cell, and exact location
(every leaf whose closed box holds a point).

:func:`locate` finds a point's leaf from its rounded lattice coordinate: one look-up in a dense
table of a coarse level (:func:`coarse_table`, built once per tree), then a binary search of the
leaf keys per deeper level.

:meth:`RegionTree.locate` gives one leaf per point from the point's lattice coordinate, a
floating-point quotient: a point within rounding of a face can land in the leaf on either side
(a point just below a face lands in the leaf above it). That leaf does not hold the point, and a
proof read off it (inside, outside, which component) is about another cell. :func:`holding`
gives instead every leaf whose closed floating-point box (:meth:`RegionTree.leaf_boxes`, the
boxes the certified labels are proven on) holds the point, by comparing the point with the boxes
themselves: a point on a face or a corner gets every leaf it belongs to (two closed leaves that
share a face both hold it), and any other point its one leaf. The leaf boxes tile the tree's box
exactly in floating point (adjacent leaves compute their shared face with the same operations),
so every point of the box gets at least one leaf.

A point known only to within a ``slack`` (a periodic coordinate wrapped by floating-point
arithmetic) gets every leaf whose box comes within the slack of it: a superset of the leaves
that may hold it, which a proof must then hold for as a whole.
"""

from __future__ import annotations

import numpy as np

from moveplan.errors import InputError
from moveplan.regions.labels import corner_offsets
from moveplan.regions.lattice import leaf_keys

__all__ = ["coarse_table", "holding", "lattice_margin", "locate", "locate_cells"]

_COARSE_BITS = 22  # cells of the dense location table: 2^22 at most

# Margin of the lattice coordinate (finest cells) per unit of 1 + |box end| / width: it covers
# the rounding of the quotient (a few ulps of 2^depth) and of the faces (a few ulps of the box
# ends), 2^5 times over. Leaves within it of the point are candidates, then compared exactly.
_ROUNDING = 2.0 ** -47
_CHUNK = 1 << 15  # points per pass: (chunk, 2^n, n, 2) boxes stay a few MB


def lattice_margin(tree) -> np.ndarray:
    """(n,) how close to a face of the finest lattice, in finest cells, a point's lattice
    coordinate (``(x - low) / width * 2^depth``) must be for the face to be in doubt: closer,
    the point may lie in the cell on either side (its leaf is then found by :func:`holding`)."""
    lo, hi = tree.box[:, 0], tree.box[:, 1]
    side = 1 << tree.max_depth
    return _ROUNDING * side * (1 + np.maximum(np.abs(lo), np.abs(hi)) / (hi - lo))


def holding(tree, points, slack=None) -> np.ndarray:
    """(N, 2^n) int64: the leaves whose closed box holds each point, each once, first in the
    row; the rest of the row is -1 (a row of -1: the point lies outside the box).

    Parameters
    ----------
    tree : RegionTree
    points : (N, n) array, box units. On periodic axes the points must lie within the box
        (wrapped); the glued faces are one face there (a point on one is on both).
    slack : None, or (n,) or (N, n) non-negative, under a quarter of the finest cell: how far
        each coordinate may be from the point it stands for; leaves whose box comes within the
        slack are included (outward-rounded comparisons).
    """
    p = np.asarray(points, dtype=np.float64)
    n = tree.n
    if p.ndim != 2 or p.shape[1] != n:
        raise InputError(f"points must have shape (N, {n}), got {p.shape}")
    lo, hi = tree.box[:, 0], tree.box[:, 1]
    cell = (hi - lo) / (1 << tree.max_depth)
    if slack is None:
        s = np.zeros_like(p)
    else:
        s = np.broadcast_to(np.asarray(slack, dtype=np.float64), p.shape)
        if not np.all(np.isfinite(s) & (s >= 0)) or np.any(s >= cell / 4):
            raise InputError("slack must be finite, >= 0 and under a quarter of the finest "
                             f"cell ({cell.tolist()})")
    with np.errstate(invalid="ignore"):
        off_circle = tree.periodic & ~((p >= lo) & (p <= hi))
    if np.any(off_circle & np.isfinite(p)):
        raise InputError("points must lie within the box on its periodic axes (wrap them "
                         "first, with a slack for the rounding of the wrap)")
    out = np.full((len(p), 1 << n), -1, dtype=np.int64)
    for start in range(0, len(p), _CHUNK):
        part = slice(start, start + _CHUNK)
        out[part] = _holding(tree, p[part], s[part])
    return out


def _holding(tree, p: np.ndarray, s: np.ndarray) -> np.ndarray:
    n, side = tree.n, 1 << tree.max_depth
    lo, hi = tree.box[:, 0], tree.box[:, 1]
    width = hi - lo
    periodic = tree.periodic
    loose = s > 0
    with np.errstate(invalid="ignore"):
        low_edge = np.where(loose, np.nextafter(lo - s, -np.inf), lo)
        high_edge = np.where(loose, np.nextafter(hi + s, np.inf), hi)
        in_box = np.all(np.isfinite(p) & (periodic | ((p >= low_edge) & (p <= high_edge))),
                        axis=1)
    q = np.where(in_box[:, None], p, lo)
    t = (q - lo) / width * side
    reach = s / width * side + lattice_margin(tree)
    first, last = (np.floor(t - reach).astype(np.int64), np.floor(t + reach).astype(np.int64))
    first = np.where(periodic, np.mod(first, side), np.clip(first, 0, side - 1))
    last = np.where(periodic, np.mod(last, side), np.clip(last, 0, side - 1))
    out = np.full((len(p), 1 << n), -1, dtype=np.int64)
    # far from every face (most points): one lattice cell
    far = np.flatnonzero(np.all(first == last, axis=1))
    leaves = tree._locate_cells(first[far])[:, None]
    out[far, :1] = _kept(tree, p[far], s[far], in_box[far], leaves)
    # near a face: the 2^n lattice cells around the point, axis i taking `last` where bit i of
    # the corner is set
    near = np.flatnonzero(np.any(first != last, axis=1))
    if near.size:
        bits = corner_offsets(n).astype(bool)  # (2^n, n)
        cells = np.where(bits[None], last[near][:, None, :], first[near][:, None, :])
        leaves = tree._locate_cells(cells.reshape(-1, n)).reshape(near.size, 1 << n)
        leaves.sort(axis=1)
        leaves[:, 1:][leaves[:, 1:] == leaves[:, :-1]] = -1  # each leaf once per row
        out[near] = _kept(tree, p[near], s[near], in_box[near], leaves)
    return out


def _kept(tree, p: np.ndarray, s: np.ndarray, in_box: np.ndarray, leaves: np.ndarray
          ) -> np.ndarray:
    """``leaves`` (M, K) with -1 for those whose box is not within the slack of the point,
    the kept ones first in each row."""
    lo, hi = tree.box[:, 0], tree.box[:, 1]
    periodic = tree.periodic
    boxes = tree.leaf_boxes()[np.maximum(leaves, 0)]  # (M, K, n, 2)
    lower, upper = boxes[..., 0], boxes[..., 1]
    point, room, wide = p[:, None, :], s[:, None, :], (s > 0)[:, None, :]
    with np.errstate(invalid="ignore"):
        if wide.any():
            ok = ((point >= np.where(wide, np.nextafter(lower - room, -np.inf), lower))
                  & (point <= np.where(wide, np.nextafter(upper + room, np.inf), upper)))
        else:
            ok = (point >= lower) & (point <= upper)
        if periodic.any():
            # glued faces: a point on (or within its slack of) the box's lower face is on the
            # upper face too, and the other way round
            near_low = np.where(wide, point - lo <= 2 * room, point == lo)
            near_high = np.where(wide, hi - point <= 2 * room, point == hi)
            ok |= periodic & ((near_low & (upper == hi)) | (near_high & (lower == lo)))
    held = (leaves >= 0) & in_box[:, None] & ok.all(axis=2)
    leaves = np.where(held, leaves, -1)
    if leaves.shape[1] > 1:
        order = np.argsort(leaves < 0, axis=1, kind="stable")
        leaves = np.take_along_axis(leaves, order, axis=1)
    return leaves


# ------------------------------------------------------------------ one leaf per lattice cell
def coarse_table(tree) -> tuple[int, np.ndarray]:
    """(D0, table): for every cell of level D0 = min(max_depth, 22 // n) (at most 2^22
    cells, 16 MB), the leaf that holds it, or -1 where it is split among deeper leaves."""
    n = tree.n
    d0 = min(tree.max_depth, _COARSE_BITS // n)
    table = np.full(1 << (n * d0), -1, dtype=np.int32 if tree.n_leaves < 2**31
                    else np.int64)
    weights = np.left_shift(1, d0 * np.arange(n, dtype=np.int64))
    for lev in tree._levels_present:
        if lev > d0:
            break
        rows = np.flatnonzero(tree.level == lev)
        side = 1 << (d0 - int(lev))
        block = np.indices((side,) * n).reshape(n, -1).T.astype(np.int64)  # (s^n, n)
        step = max(1, (1 << 20) // block.shape[0])  # leaves per pass: 2^20 entries
        for start in range(0, rows.size, step):
            part = rows[start:start + step]
            cells = (tree.coords[part] * side)[:, None, :] + block[None]
            table[cells @ weights] = part[:, None]
    return d0, table


def locate_cells(tree, u: np.ndarray) -> np.ndarray:
    """Leaf index (N,) of the finest-lattice cells ``u`` ((N, n) int64 in [0, 2^max)): one
    look-up in the tree's coarse table, then a binary search per deeper level for the cells it
    does not settle."""
    d0, table = tree._coarse_table()
    weights = np.left_shift(1, d0 * np.arange(tree.n, dtype=np.int64))
    result = table[(u >> (tree.max_depth - d0)) @ weights].astype(np.int64)
    todo = np.flatnonzero(result < 0)
    for lev in tree._levels_present:
        if todo.size == 0:
            break
        if lev <= d0:
            continue
        key = leaf_keys(tree._offsets, lev, u[todo] >> (tree.max_depth - lev))
        pos = np.minimum(np.searchsorted(tree._keys, key), tree._keys.size - 1)
        hit = tree._keys[pos] == key
        result[todo[hit]] = pos[hit]
        todo = todo[~hit]
    return result


def locate(tree, points: object) -> np.ndarray:
    """(N,) int64 leaf index of each (N, n) point, -1 outside the box: see
    :meth:`RegionTree.locate`."""
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != tree.n:
        raise InputError(f"points must have shape (N, {tree.n}), got {p.shape}")
    side = 1 << tree.max_depth
    lo, hi = tree.box[:, 0], tree.box[:, 1]
    with np.errstate(invalid="ignore"):
        t = (p - lo) / (hi - lo) * side
        t = np.where(tree.periodic, np.mod(t, side), t)
    ok = np.all(np.where(tree.periodic, np.isfinite(p), (p >= lo) & (p <= hi)), axis=1)
    u = np.clip(np.floor(np.where(ok[:, None], t, 0.0)), 0, side - 1).astype(np.int64)
    result = locate_cells(tree, u)
    result[~ok] = -1
    return result
