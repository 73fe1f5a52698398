"""The joint-space predicate against its definition: a joint vector is in aspect k when one of
its assembly modes lies in that chart (working mode, det sign, and for a free aspect no
collision) and in the W-tree component of k (the leaf's own if inside, its owner if it straddles
the boundary); Q holds any assembly mode, Q_F a collision-free one."""

from __future__ import annotations

import numpy as np
import pytest

from moveplan.aspects import free_aspects
from moveplan.aspects.joint_space import _joint_space_labels
from moveplan.geometry.collision import CollisionChecker
from moveplan.regions import INSIDE
from moveplan.robots import load_robot
from moveplan.robots.base import Obstacle
from moveplan.robots.fivebar import FiveBar


def definition(amap, q: np.ndarray) -> np.ndarray:
    """(N, K + 2) bool straight from the definition, every assembly mode checked."""
    robot, charts = amap.robot, amap.charts
    everything = amap.aspects + amap.plain_aspects
    X, valid = robot.direct(q)
    rows, columns = np.nonzero(valid)
    poses, joints = X[rows, columns], q[rows]
    modes = robot.working_mode_of(poses, joints)
    det_sign = np.sign(robot.det_A(poses, joints))
    free = CollisionChecker(robot).collision_free(poses, joints)
    leaves = amap.w_tree.locate(poses)
    safe = np.maximum(leaves, 0)
    bits = np.zeros((len(q), len(everything) + 2), dtype=bool)
    bits[rows, -2] = True
    bits[rows[free], -1] = True
    for k, aspect in enumerate(everything):
        chart = charts[aspect.chart]
        channel = amap.chart_channel(aspect)
        comps = amap.components(channel)
        component = np.where(amap.w_tree.leaf_class(channel)[safe] == INSIDE,
                             comps.labels[safe], comps.boundary_owner[safe])
        hit = ((leaves >= 0) & (det_sign == chart.det_sign)
               & np.all(modes == np.asarray(chart.working_mode), axis=1)
               & (component == aspect.component))
        if aspect.free:
            hit &= free
        bits[rows[hit], k] = True
    return bits


def unpack(labels: np.ndarray, width: int) -> np.ndarray:
    return ((labels[:, None] >> np.arange(width)) & 1).astype(bool)


CASES = {
    "fivebar": (lambda: load_robot("fivebar"), 7),
    "fivebar+obstacles": (lambda: FiveBar(link_radius=0.2, obstacles=(
        Obstacle("circle", center=(4.0, 6.0), radius=1.5),
        Obstacle("polygon", points=((9.0, 2.0), (12.0, 2.0), (12.0, 5.0))))), 7),
    "rpr3": (lambda: load_robot("rpr3"), 5),
}


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(CASES))
def test_labels_follow_the_definition(case):
    make, depth = CASES[case]
    robot = make()
    amap = free_aspects(robot, depth=depth, joint_space=False)
    everything = amap.aspects + amap.plain_aspects
    labels = _joint_space_labels(amap, CollisionChecker(robot), everything)
    rng = np.random.default_rng(0)
    bounds = robot.joint_bounds
    q = rng.uniform(bounds[:, 0], bounds[:, 1], (20000, robot.dof))
    q[:3] = np.nan  # no assembly mode
    expected = definition(amap, q)
    assert expected[:, :-2].any(axis=0).sum() >= len(everything) - 1  # the test sees them
    assert (expected[:, -2] & ~expected[:, -1]).any()  # and joints that only collide
    # one tree with every aspect, Q and Q_F
    k = len(everything)
    bit_of = np.r_[1 << np.arange(k), 0].astype(np.int64)
    got = unpack(labels(q, bit_of, (1 << k, 1 << (k + 1))), k + 2)
    assert np.array_equal(got, expected)
    # a tree with a slice of the aspects (channels renumbered), without Q and Q_F
    chunk = list(range(1, k, 2))
    bit_of = np.zeros(k + 1, dtype=np.int64)
    bit_of[chunk] = 1 << np.arange(len(chunk))
    got = unpack(labels(q, bit_of, (0, 0)), len(chunk) + 2)
    assert np.array_equal(got[:, :len(chunk)], expected[:, chunk])
    assert not got[:, len(chunk):].any()
    # the first tree of several (more aspects than one tree's channels): a slice of the
    # aspects with Q and Q_F, which must not depend on which aspects the tree holds
    chunk = list(range(0, k, 2))
    bit_of = np.zeros(k + 1, dtype=np.int64)
    bit_of[chunk] = 1 << np.arange(len(chunk))
    got = unpack(labels(q, bit_of, (1 << len(chunk), 1 << (len(chunk) + 1))), len(chunk) + 2)
    assert np.array_equal(got[:, :len(chunk)], expected[:, chunk])
    assert np.array_equal(got[:, len(chunk):], expected[:, -2:])


def test_mirror_pairs_of_the_five_bar_have_one_q_measure():
    """Issue 27, item 4. The five-bar is symmetric about the x-axis: X -> (x, -y) maps chart
    (s, sigma) to (-s, -sigma) and q to -q, so mirror aspects have one Q measure. (+,+) det+
    and (-,-) det- differed by 3.3 % at q-depth 8 where the other pairs agreed to four digits:
    the corners on the glued faces theta = +-pi were all evaluated at -pi. There leg 2's
    proximal link lies along the base in exact arithmetic (a collision), and the rounding of
    sin(-pi) put the elbow below the base: free below, colliding above, on that face only."""
    amap = free_aspects(load_robot("fivebar"), depth=8, q_depth=8)
    mirrored = 0
    for a in amap.aspects:
        chart = amap.charts[a.chart]
        mirror = tuple(-s for s in chart.working_mode), -chart.det_sign
        partner = min((b for b in amap.aspects if (b.working_mode, b.det_sign) == mirror),
                      key=lambda b: abs(b.w_measure - a.w_measure))
        assert partner.w_measure == pytest.approx(a.w_measure, rel=1e-9)
        # the same tree up to rounding at its faces: equal to far better than the 0.1 % stated
        assert partner.q_measure == pytest.approx(a.q_measure, rel=1e-3), (a.id, partner.id)
        mirrored += 1
    assert mirrored == len(amap.aspects) == 10


def test_the_seam_labels_of_the_five_bar_differ_at_plus_and_minus_pi():
    """What the mirror test rests on: at theta2 = pi and -pi (one joint angle, two floats) the
    predicate does tell the two apart; each face's corners must be taken on its own side."""
    amap = free_aspects(load_robot("fivebar"), depth=7, q_depth=7)
    everything = amap.aspects + amap.plain_aspects
    labels = _joint_space_labels(amap, CollisionChecker(amap.robot), everything)
    bit_of = np.zeros(len(everything) + 1, dtype=np.int64)
    bit_of[:len(everything)] = np.left_shift(1, np.arange(len(everything)))
    theta1 = np.linspace(-np.pi, np.pi, 129)
    low = labels(np.column_stack([theta1, np.full_like(theta1, -np.pi)]), bit_of, (0, 0))
    high = labels(np.column_stack([theta1, np.full_like(theta1, np.pi)]), bit_of, (0, 0))
    assert np.any(low != high)
