"""The check the tolerance tests share: an interval robot's enclosures hold point designs."""

from __future__ import annotations

import numpy as np


def check_enclosures(functions, points, lower, upper, modes, rng) -> tuple[int, int]:
    """Assert that on the pose boxes [lower, upper] the enclosures of ``functions`` (the
    interval robot's ChartFunctions) hold every watched function of each point design's
    ChartFunctions in ``points`` at a pose drawn from each box (relative slack 1e-9 for the
    point designs' rounding), and that a pair proven apart is apart in each design that
    reaches the pose; in working modes ``modes``. Returns (values checked, pairs checked)."""
    first = functions.first_collision
    inside = apart_checked = 0
    for m in modes:
        lo, hi = functions.enclosures(lower, upper, m)
        for point in points:
            assert point.pairs == functions.pairs
            X = lower + rng.random(lower.shape) * (upper - lower)
            v = point.point_values(X, m)
            known = ~np.isnan(lo[:first]) & ~np.isnan(v[:first])
            slack = 1e-9 * (1 + np.abs(v[:first]))
            assert np.all(v[:first][known] >= lo[:first][known] - slack[known])
            assert np.all(v[:first][known] <= hi[:first][known] + slack[known])
            inside += int(known.sum())
            for p in range(len(functions.pairs)):
                terms = first + np.flatnonzero(functions.pair_of_term == p)
                # (where the design reaches the pose: its bodies exist)
                apart = np.all(lo[terms] > 0, axis=0) & ~np.isnan(v[terms]).any(axis=0)
                assert np.all(v[terms][:, apart] > 0)
                apart_checked += int(apart.sum())
    return inside, apart_checked
