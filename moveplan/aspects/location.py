"""Where poses lie in an aspect map: chart statuses, aspects and outer components, with proofs.

Every answer starts from the leaves that may hold the pose (:meth:`RegionTree.holding`), never
from the one leaf a rounded lattice coordinate picks (:meth:`RegionTree.locate` can put a pose
just below a face into the leaf above it). A pose given within its box holds exactly: it lies in
every leaf of its row, and what one of those leaves proves holds for it. A periodic coordinate
given outside its period is wrapped with rounding: the pose is then known only to within the
wrap's bound (:func:`moveplan.core.angles.wrap_slack`), its row holds every leaf that close, and a
proof must hold for all of them. Exact checks evaluate the pose as given (the watched functions
take periodic coordinates through their cosine and sine, so no wrap is needed there).

A pose in the chart (open: every watched function > 0) lies in no OUTSIDE leaf; so the leaves
of its row that are not OUTSIDE (*open* ones) are where its region component meets the tree:

- it lies in the aspect of an INSIDE leaf of its row (the closed leaf lies in the chart) and in
  the destination of an attached undecided leaf (every chart point of the closed leaf slides
  there);
- its region component lies in the outer component of every open leaf of its row; so it is
  proven outside aspect k when an open leaf of its row (every one, for a wrapped pose) lies in
  another outer component than k, and outside the chart when the open leaves of its row lie in
  different outer components.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from moveplan.core.angles import wrap_slack
from moveplan.core.arith import NEGATIVE, POSITIVE
from moveplan.regions import INSIDE, OUTSIDE, UNDECIDED

__all__ = ["Placement", "chart_status", "locate", "outer_component", "place"]

#: outer_component's answer for a wrapped pose whose leaves do not agree: not determined
UNDETERMINED = -2


@dataclass(frozen=True)
class Placement:
    """The leaves that may hold each pose of a batch.

    Attributes
    ----------
    poses : (N, n) the poses as given (checked); exact checks are made on them.
    leaves : (N, 2^n) int64, the leaves that may hold each pose, first in the row, then -1.
    exact : (N,) bool, the pose lies in every leaf of its row (no coordinate was rounded);
        otherwise in at least one.
    in_box : (N,) bool, the pose lies in the map's box (a pose outside it is in no chart).
    """

    poses: np.ndarray
    leaves: np.ndarray
    exact: np.ndarray
    in_box: np.ndarray

    @property
    def valid(self) -> np.ndarray:
        """(N, 2^n) bool: the entries of ``leaves`` that are leaves."""
        return self.leaves >= 0

    @property
    def safe(self) -> np.ndarray:
        """``leaves`` with -1 replaced by 0 (for indexing; mask with :attr:`valid`)."""
        return np.maximum(self.leaves, 0)


def place(amap, X) -> Placement:
    """The :class:`Placement` of poses X ((n,) or (N, n)) in the map's workspace tree."""
    robot, tree = amap.robot, amap.w_tree
    poses, _ = robot.check_poses(X, "X")
    wrapped = robot.wrap_poses(poses)
    periodic = np.asarray(robot.pose_periodic, dtype=bool)
    low = robot.workspace_bounds[:, 0]
    slack = np.where(periodic, wrap_slack(poses, wrapped, low), 0.0)
    # a pose wrapped from very far (slack near a cell) is not placed: exact checks only
    cell = (tree.box[:, 1] - tree.box[:, 0]) / (1 << tree.max_depth)
    lost = np.any(slack >= cell / 8, axis=1)
    leaves = tree.holding(np.where(lost[:, None], tree.box[:, 0], wrapped),
                          np.where(lost[:, None], 0.0, slack))
    leaves[lost] = -1
    # (the leaves come first in a row: keep the columns some row uses, one for most batches)
    width = max(1, int((leaves >= 0).sum(axis=1).max(initial=0)))
    leaves = np.ascontiguousarray(leaves[:, :width])
    bounded = (poses >= tree.box[:, 0]) & (poses <= tree.box[:, 1])
    in_box = np.all(periodic | bounded, axis=1)
    return Placement(poses, leaves, ~np.any(slack > 0, axis=1), in_box)


def _agreeing(values: np.ndarray, among: np.ndarray) -> np.ndarray:
    """(N,) the value that every entry of a row selected by ``among`` holds, -1 when they
    differ or none is selected (``values`` >= 0 where selected)."""
    first = np.where(among, values, np.iinfo(np.int64).max).min(axis=1)
    last = np.where(among, values, -1).max(axis=1)
    return np.where(among.any(axis=1) & (first == last), last, -1)


def _first(values: np.ndarray) -> np.ndarray:
    """(N,) the first entry >= 0 of each row, -1 when there is none."""
    if values.shape[1] == 1:
        return np.maximum(values[:, 0], -1)
    hit = values >= 0
    column = np.argmax(hit, axis=1)
    return np.where(hit.any(axis=1), values[np.arange(len(values)), column], -1)


def chart_status(amap, X, collisions: bool = True, placement: Placement | None = None
                 ) -> np.ndarray:
    """(N, C) int8 per chart: POSITIVE (proven in), NEGATIVE (proven out), UNKNOWN (within
    rounding of the chart's boundary). See :meth:`AspectMap.chart_status`."""
    where = place(amap, X) if placement is None else placement
    tree = amap.w_tree
    valid, safe = where.valid, where.safe
    N, C = len(where.poses), len(amap.charts)
    status = np.zeros((N, C), dtype=np.int8)
    todo = np.zeros((N, C), dtype=bool)
    for c in range(C):
        cls = tree.leaf_class(amap.layout.chart_channel(c, collisions))[safe]
        inside, outside = valid & (cls == INSIDE), valid & (cls == OUTSIDE)
        if tree.certified:
            # exact rows: one leaf that holds the pose decides; wrapped rows: all must agree
            placed = valid.any(axis=1)
            every_in = placed & np.all(~valid | inside, axis=1)
            every_out = placed & np.all(~valid | outside, axis=1)
            some_in, some_out = inside.any(axis=1), outside.any(axis=1)
            proven_in = np.where(where.exact, some_in & ~some_out, every_in)
            proven_out = np.where(where.exact, some_out & ~some_in, every_out)
        else:
            proven_in = proven_out = np.zeros(N, dtype=bool)
        status[proven_in, c] = POSITIVE
        status[proven_out | ~where.in_box, c] = NEGATIVE
        todo[:, c] = where.in_box & ~proven_in & ~proven_out
    rows = np.flatnonzero(todo.any(axis=1))
    if rows.size:
        exact = amap._point_status(where.poses[rows], collisions)
        status[rows] = np.where(todo[rows], exact, status[rows])
    return status


def outer_component(amap, X, chart: int, collisions: bool = True,
                    placement: Placement | None = None) -> np.ndarray:
    """(N,) the outer component of the chart's channel that holds each pose if the chart
    does; -1 when it is proven not to, -2 (:data:`UNDETERMINED`) when the leaves of a wrapped
    pose disagree. See :meth:`AspectMap.outer_component`."""
    where = place(amap, X) if placement is None else placement
    tree = amap.w_tree
    channel = amap.layout.chart_channel(amap._chart_index(chart), collisions)
    comps = amap.components(channel)
    cls = tree.leaf_class(channel)[where.safe]
    open_ = where.valid & (cls != OUTSIDE)
    outer = np.where(open_, comps.outer_labels[where.safe], -1)
    agreed = _agreeing(outer, open_)
    # -1 (not in the chart): no open leaf may hold the pose, or the open leaves that all hold
    # it lie in different outer components; a wrapped pose's leaves may disagree, and a pose
    # wrapped from too far has none
    undetermined = ~where.exact & open_.any(axis=1) & (agreed < 0)
    unplaced = where.in_box & ~where.valid.any(axis=1)
    return np.where(undetermined | unplaced, UNDETERMINED, agreed)


def locate(amap, X, collisions: bool = True):
    """(hits, sure), each (N, K) bool over the free aspects (the plain ones without
    ``collisions``): which aspects hold
    each pose, and where that answer is proven. See :meth:`AspectMap.locate`."""
    where = place(amap, X)
    tree = amap.w_tree
    aspects = amap.aspects if collisions else amap.plain_aspects
    status = chart_status(amap, X, collisions, placement=where)
    valid, safe = where.valid, where.safe
    N = len(where.poses)
    hits = np.zeros((N, len(aspects)), dtype=bool)
    sure = np.zeros_like(hits)
    functions = None
    for c in range(len(amap.charts)):
        columns = [k for k, aspect in enumerate(aspects) if aspect.chart == c]
        if not columns:
            continue
        in_chart, out_chart = status[:, c] == POSITIVE, status[:, c] == NEGATIVE
        unknown = status[:, c] == 0
        if unknown.any():  # within rounding of the boundary: the floating-point verdict
            if functions is None:
                functions = amap._chart_functions()
            values = functions.point_values(where.poses[unknown], amap._mode_index(c),
                                            collisions=collisions)
            idx = functions.chart_functions(amap.charts[c].det_sign, collisions)
            in_chart[unknown] = np.all(values[idx] > 0, axis=0)
        channel = amap.layout.chart_channel(c, collisions)
        comps = amap.components(channel)
        cls = tree.leaf_class(channel)[safe]
        open_ = valid & (cls != OUTSIDE)
        label = np.where(valid & (cls == INSIDE), comps.labels[safe], -1)
        destination = np.where(valid & (cls == UNDECIDED), comps.destination[safe], -1)
        proven_at = np.where(label >= 0, label, destination)  # (N, 2^n)
        every_proven = np.all(~open_ | (proven_at >= 0), axis=1)
        proven = np.where(where.exact, _first(proven_at),
                          np.where(every_proven, _agreeing(proven_at, open_), -1))
        # unproven: the component an open leaf's points are attributed to
        fallback = _first(np.where(open_, np.where(label >= 0, label, comps.owner[safe]), -1))
        component = np.where(proven >= 0, proven, fallback)
        # proven out of aspect k: an open leaf that holds the pose lies in another outer
        # component than k's (every open leaf, for a wrapped pose): from the smallest and the
        # largest outer label of the open leaves of each row, and, for wrapped rows, whether
        # one of them is k's
        outer = np.where(open_, comps.outer_labels[safe], -1)
        placed = open_.any(axis=1)
        low = np.where(open_, outer, np.iinfo(np.int64).max).min(axis=1)
        high = outer.max(axis=1)
        loose = np.flatnonzero(~where.exact & placed)
        certified = tree.certified
        for k in columns:
            aspect = aspects[k]
            home = comps.outer_of[aspect.component]
            mine = in_chart & (component == aspect.component)
            hits[:, k] = mine
            apart = placed & ((low != home) | (high != home))
            if loose.size:
                apart[loose] = ~np.any(open_[loose] & (outer[loose] == home), axis=1)
            proven_in = mine & (proven == aspect.component) & (status[:, c] == POSITIVE)
            sure[:, k] = (certified & (proven_in | apart)) | out_chart
    return hits, sure
