"""The planar 3-RRR preset against an independent reference: its 16 plain chart volumes and W,
estimated by Monte Carlo with inverse kinematics written here with the law of cosines and
atan2 (plain numpy, apart from the leg library's angle-free formulas), must lie inside the
proven bounds [inner, outer] of the certified map."""

from __future__ import annotations

import math

import numpy as np
import pytest

from moveplan.aspects import free_aspects
from moveplan.robots import load_robot

G = np.radians([90.0, 210.0, 330.0])
BASE = 1.0 * np.column_stack([np.cos(G), np.sin(G)])
PLATFORM = 0.25 * np.column_stack([np.cos(G), np.sin(G)])
L, D = 0.6, 0.6


def chart_fractions(X: np.ndarray) -> dict[tuple[tuple[int, ...], int], np.ndarray]:
    """For poses X (N, 3): per (working mode, det sign), which poses lie in the plain chart."""
    c, s = np.cos(X[:, 2]), np.sin(X[:, 2])
    C = X[:, None, :2] + np.stack([c[:, None] * PLATFORM[:, 0] - s[:, None] * PLATFORM[:, 1],
                                   s[:, None] * PLATFORM[:, 0] + c[:, None] * PLATFORM[:, 1]],
                                  axis=-1)
    w = C - BASE[None]
    r = np.linalg.norm(w, axis=2)
    reach = (r > abs(L - D)) & (r < L + D)
    with np.errstate(invalid="ignore"):
        alpha = np.arccos(np.clip((L * L + r * r - D * D) / (2 * L * r), -1.0, 1.0))
    heading = np.arctan2(w[..., 1], w[..., 0])
    turned = np.stack([-(C - X[:, None, :2])[..., 1], (C - X[:, None, :2])[..., 0]], axis=-1)
    out = {}
    for mode in np.array(np.meshgrid(*[[1, -1]] * 3, indexing="ij")).reshape(3, -1).T:
        theta = heading + mode * alpha  # s_i = sign of B_ii (law of cosines, as the paper)
        B = BASE[None] + L * np.stack([np.cos(theta), np.sin(theta)], axis=-1)
        v = C - B
        A = 2.0 * np.concatenate([v, np.einsum("nij,nij->ni", v, turned)[..., None]], axis=2)
        det = np.linalg.det(A)
        ok = reach.all(axis=1)
        for sign in (1, -1):
            out[(tuple(int(m) for m in mode), sign)] = ok & (np.sign(det) == sign)
    return out


@pytest.fixture(scope="module")
def reference():
    robot = load_robot("rrr3")
    box = robot.workspace_bounds
    rng = np.random.default_rng(12)
    count = 400_000
    X = rng.uniform(box[:, 0], box[:, 1], size=(count, 3))
    volume = float(np.prod(box[:, 1] - box[:, 0]))
    fractions = chart_fractions(X)
    return robot, volume, count, fractions


def test_law_of_cosines_modes_are_the_sign_of_B(reference):
    """The reference's modes are the contract's: sign B_ii for theta = atan2 + s alpha."""
    robot, _, _, _ = reference
    rng = np.random.default_rng(3)
    box = robot.workspace_bounds
    X = rng.uniform(box[:, 0], box[:, 1], size=(20_000, 3))
    fractions = chart_fractions(X)
    for (mode, sign), inside in fractions.items():
        q, valid = robot.inverse(X, mode)
        det = robot.det_A(X[valid], q[valid])
        ours = np.zeros(len(X), dtype=bool)
        ours[np.flatnonzero(valid)[np.sign(det) == sign]] = True
        assert (ours != inside).mean() < 1e-3, (mode, sign)


@pytest.mark.slow
def test_plain_chart_volumes_and_W_lie_in_the_proven_bounds(reference):
    robot, volume, count, fractions = reference
    amap = free_aspects(robot, depth=5, joint_space=False)
    assert amap.method == "certified"

    def check(estimate_of_fraction, channel, what):
        p = float(estimate_of_fraction)
        sigma = volume * math.sqrt(max(p * (1 - p), 1.0 / count) / count)
        _, inner, outer = amap.w_tree.measure(channel)
        assert inner - 5 * sigma <= p * volume <= outer + 5 * sigma, (what, p * volume,
                                                                     inner, outer)

    layout = amap.layout
    for c, chart in enumerate(layout.charts):
        inside = fractions[(chart.working_mode, chart.det_sign)]
        check(inside.mean(), layout.chart_channel(c, collisions=False), chart.label())
    W = np.logical_or.reduce([m for m in fractions.values()])
    check(W.mean(), layout.workspace, "W")
