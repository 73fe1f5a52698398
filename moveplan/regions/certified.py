"""Build a certified tree: every cell asked about as a whole (see :meth:`RegionTree.certify`)."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from moveplan.errors import InputError
from moveplan.regions.labels import bit_counts, check_labels, corner_offsets, direction_vectors
from moveplan.regions.lattice import (
    cell_bounds,
    check_box,
    check_depths,
    check_periodic,
    joined,
    sorted_leaves,
)

__all__ = ["BoxClassifier", "Estimate", "certified_leaves"]

_SAMPLE_CHUNK = 1 << 16  # sample points per classifier call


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



def certified_leaves(
    box: object,
    classifier: BoxClassifier,
    *,
    min_depth: int,
    max_depth: int,
    periodic: object,
    progress: Callable[[int], object] | None,
    estimate: Callable[[Estimate], object] | None,
) -> dict:
    """The leaves of the certified tree of ``box`` as the keyword arguments of
    :class:`~moveplan.regions.tree.RegionTree` (in key order): what
    :meth:`RegionTree.certify <moveplan.regions.tree.RegionTree.certify>` builds, its arguments
    and their meaning as documented there.

    On a periodic axis the box is one period with its ends rounded to floats (one turn
    as [-pi, pi] is 2.4e-16 short of 2 pi), so the cells on its lower face are asked
    about on a box that starts a little lower (:func:`_glued_start`): the cells proven
    then cover the whole period, and no point lies between the glued faces.
    """
    b = check_box(box)
    n = b.shape[0]
    min_depth, max_depth = check_depths(min_depth, max_depth, n)
    per = check_periodic(periodic, n)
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
        lower, upper = cell_bounds(b, cells, lev)
        if per.any():
            lower = np.where(per & (lower == b[:, 0]), seam, lower)
        last = lev == max_depth
        answer = classifier.classify(lower, upper, state, vectors if last else None)
        inside, outside, state = answer[:3]
        slides = answer[3] if last else np.zeros((len(cells), channels), dtype=np.int64)
        inside = check_labels(inside, len(cells), "classify (inside)") & every
        outside = check_labels(outside, len(cells), "classify (outside)") & every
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
    level, coords, inside, outside, directions = (joined(x) for x in columns)
    counts = np.where(((inside[:, None] >> np.arange(channels)) & 1).astype(bool),
                      1 << n, 0).astype(np.uint8)
    undecided = every & ~(inside | outside)
    open_rows = np.flatnonzero(undecided != 0)
    if open_rows.size:
        lower, upper = cell_bounds(b, coords[open_rows], level[open_rows].astype(np.int64))
        # sample points: the centres of the 2^n children (the midpoint rule one level down)
        offsets = (corners + 0.5) / 2.0
        points = (lower[:, None, :] + (upper - lower)[:, None, :] * offsets[None]).reshape(
            -1, n)
        labels = np.empty(len(points), dtype=np.int64)
        for start in range(0, len(points), _SAMPLE_CHUNK):  # bounded memory
            part = slice(start, start + _SAMPLE_CHUNK)
            labels[part] = check_labels(classifier.sample(points[part]),
                                         len(points[part]), "sample")
        counts[open_rows] = bit_counts(labels.reshape(-1, 1 << n) & every, channels)
    directions &= np.where((undecided[:, None] >> np.arange(channels)) & 1, -1, 0)
    leaves_arrays = [level, coords, inside, outside, counts, directions]
    del level, coords, inside, outside, counts, directions
    level, coords, inside, outside, counts, directions = sorted_leaves(max_depth,
                                                                        leaves_arrays)
    return dict(box=b, min_depth=min_depth, max_depth=max_depth, periodic=per, level=level,
                coords=coords, inside=inside, outside=outside, counts=counts, samples=1 << n,
                directions=directions, evaluations=evaluations, certified=True)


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

