"""Faces between the leaves of a :class:`~moveplan.regions.tree.RegionTree`: the neighbours
across each side of every leaf, the face-adjacent pairs with the measure of their shared face,
and the adjacency matrix.

The functions take the tree as their first argument and return what they find; the tree caches
the answers (:meth:`RegionTree.exit_faces`, :meth:`RegionTree.face_edges`,
:meth:`RegionTree.adjacency`) and drops them with :meth:`RegionTree.release_faces`.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

__all__ = ["adjacency", "axis_faces", "face_edges"]


def face_edges(tree) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unique face-adjacent pairs (i < j) and the measure of their shared face."""
    # every shared face is the upper face of exactly one of its two leaves along its axis;
    # only a periodic axis two leaves wide can give one pair twice
    pieces = [tree.face_neighbours(axis, 1) for axis in range(tree.n)]
    src, dst = (np.concatenate([piece[k] for piece in pieces]) for k in (0, 1))
    dim = np.concatenate([np.full(piece[0].size, axis, dtype=np.int64)
                          for axis, piece in enumerate(pieces)])
    lo, hi = np.minimum(src, dst), np.maximum(src, dst)
    _, first = np.unique(lo * tree.n_leaves + hi, return_index=True)  # (sorted)
    lo, hi, dim = lo[first], hi[first], dim[first]
    width = tree.box[:, 1] - tree.box[:, 0]
    face = np.prod(width) / width[dim]
    lev = tree.level.astype(np.int64)
    finest = np.maximum(lev[lo], lev[hi])
    return lo, hi, face * np.ldexp(1.0, -(tree.n - 1) * finest)


def _probe(tree, axis: int, sign: int) -> np.ndarray:
    """(L,) the leaf holding the point just across the centre of each leaf's face on side
    ``sign`` of ``axis``; -1 on the box's own (unglued) faces."""
    side = 1 << tree.max_depth
    h = np.left_shift(1, tree.max_depth - tree.level.astype(np.int64))
    a = tree.coords * h[:, None]
    u = a + (h // 2)[:, None]
    u[:, axis] = a[:, axis] + h if sign > 0 else a[:, axis] - 1
    if tree.periodic[axis]:
        u[:, axis] %= side
        valid = np.ones(len(u), dtype=bool)
    else:
        valid = (u[:, axis] >= 0) & (u[:, axis] < side)
    dst = np.full(len(u), -1, dtype=np.int64)
    dst[valid] = tree._locate_cells(u[valid])
    dst[dst == np.arange(len(u))] = -1  # a leaf spanning a periodic axis meets itself
    return dst


def axis_faces(tree, axis: int) -> dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """:meth:`RegionTree.exit_faces` on both sides (+1, -1) of ``axis``, from two probes. A
    neighbour as large as the leaf or larger holds the point just across the centre of the
    leaf's face (found from the leaf); a smaller one holds that point of its own opposite face
    (it finds the leaf): so each pair comes once."""
    upper, lower = _probe(tree, axis, 1), _probe(tree, axis, -1)
    leaves = np.arange(tree.n_leaves)
    level = tree.level
    h = np.left_shift(1, tree.max_depth - tree.level.astype(np.int64))
    a = tree.coords[:, axis] * h
    out = {}
    for sign, forward, backward in ((1, upper, lower), (-1, lower, upper)):
        ahead = (forward >= 0) & (level[np.maximum(forward, 0)] <= level)
        behind = (backward >= 0) & (level > level[np.maximum(backward, 0)])
        src = np.concatenate([leaves[ahead], backward[behind]])
        dst = np.concatenate([forward[ahead], leaves[behind]])
        order = np.lexsort((dst, src))
        src, dst = src[order], dst[order]
        indptr = np.zeros(tree.n_leaves + 1, dtype=np.int64)
        indptr[1:] = np.cumsum(np.bincount(src, minlength=tree.n_leaves))
        if tree.periodic[axis]:
            box_face = np.zeros(tree.n_leaves, dtype=bool)
        else:
            box_face = (a + h == 1 << tree.max_depth) if sign > 0 else (a == 0)
        out[sign] = (indptr, dst, box_face)
    return out


def adjacency(tree) -> sp.csr_matrix:
    """(L, L) symmetric boolean csr_matrix of face adjacency between leaves."""
    lo, hi, _ = tree.face_edges()
    rows, cols = np.concatenate([lo, hi]), np.concatenate([hi, lo])
    L = tree.n_leaves
    return sp.csr_matrix((np.ones(rows.size, dtype=bool), (rows, cols)), shape=(L, L),
                         dtype=bool)
