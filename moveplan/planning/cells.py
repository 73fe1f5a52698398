"""The cells of one aspect as a lookup table: which poses the map accepts, rejects or leaves to
an exact check.

Planning asks the same question of the map millions of times: in which leaf is this pose, and is
that leaf one of the aspect's (proven inside, or undecided)? :class:`AspectCells` answers it per
pose with a code, ACCEPT (a leaf of the aspect's outer component proven inside its chart),
EXACT (an undecided leaf of it: evaluate the pose) or REJECT (any other leaf, or outside the
box). When the finest lattice of the tree is small enough (at most ``LATTICE_CELLS`` cells, e.g.
a 2-D tree to depth 11 or a 3-D one to depth 8) the codes are stored per finest cell, so a batch
of poses is one indexing operation and a single pose a few integer operations; otherwise poses
are located in the tree. A pose within rounding of a face of the finest lattice may lie in the
leaf on either side: it gets the code of every leaf that may hold it
(:meth:`RegionTree.holding`) when they agree, else EXACT, so that a pose just across the face
of an aspect's leaf is neither rejected nor accepted on that leaf's word.
"""

from __future__ import annotations

import math

import numpy as np

from moveplan.core.angles import wrap_into, wrap_slack
from moveplan.regions import INSIDE, UNDECIDED
from moveplan.regions.location import lattice_margin

__all__ = ["ACCEPT", "EXACT", "LATTICE_CELLS", "REJECT", "AspectCells", "aspect_cells"]

REJECT, ACCEPT, EXACT = 0, 1, 2
LATTICE_CELLS = 1 << 24  # one byte per finest cell: 16 MB at most per aspect


def aspect_cells(aspect_map, aspect) -> AspectCells:
    """The :class:`AspectCells` of ``aspect``, built once per map and aspect."""
    key = ("cells", aspect.chart, aspect.component, aspect.free)
    return aspect_map.data.derived(key, lambda: AspectCells(aspect_map, aspect))


class AspectCells:
    """Per-leaf masks and per-pose codes of one aspect of an aspect map.

    Attributes
    ----------
    inside, undecided : (L,) bool over the tree's leaves: the leaves of the aspect's outer
        component proven inside its chart, and its undecided leaves (on a certified map the
        chart's other aspects lie in other outer components).
    lattice : bool, whether the codes are stored per finest cell.
    """

    def __init__(self, aspect_map, aspect, lattice_cells: int = LATTICE_CELLS) -> None:
        tree = aspect_map.w_tree
        channel = aspect_map.chart_channel(aspect)
        components = aspect_map.components(channel)
        cls = tree.leaf_class(channel)
        member = components.outer_labels == components.outer_of[aspect.component]
        self.inside = (cls == INSIDE) & member
        self.undecided = (cls == UNDECIDED) & member
        self.tree = tree
        self.n = n = tree.n
        self.low = tree.box[:, 0].copy()
        self.high = tree.box[:, 1].copy()
        self.side = 1 << tree.max_depth
        self.periodic = tree.periodic.copy()
        codes = np.where(self.inside, ACCEPT, np.where(self.undecided, EXACT, REJECT))
        self.leaf_codes = codes.astype(np.uint8)
        self.lattice = self.side ** n <= lattice_cells
        # one copy of the lattice: bytes for the scalar path (indexing bytes gives a Python
        # int), a read-only numpy view of them for batches
        self._bytes = self._fill(tree).tobytes() if self.lattice else b""
        self._codes = np.frombuffer(self._bytes, dtype=np.uint8) if self.lattice else None
        # scalar path: Python numbers only (numpy scalars are slow one at a time)
        self._low = self.low.tolist()
        self._high = self.high.tolist()
        self._width = (self.high - self.low).tolist()
        self._periodic = self.periodic.tolist()
        self._strides = [self.side ** (n - 1 - i) for i in range(n)]
        self._stride_array = np.asarray(self._strides, dtype=np.int64)
        self._width_array = self.high - self.low
        self._any_periodic = bool(self.periodic.any())
        self._margin = lattice_margin(tree)
        self._margin_list = self._margin.tolist()

    def _fill(self, tree) -> np.ndarray:
        """(side^n,) codes per finest cell, C order over the axes: refined level by level, each
        leaf writing its code over the block of cells it covers."""
        n = self.n
        grid = np.zeros((1,) * n, dtype=np.uint8)
        for level in range(tree.max_depth + 1):
            if level:
                for axis in range(n):
                    grid = grid.repeat(2, axis=axis)
            at = tree.level == level
            if at.any():
                grid[tuple(tree.coords[at].T)] = self.leaf_codes[at]
        return grid.ravel()

    def cells(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Finest-lattice cells (N, n) of poses X (N, n) and whether each is in the box, exactly
        as :meth:`RegionTree.locate` computes them (the same operations in the same order)."""
        u, ok, _ = self._cells(X)
        return u, ok

    def _cells(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`cells`, and which poses are within rounding of a lattice face."""
        with np.errstate(invalid="ignore"):
            t = (X - self.low) / self._width_array * self.side
            if self._any_periodic:
                t[:, self.periodic] = np.mod(t[:, self.periodic], self.side)
                ok = np.isfinite(X[:, self.periodic]).all(axis=1)
                bounded = X[:, ~self.periodic]
                ok &= ((bounded >= self.low[~self.periodic])
                       & (bounded <= self.high[~self.periodic])).all(axis=1)
            else:
                ok = ((X >= self.low) & (X <= self.high)).all(axis=1)
            t[~ok] = 0.0
            fraction = t - np.floor(t)
            near = ok & np.any((fraction <= self._margin) | (1.0 - fraction <= self._margin),
                               axis=1)
            np.floor(t, out=t)
        u = np.clip(t, 0, self.side - 1, out=t).astype(np.int64)
        return u, ok, near

    def codes(self, X: np.ndarray) -> np.ndarray:
        """(N,) uint8 code of every pose of X (N, n)."""
        X = np.asarray(X, dtype=float)
        u, ok, near = self._cells(X)
        if self.lattice:
            codes = self._codes[u @ self._stride_array]
        else:
            leaves = self.tree.locate(X)
            codes = self.leaf_codes[np.maximum(leaves, 0)]
        codes[~ok] = REJECT
        if near.any():
            codes[near] = self._near_codes(X[near])
        return codes

    def _near_codes(self, X: np.ndarray) -> np.ndarray:
        """Codes of poses within rounding of a lattice face: the code of every leaf that may
        hold the pose when they agree, else EXACT (REJECT outside the box)."""
        wrapped, slack = X, None
        if self._any_periodic:
            per = self.periodic
            wrapped = X.copy()
            wrapped[:, per] = wrap_into(X[:, per], self.low[per], self._width_array[per])
            slack = np.zeros_like(X)
            slack[:, per] = wrap_slack(X[:, per], wrapped[:, per], self.low[per],
                                       self._width_array[per])
            lost = np.any(slack * self.side >= self._width_array / 8, axis=1)
            slack[lost] = 0.0  # (wrapped from very far: EXACT below)
        leaves = self.tree.holding(wrapped, slack)
        valid = leaves >= 0
        codes = self.leaf_codes[np.maximum(leaves, 0)]
        agree = np.all(~valid | (codes == codes[:, :1]), axis=1)
        out = np.where(agree, codes[:, 0], EXACT).astype(np.uint8)
        if self._any_periodic:
            out[lost] = EXACT
        out[~valid[:, 0]] = REJECT
        return out

    def code(self, x) -> int:
        """The code of one pose given as n Python floats (the per-state path from OMPL)."""
        if not self.lattice:
            return int(self.codes(np.array([x], dtype=float))[0])
        side = self.side
        flat = 0
        for value, low, high, width, periodic, stride, margin in zip(
                x, self._low, self._high, self._width, self._periodic, self._strides,
                self._margin_list):
            # the same operations, in the same order, as the batch path and the tree
            if periodic:
                if not math.isfinite(value):
                    return REJECT
                t = (value - low) / width * side % side
            elif low <= value <= high:  # False for NaN too
                t = (value - low) / width * side
            else:
                return REJECT
            cell = int(t)  # t >= 0: truncation is floor
            if t - cell <= margin or cell + 1 - t <= margin:  # within rounding of a face
                return int(self.codes(np.array([x], dtype=float))[0])
            flat += (cell if cell < side else side - 1) * stride
        return self._bytes[flat]
