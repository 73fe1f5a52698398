"""Why no chart of a robot's map is ``resolved`` (issue 27, item 3; docs/design.md section 7).

A chart is resolved when every undecided cell is attached: its chart points proven to slide into
an INSIDE cell. The slides are computed as a fixed point; these tests check, independently of
the components code (exit neighbours recomputed from the leaf boxes), that the fixed point is
complete, and what is left: cells where no direction is proven at all, at points where the
chart's boundary is not smooth, and the cells whose slides run into those.
"""

from __future__ import annotations

import numpy as np
import pytest

from moveplan.aspects import free_aspects
from moveplan.regions import INSIDE, OUTSIDE, direction_vectors
from moveplan.robots import load_robot


@pytest.fixture(scope="module")
def maps():
    robot = load_robot("fivebar")
    return {depth: free_aspects(robot, depth=depth, joint_space=False) for depth in (8, 9)}


def exit_neighbours(boxes: np.ndarray, leaf: int, axis: int, sign: int) -> np.ndarray:
    """Independent: the leaves across the face of ``leaf`` on side ``sign`` of ``axis`` (their
    boxes share a piece of that face of positive measure), from the boxes alone."""
    face = boxes[leaf, axis, 1 if sign > 0 else 0]
    touching = boxes[:, axis, 0 if sign > 0 else 1] == face
    others = [k for k in range(boxes.shape[1]) if k != axis]
    overlap = np.ones(len(boxes), dtype=bool)
    for k in others:
        low = np.maximum(boxes[:, k, 0], boxes[leaf, k, 0])
        high = np.minimum(boxes[:, k, 1], boxes[leaf, k, 1])
        overlap &= high > low
    return np.flatnonzero(touching & overlap)


@pytest.mark.slow
def test_the_slides_fixed_point_is_complete(maps):
    """No unattached undecided cell has a proven direction whose exits are all settled (INSIDE,
    OUTSIDE or attached) away from the box's own faces: attachment stops only where a slide
    runs into another unattached cell or the box, or where no direction is proven."""
    amap = maps[8]
    tree = amap.w_tree
    boxes = tree.leaf_boxes()
    vectors = direction_vectors(tree.n)
    for c in range(len(amap.charts)):
        for free in (False, True):
            channel = amap.layout.chart_channel(c, free)
            comps = amap.components(channel)
            cls = tree.leaf_class(channel)
            settled = (cls == INSIDE) | (cls == OUTSIDE) | comps.attached
            for leaf in comps.unattached():
                mask = int(tree.directions[leaf, channel])
                for d in np.flatnonzero([(mask >> k) & 1 for k in range(len(vectors))]):
                    exits = [exit_neighbours(boxes, leaf, axis, int(vectors[d, axis]))
                             for axis in range(tree.n) if vectors[d, axis]]
                    assert any(e.size == 0 or not settled[e].all() for e in exits), \
                        (amap.charts[c].label(), free, leaf, d)


def test_the_paper_s_charts_keep_cells_where_their_boundary_is_not_smooth(maps):
    """Where the boundary is one smooth curve every undecided cell slides in (a disk is
    resolved: test_regions.py); the paper's charts keep cells with no proven direction (at the
    base joints, where the leg lengths are equal and q_s has no limit, and where det A = 0
    meets the reach boundary, where det A's slope through sqrt(Delta) is unbounded), and those
    whose slides run into them."""
    amap = maps[9]
    for c in range(len(amap.charts)):
        for plain in (True, False):
            count = amap.chart_count(c, collisions=not plain)
            assert not count.resolved and len(count.unresolved) > 0
    # plain (+,+) det+: cells with no direction at all around the base joints A1 = (0, 0),
    # A2 = (8, 0) (within a few cells), the rest along the arc where det A = 0 meets leg 2's
    # outer reach circle |P - A2| = 10
    channel = amap.layout.chart_channel(0, False)
    tree = amap.w_tree
    left = amap.components(channel).unattached()
    centres = tree.leaf_boxes()[left].mean(axis=2)
    near_joint = np.min([np.hypot(*(centres - joint).T) for joint in ((0, 0), (8, 0))],
                        axis=0) < 0.3
    near_circle = np.abs(np.hypot(*(centres - (8, 0)).T) - 10.0) < 0.3
    assert np.all(near_joint | near_circle)
    assert near_joint.sum() > 50 and near_circle.sum() > 50


def test_plain_charts_leave_points_not_curves(maps):
    """In the plain charts the unattached cells hardly grow with depth while the attached ones
    double (the boundary is a curve): they sit at finitely many points."""
    for c in range(4):
        channel = maps[8].layout.chart_channel(c, False)
        left = [maps[d].components(channel).unattached().size for d in (8, 9)]
        attached = [int(maps[d].components(channel).attached.sum()) for d in (8, 9)]
        assert attached[1] > 1.8 * attached[0]
        assert left[1] < 1.3 * left[0], (maps[8].charts[c].label(), left)
