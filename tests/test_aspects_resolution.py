"""The default coarsest level resolves small collision regions (regression)."""

from __future__ import annotations

import numpy as np

from moveplan.aspects import _chart_predicates, free_aspects
from moveplan.collision import CollisionChecker
from moveplan.robots.base import Obstacle
from moveplan.robots.fivebar import FiveBar


def test_no_colliding_pose_is_located_in_a_free_aspect():
    # A small circle off the base: at min_depth 4 the corner samples of some coarse leaves
    # missed the thin region where leg 2's distal link meets it (644 of these 200k grid poses
    # were placed in free aspects); the default coarsest level must place none.
    robot = FiveBar(obstacles=(Obstacle("circle", center=(12.0, 3.0), radius=0.5),))
    amap = free_aspects(robot, depth=9, joint_space=False)
    xs, ys = np.meshgrid(np.linspace(-2, 14, 401), np.linspace(-10, 10, 501))
    grid = np.column_stack([xs.ravel(), ys.ravel()])
    free, _, _ = _chart_predicates(robot, amap.charts, grid, CollisionChecker(robot))
    hits = amap.locate(grid)
    wrong = sum(int((hits[:, k] & ~free[:, a.chart]).sum()) for k, a in enumerate(amap.aspects))
    assert wrong == 0


def test_an_obstacle_on_the_base_line_only_removes_what_it_touches():
    # The robot-file example of docs/design.md: a circle across the base segment. The base is
    # fixed (part of the environment), so it is not a collision by itself; only moving bodies
    # count.
    robot = FiveBar(obstacles=(Obstacle("circle", center=(4.5, 0.0), radius=1.0),))
    plain = free_aspects(FiveBar(), depth=7, joint_space=False)
    amap = free_aspects(robot, depth=7, joint_space=False)
    assert all(pair[0] != "base" for pair in CollisionChecker(robot).pairs[8:])
    ratio = amap.free_workspace_measure[0] / plain.free_workspace_measure[0]
    assert 0.9 < ratio < 0.995  # it loses area, but not everything
    assert len(amap.aspects) >= 10
