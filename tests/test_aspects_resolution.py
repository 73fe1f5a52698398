"""Small collision regions are resolved by the certified map (regression)."""

from __future__ import annotations

import numpy as np
import pytest

from moveplan.aspects import free_aspects
from moveplan.geometry.charts import ChartFunctions
from moveplan.robots.base import Obstacle
from moveplan.robots.fivebar import FiveBar


def free_charts(robot, charts, X):
    """(N, C) bool: X lies in each free chart (floating-point watched functions)."""
    functions = ChartFunctions(robot)
    out = np.zeros((len(X), len(charts)), dtype=bool)
    for c, chart in enumerate(charts):
        m = functions.modes.index(tuple(chart.working_mode))
        values = functions.point_values(X, m)
        out[:, c] = np.all(values[functions.chart_functions(chart.det_sign, True)] > 0, axis=0)
    return out


@pytest.mark.slow
def test_no_colliding_pose_is_located_in_a_free_aspect():
    # A small circle off the base: the corner samples of coarse leaves once missed the thin
    # region where leg 2's distal link meets it (644 of these 200k grid poses were placed in
    # free aspects); a certified map places none, at any coarsest level.
    robot = FiveBar(obstacles=(Obstacle("circle", center=(12.0, 3.0), radius=0.5),))
    xs, ys = np.meshgrid(np.linspace(-2, 14, 401), np.linspace(-10, 10, 501))
    grid = np.column_stack([xs.ravel(), ys.ravel()])
    for min_depth in (4, 6):
        amap = free_aspects(robot, depth=9, min_depth=min_depth, joint_space=False)
        free = free_charts(robot, amap.charts, grid)
        hits = amap.locate(grid)
        wrong = sum(int((hits[:, k] & ~free[:, a.chart]).sum())
                    for k, a in enumerate(amap.aspects))
        assert wrong == 0, min_depth


def test_an_obstacle_on_the_base_line_only_removes_what_it_touches():
    # The robot-file example of docs/design.md: a circle across the base segment. The base is
    # fixed (part of the environment), so it is not a collision by itself; only moving bodies
    # count.
    robot = FiveBar(obstacles=(Obstacle("circle", center=(4.5, 0.0), radius=1.0),))
    plain = free_aspects(FiveBar(), depth=7, joint_space=False)
    amap = free_aspects(robot, depth=7, joint_space=False)
    assert all(pair[0] != "base" for pair in ChartFunctions(robot).pairs[8:])
    ratio = amap.free_workspace_measure[0] / plain.free_workspace_measure[0]
    assert 0.9 < ratio < 0.995  # it loses area, but not everything
    assert len(amap.aspects) >= 10
