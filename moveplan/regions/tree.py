"""Adaptive 2^n-trees (quadtree, octree, ...) over a box in R^n, with three labels per channel.

A :class:`RegionTree` covers the box with the leaves of a 2^n-tree. For every channel (a region,
numbered 0..62) each leaf is INSIDE, OUTSIDE or UNDECIDED, stored as two int64 bitmasks per leaf.
Two ways to build one:

- :meth:`RegionTree.certify` asks a :class:`BoxClassifier` about whole cells. A cell is INSIDE
  a channel only when the classifier *proves* the whole closed cell lies in the region, OUTSIDE
  only when it proves the cell misses it, UNDECIDED otherwise; undecided cells are refined down
  to ``max_depth``. This is the default of every map moveplan computes.
- :meth:`RegionTree.build` labels cell corners with a point classifier and calls a cell INSIDE
  when its 2^n corners are all in, OUTSIDE when none is (the corner-sampled fast mode: a region
  thinner than a cell can hide between corners, so nothing it says is proven).

Undecided leaves also carry ``counts``: how many of ``samples`` points of the leaf the classifier
put in each channel (floating-point verdicts, for measure estimates only), and, for certified
trees, ``directions``: per channel a bitmask over :func:`direction_vectors` of the directions
along which the classifier proved that the region, inside that leaf, only grows (see
:mod:`moveplan.regions.components`).

The class holds the leaves and what is derived from them (cached on first use); the work lives
beside it in the package: :mod:`~moveplan.regions.certified` and
:mod:`~moveplan.regions.sampled` (the two builders), :mod:`~moveplan.regions.lattice` (cell keys,
bounds and the argument checks), :mod:`~moveplan.regions.location` (point location),
:mod:`~moveplan.regions.faces` (neighbours and adjacency), :mod:`~moveplan.regions.components`
and :mod:`~moveplan.regions.storage` (arrays and back).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.sparse as sp

from moveplan.errors import InputError
from moveplan.regions import faces as _faces
from moveplan.regions import location as _location
from moveplan.regions import storage as _storage
from moveplan.regions.certified import BoxClassifier, Estimate, certified_leaves
from moveplan.regions.components import components as _components
from moveplan.regions.labels import (
    BOUNDARY,
    INSIDE,
    OUTSIDE,
    UNDECIDED,
    direction_vectors,
)
from moveplan.regions.lattice import MAX_DIMENSION, cell_bounds, is_int, leaf_keys, level_offsets
from moveplan.regions.sampled import sampled_leaves

__all__ = ["BOUNDARY", "INSIDE", "OUTSIDE", "UNDECIDED", "BoxClassifier", "Estimate",
           "MAX_DIMENSION", "RegionTree", "direction_vectors"]


class RegionTree:
    """Adaptive 2^n-tree over a box; every leaf is INSIDE, OUTSIDE or UNDECIDED per channel.

    Attributes
    ----------
    n, box ((n, 2) float), min_depth, max_depth, periodic ((n,) bool), channels (C),
    certified (whether INSIDE and OUTSIDE are proven), evaluations (cells or points passed to
    the classifier), level ((L,) int8), coords ((L, n) int64), inside and outside ((L,) int64
    bitmasks), counts ((L, C) uint8: sample points of the leaf in each channel, out of
    ``samples``), directions ((L, C) int64 bitmasks over :func:`direction_vectors`, or None).
    """

    def __init__(
        self,
        box: np.ndarray,
        min_depth: int,
        max_depth: int,
        periodic: np.ndarray,
        level: np.ndarray,
        coords: np.ndarray,
        inside: np.ndarray,
        outside: np.ndarray,
        counts: np.ndarray,
        samples: int,
        *,
        directions: np.ndarray | None = None,
        evaluations: int = 0,
        certified: bool = False,
    ) -> None:
        """Low-level constructor from leaf arrays (any order; arrays already in key order are
        kept as they are, not copied); use :meth:`certify` or :meth:`build`."""
        self.box = np.asarray(box, dtype=np.float64)
        self.n = int(self.box.shape[0])
        self.min_depth, self.max_depth = int(min_depth), int(max_depth)
        self.periodic = np.asarray(periodic, dtype=bool)
        self.evaluations = int(evaluations)
        self.certified = bool(certified)
        self.samples = int(samples)
        n, lev = self.n, np.asarray(level, dtype=np.int64)
        coords = np.asarray(coords, dtype=np.int64).reshape(-1, n)
        offs = level_offsets(self.max_depth, n)
        keys = leaf_keys(offs, lev, coords)
        self._offsets = offs
        counts = np.asarray(counts, dtype=np.uint8)
        arrays = [keys, lev.astype(np.int8), coords, np.asarray(inside, dtype=np.int64),
                  np.asarray(outside, dtype=np.int64), counts,
                  None if directions is None else np.asarray(directions, dtype=np.int64)]
        if keys.size > 1 and not np.all(keys[1:] >= keys[:-1]):  # (builders pass them sorted)
            order = np.argsort(keys, kind="stable")
            arrays = [None if a is None else a[order] for a in arrays]
        (self._keys, self.level, self.coords, self.inside, self.outside, self.counts,
         self.directions) = arrays
        self.channels = int(self.counts.shape[1]) if self.counts.ndim == 2 else 0
        self._levels_present = np.unique(self.level).astype(np.int64)
        self._edges: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self._boxes: np.ndarray | None = None
        self._coarse: tuple[int, np.ndarray] | None = None
        self._adjacency: sp.csr_matrix | None = None
        self._classes: dict[int, np.ndarray] = {}
        self._exits: dict[tuple[int, int], tuple] = {}  # (axis, sign) -> exit_faces
        self._components: dict = {}

    # ------------------------------------------------------------------ construction
    @classmethod
    def certify(
        cls,
        box: object,
        classifier: BoxClassifier,
        *,
        min_depth: int = 4,
        max_depth: int = 8,
        periodic: object = None,
        progress: Callable[[int], object] | None = None,
        estimate: Callable[[Estimate], object] | None = None,
    ) -> RegionTree:
        """Build the certified tree of ``box`` ((n, 2) [lower, upper]) from ``classifier``.

        Every cell is asked about as a whole: its labels are proofs as good as the
        classifier's. ``progress``, if given, is called with the number of cells classified
        after each level. ``estimate``, if given, is called after every level from the second
        on with an :class:`Estimate` of what is left (it may raise to stop a build that would
        not fit). The memory per cell is ``classifier.bytes_per_cell`` when it has one.

        On a periodic axis the box is one period with its ends rounded to floats (one turn
        as [-pi, pi] is 2.4e-16 short of 2 pi), so the cells on its lower face are asked
        about on a box that starts a little lower (see :mod:`moveplan.regions.certified`): the
        cells proven then cover the whole period, and no point lies between the glued faces.
        """
        return cls(**certified_leaves(box, classifier, min_depth=min_depth,
                                      max_depth=max_depth, periodic=periodic, progress=progress,
                                      estimate=estimate))

    @classmethod
    def build(
        cls,
        box: object,
        classify: Callable[[np.ndarray], np.ndarray],
        *,
        min_depth: int = 4,
        max_depth: int = 8,
        periodic: object = None,
        progress: Callable[[int], object] | None = None,
    ) -> RegionTree:
        """Build the corner-sampled tree of ``box`` labelled by a point classifier (fast mode:
        nothing it says is proven).

        ``classify`` maps (N, n) float64 points to (N,) int64 bitmasks (bit c: in channel c).
        Every cell is refined to ``min_depth``; then cells whose corner labels differ are
        refined level by level down to ``max_depth``. Each lattice point of the finest level is
        evaluated once. ``periodic`` is None or n booleans (the axis' faces at lower and upper
        are glued). On a glued face the corners of the cells below the upper face are
        evaluated there, those of the cells above the lower face there: the two are the same
        point only up to the rounding of the box's ends (one turn, [-pi, pi] in floats, is
        2.4e-16 short of 2 pi), and a classifier can tell them apart where a boundary runs
        along the face; taking either for both would favour one side (one aspect of a mirror
        pair). ``progress``, if given, is called with the number of new evaluations after
        each batch.

        Examples
        --------
        The unit disk in the box [-2, 2]^2 as channel 0; its measure comes with bounds (from
        corner samples: not proven):

        >>> import numpy as np
        >>> from moveplan.regions import RegionTree
        >>> def disk(X):
        ...     return (np.sum(X ** 2, axis=1) <= 1).astype(np.int64)
        >>> tree = RegionTree.build([[-2, 2], [-2, 2]], disk, min_depth=3, max_depth=7)
        >>> estimate, inner, outer = tree.measure(0)
        >>> bool(inner <= np.pi <= outer), round(estimate, 1)
        (True, 3.1)
        """
        return cls(**sampled_leaves(box, classify, min_depth=min_depth, max_depth=max_depth,
                                    periodic=periodic, progress=progress))

    # ------------------------------------------------------------------ geometry
    @property
    def n_leaves(self) -> int:
        """Number of leaves L."""
        return int(self._keys.size)

    @property
    def channels_seen(self) -> int:
        """Bitmask of the channels some leaf (or sample) lies in."""
        bits = np.bitwise_or.reduce(self.inside) if self.n_leaves else 0
        held = np.flatnonzero(self.counts.any(axis=0)) if self.channels else []
        for c in held:
            bits |= 1 << int(c)
        return int(bits)

    def leaf_boxes(self) -> np.ndarray:
        """Return (L, n, 2) lower/upper bounds of every leaf, in box units (cached,
        read-only)."""
        if self._boxes is None:
            lower, upper = cell_bounds(self.box, self.coords, self.level.astype(np.int64))
            self._boxes = np.stack([lower, upper], axis=-1)
            self._boxes.setflags(write=False)
        return self._boxes

    def leaf_volume(self) -> np.ndarray:
        """Return (L,) volume of every leaf: prod of its side lengths in box units."""
        total = float(np.prod(self.box[:, 1] - self.box[:, 0]))
        return total * np.ldexp(1.0, -self.n * self.level.astype(np.int64))

    def _check_channel(self, channel: int) -> int:
        if not (is_int(channel) and 0 <= channel <= 62):
            raise InputError(f"channel must be an integer in 0..62, got {channel!r}")
        return int(channel)

    def leaf_class(self, channel: int) -> np.ndarray:
        """Return (L,) int8: INSIDE, OUTSIDE or UNDECIDED for one channel (cached, read-only)."""
        channel = self._check_channel(channel)
        cached = self._classes.get(channel)
        if cached is not None:
            return cached
        bit = np.int64(1) << np.int64(channel)
        if channel >= self.channels:  # a channel the classifier never had: empty
            out = np.full(self.n_leaves, OUTSIDE, dtype=np.int8)
            out.setflags(write=False)
            self._classes[channel] = out
            return out
        out = np.full(self.n_leaves, UNDECIDED, dtype=np.int8)
        out[(self.inside & bit) != 0] = INSIDE
        out[(self.outside & bit) != 0] = OUTSIDE
        out.setflags(write=False)
        self._classes[channel] = out
        return out

    def leaf_fraction(self, channel: int) -> np.ndarray:
        """Return (L,) float: the estimated fraction of each leaf in ``channel`` (1 for INSIDE,
        0 for OUTSIDE, the share of its sample points for UNDECIDED leaves)."""
        channel = self._check_channel(channel)
        if channel >= self.channels:
            return np.zeros(self.n_leaves)
        return self.counts[:, channel] / float(self.samples)

    def measure(self, channel: int) -> tuple[float, float, float]:
        """Return (estimate, inner, outer) measure of the ``channel`` region.

        For a certified tree inner <= measure <= outer is proven: inner is the volume of the
        INSIDE leaves, outer adds the UNDECIDED ones."""
        cls, vol = self.leaf_class(channel), self.leaf_volume()
        inner = float(vol[cls == INSIDE].sum())
        undecided = cls == UNDECIDED
        outer = inner + float(vol[undecided].sum())
        estimate = inner + float((self.leaf_fraction(channel)[undecided] * vol[undecided]).sum())
        return estimate, inner, outer

    # ------------------------------------------------------------------ point location
    def _coarse_table(self) -> tuple[int, np.ndarray]:
        """(D0, table) of :func:`moveplan.regions.location.coarse_table`, built once, on the
        first location."""
        if self._coarse is None:
            self._coarse = _location.coarse_table(self)
        return self._coarse

    def _locate_cells(self, u: np.ndarray) -> np.ndarray:
        """Leaf index (N,) of the finest-lattice cells ``u`` ((N, n) int64 in [0, 2^max))."""
        return _location.locate_cells(self, u)

    def locate(self, points: object) -> np.ndarray:
        """Return (N,) int64 leaf index of each (N, n) point, -1 outside the box.

        Points on a face shared by two leaves go to the upper-side leaf; points on the box's
        upper face go to the last leaf; periodic axes wrap points into the box first. The leaf
        comes from the point's rounded lattice coordinate: a point within rounding of a face
        may get the leaf across it, which does not hold it. Anything proven about a point from
        its leaf must use :meth:`holding` instead.
        """
        return _location.locate(self, points)

    def holding(self, points: object, slack: object = None) -> np.ndarray:
        """Return (N, 2^n) int64: every leaf whose closed box holds each (N, n) point, first in
        its row, then -1 (all -1 outside the box).

        Exact: the point is compared with the leaves' floating-point boxes, so a point on a
        face or a corner, or within rounding of one, gets every leaf that holds it, and no
        other. With ``slack`` ((n,) or (N, n), box units, under a quarter of the finest cell),
        also every leaf whose box comes within the slack of the point: for points known only
        to that precision. Periodic axes: points within the box (see
        :func:`moveplan.regions.location.holding`).
        """
        return _location.holding(self, points, slack)

    # ------------------------------------------------------------------ adjacency
    def face_edges(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Unique face-adjacent pairs (i < j) and the measure of their shared face (cached)."""
        if self._edges is None:
            self._edges = _faces.face_edges(self)
        return self._edges

    def face_neighbours(self, axis: int, sign: int) -> tuple[np.ndarray, np.ndarray]:
        """Every (leaf, neighbour) pair across the face of the leaf on side ``sign`` (+1: upper,
        -1: lower) of ``axis``, as two (P,) arrays sorted by leaf, then neighbour: all the
        neighbours of every leaf (a large leaf borders several small ones). Periodic axes are
        glued; the box's own faces have none."""
        indptr, dst, _ = self.exit_faces(axis, sign)
        src = np.repeat(np.arange(self.n_leaves), np.diff(indptr))
        return src, dst

    def exit_faces(self, axis: int, sign: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The neighbours across every leaf's face on side ``sign`` of ``axis`` in CSR form
        (indptr (L + 1,), indices sorted within each leaf), and whether that face is the box's
        own (unglued) face ((L,) bool). Cached (both sides of an axis at once)."""
        if (axis, sign) not in self._exits:
            for side, faces in _faces.axis_faces(self, axis).items():
                self._exits[(axis, side)] = faces
        return self._exits[(axis, sign)]

    def release_faces(self) -> None:
        """Drop the cached exit faces and face edges (the adjacency, the components and the
        rest stay). Nothing is lost: they are recomputed on demand; a large map drops them
        once its components are known, before the joint space is covered."""
        self.adjacency()  # (built from the edges and exit faces first, if it was not yet)
        self._exits.clear()
        self._edges = None

    def adjacency(self) -> sp.csr_matrix:
        """Return (L, L) symmetric boolean csr_matrix of face adjacency between leaves
        (cached)."""
        if self._adjacency is None:
            self._adjacency = _faces.adjacency(self)
        return self._adjacency

    # ------------------------------------------------------------------ components
    def components(self, channel: int, min_cells: int = 0, links=()):
        """The :class:`~moveplan.regions.components.Components` of one channel (cached).

        ``links``: pairs of INSIDE leaves known to lie in one region component (merged)."""
        links = tuple(tuple(int(i) for i in pair) for pair in links)
        key = (self._check_channel(channel), int(min_cells), links)
        if key not in self._components:
            self._components[key] = _components(self, key[0], key[1], links)
        return self._components[key]

    # ------------------------------------------------------------------ persistence
    def to_arrays(self) -> dict[str, np.ndarray]:
        """Return a dict of numpy arrays from which :meth:`from_arrays` rebuilds the tree."""
        return _storage.to_arrays(self)

    @classmethod
    def from_arrays(cls, d: dict[str, np.ndarray]) -> RegionTree:
        """Rebuild a tree from the output of :meth:`to_arrays` (e.g. a loaded npz file)."""
        return cls(**_storage.from_arrays(d))

    def __repr__(self) -> str:
        kind = "certified" if self.certified else "corner-sampled"
        return (
            f"RegionTree(n={self.n}, {kind}, leaves={self.n_leaves}, depth={self.min_depth}.."
            f"{self.max_depth}, evaluations={self.evaluations})"
        )

