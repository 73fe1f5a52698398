"""Adaptive 2^n-trees (quadtree, octree, ...) over a box in R^n, labelled by a classifier.

A :class:`RegionTree` discretizes the box into the cells of a 2^n-tree and labels every cell
corner with an int64 bitmask (bit c set when the point lies in channel c). Every cell is
refined down to ``min_depth``; then cells whose corner labels differ are refined level by level
down to ``max_depth``. Corners live on the integer lattice of the finest level and each lattice
point is evaluated once over the whole build.

Cell coordinates are integers at the cell's own level; corner ``k`` of a cell is offset by
bit ``i`` of ``k`` along axis ``i``. Leaves are stored sorted by the key
``offset(level) + sum_i coords[i] * 2^(level * i)``. Volumes are in the box's own units.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from moveplan.errors import FileFormatError, InputError

__all__ = ["BOUNDARY", "INSIDE", "OUTSIDE", "Components", "RegionTree"]

INSIDE, OUTSIDE, BOUNDARY = 1, 0, 2

_ARRAY_FIELDS = tuple(
    "box min_depth max_depth periodic evaluations channels_seen level coords corner_labels".split()
)


@dataclass(frozen=True, eq=False)
class Components:
    """Connected components of the INSIDE leaves of one channel.

    Attributes
    ----------
    labels : (L,) int64, component id per INSIDE leaf, -1 for other leaves.
    count : number of components; ids are ordered by decreasing ``inner``.
    inner : (count,) float, measure of the inside leaves of each component.
    outer : (count,) float, ``inner`` plus the volume of face-adjacent boundary leaves.
    estimate : (count,) float, ``inner`` plus fraction * volume of adjacent boundary leaves
        (a boundary leaf adjacent to k components gives each 1/k of it).
    boundary_owner : (L,) int64, for BOUNDARY leaves the adjacent component sharing the most
        face measure (-1 if none), -1 for other leaves.
    """

    labels: np.ndarray
    count: int
    inner: np.ndarray
    outer: np.ndarray
    estimate: np.ndarray
    boundary_owner: np.ndarray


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
    if b.ndim != 2 or b.shape[1] != 2 or b.shape[0] < 1:
        raise InputError(
            f"box must have shape (n, 2) with n >= 1 rows [lower, upper], got shape {b.shape}"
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


def _check_labels(out: object, n_points: int) -> np.ndarray:
    lab = np.asarray(out)
    if lab.shape != (n_points,):
        raise InputError(
            f"classify must return an ({n_points},) array of int64 bitmasks for "
            f"{n_points} points, got shape {lab.shape}"
        )
    if lab.dtype.kind not in "biu":
        raise InputError(f"classify must return integer bitmasks (int64), got dtype {lab.dtype}")
    if lab.dtype.kind == "u" and lab.size and lab.max() >= 2**63:
        raise InputError("classify bitmasks must use bits 0..62 only (at most 63 channels)")
    lab = lab.astype(np.int64)
    if lab.size and lab.min() < 0:
        raise InputError("classify bitmasks must be non-negative (bits 0..62, at most 63 channels)")
    return lab


class RegionTree:
    """Adaptive 2^n-tree over a box; leaves carry the classifier labels of their 2^n corners.

    Attributes
    ----------
    n, box ((n, 2) float), min_depth, max_depth, periodic ((n,) bool), evaluations (number of
    points passed to classify), channels_seen (OR of all labels), level ((L,) int8),
    coords ((L, n) int64), corner_labels ((L, 2^n) int64).
    """

    def __init__(
        self,
        box: np.ndarray,
        min_depth: int,
        max_depth: int,
        periodic: np.ndarray,
        level: np.ndarray,
        coords: np.ndarray,
        corner_labels: np.ndarray,
        evaluations: int = 0,
        channels_seen: int = 0,
    ) -> None:
        """Low-level constructor from leaf arrays (any order); use :meth:`build`."""
        self.box = np.asarray(box, dtype=np.float64)
        self.n = int(self.box.shape[0])
        self.min_depth, self.max_depth = int(min_depth), int(max_depth)
        self.periodic = np.asarray(periodic, dtype=bool)
        self.evaluations, self.channels_seen = int(evaluations), int(channels_seen)
        n, lev = self.n, np.asarray(level, dtype=np.int64)
        coords = np.asarray(coords, dtype=np.int64).reshape(-1, n)
        offs = np.array([_level_offset(k, n) for k in range(self.max_depth + 1)], dtype=np.int64)
        keys = offs[lev] + (coords << (lev[:, None] * np.arange(n))).sum(axis=1)
        order = np.argsort(keys, kind="stable")
        self._offsets = offs
        self._keys = keys[order]
        self.level = lev[order].astype(np.int8)
        self.coords = coords[order]
        self.corner_labels = np.asarray(corner_labels, dtype=np.int64)[order]
        self._levels_present = np.unique(self.level).astype(np.int64)
        self._edges: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self._adjacency: sp.csr_matrix | None = None
        self._classes: dict[int, np.ndarray] = {}
        self._components: dict[int, Components] = {}

    # ------------------------------------------------------------------ construction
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
        """Build the tree of ``box`` ((n, 2) [lower, upper]) labelled by ``classify``.

        ``classify`` maps (N, n) float64 points to (N,) int64 bitmasks (bit c: in channel c).
        ``periodic`` is None or n booleans (the axis' faces at lower and upper are glued).
        ``progress``, if given, is called with the number of new evaluations after each batch.

        Examples
        --------
        The unit disk in the box [-2, 2]^2 as channel 0; its measure comes with bounds:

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
        corners = (np.arange(1 << n)[:, None] >> np.arange(n)) & 1  # (2^n, n)
        cache_keys = np.empty(0, dtype=np.int64)
        cache_labels = np.empty(0, dtype=np.int64)
        evaluations, seen = 0, 0
        m = 1 << min_depth
        cells = np.indices((m,) * n).reshape(n, -1).T.astype(np.int64)
        out_level, out_coords, out_labels = [], [], []
        for lev in range(min_depth, max_depth + 1):
            lattice = (cells[:, None, :] + corners) << (max_depth - lev)  # (M, 2^n, n)
            lattice[..., per] %= side
            ckeys = lattice @ radix  # (M, 2^n)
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
            lab = cache_labels[np.searchsorted(cache_keys, ckeys)]  # (M, 2^n)
            split = (lab != lab[:, :1]).any(axis=1) & (lev < max_depth)
            keep = ~split
            out_level.append(np.full(int(keep.sum()), lev, dtype=np.int8))
            out_coords.append(cells[keep])
            out_labels.append(lab[keep])
            cells = ((cells[split] << 1)[:, None, :] + corners).reshape(-1, n)
            if cells.size == 0:
                break
        leaves = (np.concatenate(x) for x in (out_level, out_coords, out_labels))
        return cls(b, min_depth, max_depth, per, *leaves, evaluations, seen)

    # ------------------------------------------------------------------ geometry
    @property
    def n_leaves(self) -> int:
        """Number of leaves L."""
        return int(self._keys.size)

    def leaf_boxes(self) -> np.ndarray:
        """Return (L, n, 2) lower/upper bounds of every leaf, in box units."""
        lo, width = self.box[:, 0], self.box[:, 1] - self.box[:, 0]
        scale = np.ldexp(1.0, -self.level.astype(np.int64))[:, None]
        lower = lo + width * (self.coords * scale)
        upper = lo + width * ((self.coords + 1) * scale)
        return np.stack([lower, upper], axis=-1)

    def leaf_volume(self) -> np.ndarray:
        """Return (L,) volume of every leaf: prod of its side lengths in box units."""
        total = float(np.prod(self.box[:, 1] - self.box[:, 0]))
        return total * np.ldexp(1.0, -self.n * self.level.astype(np.int64))

    def _bits(self, channel: int) -> np.ndarray:
        if not (_is_int(channel) and 0 <= channel <= 62):
            raise InputError(f"channel must be an integer in 0..62, got {channel!r}")
        return (self.corner_labels >> np.int64(channel)) & 1

    def leaf_class(self, channel: int) -> np.ndarray:
        """Return (L,) int8: INSIDE (all corners in ``channel``), OUTSIDE (none), BOUNDARY.

        Cached per channel (read-only)."""
        cached = self._classes.get(channel)
        if cached is not None:
            return cached
        s = self._bits(channel).sum(axis=1)
        out = np.where(s == 0, OUTSIDE, BOUNDARY).astype(np.int8)
        out[s == 1 << self.n] = INSIDE
        out.setflags(write=False)
        self._classes[int(channel)] = out
        return out

    def leaf_fraction(self, channel: int) -> np.ndarray:
        """Return (L,) float: fraction of each leaf's 2^n corners that are in ``channel``."""
        return self._bits(channel).mean(axis=1)

    def measure(self, channel: int) -> tuple[float, float, float]:
        """Return (estimate, inner, outer) measure of the ``channel`` region."""
        cls, vol = self.leaf_class(channel), self.leaf_volume()
        inner = float(vol[cls == INSIDE].sum())
        outer = inner + float(vol[cls == BOUNDARY].sum())
        bnd = cls == BOUNDARY
        estimate = inner + float((self.leaf_fraction(channel)[bnd] * vol[bnd]).sum())
        return estimate, inner, outer

    # ------------------------------------------------------------------ point location
    def _locate_cells(self, u: np.ndarray) -> np.ndarray:
        """Leaf index (N,) of the finest-lattice cells ``u`` ((N, n) int64 in [0, 2^max))."""
        result = np.full(u.shape[0], -1, dtype=np.int64)
        todo = np.arange(u.shape[0])
        dims = np.arange(self.n)
        for lev in self._levels_present:
            if todo.size == 0:
                break
            cell = u[todo] >> (self.max_depth - lev)
            key = self._offsets[lev] + (cell << (lev * dims)).sum(axis=1)
            pos = np.minimum(np.searchsorted(self._keys, key), self._keys.size - 1)
            hit = self._keys[pos] == key
            result[todo[hit]] = pos[hit]
            todo = todo[~hit]
        return result

    def locate(self, points: object) -> np.ndarray:
        """Return (N,) int64 leaf index of each (N, n) point, -1 outside the box.

        Points on a face shared by two leaves go to the upper-side leaf; points on the box's
        upper face go to the last leaf; periodic axes wrap points into the box first.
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

    # ------------------------------------------------------------------ adjacency
    def _face_edges(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Unique face-adjacent pairs (i < j) and the measure of their shared face."""
        if self._edges is None:
            n, side = self.n, 1 << self.max_depth
            lev = self.level.astype(np.int64)
            h = np.left_shift(1, self.max_depth - lev)  # leaf side in finest-lattice units
            a = self.coords * h[:, None]
            mid = a + (h // 2)[:, None]
            src_all, dst_all, dim_all = [], [], []
            for i in range(n):
                for step in (h, -np.ones_like(h)):
                    u = mid.copy()
                    u[:, i] = a[:, i] + step
                    if self.periodic[i]:
                        u[:, i] %= side
                        valid = np.ones(u.shape[0], dtype=bool)
                    else:
                        valid = (u[:, i] >= 0) & (u[:, i] < side)
                    src = np.flatnonzero(valid)
                    dst = self._locate_cells(u[valid])
                    keep = dst != src
                    src_all.append(src[keep])
                    dst_all.append(dst[keep])
                    dim_all.append(np.full(int(keep.sum()), i, dtype=np.int64))
            src, dst, dim = (np.concatenate(x) for x in (src_all, dst_all, dim_all))
            lo, hi = np.minimum(src, dst), np.maximum(src, dst)
            _, first = np.unique(lo * self.n_leaves + hi, return_index=True)
            lo, hi, dim = lo[first], hi[first], dim[first]
            width = self.box[:, 1] - self.box[:, 0]
            face = np.prod(width) / width[dim]
            finest = np.maximum(lev[lo], lev[hi])
            self._edges = (lo, hi, face * np.ldexp(1.0, -(n - 1) * finest))
        return self._edges

    def adjacency(self) -> sp.csr_matrix:
        """Return (L, L) symmetric boolean csr_matrix of face adjacency between leaves."""
        if self._adjacency is None:
            lo, hi, _ = self._face_edges()
            rows, cols = np.concatenate([lo, hi]), np.concatenate([hi, lo])
            L = self.n_leaves
            self._adjacency = sp.csr_matrix(
                (np.ones(rows.size, dtype=bool), (rows, cols)), shape=(L, L), dtype=bool
            )
        return self._adjacency

    # ------------------------------------------------------------------ components
    def components(self, channel: int, min_cells: int = 0) -> Components:
        """Return the :class:`Components` of the INSIDE leaves of ``channel`` (cached).

        ``min_cells``: a component of fewer than this many finest-level cells is below the
        tree's resolution (typically a piece of a thin tail cut off by boundary leaves). It is
        merged into the largest component it touches through a boundary leaf, or dropped (its
        leaves get label -1) when it touches none and its group stays under the threshold.
        """
        cls = self.leaf_class(channel)
        channel = int(channel)
        key = (channel, int(min_cells))
        if key in self._components:
            return self._components[key]
        L = self.n_leaves
        vol, frac = self.leaf_volume(), self.leaf_fraction(channel)
        inside = np.flatnonzero(cls == INSIDE)
        labels = np.full(L, -1, dtype=np.int64)
        count = 0
        if inside.size:
            sub = self.adjacency()[inside][:, inside]
            count, raw = connected_components(sub, directed=False)
            inner_raw = np.bincount(raw, weights=vol[inside], minlength=count)
            if min_cells > 0 and count > 1:
                count, raw = self._merge_unresolved(inside, raw, count, inner_raw, cls,
                                                    min_cells)
                keep = raw >= 0
                inside, raw = inside[keep], raw[keep]
                inner_raw = np.bincount(raw, weights=vol[inside], minlength=count)
            first_leaf = np.full(count, L, dtype=np.int64)
            np.minimum.at(first_leaf, raw, inside)
            order = np.lexsort((first_leaf, -inner_raw))
            rank = np.empty(count, dtype=np.int64)
            rank[order] = np.arange(count)
            labels[inside] = rank[raw]
        inner = np.bincount(labels[inside], weights=vol[inside], minlength=count)
        # (boundary leaf, component) pairs across faces, with shared face measure
        lo, hi, area = self._face_edges()
        b = np.concatenate([lo, hi])
        c = labels[np.concatenate([hi, lo])]
        w = np.concatenate([area, area])
        sel = (cls[b] == BOUNDARY) & (c >= 0)
        b, c, w = b[sel], c[sel], w[sel]
        pair, inv = np.unique(b * max(count, 1) + c, return_inverse=True)
        pw = np.bincount(inv.ravel(), weights=w, minlength=pair.size)
        pb, pc = pair // max(count, 1), pair % max(count, 1)
        k = np.bincount(pb, minlength=L)  # components adjacent to each leaf
        outer = inner + np.bincount(pc, weights=vol[pb], minlength=count)
        estimate = inner + np.bincount(
            pc, weights=frac[pb] * vol[pb] / np.maximum(k[pb], 1), minlength=count
        )
        owner = np.full(L, -1, dtype=np.int64)
        best = np.lexsort((pc, -pw, pb))
        firsts = best[np.r_[True, pb[best][1:] != pb[best][:-1]]] if best.size else best
        owner[pb[firsts]] = pc[firsts]
        for arr in (labels, inner, outer, estimate, owner):
            arr.setflags(write=False)
        result = Components(labels, int(count), inner, outer, estimate, owner)
        self._components[key] = result
        return result

    def _merge_unresolved(self, inside: np.ndarray, raw: np.ndarray, count: int,
                          inner_raw: np.ndarray, cls: np.ndarray,
                          min_cells: int) -> tuple[int, np.ndarray]:
        """Relabel raw components so that those under ``min_cells`` finest cells join their
        largest neighbour across a boundary leaf; returns (count, labels with -1 dropped)."""
        cell = float(np.prod(self.box[:, 1] - self.box[:, 0])) / 2.0 ** (self.n * self.max_depth)
        small = inner_raw < min_cells * cell * (1 - 1e-9)
        label_of = np.full(self.n_leaves, -1, dtype=np.int64)
        label_of[inside] = raw
        lo, hi, _ = self._face_edges()
        b = np.concatenate([lo, hi])
        c = label_of[np.concatenate([hi, lo])]
        sel = (cls[b] == BOUNDARY) & (c >= 0)
        pair = np.unique(b[sel] * count + c[sel])
        pb, pc = pair // count, pair % count
        # components meeting at one boundary leaf: link each to the largest one there
        order = np.lexsort((-inner_raw[pc], pb))
        pb, pc = pb[order], pc[order]
        starts = np.r_[True, pb[1:] != pb[:-1]]
        head = pc[np.maximum.accumulate(np.where(starts, np.arange(pb.size), 0))]
        # each small component points at its largest neighbour (a small one may point at a
        # larger small one); the pointer graph is a forest with at most one large root per tree
        linked = (head != pc) & small[pc]
        member, target = pc[linked], head[linked]
        order = np.lexsort((-inner_raw[target], member))
        member, target = member[order], target[order]
        first = np.r_[True, member[1:] != member[:-1]] if member.size else member.astype(bool)
        best = np.arange(count)
        best[member[first]] = target[first]
        edges = np.flatnonzero(best != np.arange(count))
        graph = sp.coo_matrix((np.ones(edges.size), (edges, best[edges])), shape=(count, count))
        groups, group_of = connected_components(graph, directed=False)
        group_size = np.bincount(group_of, weights=inner_raw, minlength=groups)
        has_large = np.bincount(group_of, weights=~small, minlength=groups) > 0
        keep = has_large | (group_size >= min_cells * cell)
        new_id = np.cumsum(keep) - 1
        labels = np.where(keep[group_of], new_id[group_of], -1)
        return int(keep.sum()), labels[raw]

    # ------------------------------------------------------------------ persistence
    def to_arrays(self) -> dict[str, np.ndarray]:
        """Return a dict of numpy arrays from which :meth:`from_arrays` rebuilds the tree."""
        return {
            "box": self.box.copy(),
            "min_depth": np.array(self.min_depth, dtype=np.int64),
            "max_depth": np.array(self.max_depth, dtype=np.int64),
            "periodic": self.periodic.copy(),
            "evaluations": np.array(self.evaluations, dtype=np.int64),
            "channels_seen": np.array(self.channels_seen, dtype=np.int64),
            "level": self.level.copy(),
            "coords": self.coords.copy(),
            "corner_labels": self.corner_labels.copy(),
        }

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
            evaluations, seen = int(d["evaluations"]), int(d["channels_seen"])
        except (InputError, TypeError, ValueError) as exc:
            raise FileFormatError(f"invalid region tree arrays: {exc}") from None
        level = np.asarray(d["level"])
        coords = np.asarray(d["coords"])
        labels = np.asarray(d["corner_labels"])
        L = level.shape[0] if level.ndim == 1 else -1
        shapes_ok = L >= 1 and coords.shape == (L, n) and labels.shape == (L, 1 << n)
        if not shapes_ok or any(a.dtype.kind not in "iu" for a in (level, coords, labels)):
            raise FileFormatError(
                f"region tree arrays need level (L,), coords (L, {n}) and "
                f"corner_labels (L, {1 << n}) integer arrays, got shapes "
                f"{level.shape}, {coords.shape}, {labels.shape}"
            )
        lev = level.astype(np.int64)
        bad_coords = coords.min() < 0 or np.any(coords >= np.left_shift(1, lev)[:, None])
        if lev.min() < min_depth or lev.max() > max_depth or bad_coords:
            raise FileFormatError(
                "region tree arrays have levels outside [min_depth, max_depth] or coords "
                "outside 0..2^level - 1"
            )
        return cls(b, min_depth, max_depth, per, level, coords, labels, evaluations, seen)

    def __repr__(self) -> str:
        return (
            f"RegionTree(n={self.n}, leaves={self.n_leaves}, depth={self.min_depth}.."
            f"{self.max_depth}, evaluations={self.evaluations})"
        )
