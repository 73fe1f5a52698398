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

Cell coordinates are integers at the cell's own level; corner ``k`` of a cell is offset by
bit ``i`` of ``k`` along axis ``i``. Leaves are stored sorted by the key
``offset(level) + sum_i coords[i] * 2^(level * i)``. Volumes are in the box's own units.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import scipy.sparse as sp

from moveplan.errors import FileFormatError, InputError
from moveplan.regions.components import components as _components
from moveplan.regions.labels import (
    BOUNDARY,
    INSIDE,
    OUTSIDE,
    UNDECIDED,
    corner_offsets,
    direction_vectors,
)
from moveplan.regions.location import holding as _holding

__all__ = ["BOUNDARY", "INSIDE", "OUTSIDE", "UNDECIDED", "BoxClassifier", "Estimate",
           "RegionTree", "direction_vectors"]

MAX_DIMENSION = 7  # a leaf's 2^n samples per channel are counted in a uint8
_SAMPLE_CHUNK = 1 << 16  # sample points per classifier call
_COARSE_BITS = 22  # cells of the dense location table: 2^22 at most
_BUILD_CHUNK = 1 << 18  # cells per block of a corner-sampled level (lattice ~50 MB in 3-D)

_ARRAY_FIELDS = tuple(
    "box min_depth max_depth periodic evaluations certified level coords inside outside "
    "counts samples".split()
)


class BoxClassifier(Protocol):
    """What :meth:`RegionTree.certify` asks about cells (the regions layer knows no robot).

    ``channels`` is the number C of channels. ``classify(lower, upper, state, directions=None)``
    gets (N, n) cell corners and the per-cell ``state`` rows it returned for the parent cell
    (None at the coarsest level) and returns ``(inside, outside, state)``: int64 bitmasks of
    the channels proven to hold on the whole closed cell, and of those proven to miss it, and
    the new state rows (children inherit their parent's). At the last level it gets the
    candidate slide ``directions`` ((D, n) vectors) and returns a fourth array, (N, C) int64:
    bit d of channel c set when, on the whole cell, moving along ``directions[d]`` never leaves
    the channel's region (every condition still open on the cell is proven to increase along
    it). ``sample(points)`` returns the floating-point bitmask (N,) at points, used only for
    estimates.
    """

    channels: int

    def classify(self, lower: np.ndarray, upper: np.ndarray, state: np.ndarray | None,
                 directions: np.ndarray | None = None) -> tuple: ...

    def sample(self, points: np.ndarray) -> np.ndarray: ...


@dataclass(frozen=True)
class Estimate:
    """A projection of what a tree build will still cost, from the levels built so far.

    Undecided cells follow the boundary of the regions, so their number grows by a nearly
    constant factor per level (2^(n-1) for smooth boundaries in n dimensions); the projection
    extends the factor measured between the last two levels down to ``max_depth``.
    """

    level: int
    max_depth: int
    leaves: int  # leaves of the finished tree
    largest_level: int  # cells of the largest level still to classify
    seconds: float  # still to spend
    bytes: int  # peak memory of the build and its components (about)


def _level_offset(level: int, n: int) -> int:
    """Number of cells of all levels coarser than ``level``: sum_{k<level} 2^(k n)."""
    return ((1 << (level * n)) - 1) // ((1 << n) - 1)


def _is_int(v: object) -> bool:
    return isinstance(v, (int, np.integer)) and not isinstance(v, bool)


def _check_depths(min_depth: object, max_depth: object, n: int) -> tuple[int, int]:
    for name, v in (("min_depth", min_depth), ("max_depth", max_depth)):
        if not _is_int(v):
            raise InputError(f"{name} must be an integer, got {v!r}")
    min_depth, max_depth = int(min_depth), int(max_depth)
    if not 0 <= min_depth <= max_depth:
        raise InputError(
            f"depths must satisfy 0 <= min_depth <= max_depth, got min_depth="
            f"{min_depth}, max_depth={max_depth}"
        )
    if (2**max_depth + 1) ** n >= 2**62 or _level_offset(max_depth + 1, n) >= 2**62:
        raise InputError(
            f"max_depth={max_depth} is too deep for n={n} dimensions: lattice keys "
            f"must fit in int64, which needs (2^max_depth + 1)^n < 2^62"
        )
    return min_depth, max_depth


def _check_box(box: object) -> np.ndarray:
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


def _check_periodic(periodic: object, n: int) -> np.ndarray:
    if periodic is None:
        return np.zeros(n, dtype=bool)
    p = np.asarray(periodic)
    if p.shape != (n,) or p.dtype.kind not in "bi" or not np.all((p == 0) | (p == 1)):
        raise InputError(
            f"periodic must be None or {n} booleans (one per box axis), got {periodic!r}"
        )
    return p.astype(bool)


def _check_labels(out: object, n_points: int, what: str = "classify") -> np.ndarray:
    lab = np.asarray(out)
    if lab.shape != (n_points,):
        raise InputError(
            f"{what} must return an ({n_points},) array of int64 bitmasks for "
            f"{n_points} points, got shape {lab.shape}"
        )
    if lab.dtype.kind not in "biu":
        raise InputError(f"{what} must return integer bitmasks (int64), got dtype {lab.dtype}")
    if lab.dtype.kind == "u" and lab.size and lab.max() >= 2**63:
        raise InputError(f"{what} bitmasks must use bits 0..62 only (at most 63 channels)")
    lab = lab.astype(np.int64)
    if lab.size and lab.min() < 0:
        raise InputError(f"{what} bitmasks must be non-negative (bits 0..62, at most 63 "
                         "channels)")
    return lab


_COUNT_CHUNK = 1 << 15  # leaves per block of _bit_counts: (block, k, 64) bytes stay small


def _offsets(max_depth: int, n: int) -> np.ndarray:
    """The first key of every level (keys run level by level)."""
    return np.array([_level_offset(k, n) for k in range(max_depth + 1)], dtype=np.int64)


def _leaf_keys(offsets: np.ndarray, level, coords: np.ndarray) -> np.ndarray:
    """(L,) int64 key of each leaf: its level's offset plus its coordinates in base 2^level
    (``level`` (L,), or one level for all)."""
    level = np.asarray(level, dtype=np.int64)
    return offsets[level] + (coords << (level[..., None] * np.arange(coords.shape[1]))).sum(
        axis=1)


def _sorted_leaves(max_depth: int, arrays: list) -> list:
    """The leaf arrays [level, coords, ...] in key order, one array at a time (each unsorted
    one is freed as its sorted copy is made): the order the tree keeps them in."""
    level, coords = arrays[0], arrays[1]
    order = np.argsort(_leaf_keys(_offsets(max_depth, coords.shape[1]), level, coords),
                       kind="stable")
    out = []
    while arrays:
        a = arrays.pop(0)
        out.append(None if a is None else a[order])
        del a
    return out


def _joined(parts: list) -> np.ndarray:
    """np.concatenate(parts), emptying the list: its pieces are freed as soon as they are
    copied, so that a tree's leaf arrays never sit in memory twice."""
    out = np.concatenate(parts)
    parts.clear()
    return out


def _bits_of(labels: np.ndarray, channels: int) -> np.ndarray:
    """(..., ) int64 bitmasks -> (..., C) uint8 bits (little-endian unpacking)."""
    raw = np.ascontiguousarray(labels, dtype="<i8").view(np.uint8).reshape(*labels.shape, 8)
    return np.unpackbits(raw, axis=-1, count=channels, bitorder="little")


def _bit_counts(labels: np.ndarray, channels: int) -> np.ndarray:
    """(L, k) bitmasks -> (L, C) uint8: how many of the k labels hold each channel. Leaves
    whose k labels agree (most of them) count k times their one label's bits; the others are
    unpacked in blocks, so that no (L, k, C) intermediate dwarfs the tree."""
    k = labels.shape[1]
    counts = np.empty((len(labels), channels), dtype=np.uint8)
    uniform = (labels == labels[:, :1]).all(axis=1)
    rows = np.flatnonzero(uniform)
    counts[rows] = _bits_of(labels[rows, 0], channels) * np.uint8(k)
    rows = np.flatnonzero(~uniform)
    for start in range(0, rows.size, _COUNT_CHUNK):
        part = rows[start:start + _COUNT_CHUNK]
        counts[part] = _bits_of(labels[part], channels).sum(axis=1, dtype=np.uint8)
    return counts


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
        offs = _offsets(self.max_depth, n)
        keys = _leaf_keys(offs, lev, coords)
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
        about on a box that starts a little lower (:func:`_glued_start`): the cells proven
        then cover the whole period, and no point lies between the glued faces.
        """
        b = _check_box(box)
        n = b.shape[0]
        min_depth, max_depth = _check_depths(min_depth, max_depth, n)
        per = _check_periodic(periodic, n)
        if not hasattr(classifier, "classify"):
            raise InputError("classifier must provide classify(lower, upper, state, "
                             "directions) and sample(points) (see BoxClassifier)")
        channels = int(classifier.channels)
        if not 1 <= channels <= 63:
            raise InputError(f"classifier.channels must be in 1..63, got {channels}")
        every = np.int64((1 << channels) - 1)
        corners = corner_offsets(n)  # (2^n, n)
        m = 1 << min_depth
        cells = np.indices((m,) * n).reshape(n, -1).T.astype(np.int64)
        state = None
        evaluations = 0
        kept: list[tuple] = []
        vectors = direction_vectors(n)
        per_cell = int(getattr(classifier, "bytes_per_cell", 256))
        started, history, leaves_so_far = time.perf_counter(), [], 0
        seam = _glued_start(b)
        for lev in range(min_depth, max_depth + 1):
            lower, upper = _cell_bounds(b, cells, lev)
            if per.any():
                lower = np.where(per & (lower == b[:, 0]), seam, lower)
            last = lev == max_depth
            answer = classifier.classify(lower, upper, state, vectors if last else None)
            inside, outside, state = answer[:3]
            slides = answer[3] if last else np.zeros((len(cells), channels), dtype=np.int64)
            inside = _check_labels(inside, len(cells), "classify (inside)") & every
            outside = _check_labels(outside, len(cells), "classify (outside)") & every
            if np.any(inside & outside):
                raise InputError("classify proved a cell both inside and outside a channel")
            evaluations += len(cells)
            if progress is not None:
                progress(len(cells))
            undecided = every & ~(inside | outside)
            split = (undecided != 0) & (lev < max_depth)
            keep = ~split
            slides = np.asarray(slides, dtype=np.int64).reshape(len(cells), channels)
            kept.append((np.full(int(keep.sum()), lev, dtype=np.int8), cells[keep],
                         inside[keep], outside[keep], slides[keep]))
            leaves_so_far += int(keep.sum())
            history.append((len(cells), int(split.sum()), time.perf_counter() - started))
            cells = ((cells[split] << 1)[:, None, :] + corners).reshape(-1, n)
            if state is not None:
                state = np.repeat(state[split], 1 << n, axis=0)
            if estimate is not None and len(history) >= 2 and lev < max_depth:
                estimate(_project(history, lev, max_depth, n, leaves_so_far, per_cell))
            if cells.size == 0:
                break
        columns = [list(column) for column in zip(*kept)]
        kept.clear()
        level, coords, inside, outside, directions = (_joined(x) for x in columns)
        counts = np.where(((inside[:, None] >> np.arange(channels)) & 1).astype(bool),
                          1 << n, 0).astype(np.uint8)
        undecided = every & ~(inside | outside)
        open_rows = np.flatnonzero(undecided != 0)
        if open_rows.size:
            lower, upper = _cell_bounds(b, coords[open_rows], level[open_rows].astype(np.int64))
            # sample points: the centres of the 2^n children (the midpoint rule one level down)
            offsets = (corners + 0.5) / 2.0
            points = (lower[:, None, :] + (upper - lower)[:, None, :] * offsets[None]).reshape(
                -1, n)
            labels = np.empty(len(points), dtype=np.int64)
            for start in range(0, len(points), _SAMPLE_CHUNK):  # bounded memory
                part = slice(start, start + _SAMPLE_CHUNK)
                labels[part] = _check_labels(classifier.sample(points[part]),
                                             len(points[part]), "sample")
            counts[open_rows] = _bit_counts(labels.reshape(-1, 1 << n) & every, channels)
        directions &= np.where((undecided[:, None] >> np.arange(channels)) & 1, -1, 0)
        leaves_arrays = [level, coords, inside, outside, counts, directions]
        del level, coords, inside, outside, counts, directions
        level, coords, inside, outside, counts, directions = _sorted_leaves(max_depth,
                                                                            leaves_arrays)
        return cls(b, min_depth, max_depth, per, level, coords, inside, outside, counts,
                   1 << n, directions=directions, evaluations=evaluations, certified=True)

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
        b = _check_box(box)
        n = b.shape[0]
        min_depth, max_depth = _check_depths(min_depth, max_depth, n)
        per = _check_periodic(periodic, n)
        if not callable(classify):
            raise InputError(f"classify must be callable, got {type(classify).__name__}")
        if progress is not None and not callable(progress):
            raise InputError(f"progress must be None or callable, got {type(progress).__name__}")
        side = 1 << max_depth
        radix = np.int64(side + 1) ** np.arange(n, dtype=np.int64)
        corners = corner_offsets(n)  # (2^n, n)
        k = 1 << n
        cache_keys = np.empty(0, dtype=np.int64)
        cache_labels = np.empty(0, dtype=np.int64)
        evaluations, seen = 0, 0
        m = 1 << min_depth
        cells = np.indices((m,) * n).reshape(n, -1).T.astype(np.int64)
        # per leaf: level, coords, the AND and the OR of its corner labels; the corner labels
        # themselves only for the leaves whose corners disagree (for the sample counts)
        out_level, out_coords, out_and, out_or, mixed_at, mixed_labels = [], [], [], [], [], []
        leaves = 0
        for lev in range(min_depth, max_depth + 1):
            splits = []
            # in blocks of cells: the (cells, 2^n, n) lattice of a deep level would not fit
            for start in range(0, len(cells), _BUILD_CHUNK):
                block = cells[start:start + _BUILD_CHUNK]
                # (no wrap on periodic axes: a cell's corners on a glued face are evaluated on
                # its own side of the box, see the docstring)
                lattice = (block[:, None, :] + corners) << (max_depth - lev)  # (B, 2^n, n)
                ckeys = lattice @ radix  # (B, 2^n)
                uniq, first = np.unique(ckeys, return_index=True)
                if cache_keys.size:
                    pos = np.minimum(np.searchsorted(cache_keys, uniq), cache_keys.size - 1)
                    new = cache_keys[pos] != uniq
                else:
                    new = np.ones(uniq.size, dtype=bool)
                if new.any():
                    pts_lat = lattice.reshape(-1, n)[first[new]]
                    pts = b[:, 0] + (b[:, 1] - b[:, 0]) * (pts_lat / side)
                    pts = np.where(pts_lat == side, b[:, 1], pts)
                    labels = _check_labels(classify(np.ascontiguousarray(pts)), pts.shape[0])
                    evaluations += labels.size
                    seen |= int(np.bitwise_or.reduce(labels)) if labels.size else 0
                    ins = np.searchsorted(cache_keys, uniq[new])
                    cache_keys = np.insert(cache_keys, ins, uniq[new])
                    cache_labels = np.insert(cache_labels, ins, labels)
                    if progress is not None:
                        progress(int(labels.size))
                del lattice, uniq, first
                lab = cache_labels[np.searchsorted(cache_keys, ckeys)]  # (B, 2^n)
                differ = (lab != lab[:, :1]).any(axis=1)
                split = differ & (lev < max_depth)
                keep = ~split
                out_level.append(np.full(int(keep.sum()), lev, dtype=np.int8))
                out_coords.append(block[keep])
                out_and.append(np.bitwise_and.reduce(lab[keep], axis=1))
                out_or.append(np.bitwise_or.reduce(lab[keep], axis=1))
                mixed = differ[keep]
                mixed_at.append(leaves + np.flatnonzero(mixed))
                mixed_labels.append(lab[keep][mixed])
                leaves += int(keep.sum())
                splits.append(block[split])
            split_cells = np.concatenate(splits)
            cells = ((split_cells << 1)[:, None, :] + corners).reshape(-1, n)
            if cells.size == 0:
                break
        del cache_keys, cache_labels, cells  # before the leaf arrays are joined
        level, coords, inside, union = (_joined(x) for x in
                                        (out_level, out_coords, out_and, out_or))
        channels = max(int(seen).bit_length(), 1)
        every = np.int64((1 << channels) - 1)
        outside = ~union & every
        # a leaf whose corners agree holds each of its label's channels at all 2^n corners
        counts = _bits_of(inside, channels) * np.uint8(k)
        at = _joined(mixed_at)
        if at.size:
            counts[at] = _bit_counts(_joined(mixed_labels), channels)
        leaves_arrays = [level, coords, inside, outside, counts]
        del level, coords, inside, outside, counts, union
        level, coords, inside, outside, counts = _sorted_leaves(max_depth, leaves_arrays)
        return cls(b, min_depth, max_depth, per, level, coords, inside, outside, counts, k,
                   evaluations=evaluations, certified=False)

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
            lower, upper = _cell_bounds(self.box, self.coords, self.level.astype(np.int64))
            self._boxes = np.stack([lower, upper], axis=-1)
            self._boxes.setflags(write=False)
        return self._boxes

    def leaf_volume(self) -> np.ndarray:
        """Return (L,) volume of every leaf: prod of its side lengths in box units."""
        total = float(np.prod(self.box[:, 1] - self.box[:, 0]))
        return total * np.ldexp(1.0, -self.n * self.level.astype(np.int64))

    def _check_channel(self, channel: int) -> int:
        if not (_is_int(channel) and 0 <= channel <= 62):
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
        """(D0, table): for every cell of level D0 = min(max_depth, 22 // n) (at most 2^22
        cells, 16 MB), the leaf that holds it, or -1 where it is split among deeper leaves.
        Built once, on the first location."""
        if self._coarse is None:
            n = self.n
            d0 = min(self.max_depth, _COARSE_BITS // n)
            table = np.full(1 << (n * d0), -1, dtype=np.int32 if self.n_leaves < 2**31
                            else np.int64)
            weights = np.left_shift(1, d0 * np.arange(n, dtype=np.int64))
            for lev in self._levels_present:
                if lev > d0:
                    break
                rows = np.flatnonzero(self.level == lev)
                side = 1 << (d0 - int(lev))
                block = np.indices((side,) * n).reshape(n, -1).T.astype(np.int64)  # (s^n, n)
                step = max(1, (1 << 20) // block.shape[0])  # leaves per pass: 2^20 entries
                for start in range(0, rows.size, step):
                    part = rows[start:start + step]
                    cells = (self.coords[part] * side)[:, None, :] + block[None]
                    table[cells @ weights] = part[:, None]
            self._coarse = (d0, table)
        return self._coarse

    def _locate_cells(self, u: np.ndarray) -> np.ndarray:
        """Leaf index (N,) of the finest-lattice cells ``u`` ((N, n) int64 in [0, 2^max)): one
        look-up in the coarse table, then a binary search per deeper level for the cells it
        does not settle."""
        d0, table = self._coarse_table()
        weights = np.left_shift(1, d0 * np.arange(self.n, dtype=np.int64))
        result = table[(u >> (self.max_depth - d0)) @ weights].astype(np.int64)
        todo = np.flatnonzero(result < 0)
        for lev in self._levels_present:
            if todo.size == 0:
                break
            if lev <= d0:
                continue
            key = _leaf_keys(self._offsets, lev, u[todo] >> (self.max_depth - lev))
            pos = np.minimum(np.searchsorted(self._keys, key), self._keys.size - 1)
            hit = self._keys[pos] == key
            result[todo[hit]] = pos[hit]
            todo = todo[~hit]
        return result

    def locate(self, points: object) -> np.ndarray:
        """Return (N,) int64 leaf index of each (N, n) point, -1 outside the box.

        Points on a face shared by two leaves go to the upper-side leaf; points on the box's
        upper face go to the last leaf; periodic axes wrap points into the box first. The leaf
        comes from the point's rounded lattice coordinate: a point within rounding of a face
        may get the leaf across it, which does not hold it. Anything proven about a point from
        its leaf must use :meth:`holding` instead.
        """
        p = np.asarray(points, dtype=np.float64)
        if p.ndim != 2 or p.shape[1] != self.n:
            raise InputError(f"points must have shape (N, {self.n}), got {p.shape}")
        side = 1 << self.max_depth
        lo, hi = self.box[:, 0], self.box[:, 1]
        with np.errstate(invalid="ignore"):
            t = (p - lo) / (hi - lo) * side
            t = np.where(self.periodic, np.mod(t, side), t)
        ok = np.all(np.where(self.periodic, np.isfinite(p), (p >= lo) & (p <= hi)), axis=1)
        u = np.clip(np.floor(np.where(ok[:, None], t, 0.0)), 0, side - 1).astype(np.int64)
        result = self._locate_cells(u)
        result[~ok] = -1
        return result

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
        return _holding(self, points, slack)

    # ------------------------------------------------------------------ adjacency
    def face_edges(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Unique face-adjacent pairs (i < j) and the measure of their shared face."""
        if self._edges is None:
            # every shared face is the upper face of exactly one of its two leaves along its
            # axis; only a periodic axis two leaves wide can give one pair twice
            pieces = [self.face_neighbours(axis, 1) for axis in range(self.n)]
            src, dst = (np.concatenate([piece[k] for piece in pieces]) for k in (0, 1))
            dim = np.concatenate([np.full(piece[0].size, axis, dtype=np.int64)
                                  for axis, piece in enumerate(pieces)])
            lo, hi = np.minimum(src, dst), np.maximum(src, dst)
            _, first = np.unique(lo * self.n_leaves + hi, return_index=True)  # (sorted)
            lo, hi, dim = lo[first], hi[first], dim[first]
            width = self.box[:, 1] - self.box[:, 0]
            face = np.prod(width) / width[dim]
            lev = self.level.astype(np.int64)
            finest = np.maximum(lev[lo], lev[hi])
            self._edges = (lo, hi, face * np.ldexp(1.0, -(self.n - 1) * finest))
        return self._edges

    def _probe(self, axis: int, sign: int) -> np.ndarray:
        """(L,) the leaf holding the point just across the centre of each leaf's face on side
        ``sign`` of ``axis``; -1 on the box's own (unglued) faces."""
        side = 1 << self.max_depth
        h = np.left_shift(1, self.max_depth - self.level.astype(np.int64))
        a = self.coords * h[:, None]
        u = a + (h // 2)[:, None]
        u[:, axis] = a[:, axis] + h if sign > 0 else a[:, axis] - 1
        if self.periodic[axis]:
            u[:, axis] %= side
            valid = np.ones(len(u), dtype=bool)
        else:
            valid = (u[:, axis] >= 0) & (u[:, axis] < side)
        dst = np.full(len(u), -1, dtype=np.int64)
        dst[valid] = self._locate_cells(u[valid])
        dst[dst == np.arange(len(u))] = -1  # a leaf spanning a periodic axis meets itself
        return dst

    def face_neighbours(self, axis: int, sign: int) -> tuple[np.ndarray, np.ndarray]:
        """Every (leaf, neighbour) pair across the face of the leaf on side ``sign`` (+1: upper,
        -1: lower) of ``axis``, as two (P,) arrays sorted by leaf, then neighbour: all the
        neighbours of every leaf (a large leaf borders several small ones). Periodic axes are
        glued; the box's own faces have none."""
        indptr, dst, _ = self.exit_faces(axis, sign)
        src = np.repeat(np.arange(self.n_leaves), np.diff(indptr))
        return src, dst

    def _axis_faces(self, axis: int) -> None:
        """Cache :meth:`exit_faces` on both sides of ``axis``, from two probes. A neighbour as
        large as the leaf or larger holds the point just across the centre of the leaf's face
        (found from the leaf); a smaller one holds that point of its own opposite face (it
        finds the leaf): so each pair comes once."""
        upper, lower = self._probe(axis, 1), self._probe(axis, -1)
        leaves = np.arange(self.n_leaves)
        level = self.level
        h = np.left_shift(1, self.max_depth - self.level.astype(np.int64))
        a = self.coords[:, axis] * h
        for sign, forward, backward in ((1, upper, lower), (-1, lower, upper)):
            ahead = (forward >= 0) & (level[np.maximum(forward, 0)] <= level)
            behind = (backward >= 0) & (level > level[np.maximum(backward, 0)])
            src = np.concatenate([leaves[ahead], backward[behind]])
            dst = np.concatenate([forward[ahead], leaves[behind]])
            order = np.lexsort((dst, src))
            src, dst = src[order], dst[order]
            indptr = np.zeros(self.n_leaves + 1, dtype=np.int64)
            indptr[1:] = np.cumsum(np.bincount(src, minlength=self.n_leaves))
            if self.periodic[axis]:
                box_face = np.zeros(self.n_leaves, dtype=bool)
            else:
                box_face = (a + h == 1 << self.max_depth) if sign > 0 else (a == 0)
            self._components[("exit", axis, sign)] = (indptr, dst, box_face)

    def exit_faces(self, axis: int, sign: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The neighbours across every leaf's face on side ``sign`` of ``axis`` in CSR form
        (indptr (L + 1,), indices sorted within each leaf), and whether that face is the box's
        own (unglued) face ((L,) bool). Cached."""
        key = ("exit", axis, sign)
        if key not in self._components:
            self._axis_faces(axis)
        return self._components[key]

    def release_faces(self) -> None:
        """Drop the cached exit faces and face edges (the adjacency, the components and the
        rest stay). Nothing is lost: they are recomputed on demand; a large map drops them
        once its components are known, before the joint space is covered."""
        self.adjacency()  # (built from the edges and exit faces first, if it was not yet)
        for key in [k for k in self._components if isinstance(k, tuple) and k[0] == "exit"]:
            del self._components[key]
        self._edges = None

    def adjacency(self) -> sp.csr_matrix:
        """Return (L, L) symmetric boolean csr_matrix of face adjacency between leaves."""
        if self._adjacency is None:
            lo, hi, _ = self.face_edges()
            rows, cols = np.concatenate([lo, hi]), np.concatenate([hi, lo])
            L = self.n_leaves
            self._adjacency = sp.csr_matrix(
                (np.ones(rows.size, dtype=bool), (rows, cols)), shape=(L, L), dtype=bool
            )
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
        out = {
            "box": self.box.copy(),
            "min_depth": np.array(self.min_depth, dtype=np.int64),
            "max_depth": np.array(self.max_depth, dtype=np.int64),
            "periodic": self.periodic.copy(),
            "evaluations": np.array(self.evaluations, dtype=np.int64),
            "certified": np.array(self.certified),
            "level": self.level.copy(),
            "coords": self.coords.copy(),
            "inside": self.inside.copy(),
            "outside": self.outside.copy(),
            "counts": self.counts.copy(),
            "samples": np.array(self.samples, dtype=np.int64),
        }
        if self.directions is not None:
            out["directions"] = self.directions.copy()
        return out

    @classmethod
    def from_arrays(cls, d: dict[str, np.ndarray]) -> RegionTree:
        """Rebuild a tree from the output of :meth:`to_arrays` (e.g. a loaded npz file)."""
        missing = [k for k in _ARRAY_FIELDS if k not in d]
        if missing:
            raise FileFormatError(f"region tree arrays lack {missing}; expected {_ARRAY_FIELDS}")
        try:
            b = _check_box(d["box"])
            n = b.shape[0]
            min_depth, max_depth = _check_depths(int(d["min_depth"]), int(d["max_depth"]), n)
            per = _check_periodic(np.asarray(d["periodic"]), n)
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
        return cls(b, min_depth, max_depth, per, level, coords, inside, outside, counts,
                   samples, directions=directions, evaluations=evaluations,
                   certified=certified)

    def __repr__(self) -> str:
        kind = "certified" if self.certified else "corner-sampled"
        return (
            f"RegionTree(n={self.n}, {kind}, leaves={self.n_leaves}, depth={self.min_depth}.."
            f"{self.max_depth}, evaluations={self.evaluations})"
        )


def _project(history, level: int, max_depth: int, n: int, leaves: int, per_cell: int
             ) -> Estimate:
    """Extend the measured growth of the split cells to the last level."""
    (_, split_before, elapsed_before), (cells_now, split_now, elapsed) = history[-2], history[-1]
    # the boundary law: undecided cells grow by 2^(n-1) per level once the cells are smaller
    # than the regions' features; coarse levels grow faster, so the factor is capped near it
    growth = min(max(split_now / max(split_before, 1), 1.0), 1.25 * (1 << (n - 1)))
    seconds_per_cell = (elapsed - elapsed_before) / max(cells_now, 1)
    total_cells, largest, split, future_leaves = 0, 0, split_now, leaves
    for lev in range(level + 1, max_depth + 1):
        cells = split * (1 << n)
        total_cells += cells
        largest = max(largest, cells)
        split = 0 if lev == max_depth else int(split * growth)
        future_leaves += cells - split
    # the largest level's working set, then every leaf with its components
    return Estimate(level=level, max_depth=max_depth, leaves=int(future_leaves),
                    largest_level=int(largest), seconds=total_cells * seconds_per_cell,
                    bytes=int(largest * per_cell + future_leaves * 600))


def _glued_start(box: np.ndarray) -> np.ndarray:
    """(n,) where the cells on the lower face of a periodic axis are classified from: the
    box's lower end minus one ulp of each end, rounded down. A box whose ends are the floats
    nearest the two ends of one period is short of it by at most half an ulp of each end."""
    low, high = box[:, 0], box[:, 1]
    return np.nextafter(low - (np.spacing(np.abs(low)) + np.spacing(np.abs(high))), -np.inf)


def _cell_bounds(box: np.ndarray, coords: np.ndarray, level) -> tuple[np.ndarray, np.ndarray]:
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
