"""Tests of the five-bar RR-RRR model (moveplan.robots.fivebar) against docs/design.md section 1.

Tolerances (all absolute, in the robot's length unit or radians; the robots have lengths ~10):

- ``CLOSE = 1e-9``: loop closure |F| (F ~ length^2 ~ 100, rounding ~ 1e-13), poses and angles.
- Finite differences use a central step ``H = 1e-6``: F is quadratic in X (no truncation error)
  and trigonometric in q (truncation ~ H^2 x 100 ~ 1e-10); rounding ~ eps x 100 / H ~ 2e-8, so
  ``FD_TOL = 1e-6``.
- Direct and inverse kinematics lose accuracy like eps / sin(angle) near parallel and serial
  singularities, so those round trips require ``WELL_CONDITIONED = 1e-3`` for the sine of the
  angle at P between the distal links and at B_i between proximal and distal link (then the
  error is ~ 1e-16 x 100 / 1e-3 ~ 1e-11 < CLOSE).
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from moveplan.errors import InputError, MoveplanError, RobotDefinitionError
from moveplan.geometry.pose import configurations_at
from moveplan.robots import FiveBar, Obstacle, load_robot, robot_from_dict

CLOSE = 1e-9
H = 1e-6
FD_TOL = 1e-6
WELL_CONDITIONED = 1e-3
MARGIN_BAND = 1e-9  # values this close to 0 are boundary cases, not compared
TWO_PI = 2 * np.pi

PRESET = FiveBar.preset()
# A second geometry with unequal proximal/distal lengths, so both legs reach annuli (inner > 0).
ASYM = FiveBar(L0=6.0, L1=4.0, L2=7.0, L3=5.0, L4=3.0)
ROBOTS = {"preset": PRESET, "asym": ASYM}
MODES = [tuple(int(v) for v in m) for m in PRESET.working_modes()]
HYP = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                       HealthCheck.filter_too_much])

unit = st.floats(0.0, 1.0, allow_nan=False, allow_infinity=False)
angle = st.floats(-np.pi, np.pi, allow_nan=False, allow_infinity=False)
robot_names = st.sampled_from(sorted(ROBOTS))


def pose_in_box(robot: FiveBar, u: float, v: float) -> np.ndarray:
    """Map (u, v) in [0, 1]^2 into the robot's workspace box, as a (1, 2) batch."""
    b = robot.workspace_bounds
    return np.array([[b[0, 0] + u * (b[0, 1] - b[0, 0]), b[1, 0] + v * (b[1, 1] - b[1, 0])]])


def angle_gap(a, b) -> np.ndarray:
    """|a - b| modulo 2 pi, in [0, pi]."""
    return np.abs((np.asarray(a) - np.asarray(b) + np.pi) % TWO_PI - np.pi)


def elbows(robot: FiveBar, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """B1, B2 from the docs/design.md formulas (independent of FiveBar.elbows)."""
    b1 = np.stack([robot.L1 * np.cos(q[:, 0]), robot.L1 * np.sin(q[:, 0])], axis=1)
    b2 = np.stack([robot.L0 + robot.L3 * np.cos(q[:, 1]), robot.L3 * np.sin(q[:, 1])], axis=1)
    return b1, b2


def cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def conditioning(robot: FiveBar, X: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Smallest |sine| of the parallel (at P) and serial (at B_i) angles, (N,)."""
    b1, b2 = elbows(robot, q)
    a1, a2 = np.zeros(2), np.array([robot.L0, 0.0])
    parallel = np.abs(cross(X - b1, X - b2)) / (robot.L2 * robot.L4)
    serial1 = np.abs(cross(b1 - a1, X - b1)) / (robot.L1 * robot.L2)
    serial2 = np.abs(cross(b2 - a2, X - b2)) / (robot.L3 * robot.L4)
    return np.minimum(parallel, np.minimum(serial1, serial2))


def all_inverse(robot: FiveBar, X: np.ndarray):
    """[(mode, q (N, 2), valid (N,))] for every working mode."""
    return [(np.array(m), *robot.inverse(X, m)) for m in MODES]


# ---------------------------------------------------------------------- inverse kinematics
@HYP
@given(robot_names, unit, unit)
def test_inverse_closes_the_loop_in_every_working_mode(name, u, v):
    robot = ROBOTS[name]
    X = pose_in_box(robot, u, v)
    results = all_inverse(robot, X)
    valid = [bool(ok[0]) for _, _, ok in results]
    assume(any(valid))
    # Without joint limits each leg reaches X in both of its modes or in neither.
    assert all(valid)
    for mode, q, _ok in results:
        assert np.all(np.isfinite(q))
        residual = robot.constraint(X, q)
        assert np.max(np.abs(residual)) < CLOSE, (mode, residual)
        # independent residual from the docs/design.md formula F_i = |P - B_i|^2 - d_i^2
        b1, b2 = elbows(robot, q)
        assert abs(np.sum((X - b1) ** 2) - robot.L2**2) < CLOSE
        assert abs(np.sum((X - b2) ** 2) - robot.L4**2) < CLOSE


@HYP
@given(robot_names, unit, unit)
def test_sign_of_B_is_the_working_mode_label(name, u, v):
    robot = ROBOTS[name]
    X = pose_in_box(robot, u, v)
    for mode, q, ok in all_inverse(robot, X):
        if not ok[0]:
            continue
        _, B = robot.jacobians(X, q)
        assert np.array_equal(np.sign(B[0]), mode)
        assert np.array_equal(robot.working_mode_of(X, q)[0], mode)
        # docs/design.md: B_ii = -2 l_i u_i x (P - A_i), computed independently
        a = np.array([[0.0, 0.0], [robot.L0, 0.0]])
        u_vec = np.stack([np.cos(q[0]), np.sin(q[0])], axis=1)
        b_design = -2 * np.array([robot.L1, robot.L3]) * cross(u_vec, X[0] - a)
        assert np.array_equal(np.sign(b_design), mode)


def test_inverse_rejects_unknown_working_modes_and_marks_unreachable_poses():
    X = np.array([[4.0, 6.0], [40.0, 0.0], [0.0, 0.0]])  # reachable, too far, on A1 (r = 0)
    q, valid = PRESET.inverse(X, (1, -1))
    assert valid.tolist() == [True, False, False]
    assert np.all(np.isnan(q[1:])) and np.all(np.isfinite(q[0]))
    for bad in [(1, 0), (2, 1), (1, 1, 1), "up"]:
        with pytest.raises(InputError):
            PRESET.inverse(X, bad)


# ------------------------------------------------------------------------ direct kinematics
@HYP
@given(robot_names, unit, unit)
def test_direct_of_inverse_contains_the_pose(name, u, v):
    robot = ROBOTS[name]
    X = pose_in_box(robot, u, v)
    checked = 0
    for _, q, ok in all_inverse(robot, X):
        if not ok[0] or conditioning(robot, X, q)[0] < WELL_CONDITIONED:
            continue
        checked += 1
        poses, valid = robot.direct(q)
        assert poses.shape == (1, 2, 2) and valid.shape == (1, 2)
        assert valid[0].all()
        gap = np.linalg.norm(poses[0] - X[0], axis=1).min()
        assert gap < CLOSE
    assume(checked > 0)


@HYP
@given(robot_names, angle, angle)
def test_inverse_of_direct_contains_the_joints(name, t1, t2):
    robot = ROBOTS[name]
    q = np.array([[t1, t2]])
    poses, valid = robot.direct(q)
    assume(valid[0].any())
    checked = 0
    for k in range(2):
        X = poses[:, k]
        if conditioning(robot, X, q)[0] < WELL_CONDITIONED:
            continue
        checked += 1
        assert np.max(np.abs(robot.constraint(X, q))) < CLOSE
        gaps = [angle_gap(sol[0], q[0]).max() for _, sol, ok in all_inverse(robot, X) if ok[0]]
        assert len(gaps) == 4
        assert min(gaps) < CLOSE
    assume(checked > 0)


def test_direct_validity_mask_and_assembly_mode_order():
    rng = np.random.default_rng(1)
    for robot in ROBOTS.values():
        q = rng.uniform(-np.pi, np.pi, size=(20000, 2))
        poses, valid = robot.direct(q)
        b1, b2 = elbows(robot, q)
        span = np.linalg.norm(b2 - b1, axis=1)
        low, high = abs(robot.L2 - robot.L4), robot.L2 + robot.L4
        expected = (span > low) & (span < high)
        clear = (np.abs(span - low) > MARGIN_BAND) & (np.abs(span - high) > MARGIN_BAND)
        assert np.array_equal(valid[clear, 0], expected[clear])
        assert np.array_equal(valid[:, 0], valid[:, 1])
        assert 0.05 < expected.mean() < 0.95  # both cases occur
        assert np.all(np.isnan(poses[~valid])) and np.all(np.isfinite(poses[valid]))
        for k in range(2):
            X = poses[valid[:, k], k]
            qk = q[valid[:, k]]
            assert np.max(np.abs(robot.constraint(X, qk))) < CLOSE
            # the documented order: det A > 0 first, det A < 0 second
            det = robot.det_A(X, qk)
            assert np.all(det > 0) if k == 0 else np.all(det < 0)


# ------------------------------------------------------------------------------- jacobians
@HYP
@given(robot_names, st.floats(-15, 15), st.floats(-15, 15), angle, angle)
def test_jacobians_equal_central_finite_differences(name, x, y, t1, t2):
    # A = dF/dX and B = dF/dq hold everywhere, not only where F = 0.
    robot = ROBOTS[name]
    X = np.array([[x, y]])
    q = np.array([[t1, t2]])
    A, B = robot.jacobians(X, q)
    assert A.shape == (1, 2, 2) and B.shape == (1, 2)
    for j in range(2):
        step = np.zeros((1, 2))
        step[0, j] = H
        dF_dX = (robot.constraint(X + step, q) - robot.constraint(X - step, q)) / (2 * H)
        np.testing.assert_allclose(A[0, :, j], dF_dX[0], rtol=0, atol=FD_TOL)
        dF_dq = (robot.constraint(X, q + step) - robot.constraint(X, q - step)) / (2 * H)
        np.testing.assert_allclose(dF_dq[0, j], B[0, j], rtol=0, atol=FD_TOL)
        # B is diagonal: F_i does not depend on q_j, j != i (exactly)
        assert dF_dq[0, 1 - j] == 0.0


@HYP
@given(robot_names, st.floats(-15, 15), st.floats(-15, 15), angle, angle)
def test_det_A_equals_numpy_det_and_the_design_formula(name, x, y, t1, t2):
    robot = ROBOTS[name]
    X = np.array([[x, y]])
    q = np.array([[t1, t2]])
    A, _ = robot.jacobians(X, q)
    b1, b2 = elbows(robot, q)
    design = 4 * cross(X - b1, X - b2)
    det = robot.det_A(X, q)
    # |det A| <= 4 |P - B1| |P - B2| <= 4 x 30^2; rounding ~ 1e-16 x that, so 1e-9 is ample
    np.testing.assert_allclose(det, np.linalg.det(A), rtol=0, atol=CLOSE)
    np.testing.assert_allclose(det, design, rtol=0, atol=CLOSE)


# --------------------------------------------------------------------------------- mirror
@HYP
@given(robot_names, unit, unit, st.sampled_from(MODES))
def test_mirror_about_the_x_axis(name, u, v, mode):
    robot = ROBOTS[name]
    X = pose_in_box(robot, u, v)
    q, ok = robot.inverse(X, mode)
    assume(ok[0])
    Xm, qm = X * np.array([1.0, -1.0]), -q
    assert np.max(np.abs(robot.constraint(Xm, qm))) < CLOSE
    np.testing.assert_allclose(robot.det_A(Xm, qm), -robot.det_A(X, q), rtol=0, atol=CLOSE)
    assert np.array_equal(robot.working_mode_of(Xm, qm)[0], -np.array(mode))
    # and the inverse kinematics of the mirrored pose in the mirrored mode is the mirror
    q_back, ok_back = robot.inverse(Xm, tuple(-m for m in mode))
    assert ok_back[0]
    assert angle_gap(q_back[0], qm[0]).max() < CLOSE


# --------------------------------------------------------------------------- reach margin
LIMITED = FiveBar(joint_limits=[[-1.0, 2.0], [0.5, 3.0]])


# ----------------------------------------------------------------------------- joint limits
def test_joint_limits_reject_solutions_outside_them():
    rng = np.random.default_rng(3)
    X = rng.uniform([-2, -10], [14, 10], size=(20000, 2))
    for mode in MODES:
        q_free, ok_free = PRESET.inverse(X, mode)
        q_lim, ok_lim = LIMITED.inverse(X, mode)
        inside = np.ones(len(X), dtype=bool)
        clear = np.ones(len(X), dtype=bool)  # not within CLOSE of a limit (or invalid anyway)
        for j, (low, high) in enumerate(LIMITED.joint_limits):
            with np.errstate(invalid="ignore"):
                clear &= (angle_gap(q_free[:, j], low) > CLOSE) & (
                    angle_gap(q_free[:, j], high) > CLOSE) | ~ok_free
                wrapped = (q_free[:, j] - low) % TWO_PI + low  # into [low, low + 2 pi)
                inside &= wrapped <= high
        expected = ok_free & inside
        assert np.array_equal(ok_lim[clear], expected[clear])
        assert 0 < ok_lim.sum() < ok_free.sum()  # the limits do remove some solutions
        assert angle_gap(q_lim[ok_lim], q_free[ok_lim]).max() < CLOSE
        assert np.all(np.isnan(q_lim[~ok_lim]))
        low, high = LIMITED.joint_limits[:, 0], LIMITED.joint_limits[:, 1]
        assert np.all((q_lim[ok_lim] >= low) & (q_lim[ok_lim] <= high))
        assert LIMITED.within_joint_limits(q_lim[ok_lim]).all()


def test_a_hand_picked_pose_loses_the_modes_outside_the_limits():
    # At (4, 6) the modes with s1 = -1 have theta1 = -0.0469 < 0.
    free = {c.working_mode: c.q for c in configurations_at(PRESET, [4.0, 6.0])}
    assert free[(-1, 1)][0] < 0 and free[(1, 1)][0] > 0
    robot = FiveBar(joint_limits=[[0.0, np.pi], [-np.pi, np.pi]])
    limited = {c.working_mode for c in configurations_at(robot, [4.0, 6.0])}
    assert limited == {(1, 1), (1, -1)}
    q, ok = robot.inverse(np.array([[4.0, 6.0]]), (-1, 1))
    assert not ok[0] and np.all(np.isnan(q))


# ----------------------------------------------------------------------------- the preset
def test_paper_preset_values():
    robot = load_robot("fivebar")
    assert isinstance(robot, FiveBar)
    assert (robot.L0, robot.L1, robot.L2, robot.L3, robot.L4) == (8, 7, 7, 5, 5)
    assert robot.dof == 2 and robot.obstacles == () and robot.joint_limits is None
    modes = {tuple(m) for m in robot.working_modes().tolist()}
    assert modes == {(1, 1), (1, -1), (-1, 1), (-1, -1)}
    # the box is the intersection of the boxes of the disks |P - A1| <= 14 and |P - A2| <= 10
    np.testing.assert_array_equal(robot.workspace_bounds, [[-2.0, 14.0], [-10.0, 10.0]])
    np.testing.assert_allclose(robot.joint_bounds, [[-np.pi, np.pi], [-np.pi, np.pi]])
    assert len(configurations_at(robot, [4.0, 6.0])) == 4


def test_workspace_bounds_contain_every_reachable_pose():
    rng = np.random.default_rng(4)
    for robot in ROBOTS.values():
        poses, valid = robot.direct(rng.uniform(-np.pi, np.pi, size=(20000, 2)))
        X = poses[valid]
        b = robot.workspace_bounds
        assert np.all((X >= b[:, 0] - CLOSE) & (X <= b[:, 1] + CLOSE))


@pytest.mark.parametrize("robot", [
    PRESET,
    ASYM,
    LIMITED,
    FiveBar(link_radius=0.25, platform_radius=0.5,
            obstacles=(Obstacle("circle", center=(4.5, 0.0), radius=1.0, name="pillar"),
                       Obstacle("polygon", points=((10, 2), (12, 2), (12, 4))))),
    FiveBar(layers={"leg1.proximal": 0.0, "leg2.proximal": 1.0}, thickness=0.5),
], ids=["preset", "asym", "limited", "obstacles", "layers"])
def test_to_json_round_trips_through_robot_from_dict(robot):
    text = json.dumps(robot.to_json(), allow_nan=False)  # a valid JSON robot file
    again = robot_from_dict(json.loads(text))
    data = again.to_json()
    assert robot_from_dict(data).to_json() == data  # a fixed point after one trip
    for key in ("L0", "L1", "L2", "L3", "L4", "link_radius", "platform_radius", "thickness",
                "layers"):
        assert getattr(again, key) == getattr(robot, key)
    assert (again.joint_limits is None) == (robot.joint_limits is None)
    if robot.joint_limits is not None:
        np.testing.assert_array_equal(again.joint_limits, robot.joint_limits)
    assert [o.to_json() | {"name": None} for o in again.obstacles] == [
        json.loads(json.dumps(o.to_json())) | {"name": None} for o in robot.obstacles]
    # a given obstacle name survives (it names collisions)
    named = [o.name for o in robot.obstacles if o.name != "obstacle"]
    assert named == [o.name for o in again.obstacles if o.name in named]
    X = np.array([[4.0, 6.0], [5.0, -3.0]])
    for mode in MODES:
        q1, ok1 = robot.inverse(X, mode)
        q2, ok2 = again.inverse(X, mode)
        assert np.array_equal(ok1, ok2)
        np.testing.assert_array_equal(q1[ok1], q2[ok2])


def test_constructor_rejects_bad_parameters():
    for kwargs in [{"L0": 0}, {"L2": -1}, {"L1": np.nan}, {"L3": np.inf}, {"L1": "7"},
                   {"link_radius": -0.1}, {"platform_radius": np.nan}, {"L0": 100},
                   {"joint_limits": [[1, 0], [0, 1]]}, {"joint_limits": [[0, 4], [0, 1]]},
                   {"joint_limits": [[0, 1]]}, {"layers": {"arm": 0.0}}]:
        with pytest.raises(RobotDefinitionError) as info:
            FiveBar(**kwargs)
        assert isinstance(info.value, MoveplanError) and isinstance(info.value, ValueError)


# ------------------------------------------------------------------------- joint limits
LIMITS = [[-1.0, 2.5], [-2.0, 0.5]]


def test_limited_joints_are_not_periodic_and_full_circles_are():
    assert FiveBar(joint_limits=LIMITS).joint_periodic == (False, False)
    assert FiveBar().joint_periodic == (True, True)
    full = FiveBar(joint_limits=[[-np.pi, np.pi], [-np.pi, np.pi]])
    assert full.joint_periodic == (True, True) and full.joint_limits is None
    half = FiveBar(joint_limits=[[-np.pi, np.pi], [-1.0, 1.0]])
    assert half.joint_periodic == (True, False)


def test_reach_margin_is_continuous_across_a_joint_limit():
    """The margin is the signed distance to the limit (l sin of the angle to it): it changes
    sign at the limit without a jump (an angle difference wrapped into [-pi, pi) used to jump
    there)."""
    robot = FiveBar(joint_limits=LIMITS)
    mode = (1, 1)
    # poses along a circle around A1 at radius 9: theta1 sweeps past its lower limit -1
    r = 9.0
    phi = np.linspace(-2.5, 1.0, 2001)
    X = np.column_stack([r * np.cos(phi), r * np.sin(phi)])
    alpha = np.arccos((7.0**2 + r**2 - 7.0**2) / (2 * 7.0 * r))  # leg 1: L1 = L2 = 7
    theta1 = phi + mode[0] * alpha
    terms = robot.chart_terms((X[:, 0], X[:, 1]), mode)
    margin = np.asarray(terms.reach[4])  # leg 1's limit term, after the four reach factors
    near = np.abs(theta1 - (-1.0)) < 0.2
    assert near.any() and np.any(margin[near] > 0) and np.any(margin[near] < 0)
    steps = np.abs(np.diff(margin[near]))
    assert steps.max() < 0.05  # no jump (the poses are 0.016 rad apart along the circle)
    crossing = np.flatnonzero(np.diff(np.sign(margin[near])) != 0)
    assert crossing.size == 1
    assert abs(theta1[near][crossing[0]] - (-1.0)) < 0.02


def test_joint_space_of_a_limited_five_bar_stays_inside_its_limits():
    from moveplan.aspects import free_aspects

    robot = FiveBar(joint_limits=LIMITS)
    amap = free_aspects(robot, depth=6)
    tree = amap.q_trees[0]
    assert not tree.periodic.any()
    np.testing.assert_allclose(tree.box, np.array(LIMITS))
    # every pose the map places in an aspect has its joints inside the limits
    rng = np.random.default_rng(3)
    box = robot.workspace_bounds
    X = rng.uniform(box[:, 0], box[:, 1], size=(20_000, 2))
    hits = amap.locate(X)
    for k, aspect in enumerate(amap.aspects):
        q, valid = robot.inverse(X[hits[:, k]], aspect.working_mode)
        assert valid.all()
        assert np.all((q >= np.array(LIMITS)[:, 0]) & (q <= np.array(LIMITS)[:, 1]))
