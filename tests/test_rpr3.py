"""Tests of the planar 3-RPR model: loop closure, Jacobians, inverse and direct kinematics."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from moveplan.errors import InputError, RobotDefinitionError
from moveplan.robots.base import Body, Obstacle
from moveplan.robots.rpr3 import RPR3

MODE = (-1, -1, -1)
ROBOT = RPR3.preset()
#: a design with A1, b1 away from the origins and a clockwise platform
GENERAL = RPR3(
    base=[[1.0, 2.0], [14.0, -1.0], [3.0, 11.0]],
    platform=[[2.0, 1.0], [-9.0, 3.0], [1.0, -8.0]],
    joint_limits=[[1.0, 30.0]] * 3,
)


def reachable(robot: RPR3, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    q, valid = robot.inverse(X, MODE)
    return X[valid], q[valid]


def random_configurations(robot: RPR3, count: int, seed: int):
    rng = np.random.default_rng(seed)
    bounds = robot.workspace_bounds
    return reachable(robot, rng.uniform(bounds[:, 0], bounds[:, 1], (count, 3)))


poses = st.tuples(st.floats(-12.0, 28.0), st.floats(-18.0, 22.0), st.floats(-np.pi, np.pi)).map(
    lambda v: np.array([v])
)
# reachable poses: a pool of reachable preset poses, each moved by up to 0.5 in x, y and phi
# (most stay reachable; the others are filtered out)
_POOL = random_configurations(ROBOT, 20000, seed=0)[0]
reachable_poses = st.tuples(st.integers(0, len(_POOL) - 1), *[st.floats(-0.5, 0.5)] * 3).map(
    lambda v: _POOL[v[0]][None] + np.array([v[1:]])
)


def well_conditioned(robot: RPR3, X: np.ndarray, q: np.ndarray) -> np.ndarray:
    """|det A| relative to the product of its row norms, (N,)."""
    A, _ = robot.jacobians(X, q)
    return np.abs(np.linalg.det(A)) / np.prod(np.linalg.norm(A, axis=2), axis=1)


def pose_distance(solutions: np.ndarray, X: np.ndarray) -> np.ndarray:
    """Max-norm distance from each X (N, 3) to the nearest of its solutions (N, K, 3)."""
    delta = solutions - X[:, None, :]
    delta[..., 2] = np.angle(np.exp(1j * delta[..., 2]))  # phi modulo 2 pi
    return np.nanmin(np.max(np.abs(delta), axis=2), axis=1)


# ----------------------------------------------------------------------------------- geometry
def test_preset_platform_triangle():
    b = ROBOT.platform_points
    assert np.allclose(b[:2], [[0.0, 0.0], [17.04, 0.0]])
    assert np.linalg.norm(b[2] - b[0]) == pytest.approx(20.84, abs=1e-12)
    assert np.linalg.norm(b[2] - b[1]) == pytest.approx(16.54, abs=1e-12)
    assert b[2, 1] > 0
    assert ROBOT.working_modes().tolist() == [[-1, -1, -1]]
    assert ROBOT.describe() == "planar 3-RPR, 0 obstacle(s)"  # (the commands' headline)


def test_workspace_bounds_contain_reachable_poses():
    bounds = ROBOT.workspace_bounds
    assert bounds.shape == (3, 2)
    assert np.allclose(bounds[2], [-np.pi, np.pi])
    rng = np.random.default_rng(3)
    X, _ = reachable(ROBOT, rng.uniform(-60, 60, (20000, 3)))
    assert len(X) > 0
    assert np.all((X[:, :2] >= bounds[:2, 0]) & (X[:, :2] <= bounds[:2, 1]))
    assert np.array_equal(ROBOT.joint_bounds, [[10.0, 32.0]] * 3)


# --------------------------------------------------------------------------------- kinematics
@settings(max_examples=200, deadline=None)
@given(reachable_poses)
def test_inverse_closes_the_loop(X):
    q, valid = ROBOT.inverse(X, MODE)
    assume(valid[0])
    # |F_i| <= 1e-9 rho_i^2
    assert np.all(np.abs(ROBOT.constraint(X, q)) <= 1e-9 * q**2)
    assert np.array_equal(ROBOT.working_mode_of(X, q), [MODE])


@settings(max_examples=100, deadline=None)
@given(poses, st.tuples(*[st.floats(1.0, 40.0)] * 3).map(lambda v: np.array([v])))
def test_jacobians_match_central_differences(X, q):
    # step h = 1e-6 in x, y (length) and phi (rad); F is quadratic in p and smooth in phi, so
    # the error is rounding, ~eps |F| / h: tolerance 1e-6 relative to the largest entry of A.
    h = 1e-6
    A, B = ROBOT.jacobians(X, q)
    for j in range(3):
        step = np.zeros(3)
        step[j] = h
        column = (ROBOT.constraint(X + step, q) - ROBOT.constraint(X - step, q)) / (2 * h)
        assert np.allclose(column, A[:, :, j], rtol=0, atol=1e-6 * max(1.0, np.abs(A).max()))
        column = (ROBOT.constraint(X, q + step) - ROBOT.constraint(X, q - step)) / (2 * h)
        assert np.allclose(column[:, j], B[:, j], rtol=0, atol=1e-6 * max(1.0, np.abs(B).max()))
        assert np.allclose(np.delete(column, j, axis=1), 0.0, atol=1e-9)  # B is diagonal


@settings(max_examples=150, deadline=None)
@given(reachable_poses)
def test_direct_contains_the_pose(X):
    q, valid = ROBOT.inverse(X, MODE)
    assume(valid[0] and well_conditioned(ROBOT, X, q)[0] > 1e-4)
    solutions, found = ROBOT.direct(q)
    assert pose_distance(solutions, X)[0] <= 1e-7
    assert found.sum() % 2 == 0


@pytest.mark.parametrize("robot", [ROBOT, GENERAL], ids=["preset", "general"])
def test_direct_inverse_round_trip_in_batch(robot):
    X, q = random_configurations(robot, 20000, seed=1)
    regular = well_conditioned(robot, X, q) > 1e-6
    X, q = X[regular], q[regular]
    solutions, found = robot.direct(q)
    assert solutions.shape == (len(q), 6, 3) and found.shape == (len(q), 6)
    assert np.all(pose_distance(solutions, X) <= 1e-7)
    counts = found.sum(axis=1)
    assert np.all(counts % 2 == 0) and np.all(counts <= 6)
    assert np.any(counts == 6)
    # every valid solution is an assembly mode of q: IK(DK(q)) = q within 1e-9 relative
    back, valid = robot.inverse(solutions[found], MODE)
    legs = np.repeat(q, counts, axis=0)
    rho = np.linalg.norm(robot.platform_joints(solutions[found]) - robot.base_points, axis=2)
    assert np.allclose(rho, legs, rtol=1e-9, atol=0)
    assert np.allclose(back[valid], legs[valid], rtol=1e-9, atol=0)
    assert np.all(np.abs(robot.constraint(solutions[found], legs)) <= 1e-9 * legs**2)


def test_direct_is_sorted_with_invalid_last():
    _, q = random_configurations(ROBOT, 2000, seed=2)
    solutions, found = ROBOT.direct(q)
    assert np.array_equal(np.isnan(solutions).any(axis=2), ~found)
    assert np.all(np.diff(found.astype(int), axis=1) <= 0)  # valid first
    phi = solutions[..., 2]
    assert np.all((phi[:, 1:] >= phi[:, :-1])[found[:, 1:]])
    assert np.all((phi[found] >= -np.pi) & (phi[found] < np.pi))


@pytest.mark.parametrize("phi", [np.pi, -np.pi, np.pi - 1e-9, 0.0])
def test_direct_at_half_turn(phi):
    X = np.array([[6.0, 8.5, phi], [20.0, 15.0, phi], [3.0, 25.0, phi]])  # (rho1 = 10: open limit)
    for robot in (ROBOT, GENERAL):
        q, valid = robot.inverse(X, MODE)
        assert valid.any()
        solutions, _ = robot.direct(q[valid])
        assert np.all(pose_distance(solutions, X[valid]) <= 1e-7)


def test_published_pair_and_six_assembly_modes():
    q = np.array([[14.98, 15.38, 12.00]])
    solutions, found = ROBOT.direct(q)
    assert found.sum() == 6
    published = np.array([[14.674, -3.013, 122.2], [-5.496, -13.935, -2.7]])
    det_signs = []
    for x, y, phi_deg in published:
        distance = np.hypot(solutions[0, :, 0] - x, solutions[0, :, 1] - y)
        k = int(np.nanargmin(distance))
        # published values are rounded: 1e-2 in position, 0.05 degree in phi
        assert distance[k] <= 1e-2
        assert np.degrees(solutions[0, k, 2]) == pytest.approx(phi_deg, abs=0.05)
        det_signs.append(np.sign(ROBOT.det_A(solutions[0, k : k + 1], q))[0])
    # the cuspidal pair: two assembly modes with the same sign of det A (both positive)
    assert det_signs == [1.0, 1.0]


def test_assembly_modes_where_the_linear_system_degenerates():
    # At phi ~ 0.03388 the system F_2 - F_1 = F_3 - F_1 = 0 is singular in p; the two assembly
    # modes there (phi 3.7e-7 apart, positions 21 apart) must both be found, not one.
    q = np.array([[25.5659735644, 24.4467835023, 14.3343442871]])
    solutions, found = ROBOT.direct(q)
    assert found.sum() == 4
    expected = [[-15.0380195, -20.6755163, 0.0338830], [-25.5647768, -0.2473695, 0.0338834]]
    assert pose_distance(solutions.repeat(2, axis=0), np.array(expected)).max() <= 1e-6


def test_direct_batch_shapes():
    assert ROBOT.direct(np.zeros((0, 3)))[0].shape == (0, 6, 3)
    single, found = ROBOT.direct([14.98, 15.38, 12.00])
    assert single.shape == (1, 6, 3) and found.shape == (1, 6)
    solutions, found = ROBOT.direct([[np.nan, 1.0, 1.0], [14.98, 15.38, 12.00]])
    assert not found[0].any() and np.array_equal(solutions[1], single[0])


def test_no_assembly_mode():
    solutions, found = ROBOT.direct([[0.5, 0.5, 0.5], [14.98, 15.38, 12.0]])
    assert not found[0].any() and np.isnan(solutions[0]).all()
    assert found[1].all()


def test_inverse_outside_limits():
    X = np.array([[14.674, -3.013, 2.133], [0.0, 0.0, 0.0], [40.0, 40.0, 0.0]])
    q, valid = ROBOT.inverse(X, MODE)
    assert valid.tolist() == [True, False, False]
    assert np.isnan(q[1:]).all() and np.isfinite(q[0]).all()
    # the reach terms are low^2 < rho^2 < high^2 per leg
    terms = ROBOT.chart_terms(tuple(X.T), MODE)
    rho = np.linalg.norm(ROBOT.platform_joints(X) - ROBOT.base_points, axis=2)
    np.testing.assert_allclose(np.stack(terms.reach, axis=1),
                               np.column_stack([rho**2 - 100.0, 1024.0 - rho**2]
                                               )[:, [0, 3, 1, 4, 2, 5]], rtol=1e-12)


@pytest.mark.parametrize("mode", [(1, 1, 1), (-1, -1, 1), (-1, -1), "x"])
def test_bad_working_mode(mode):
    X = np.array([[5.0, 8.0, 0.3]])
    with pytest.raises(InputError):
        ROBOT.inverse(X, mode)


def test_bad_shapes():
    with pytest.raises(InputError):
        ROBOT.direct(np.ones((2, 2)))
    with pytest.raises(InputError):
        ROBOT.inverse(np.ones((2, 4)), MODE)


# ------------------------------------------------------------------------------------- bodies
def test_bodies():
    X, q = random_configurations(ROBOT, 50, seed=4)
    bodies = ROBOT.bodies(X, q)
    assert all(isinstance(body, Body) for body in bodies)
    by_name = {body.name: body for body in bodies}
    assert set(by_name) == {"leg1", "leg2", "leg3", "platform", "base1", "base2", "base3"}
    joints = ROBOT.platform_joints(X)
    for i in range(1, 4):
        leg = by_name[f"leg{i}"]
        assert leg.kind == "segment" and leg.vertices.shape == (len(X), 2, 2)
        assert leg.joints == frozenset({f"A{i}", f"C{i}"})
        assert np.allclose(leg.vertices[:, 0], ROBOT.base_points[i - 1])
        assert np.allclose(
            np.linalg.norm(leg.vertices[:, 1] - leg.vertices[:, 0], axis=1), q[:, i - 1]
        )
        base = by_name[f"base{i}"]
        assert base.kind == "point" and base.vertices.shape == (len(X), 1, 2)
        assert base.joints == frozenset({f"A{i}"})
    platform = by_name["platform"]
    assert platform.kind == "polygon" and platform.vertices.shape == (len(X), 3, 2)
    assert platform.joints == frozenset({"C1", "C2", "C3"})
    assert np.allclose(platform.vertices, joints)
    for robot in (ROBOT, GENERAL):
        v = {b.name: b for b in robot.bodies(X, q)}["platform"].vertices
        e1, e2 = v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]
        area = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
        assert np.all(area > 0)  # counter-clockwise


def test_radii_reach_bodies():
    robot = RPR3(link_radius=0.5, platform_radius=1.5)
    by_name = {b.name: b for b in robot.bodies(np.array([[5.0, 8.0, 0.3]]), np.ones((1, 3)))}
    assert by_name["leg2"].radius == 0.5 and by_name["platform"].radius == 1.5


# ------------------------------------------------------------------------------- construction
def test_to_json_round_trip():
    robot = RPR3(link_radius=0.2, obstacles=(Obstacle("circle", center=(5.0, 5.0), radius=1.0),))
    data = robot.to_json()
    assert data["type"] == "rpr3"
    assert set(data) - {"type"} == RPR3.PARAMETERS
    assert data["obstacles"] == [{"type": "circle", "center": [5.0, 5.0], "radius": 1.0}]
    params = {k: v for k, v in data.items() if k not in ("type", "obstacles")}
    again = RPR3(**params, obstacles=robot.obstacles)
    assert again.to_json() == data


@pytest.mark.parametrize(
    "kwargs",
    [
        {"base": [[0, 0], [1, 0]]},
        {"base": [[0, 0], [1, 0], [2, 0]]},  # collinear
        {"base": [[0, 0], [0, 0], [0, 0]]},
        {"base": [[0, 0], [1, 0], [0, float("nan")]]},
        {"base": "triangle"},
        {"platform": [[0, 0], [1, 1], [2, 2]]},  # collinear
        {"platform": [[0, 0], [1, 0], [0, float("inf")]]},
        {"platform": [[0, 0, 0], [1, 0, 0], [0, 1, 0]]},
        {"joint_limits": [[10, 32]] * 2},
        {"joint_limits": [[32, 10]] * 3},
        {"joint_limits": [[10, 10]] * 3},
        {"joint_limits": [[-1, 10]] * 3},
        {"joint_limits": [[0, float("inf")]] * 3},
        {"base": [[0, 0], [100, 0], [0, 100]], "joint_limits": [[1, 2]] * 3},  # cannot close
        {"link_radius": -0.1},
        {"link_radius": "wide"},
        {"platform_radius": float("nan")},
        {"obstacles": ({"type": "circle"},)},
    ],
)
def test_bad_definition(kwargs):
    with pytest.raises(RobotDefinitionError):
        RPR3(**kwargs)
