"""Locating poses where a proof is read off a cell: exact leaves (RegionTree.holding), the wrap
of periodic coordinates, the attached leaves' destinations, and the two false proofs of issue 27
(a pose just below a cell face; a destination read in the wrong numbering)."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest

from moveplan.aspects import free_aspects
from moveplan.certify import certify_path
from moveplan.core.angles import TWO_PI, wrap_into, wrap_slack
from moveplan.errors import InputError
from moveplan.planning import plan
from moveplan.regions import INSIDE, OUTSIDE, UNDECIDED, RegionTree
from moveplan.robots import load_robot

UNIT2 = [[0.0, 1.0], [0.0, 1.0]]


def brute_holding(tree, points) -> list[set[int]]:
    """Independent: per point, every leaf whose closed box holds it (plain comparisons with
    every leaf box; on a periodic axis the box's two faces are one)."""
    boxes = tree.leaf_boxes()
    lo, hi = tree.box[:, 0], tree.box[:, 1]
    out = []
    for p in points:
        inside = (boxes[:, :, 0] <= p) & (p <= boxes[:, :, 1])
        glued = tree.periodic & (((p == lo) & (boxes[:, :, 1] == hi))
                                 | ((p == hi) & (boxes[:, :, 0] == lo)))
        out.append(set(np.flatnonzero(np.all(inside | glued, axis=1)).tolist()))
    return out


def rows(held: np.ndarray) -> list[set[int]]:
    return [set(r[r >= 0].tolist()) for r in held]


def face_points(tree, rng, count):
    """Leaf corners, face midpoints and points one ulp either side of them."""
    boxes = tree.leaf_boxes()
    pick = rng.choice(len(boxes), count)
    lower, upper = boxes[pick, :, 0], boxes[pick, :, 1]
    mid = 0.5 * (lower + upper)
    axis = rng.integers(tree.n, size=count)
    on_face = mid.copy()
    on_face[np.arange(count), axis] = lower[np.arange(count), axis]
    points = np.concatenate([lower, upper, on_face])
    return np.concatenate([points, np.nextafter(points, np.inf), np.nextafter(points, -np.inf),
                           mid])


# ------------------------------------------------------------------------ RegionTree.holding
@pytest.mark.parametrize("periodic", [None, [True, False]])
def test_holding_gives_every_leaf_that_holds_a_point_and_no_other(periodic):
    def blob(p):
        return ((p[:, 0] - 0.3) ** 2 + (p[:, 1] - 0.55) ** 2 <= 0.09).astype(np.int64)

    box = [[-1.3, 2.1], [1000.0, 1003.7]] if periodic is None else [[-np.pi, np.pi], UNIT2[1]]
    tree = RegionTree.build(box, lambda p: blob((p - tree_low(box)) / tree_width(box)),
                            min_depth=2, max_depth=7, periodic=periodic)
    rng = np.random.default_rng(1)
    points = face_points(tree, rng, 300)
    points = np.clip(points, tree.box[:, 0], tree.box[:, 1])
    points = np.concatenate([points, rng.uniform(tree.box[:, 0], tree.box[:, 1], (500, 2))])
    held = tree.holding(points)
    assert rows(held) == brute_holding(tree, points)
    assert np.all(held[:, 0] >= 0)  # every point of the box is in some leaf
    # locate's leaf is one of them far from faces; near one it may not be
    located = tree.locate(points)
    assert np.mean([leaf in row for leaf, row in zip(located, rows(held))]) > 0.5


def tree_low(box):
    return np.array(box)[:, 0]


def tree_width(box):
    b = np.array(box)
    return b[:, 1] - b[:, 0]


def test_locate_rounds_a_point_below_a_face_into_the_leaf_above_and_holding_does_not():
    tree = RegionTree.build([[-2.0, 14.0], [-10.0, 10.0]], lambda p: (p[:, 1] > 0).astype(int),
                            min_depth=3, max_depth=6)
    point = np.array([[4.0, -1e-16]])
    above = tree.locate(point)[0]
    assert tree.leaf_boxes()[above, 1, 0] == 0.0  # the leaf above y = 0: not the point's
    held = rows(tree.holding(point))[0]
    assert held == brute_holding(tree, point)[0] and above not in held


def test_holding_with_a_slack_is_a_superset_and_outside_the_box_is_empty():
    tree = RegionTree.build(UNIT2, lambda p: (p[:, 0] > 0.5).astype(int), max_depth=5,
                            periodic=[True, False])
    point = np.array([[0.5 - 1e-13, 0.3], [1e-14, 0.3], [0.25, 1.5]])
    exact = rows(tree.holding(point))
    loose = rows(tree.holding(point, slack=[1e-12, 0.0]))
    assert all(a <= b for a, b in zip(exact, loose))
    assert len(exact[0]) == 1 and len(loose[0]) == 2  # the leaf across x = 0.5
    assert len(exact[1]) == 1 and len(loose[1]) == 2  # the leaf across the glued faces
    assert exact[2] == loose[2] == set()
    with pytest.raises(InputError, match="slack"):
        tree.holding(point, slack=[0.1, 0.0])
    with pytest.raises(InputError, match="periodic"):
        tree.holding([[1.5, 0.5]])


# ------------------------------------------------------------------------------ the wrap
def test_wrap_into_keeps_angles_in_range_bit_for_bit():
    values = np.array([1e-20, 0.1, -1e-7, 2.0**-30, -math.pi, math.pi, 3.0, -3.1])
    np.testing.assert_array_equal(wrap_into(values, -math.pi), values)
    np.testing.assert_array_equal(wrap_slack(values, wrap_into(values, -math.pi), -math.pi), 0.0)
    assert wrap_into(math.pi + 0.5, -math.pi) == pytest.approx(0.5 - math.pi)


def test_wrap_slack_bounds_the_rounding_of_the_wrap():
    """Independent: the angle minus whole turns of 2 pi in 60-digit arithmetic."""
    rng = np.random.default_rng(2)
    angles = np.concatenate([rng.uniform(-40, 40, 2000), rng.uniform(-1e4, 1e4, 500),
                             math.pi + np.arange(-5, 6) * TWO_PI,
                             np.nextafter(math.pi, 10) + np.arange(-5, 6) * TWO_PI])
    wrapped = wrap_into(angles, -math.pi)
    slack = wrap_slack(angles, wrapped, -math.pi)
    mpmath.mp.dps = 60
    worst = 0.0
    for a, w, s in zip(angles.tolist(), wrapped.tolist(), slack.tolist()):
        turns = round((a - w) / TWO_PI)
        error = abs(mpmath.mpf(w) - (mpmath.mpf(a) - turns * 2 * mpmath.pi))
        assert error <= s, (a, w, s, error)
        worst = max(worst, float(error / s) if s else 0.0)
    assert worst > 1e-3  # the bound is not vacuous


# ------------------------------------------------------------- issue 27, item 3: the pose
# just below a face
def test_a_pose_just_below_the_base_is_not_proven_apart_from_its_segment(robot, amap):
    """(4, -1e-16) lies in the leaf below y = 0; its lattice coordinate rounds to the face and
    the leaf above used to decide it: plan answered 'infeasible' with proof while the straight
    segment to (4, -3) is certified feasible."""
    start, goal = np.array([4.0, -1e-16]), np.array([4.0, -3.0])
    cert = certify_path(robot, np.stack([start, goal]), aspect_map=amap)
    assert cert.feasible and cert.proof
    chart = next(c for c, chart in enumerate(amap.charts)
                 if (chart.working_mode, chart.det_sign) == (cert.working_mode, cert.det_sign))
    outer = amap.outer_component(np.stack([start, goal]), chart)
    assert outer[0] == outer[1] >= 0
    result = plan(robot, start, goal, aspect_map=amap, seed=1)
    assert result.status not in ("infeasible", "invalid_start", "invalid_goal")
    assert result.status == "solved" and result.proof


@pytest.mark.parametrize("y", [-1e-16, -5e-16, -8e-16, -2**-60, -5e-324])
def test_poses_within_rounding_below_the_base_keep_their_chart(robot, amap, y):
    start, goal = np.array([4.0, y]), np.array([4.0, -3.0])
    status = amap.chart_status(np.stack([start, goal]))
    hits, sure = amap.locate(np.stack([start, goal]), proven=True)
    chart = next(c for c, chart in enumerate(amap.charts)
                 if (chart.working_mode, chart.det_sign) == ((-1, 1), 1))
    assert status[0, chart] == status[1, chart] == 1
    # never proven in different aspects, never proven out of the goal's aspect
    both = hits & sure
    assert not (both[0] & ~hits[1] & sure[1]).any() and not (both[1] & ~hits[0] & sure[0]).any()
    outer = amap.outer_component(np.stack([start, goal]), chart)
    assert outer[0] == outer[1] >= 0


def test_chart_status_reads_only_cells_that_hold_the_pose(amap):
    """Independent: a pose gets a cell's label only from a leaf whose box holds it."""
    tree = amap.w_tree
    rng = np.random.default_rng(5)
    points = np.clip(face_points(tree, rng, 400), tree.box[:, 0], tree.box[:, 1])
    status = amap.chart_status(points)
    exact = amap._point_status(points, collisions=True)
    held = brute_holding(tree, points[:300])
    for c in range(len(amap.charts)):
        cls = tree.leaf_class(amap.layout.chart_channel(c, True))
        # the pose's own evaluation never contradicts the status
        assert not np.any((status[:, c] == 1) & (exact[:, c] == -1))
        assert not np.any((status[:, c] == -1) & (exact[:, c] == 1))
        for i, leaves in enumerate(held):
            labels = set(cls[list(leaves)].tolist())
            if status[i, c] == 1 and exact[i, c] != 1:
                assert INSIDE in labels
            if status[i, c] == -1 and exact[i, c] != -1:
                assert OUTSIDE in labels


# --------------------------------------------- issue 27, item 3: destinations after a merge
def _line_tree(classes, directions):
    """A certified 1-D tree of len(classes) cells on [0, len] with one channel."""
    L = len(classes)
    level = int(math.log2(L))
    inside = np.array([1 if c == INSIDE else 0 for c in classes], dtype=np.int64)
    outside = np.array([1 if c == OUTSIDE else 0 for c in classes], dtype=np.int64)
    counts = np.where(inside == 1, 2, np.where(outside == 1, 0, 1)).astype(np.uint8)[:, None]
    return RegionTree([[0.0, float(L)]], level, level, [False], np.full(L, level),
                      np.arange(L)[:, None], inside, outside, counts, 2,
                      directions=np.array(directions, dtype=np.int64)[:, None], certified=True)


def test_an_attached_leaf_keeps_its_destination_when_other_components_merge():
    # cells 0, 2, 4, 6 inside; 1 undecided, sliding left into 0 and touching 2 (0 and 2 are one
    # component); 7 undecided, sliding left into 6; 3 and 5 outside. Merging 0 and 2 shifts the
    # group ids: 7's destination (the group of 6) was read as the raw component 2 (cell 4).
    I, U, O = INSIDE, UNDECIDED, OUTSIDE
    left = 1  # bit 0: direction_vectors(1)[0] == [-1]
    tree = _line_tree([I, U, I, O, I, O, I, U], [0, left, 0, 0, 0, 0, 0, left])
    comps = tree.components(0)
    assert comps.count == 3 and comps.attached[[1, 7]].all()
    assert comps.labels[0] == comps.labels[2] != comps.labels[4]
    assert comps.destination[1] == comps.labels[0]
    assert comps.destination[7] == comps.labels[6] != comps.labels[4]
    assert comps.owner[7] == comps.labels[6]


@pytest.mark.slow
def test_every_destination_agrees_with_the_inside_leaves_its_leaf_touches(rpr3_map):
    """Independent: an attached leaf's points on a face shared with an INSIDE leaf lie in that
    leaf's component, so its destination is that component (every channel of the 3-RPR map)."""
    tree = rpr3_map.w_tree
    adjacency = tree.adjacency().tocoo()
    for channel in range(rpr3_map.layout.channels):
        comps = rpr3_map.components(channel)
        cls = tree.leaf_class(channel)
        a, b = adjacency.row, adjacency.col
        touching = (cls[a] == UNDECIDED) & (comps.destination[a] >= 0) & (cls[b] == INSIDE)
        assert np.array_equal(comps.destination[a[touching]], comps.labels[b[touching]]), \
            channel


@pytest.fixture(scope="module")
def rpr3_map():
    return free_aspects(load_robot("rpr3"), joint_space=False)


def test_the_rpr3_pose_of_the_issue_is_proven_in_the_aspect_a_path_joins(rpr3_map):
    robot = rpr3_map.robot
    X = np.array([16.237052076874207, -8.454053022861656, 2.0496611717815925])
    hits, sure = rpr3_map.locate(X[None], proven=True)
    proven_in = [rpr3_map.aspects[k] for k in np.flatnonzero(hits[0] & sure[0])]
    assert len(proven_in) == 1
    aspect = proven_in[0]
    # a certified path from X to the centre of an INSIDE cell of every aspect of its chart
    # that it is proven out of would contradict the map: none is found
    channel = rpr3_map.chart_channel(aspect)
    comps = rpr3_map.components(channel)
    cls = rpr3_map.w_tree.leaf_class(channel)
    centres = rpr3_map.w_tree.leaf_boxes().mean(axis=2)
    for k, other in enumerate(rpr3_map.aspects):
        if other.chart != aspect.chart:
            continue
        cells = np.flatnonzero((cls == INSIDE) & (comps.labels == other.component))[:3]
        for centre in centres[cells]:
            cert = certify_path(robot, np.stack([X, centre]), aspect_map=rpr3_map)
            if cert.feasible and cert.proof and cert.working_mode == aspect.working_mode \
                    and cert.det_sign == aspect.det_sign:
                assert not sure[0, k] or hits[0, k], (aspect.id, other.id)
