"""The planar platform's direct kinematics (the 3-RPR's, and every planar robot's): root
isolation on the circle against known roots, and against the companion-matrix solver it
replaces, on random legs and near singularities; the moving-base path (3-RRR, 3-PRR) too."""

from __future__ import annotations

import numpy as np
import pytest

import moveplan.robots.direct as direct_module
from moveplan.robots import load_robot
from moveplan.robots._trig_roots import evaluate, real_roots
from moveplan.robots.direct import PlanarDirect
from moveplan.robots.rpr3 import RPR3

MODE = (-1, -1, -1)
PRESET = RPR3.preset()
GENERAL = RPR3(
    base=[[1.0, 2.0], [14.0, -1.0], [3.0, 11.0]],
    platform=[[2.0, 1.0], [-9.0, 3.0], [1.0, -8.0]],
    joint_limits=[[1.0, 30.0]] * 3,
)


def trig_coefficients(values: np.ndarray) -> np.ndarray:
    """(N, 7) real coefficients of degree-3 trigonometric polynomials sampled at 16 angles
    2 pi j / 16, (N, 16)."""
    fourier = np.fft.fft(values, axis=1) / values.shape[1]
    return np.column_stack([fourier[:, 0].real, 2 * fourier[:, 1].real, -2 * fourier[:, 1].imag,
                            2 * fourier[:, 2].real, -2 * fourier[:, 2].imag,
                            2 * fourier[:, 3].real, -2 * fourier[:, 3].imag])


def with_roots(roots: list[np.ndarray], rng) -> np.ndarray:
    """Coefficients of prod_i sin((t - r_i) / 2) (an even number of real roots r_i, 2 m of
    them) times 3 - m factors a + cos(t - c) with a > 1 (no real root), one row per entry."""
    t = 2 * np.pi * np.arange(16) / 16
    rows = []
    for r in roots:
        value = np.prod(np.sin((t[:, None] - r[None, :]) / 2), axis=1)
        for _ in range(3 - len(r) // 2):
            value = value * (rng.uniform(1.05, 3.0) + np.cos(t - rng.uniform(-np.pi, np.pi)))
        rows.append(rng.uniform(0.1, 1e4) * value)
    return trig_coefficients(np.array(rows))


def wrap(angle):
    return np.angle(np.exp(1j * angle))


def check_rows(coefficients, expected, atol):
    """Every resolved row has exactly its expected roots (within atol); returns the
    unresolved mask."""
    rows, angles, unresolved = real_roots(coefficients)
    assert np.all(np.abs(angles) <= np.pi) and not np.any(unresolved[rows])
    for i, roots in enumerate(expected):
        if unresolved[i]:
            continue
        found = np.sort(angles[rows == i])
        assert found.size == roots.size, (i, found, roots)
        delta = np.abs(wrap(found[:, None] - roots[None, :])).min(axis=1, initial=np.inf)
        assert np.all(delta <= atol), (i, found, roots)
    return unresolved


def test_real_roots_of_well_separated_polynomials():
    rng = np.random.default_rng(0)
    expected = []
    for _ in range(3000):
        count = rng.choice([0, 2, 4, 6])
        while True:  # roots at least 0.05 apart on the circle
            roots = rng.uniform(-np.pi, np.pi, count)
            gaps = np.abs(wrap(roots[:, None] - roots[None, :])) + 10 * np.eye(count)
            if count == 0 or gaps.min() > 0.05:
                break
        expected.append(roots)
    unresolved = check_rows(with_roots(expected, rng), expected, atol=1e-10)
    assert not unresolved.any()  # separated roots never need the fallback


@pytest.mark.parametrize("gap", [1e-2, 1e-4, 1e-5, 1e-7, 0.0])
def test_real_roots_near_merging_pairs_are_exact_or_unresolved(gap):
    rng = np.random.default_rng(1)
    expected = []
    for _ in range(500):
        centre = rng.uniform(-np.pi, np.pi)
        others = rng.uniform(-np.pi, np.pi, rng.choice([0, 2]))
        expected.append(np.concatenate([[centre, centre + gap], others]))
    coefficients = with_roots(expected, rng)
    # a double root (gap 0) is a tangency: zero or two roots are both within rounding
    if gap == 0:
        _, _, unresolved = real_roots(coefficients)
        assert unresolved.mean() > 0.9
        return
    unresolved = check_rows(coefficients, expected, atol=max(1e-9, 1e-3 * gap))
    # the finest subdivision is 2 pi / 32 / 4^8 ~ 3e-6: closer pairs go to the fallback
    if gap >= 1e-4:
        assert not unresolved.any()
    if gap <= 1e-7:
        assert unresolved.all()


def test_real_roots_polish_to_rounding_and_zero_rows_are_unresolved():
    rng = np.random.default_rng(2)
    coefficients = rng.normal(size=(5000, 7)) * rng.uniform(1e-3, 1e6, (5000, 1))
    coefficients[0] = 0.0
    rows, angles, unresolved = real_roots(coefficients)
    assert unresolved[0]
    value, slope = evaluate(coefficients[rows].T, angles, 1)
    scale = np.abs(coefficients[rows]).sum(axis=1)
    assert np.all(np.abs(value) <= 1e-13 * scale)
    assert np.all(np.abs(slope) > 0)  # simple roots only
    assert unresolved.mean() < 0.01


def near_singular_legs(robot: RPR3, count: int, offset: float, seed: int) -> np.ndarray:
    """Legs of poses at parameter distance ``offset`` (both sides) from det A = 0 on segments
    between reachable poses of opposite det signs: two assembly modes nearly merge there."""
    rng = np.random.default_rng(seed)
    bounds = robot.workspace_bounds
    X = rng.uniform(bounds[:, 0], bounds[:, 1], (count * 20, 3))
    q, valid = robot.inverse(X, MODE)
    X, q = X[valid], q[valid]
    det = robot.det_A(X, q)
    m = min(int((det > 0).sum()), int((det < 0).sum()), count)
    a, b = X[det > 0][:m], X[det < 0][:m]
    low, high = np.zeros(m), np.ones(m)
    for _ in range(60):  # bisection on det A (unreachable midpoints count as negative)
        mid = 0.5 * (low + high)
        poses = a + mid[:, None] * (b - a)
        legs, ok = robot.inverse(poses, MODE)
        positive = ok & (robot.det_A(poses, np.nan_to_num(legs)) > 0)
        low, high = np.where(positive, mid, low), np.where(positive, high, mid)
    legs = []
    for side in (-1.0, 1.0):
        poses = a + (0.5 * (low + high) + side * offset)[:, None] * (b - a)
        q, ok = robot.inverse(poses, MODE)
        legs.append(q[ok])
    return np.concatenate(legs)


def assert_same_solutions(robot: RPR3, q: np.ndarray, atol: float) -> None:
    X, found = robot.direct(q)
    reference, expected = PlanarDirect(robot)._companion(q)
    assert np.array_equal(found.sum(axis=1), expected.sum(axis=1))
    assert np.array_equal(found, expected)  # both sorted by phi, valid first
    delta = X[found] - reference[found]
    delta[:, 2] = wrap(delta[:, 2])
    assert np.abs(delta).max(initial=0.0) <= atol
    legs = np.repeat(q, found.sum(axis=1), axis=0)
    assert np.all(np.abs(robot.constraint(X[found], legs)) <= 1e-9 * robot.length_scale**2)


@pytest.mark.slow
@pytest.mark.parametrize("robot", [PRESET, GENERAL, load_robot("rrr3"), load_robot("prr3")],
                         ids=["preset", "general", "rrr3", "prr3"])
def test_direct_agrees_with_the_companion_matrix_on_random_legs(robot):
    rng = np.random.default_rng(3)
    bounds = robot.joint_bounds
    assert_same_solutions(robot, rng.uniform(bounds[:, 0], bounds[:, 1], (20000, 3)), 1e-8)


@pytest.mark.parametrize("robot", [PRESET, GENERAL], ids=["preset", "general"])
@pytest.mark.parametrize("offset", [1e-3, 1e-5, 1e-7, 1e-9])
def test_direct_agrees_with_the_companion_matrix_near_singularities(robot, offset):
    q = near_singular_legs(robot, 1500, offset, seed=4)
    assert len(q) > 1000
    # two merging modes are ill-conditioned: their poses are known to ~ sqrt(rounding)
    assert_same_solutions(robot, q, 1e-5)


def test_rows_left_to_the_companion_matrix(monkeypatch):
    # without subdivision most rows stay unresolved: the merged answer must not change
    rng = np.random.default_rng(5)
    q = rng.uniform(10.0, 32.0, (3000, 3))
    fast, fast_found = PRESET.direct(q)
    monkeypatch.setattr(direct_module, "_ROOT_SUBDIVISIONS", 0)
    solver = PlanarDirect(PRESET)
    coefficients = solver._coefficients(*direct_module._legs(PRESET, q))
    assert real_roots(coefficients, direct_module._ROOT_SAMPLES, 0)[2].mean() > 0.3
    slow, slow_found = PRESET.direct(q)
    assert np.array_equal(fast_found, slow_found)
    assert np.nanmax(np.abs(fast - slow)) <= 1e-8


def test_phi_basis_reproduces_the_sampled_polynomial():
    rng = np.random.default_rng(6)
    q = rng.uniform(10.0, 32.0, (200, 3))
    angles = 2 * np.pi * np.arange(16) / 16
    solver = PlanarDirect(PRESET)
    bases, lengths = direct_module._legs(PRESET, q)
    sampled = solver._eliminated(np.broadcast_to(angles, (200, 16)), bases, lengths)[-1]
    assert solver.fixed
    coefficients = solver._coefficients(bases, lengths)
    scale = np.abs(sampled).max(axis=1, keepdims=True)
    assert np.allclose(trig_coefficients(sampled) / scale, coefficients / scale, rtol=0,
                       atol=1e-12)
