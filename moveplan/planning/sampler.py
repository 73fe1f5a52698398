"""Sampling that knows the aspect: an OMPL ValidStateSampler and a projection over X.

OMPL's default valid-state sampler in a constrained space draws an ambient (X, q) vector
uniformly in the bounds, projects it and keeps it when it is valid: in a thin or winding aspect
almost every draw is wasted. The aspect map already holds the aspect as a union of leaves:
:class:`AspectRegion` draws poses uniformly from its leaves proven inside (leaf chosen with
probability proportional to its volume, then a uniform point in it), optionally from its
undecided leaves too (checked exactly), and completes each pose with q = q_s(X) in the chart's
working mode. :func:`aspect_sampler` builds the ``ob.ValidStateSampler`` that hands these
states to OMPL's planners that draw valid states (PRM, PRMstar, BKPIECE1);
:func:`pose_projection` (an ``ob.ProjectionEvaluator`` over X, cells sized from the map's
leaves) is the grid of KPIECE1, BKPIECE1 and LBKPIECE1.
:class:`~moveplan.planning.problem.PlanningProblem` registers both.

Periodic joints: a pose has infinitely many joint vectors q_s(X) + 2 pi k. The region lifts the
joints continuously over its leaves (a breadth-first walk of the leaf adjacency from a root
leaf, each leaf's joints unwrapped near its parent's), so that two poses close in the aspect get
joints close in R^n, as the closed-form projection keeps them along a motion. Periodic pose
coordinates (the 3-RPR's phi) get a representative drawn among those within the span of the
problem's start and goal, widened by half a turn each way (a motion may wind, as the route
says: its goal is then given in the representative the motion reaches).

A share of the draws can favour a *corridor*: the leaves along the map's route between the
problem's poses and their neighbours, each leaf alike whatever its volume, so that thin passages
on the way get as many samples as wide halls (:func:`moveplan.planning.route.aspect_corridor`).
"""

from __future__ import annotations

import functools
import math
import random

import numpy as np
from scipy.sparse.csgraph import breadth_first_order, dijkstra

from moveplan.core.angles import TWO_PI, nearest_turn, turn_shift, unwrap_near, wrap_slack
from moveplan.planning.cells import aspect_cells
from moveplan.planning.space import ompl_modules

__all__ = ["SAMPLERS", "AspectRegion", "aspect_region", "aspect_sampler", "pose_projection"]

SAMPLERS = ("aspect", "uniform")
_BATCH = 256  # poses drawn per refill: one numpy batch, then one list pop per OMPL call
_NEAR_TRIES = 16  # candidate poses per sampleNear call
#: KPIECE's cell side over the typical inside leaf's (three tree levels coarser). Measured with
#: moveplan bench, projected space: BKPIECE1 on the 3-RPR set takes 0.9-1.4 s with the leaf's
#: side, 0.15-0.24 s with 4x, 0.03-0.06 s with 8x (OMPL's projection: 0.4-0.7 s); on the
#: five-bar set 8x is as fast as OMPL's projection (2-6 ms) and 16x no better.
PROJECTION_CELLS = 8.0


def aspect_region(aspect_map, aspect, undecided: bool = False) -> AspectRegion:
    """The :class:`AspectRegion` of ``aspect``, built once per map and aspect (cached while the
    map lives)."""
    key = ("region", aspect.chart, aspect.component, aspect.free, bool(undecided))
    return aspect_map.data.derived(key, lambda: AspectRegion(aspect_map, aspect, undecided))


class AspectRegion:
    """The poses of one aspect as its map holds them, ready to be drawn from.

    The region is the aspect's outer component in its chart's channel (the set
    :class:`~moveplan.planning.validity.AspectValidity` accepts): its leaves proven inside and,
    with ``undecided=True``, its undecided leaves, whose draws must be checked exactly
    (``exact`` marks them).

    Attributes
    ----------
    lower, upper, width : (K, n) the leaves' boxes.
    exact : (K,) bool, leaves whose poses need an exact check (undecided ones).
    lift : (K, n) joints of the chart's working mode at each leaf centre, lifted continuously
        over the leaves (periodic joints unwrapped leaf to leaf); NaN where the centre of an
        undecided leaf has none and no neighbour gave one.
    cell_sizes : (n,) KPIECE's cells: ``PROJECTION_CELLS`` times the side, per axis, of the
        leaf that holds the median of the inside volume (small boundary leaves are many, but
        hold little).
    """

    def __init__(self, aspect_map, aspect, undecided: bool = False) -> None:
        robot = aspect_map.robot
        self.robot = robot
        self.n = robot.dof
        self.working_mode = tuple(int(m) for m in aspect_map.charts[aspect.chart].working_mode)
        tree = aspect_map.w_tree
        channel = aspect_map.chart_channel(aspect)
        cells = aspect_cells(aspect_map, aspect)
        leaves = np.flatnonzero(cells.inside | cells.undecided)
        boxes = tree.leaf_boxes()[leaves]
        volume = tree.leaf_volume()[leaves]
        inside = cells.inside[leaves]
        # undecided leaves weigh by their estimated share of the region
        weight = np.where(inside, volume, tree.leaf_fraction(channel)[leaves] * volume
                          if undecided else 0.0)
        self.leaves = leaves
        self.lower, self.upper = boxes[:, :, 0], boxes[:, :, 1]
        self.width = boxes[:, :, 1] - boxes[:, :, 0]
        self.exact = ~inside
        total = float(weight.sum())
        self.inside_volume = float(volume[inside].sum())
        self._cdf = np.cumsum(weight) / total if total > 0 else np.zeros(0)
        self.cell_sizes = PROJECTION_CELLS * _typical_side(self.width[inside], volume[inside]) \
            if inside.any() else (robot.workspace_bounds[:, 1] - robot.workspace_bounds[:, 0]) / 20
        self.lift = self._lift(tree, boxes)
        self._index = np.full(tree.n_leaves, -1, dtype=np.int64)
        self._index[leaves] = np.arange(len(leaves))
        self._tree = tree

    def _lift(self, tree, boxes: np.ndarray) -> np.ndarray:
        """Joints at the leaf centres, continuous over the region's leaf adjacency."""
        robot = self.robot
        centres = boxes.mean(axis=2)
        q, ok = robot.inverse(centres, self.working_mode) if len(centres) else \
            (np.zeros((0, self.n)), np.zeros(0, dtype=bool))
        periodic = np.asarray(robot.joint_periodic, dtype=bool)
        if not periodic.any() or not len(centres):
            return q
        graph = tree.adjacency()[self.leaves][:, self.leaves]
        lift = np.full_like(q, np.nan)
        seen = np.zeros(len(centres), dtype=bool)
        # one walk per connected piece (the region is one outer component, but be safe);
        # leaves are lifted level by level of the walk, each near its parent
        for root in np.flatnonzero(ok):
            if seen[root]:
                continue
            order, parent = breadth_first_order(graph, root, directed=False,
                                                return_predecessors=True)
            seen[order] = True
            hops = dijkstra(graph, directed=False, indices=root, unweighted=True)[order]
            lift[root] = q[root]
            for level in range(1, int(hops.max(initial=0)) + 1):
                nodes = order[hops == level]
                ref = lift[parent[nodes]]
                lift[nodes] = np.where(ok[nodes, None], unwrap_near(q[nodes], ref, periodic),
                                       ref)
        return lift

    # ---------------------------------------------------------------------------- drawing
    @property
    def empty(self) -> bool:
        return not len(self._cdf)

    def draw(self, rng: np.random.Generator, count: int, corridor: np.ndarray | None = None,
             share: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """``count`` poses (count, n) drawn uniformly from the region, and the region index of
        the leaf each lies in. With a ``corridor`` (region indices, see :meth:`corridor`), a
        ``share`` of the draws picks one of its leaves instead (each leaf alike, whatever its
        volume), then a uniform pose in it."""
        leaf = np.minimum(np.searchsorted(self._cdf, rng.random(count), side="right"),
                          len(self._cdf) - 1)
        if corridor is not None and len(corridor) and share > 0:
            pick = np.flatnonzero(rng.random(count) < share)
            leaf[pick] = corridor[rng.integers(len(corridor), size=len(pick))]
        lower = self.lower[leaf]
        X = lower + rng.random((count, self.n)) * self.width[leaf]
        # (lower + width can round one float past the leaf's upper face: keep it in the leaf)
        return np.minimum(X, self.upper[leaf]), leaf

    def corridor(self, leaves) -> np.ndarray:
        """Region indices of the leaves proven inside among the map's ``leaves`` (e.g. a route's)
        and their neighbours: the corridor :meth:`draw` can favour."""
        leaves = np.asarray(leaves, dtype=np.int64)
        if not leaves.size:
            return np.zeros(0, dtype=np.int64)
        ring = self._tree.adjacency()[leaves].tocoo().col
        index = self._index[np.unique(np.concatenate([leaves, ring]))]
        index = index[index >= 0]
        return index[~self.exact[index]]

    def leaf_of(self, X: np.ndarray) -> np.ndarray:
        """Region index of a leaf of the region holding each pose (N,) (the first, for a
        pose on a face), -1 outside the region."""
        wrapped = self.robot.wrap_poses(X)
        periodic = np.asarray(self.robot.pose_periodic, dtype=bool)
        tree = self._tree
        slack = np.where(periodic, wrap_slack(X, wrapped, tree.box[:, 0]), 0.0)
        cell = (tree.box[:, 1] - tree.box[:, 0]) / (1 << tree.max_depth)
        held = tree.holding(wrapped, np.where(slack < cell / 8, slack, 0.0))  # (a reference)
        index = np.where(held >= 0, self._index[np.maximum(held, 0)], -1)
        first = np.argmax(index >= 0, axis=1)
        return index[np.arange(len(index)), first]

    def joints(self, X: np.ndarray, leaf: np.ndarray, shift: np.ndarray) -> tuple[np.ndarray,
                                                                                  np.ndarray]:
        """q_s(X) (N, n) in the working mode, periodic joints nearest the lift of their leaf
        (plus ``shift``, whole turns (n,)); and whether each exists."""
        q, ok = self.robot.inverse(self.robot.wrap_poses(X), self.working_mode)
        periodic = np.asarray(self.robot.joint_periodic, dtype=bool)
        if periodic.any():
            reference = self.lift[leaf] + shift
            q = np.where(np.isfinite(reference), unwrap_near(q, reference, periodic), q)
        return q, ok

    def lift_shift(self, X: np.ndarray, q: np.ndarray) -> np.ndarray:
        """Whole turns (n,) that bring the lift at pose X nearest to joints q (the problem's
        start), so that sampled joints continue the start's."""
        periodic = np.asarray(self.robot.joint_periodic, dtype=bool)
        leaf = self.leaf_of(np.asarray(X, float)[None])[0]
        if leaf < 0 or not periodic.any() or not np.all(np.isfinite(self.lift[leaf])):
            return np.zeros(self.n)
        return turn_shift(self.lift[leaf], q, periodic)


def _typical_side(width: np.ndarray, volume: np.ndarray) -> np.ndarray:
    """Per axis, the volume-weighted median of the leaves' sides (K, n)."""
    out = np.empty(width.shape[1])
    for axis in range(width.shape[1]):
        order = np.argsort(width[:, axis])
        cumulative = np.cumsum(volume[order])
        out[axis] = width[order[np.searchsorted(cumulative, 0.5 * cumulative[-1])], axis]
    return out


def _pose_span(robot, ends: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per pose coordinate, the interval periodic representatives are drawn in: the span of the
    problem's ends widened by half a turn each way (non-periodic coordinates: unused)."""
    low, high = ends.min(axis=0) - math.pi, ends.max(axis=0) + math.pi
    return low, high


@functools.cache
def _sampler_class():
    """The ValidStateSampler class, defined once (OMPL is imported on first use only)."""
    ob, _, _ = ompl_modules()

    class _AspectSampler(ob.ValidStateSampler):
        """Valid states of one aspect: poses from the region, joints in closed form."""

        def __init__(self, si, region: AspectRegion, validity, writer, ends: np.ndarray,
                     joint_shift: np.ndarray, seed: int, errors: list,
                     corridor: np.ndarray | None, share: float) -> None:
            super().__init__(si)
            self.setName("aspect")
            robot = region.robot
            self.region = region
            self.validity = validity
            self.writer = writer
            self.errors = errors
            self.n = robot.dof
            self.rng = np.random.default_rng(seed)
            self.scalar_rng = random.Random(seed)
            self.pose_periodic = np.asarray(robot.pose_periodic, dtype=bool)
            self.periodic_list = [bool(p) for p in robot.joint_periodic]
            self.span = _pose_span(robot, ends)
            self.joint_shift = joint_shift
            self.corridor = corridor
            self.share = share
            self.rows: list[list[float]] = []
            self.drawn = 0  # states handed to OMPL
            self.refills = 0

        # --------------------------------------------------------------------- batches
        def _representatives(self, X: np.ndarray) -> np.ndarray:
            """Periodic pose coordinates shifted by whole turns, uniformly among those that
            fall in the problem's span."""
            if not self.pose_periodic.any():
                return X
            low, high = self.span
            wrapped = self.region.robot.wrap_poses(X)
            first = np.ceil((low - wrapped) / TWO_PI)
            last = np.floor((high - wrapped) / TWO_PI)
            turns = first + np.floor(self.rng.random(X.shape) * np.maximum(last - first + 1, 1))
            return np.where(self.pose_periodic, wrapped + turns * TWO_PI, X)

        def _refill(self) -> None:
            region = self.region
            X, leaf = region.draw(self.rng, _BATCH, self.corridor, self.share)
            keep = ~region.exact[leaf]
            if not keep.all() or self.validity.exact_everywhere:
                keep = self.validity.valid(X)
            X, leaf = X[keep], leaf[keep]
            q, ok = region.joints(X, leaf, self.joint_shift)
            X, q = self._representatives(X[ok]), q[ok]
            rows = np.hstack([X, q])
            self.rows = rows[np.all(np.isfinite(rows), axis=1)].tolist()
            self.refills += 1

        # ------------------------------------------------------------------ OMPL calls
        def sample(self, state) -> bool:
            try:
                for _ in range(8):  # an empty refill is possible only with exact checks
                    if self.rows:
                        self.writer(state, self.rows.pop())
                        self.drawn += 1
                        return True
                    self._refill()
                return False
            except Exception as error:  # an exception must not cross into C++
                self.errors.append(error.with_traceback(None))
                return False

        def sampleNear(self, state, near, distance) -> bool:
            # one candidate at a time in plain Python: most are valid near a valid state, and
            # the scalar checks cost microseconds where a numpy batch costs a tenth of a ms
            try:
                n = self.n
                centre = [near[i] for i in range(2 * n)]
                pose, joints = centre[:n], centre[n:]
                step = float(distance) / math.sqrt(n)
                uniform = self.scalar_rng.uniform
                robot = self.region.robot
                for _ in range(_NEAR_TRIES):
                    X = [c + uniform(-step, step) for c in pose]
                    if not self.validity.valid_pose(X):
                        continue
                    q = robot.inverse_one(X, self.region.working_mode)
                    if q is None:
                        continue
                    q = [nearest_turn(value, reference) if periodic else value
                         for value, reference, periodic in zip(q, joints, self.periodic_list)]
                    self.writer(state, X + q)
                    self.drawn += 1
                    return True
                return False
            except Exception as error:
                self.errors.append(error.with_traceback(None))
                return False

    return _AspectSampler


def aspect_sampler(si, region, validity, writer, ends, joint_shift, seed, errors,
                   corridor=None, share=0.0):
    """Build the aspect's ``ob.ValidStateSampler`` (see :func:`_sampler_class`)."""
    return _sampler_class()(si, region, validity, writer, np.asarray(ends, float),
                            np.asarray(joint_shift, float), int(seed), errors, corridor,
                            float(share))


@functools.cache
def _projection_class():
    ob, _, _ = ompl_modules()

    class _PoseProjection(ob.ProjectionEvaluator):
        """The pose X of a state (its first n coordinates), for KPIECE's grid."""

        def __init__(self, space, n: int, cell_sizes, low, high) -> None:
            super().__init__(space)
            self.n = n
            bounds = ob.RealVectorBounds(n)
            for i in range(n):
                bounds.setLow(i, float(low[i]))
                bounds.setHigh(i, float(high[i]))
            self.setBounds(bounds)
            # only the one-axis setter is bound, and it needs sizes to exist: infer them from
            # the bounds first, then set each; set by hand, the space's setup keeps them
            self.inferCellSizes()
            for i, size in enumerate(cell_sizes):
                self.setCellSizes(i, float(size))

        def getDimension(self) -> int:
            return self.n

        def project(self, state, projection) -> None:
            for i in range(self.n):
                projection[i] = state[i]

    return _PoseProjection


def pose_projection(space, n: int, cell_sizes, low, high):
    """An ``ob.ProjectionEvaluator`` onto the pose X, with the given cell sizes and bounds."""
    return _projection_class()(space, n, cell_sizes, low, high)
