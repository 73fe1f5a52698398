"""Build a corner-sampled tree from a point classifier (see :meth:`RegionTree.build`)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from moveplan.errors import InputError
from moveplan.regions.labels import bit_counts, bits_of, check_labels, corner_offsets
from moveplan.regions.lattice import check_box, check_depths, check_periodic, joined, sorted_leaves

__all__ = ["sampled_leaves"]

_BUILD_CHUNK = 1 << 18  # cells per block of a corner-sampled level (lattice ~50 MB in 3-D)


def sampled_leaves(
    box: object,
    classify: Callable[[np.ndarray], np.ndarray],
    *,
    min_depth: int,
    max_depth: int,
    periodic: object,
    progress: Callable[[int], object] | None,
) -> dict:
    """The leaves of the corner-sampled tree of ``box`` as the keyword arguments of
    :class:`~moveplan.regions.tree.RegionTree` (in key order): what
    :meth:`RegionTree.build <moveplan.regions.tree.RegionTree.build>` builds, its arguments
    and their meaning as documented there.

    Each lattice point of the finest level is evaluated once. On a glued face the corners of
    the cells below the upper face are evaluated there, those of the cells above the lower
    face there: the two are the same point only up to the rounding of the box's ends (one
    turn, [-pi, pi] in floats, is 2.4e-16 short of 2 pi), and a classifier can tell them
    apart where a boundary runs along the face; taking either for both would favour one side
    (one aspect of a mirror pair).
    """
    b = check_box(box)
    n = b.shape[0]
    min_depth, max_depth = check_depths(min_depth, max_depth, n)
    per = check_periodic(periodic, n)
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
                labels = check_labels(classify(np.ascontiguousarray(pts)), pts.shape[0])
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
    level, coords, inside, union = (joined(x) for x in
                                    (out_level, out_coords, out_and, out_or))
    channels = max(int(seen).bit_length(), 1)
    every = np.int64((1 << channels) - 1)
    outside = ~union & every
    # a leaf whose corners agree holds each of its label's channels at all 2^n corners
    counts = bits_of(inside, channels) * np.uint8(k)
    at = joined(mixed_at)
    if at.size:
        counts[at] = bit_counts(joined(mixed_labels), channels)
    leaves_arrays = [level, coords, inside, outside, counts]
    del level, coords, inside, outside, counts, union
    level, coords, inside, outside, counts = sorted_leaves(max_depth, leaves_arrays)
    return dict(box=b, min_depth=min_depth, max_depth=max_depth, periodic=per, level=level,
                coords=coords, inside=inside, outside=outside, counts=counts, samples=k,
                evaluations=evaluations, certified=False)
