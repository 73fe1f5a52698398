"""Tests of moveplan.certify: the paper's trajectories, agreement with an independent dense
sampling reference on random paths, singular end points, tangential contacts, input handling
and the command line.

The paper's trajectories on the preset five-bar (L0 = 8, L1 = L2 = 7, L3 = L4 = 5); the points
were chosen with small search scripts over the aspect map and certify_path, then hard-coded:

- AB: P crosses the base segment A1A2 at (4, 0), halfway between the base joints. At A = (4, 0.5)
  only one chart, (+,-) det-, holds the robot (in the others a distal link already crosses the
  base, or det A has the other sign); that chart fails with a collision when P meets the base at
  t = 0.5. So AB is infeasible.
- CD: C = (5.5, 3.0) and D = (2.5, 3.5) lie in one free W-aspect only (the large aspect of
  (+,-) det-), and the segment keeps |det A| >= 79 and every clearance >= 3 on the way.
- EFG: E = (2.6, 4.8), F = (7.5, 4.2), G = (4.7, 6.6). Every pose of the polyline is in W_F with
  a margin (some working mode reaches it with reach margin and every clearance >= 2.6); EF is
  feasible in (+,-) det- and FG in (+,+) det+, but (+,-) det- meets det A = 0 on FG near
  (6.40, 5.14) and (+,+) det+ collides at E (leg 2's distal link crosses the base), so no
  chart holds EFG: the robot would have to change working mode at F.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from moveplan.aspects import free_aspects
from moveplan.certify import REASONS, certify_path
from moveplan.collision import CollisionChecker
from moveplan.errors import InputError, MoveplanError
from moveplan.robots import FiveBar, Obstacle, load_robot

A_POINT, B_POINT = (4.0, 0.5), (4.0, -0.5)
C_POINT, D_POINT = (5.5, 3.0), (2.5, 3.5)
E_POINT, F_POINT, G_POINT = (2.6, 4.8), (7.5, 4.2), (4.7, 6.6)
# the reach boundary of leg 2: |R - A2| = L3 + L4 = 10 exactly in floating point
REACH_POINT, REACH_INSIDE = (8.0, 10.0), (8.0, 9.0)
# a disk touching the horizontal line y = 7 at (3, 7) from above; in (+,-) det+ both elbows are
# below the line (at about (-3.9, 5.8) and (7.6, 5.0)), so only P and the distal links' ends
# at P reach the disk, at the tangency
DISK_CENTER, DISK_RADIUS = (3.0, 7.5), 0.5
TANGENT_PATH = ((2.0, 7.0), (4.0, 7.0))
TANGENT_CHART = ((1, -1), 1)

N_CONCLUSIVE = 200  # random paths compared with the reference
STEP_FRACTION = 1e-3  # reference sampling step, as a fraction of the path length
EPS_T = 1e-6  # slack on reported event parameters t (certify locates events to ~1e-9)


# ----------------------------------------------------------------------------------- helpers
def charts_of(robot) -> list[tuple[tuple[int, ...], int]]:
    """The charts in certify_path's order: every working mode with det A > 0, then < 0."""
    return [(tuple(int(s) for s in mode), sign)
            for sign in (1, -1) for mode in robot.working_modes()]


def reach_margin(robot, X: np.ndarray) -> np.ndarray:
    """(N,) min over legs of the distance to the leg's reach annulus boundary (own formula)."""
    r = np.linalg.norm(X[:, None, :] - robot.base_points[None], axis=2)
    inner = np.abs(robot.proximal - robot.distal)
    outer = robot.proximal + robot.distal
    return np.minimum(r - inner, outer - r).min(axis=1)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def point_segment_distance(p, a, b) -> np.ndarray:
    """(...) distance from points p to segments [a, b] (arrays (..., 2); a == b allowed)."""
    d = b - a
    dd = (d * d).sum(axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        w = np.clip(np.where(dd > 0, ((p - a) * d).sum(axis=-1) / dd, 0.0), 0.0, 1.0)
    return np.linalg.norm(p - (a + w[..., None] * d), axis=-1)


def signed_segment_clearance(p1, q1, p2, q2) -> np.ndarray:
    """(...) signed clearance of two closed planar segments: their distance when they do not
    cross (0 when they touch), minus the crossing depth when they cross properly (the smallest
    distance from an end point of one to the line of the other). Continuous in the end points."""
    d1, d2 = q1 - p1, q2 - p2
    o1, o2 = _cross(d1, p2 - p1), _cross(d1, q2 - p1)  # sides of p2, q2 w.r.t. segment 1
    o3, o4 = _cross(d2, p1 - p2), _cross(d2, q1 - p2)
    proper = (o1 * o2 < 0) & (o3 * o4 < 0)
    apart = np.minimum(
        np.minimum(point_segment_distance(p1, p2, q2), point_segment_distance(q1, p2, q2)),
        np.minimum(point_segment_distance(p2, p1, q1), point_segment_distance(q2, p1, q1)))
    n1, n2 = np.linalg.norm(d1, axis=-1), np.linalg.norm(d2, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        depth = np.minimum(np.minimum(np.abs(o1), np.abs(o2)) / n1,
                           np.minimum(np.abs(o3), np.abs(o4)) / n2)
    return np.where(proper, -depth, apart)


def signed_clearance(robot, X: np.ndarray, q: np.ndarray) -> np.ndarray:
    """(N,) smallest signed clearance over every pair of bodies that share no joint (the
    zero-thickness rule of docs/design.md), computed here from the bodies' end points,
    independently of moveplan.collision. Collision-free exactly when > 0 (touching is a
    collision)."""
    assert not robot.obstacles and robot.link_radius == 0 and robot.platform_radius == 0
    bodies = robot.bodies(X, q)
    pairs = [(a, b) for i, a in enumerate(bodies) for b in bodies[i + 1:]
             if not a.joints & b.joints]
    # end points (N, P, 2) of every pair; a point is a segment of length 0
    ends = [np.stack([body.vertices[:, k] for body in column], axis=1)
            for column in zip(*pairs) for k in (0, -1)]
    return signed_segment_clearance(*ends).min(axis=1)


def reference(robot, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Chart membership evaluated at poses X (N, 2) from the model (inverse kinematics, det A)
    and the geometry above.

    Returns inside (C, N) bool, margin g (C, N) and ok (3, C, N) bool: reachable in the working
    mode, det A of the chart's sign, collision-free. g > 0 exactly inside the chart and is
    continuous inside it: the reach margin where the mode cannot reach X, otherwise the
    smallest of the reach margin, sigma det A / (4 max(L2, L4)) (a length) and the signed
    clearance.
    """
    charts = charts_of(robot)
    reach = reach_margin(robot, X)
    margin = np.zeros((len(charts), len(X)))
    ok = np.zeros((3, len(charts), len(X)), dtype=bool)
    det_length = 4.0 * robot.distal.max()
    for mode in robot.working_modes():
        q, valid = robot.inverse(X, mode)
        rows = np.flatnonzero(valid)
        det = np.full(len(X), np.nan)
        clearance = np.full(len(X), np.nan)
        if rows.size:
            det[rows] = robot.det_A(X[rows], q[rows])
            clearance[rows] = signed_clearance(robot, X[rows], q[rows])
        for c, (chart_mode, sign) in enumerate(charts):
            if chart_mode != tuple(mode):
                continue
            with np.errstate(invalid="ignore"):
                ok[0, c] = valid & (reach > 0)
                ok[1, c] = valid & (sign * det > 0)
                ok[2, c] = valid & (clearance > 0)
                g = np.minimum(np.minimum(reach, sign * det / det_length), clearance)
            margin[c] = np.where(valid, g, np.minimum(reach, 0.0))
    return ok.all(axis=0), margin, ok


def in_free_workspace(robot, X: np.ndarray) -> np.ndarray:
    """(N,) bool: some working mode reaches X without collision (X in W_F)."""
    checker = CollisionChecker(robot)
    out = np.zeros(len(X), dtype=bool)
    for mode in robot.working_modes():
        q, valid = robot.inverse(X, mode)
        rows = np.flatnonzero(valid)
        out[rows] |= checker.collision_free(X[rows], q[rows])
    return out


def sample_path(path: np.ndarray, step_fraction: float = STEP_FRACTION):
    """Samples (t, X) of a polyline: every vertex, steps <= step_fraction * length."""
    lengths = np.linalg.norm(np.diff(path, axis=0), axis=1)
    total = lengths.sum()
    if total == 0:
        return np.zeros(1), path[:1]
    h = step_fraction * total
    ts, Xs, before = [], [], 0.0
    for k, length in enumerate(lengths):
        n = max(int(np.ceil(length / h)), 1)
        w = np.arange(n) / n
        ts.append((before + w * length) / total)
        Xs.append(path[k] + w[:, None] * (path[k + 1] - path[k]))
        before += length
    ts.append([1.0])
    Xs.append(path[-1:])
    return np.concatenate(ts), np.concatenate(Xs)


def bisect_det_zero(robot, mode, a, b, iterations=200) -> np.ndarray:
    """A pose on det A = 0 in ``mode`` between poses a and b (det A changes sign between)."""
    a, b = np.asarray(a, float), np.asarray(b, float)

    def det(p):
        q, valid = robot.inverse(p[None], mode)
        assert valid[0]
        return robot.det_A(p[None], q)[0]

    da = det(a)
    assert da * det(b) < 0
    for _ in range(iterations):
        m = 0.5 * (a + b)
        if np.array_equal(m, a) or np.array_equal(m, b):
            break
        if det(m) * da > 0:
            a = m
        else:
            b = m
    return 0.5 * (a + b)


def verdict(cert, chart):
    return cert.candidates[charts_of_cert(cert).index(chart)]


def charts_of_cert(cert):
    return [(v.working_mode, v.det_sign) for v in cert.candidates]


# ------------------------------------------- tests (robot and amap fixtures: tests/conftest.py)
def test_reference_geometry_matches_the_collision_checker(robot):
    """The reference's own signed clearance says "free" exactly where CollisionChecker does,
    and equals its distance where the bodies are apart."""
    rng = np.random.default_rng(5)
    box = robot.workspace_bounds
    X = rng.uniform(box[:, 0], box[:, 1], size=(20_000, 2))
    checker = CollisionChecker(robot)
    for mode in robot.working_modes():
        q, valid = robot.inverse(X, mode)
        rows = np.flatnonzero(valid)
        ours = signed_clearance(robot, X[rows], q[rows])
        assert np.array_equal(ours > 0, checker.collision_free(X[rows], q[rows]))
        theirs = checker.check(X[rows], q[rows]).clearance.min(axis=1)
        apart = ours > 0
        np.testing.assert_allclose(ours[apart], theirs[apart], atol=1e-12)
        assert np.all(theirs[~apart] <= checker.tolerance)


# --------------------------------------------------------------------- the paper's examples
def test_ab_crosses_the_base(robot, amap):
    path = np.array([A_POINT, B_POINT])
    cert = certify_path(robot, path, aspect_map=amap)
    assert not cert.feasible and cert.aspect is None and cert.working_mode is None
    inside, _, _ = reference(robot, path[:1])
    holding = np.flatnonzero(inside[:, 0])
    assert holding.size >= 1
    for c, v in enumerate(cert.candidates):
        assert not v.feasible
        if c in holding:
            assert v.violation.reason == "collision"
            assert v.violation.t == pytest.approx(0.5, abs=1e-6)  # P meets the base at (4, 0)
            assert ("base", "platform") in v.violation.bodies
            np.testing.assert_allclose(v.violation.X, [4.0, 0.0], atol=1e-6)
        else:
            assert v.violation.t == 0.0
    # A and B lie in free aspects (mirror images of each other), just not in a common one
    assert cert.aspects_at_start and cert.aspects_at_end
    assert not set(cert.aspects_at_start) & set(cert.aspects_at_end)


def test_cd_inside_one_free_aspect(robot, amap):
    path = np.array([C_POINT, D_POINT])
    cert = certify_path(robot, path, aspect_map=amap)
    assert cert.feasible
    ids = amap.aspect_ids(path)
    assert ids[0] == ids[1] == [cert.aspect]
    aspect = amap.aspects[cert.aspect]
    assert (aspect.working_mode, aspect.det_sign) == (cert.working_mode, cert.det_sign)
    chosen = cert.candidates[cert.chart_index]
    assert chosen.feasible and chosen.violation is None
    assert chosen.min_det > 50 and chosen.min_clearance > 2
    # the joint trajectory solves the loop closure and stays in the working mode
    assert cert.q.shape == cert.X.shape
    np.testing.assert_allclose(robot.constraint(cert.X, cert.q), 0.0, atol=1e-9)
    assert np.all(robot.working_mode_of(cert.X, cert.q) == np.array(cert.working_mode))
    assert np.all(np.sign(robot.det_A(cert.X, cert.q)) == cert.det_sign)
    assert cert.t[0] == 0.0 and cert.t[-1] == 1.0 and np.all(np.diff(cert.t) > 0)


def test_efg_in_the_free_workspace_but_infeasible(robot, amap):
    path = np.array([E_POINT, F_POINT, G_POINT])
    _, X = sample_path(path, 1e-4)
    assert in_free_workspace(robot, X).all()
    # the W_F channel of the map agrees: no sample in an OUTSIDE leaf of W_F
    wf_channel = 2 * len(amap.charts) + 1
    assert np.all(amap.w_tree.leaf_class(wf_channel)[amap.w_tree.locate(X)] != 0)
    cert = certify_path(robot, path, aspect_map=amap)
    assert not cert.feasible and cert.aspect is None
    ef = certify_path(robot, path[:2], aspect_map=amap)
    fg = certify_path(robot, path[1:], aspect_map=amap)
    assert ef.feasible and fg.feasible
    assert (ef.working_mode, ef.det_sign) != (fg.working_mode, fg.det_sign)
    assert ef.aspect != fg.aspect
    # the chart of EF leaves on FG, at det A = 0
    v = verdict(cert, (ef.working_mode, ef.det_sign))
    assert v.violation.reason == "parallel_singularity"
    t_f = np.linalg.norm(path[1] - path[0]) / (np.linalg.norm(path[1] - path[0])
                                                + np.linalg.norm(path[2] - path[1]))
    assert v.violation.t > t_f
    # the chart of FG does not hold E
    assert verdict(cert, (fg.working_mode, fg.det_sign)).violation.t == 0.0
    assert not set(cert.aspects_at_start) & set(cert.aspects_at_end)


# ----------------------------------------------------------------- random-path reference
def random_paths(robot, amap):
    """Endless seeded paths, alternately: 2-4 vertices uniform in the workspace box, and a
    random walk of 2-4 vertices (steps of 0.5..4, clipped to the box) from a pose in a free
    aspect, which is often feasible."""
    rng = np.random.default_rng(2024)
    box = robot.workspace_bounds
    while True:
        yield rng.uniform(box[:, 0], box[:, 1], size=(int(rng.integers(2, 5)), 2))
        start = rng.uniform(box[:, 0], box[:, 1], size=(1, 2))
        while not amap.locate(start).any():
            start = rng.uniform(box[:, 0], box[:, 1], size=(1, 2))
        n = int(rng.integers(2, 5))
        angle = rng.uniform(0, 2 * np.pi, n - 1)
        steps = rng.uniform(0.5, 4.0, size=(n - 1, 1)) * np.column_stack(
            [np.cos(angle), np.sin(angle)])
        yield np.clip(start + np.vstack([[0.0, 0.0], np.cumsum(steps, axis=0)]),
                      box[:, 0], box[:, 1])


def test_random_paths_agree_with_dense_sampling(robot, amap):
    """Per chart, certify_path's verdict equals the reference's "every sample inside", on
    N_CONCLUSIVE random paths sampled every STEP_FRACTION of their length.

    Skip rule: a path is inconclusive (skipped, and another one drawn) when, for some chart,
    - every sample is inside but min_t g <= 2 max_k |g(t_k+1) - g(t_k)| (between samples g may
      dip by about half the largest change between neighbours, so the samples do not prove
      feasibility), or
    - some sample is outside but min_t g >= -1e-6 (only touches or rounding-level violations).
    For an infeasible chart whose first outside sample is k, the reported t must be <= t_k, and
    >= t_(k-1) unless the samples show a dip of g to within the tolerance near the reported t
    (a real exit between samples). When the reported t is in [t_(k-1), t_k] and a single
    condition fails at sample k > 0, the reason must name that condition.
    """
    charts = charts_of(robot)
    reasons_of = ({"unreachable", "serial_singularity"}, {"parallel_singularity"},
                  {"collision"})
    tried = conclusive = feasible_count = exits = bracketed = reason_checked = 0
    for path in random_paths(robot, amap):
        if conclusive == N_CONCLUSIVE:
            break
        tried += 1
        assert tried < 2 * N_CONCLUSIVE, "too many inconclusive paths"
        t, X = sample_path(path)
        inside, g, ok = reference(robot, X)
        feasible = inside.all(axis=1)
        tol = 2 * np.abs(np.diff(g, axis=1)).max(axis=1, initial=0.0) + 1e-9
        low_margin = np.where(feasible, g.min(axis=1) <= tol, g.min(axis=1) >= -1e-6)
        if low_margin.any():
            continue
        conclusive += 1
        cert = certify_path(robot, path)
        assert charts_of_cert(cert) == charts
        for c in range(len(charts)):
            v = cert.candidates[c]
            where = (path.tolist(), charts[c], v.describe())
            assert v.feasible == feasible[c], where
            if feasible[c]:
                assert v.violation is None
                feasible_count += 1
                continue
            exits += 1
            k = int(np.argmax(~inside[c]))
            assert v.violation.t <= t[k] + EPS_T, where
            low = t[k - 1] if k > 0 else 0.0
            if v.violation.t < low - EPS_T:
                near = np.abs(t - v.violation.t) <= 2.5 * STEP_FRACTION
                assert g[c, near].min() <= tol[c], where  # an exit the samples nearly missed
                continue
            bracketed += 1
            failing = np.flatnonzero(~ok[:, c, k])
            if k > 0 and failing.size == 1:
                assert v.violation.reason in reasons_of[failing[0]], where
                reason_checked += 1
    print(f"random paths: {tried} drawn, {conclusive} conclusive; chart verdicts: "
          f"{feasible_count} feasible, {exits} infeasible ({bracketed} with t between the "
          f"samples around the exit, {reason_checked} reasons checked)")
    assert feasible_count >= 30, feasible_count
    assert bracketed >= 0.99 * exits, (bracketed, exits)
    assert reason_checked >= 50, reason_checked


# ---------------------------------------------------------------------- singular end points
@pytest.fixture(scope="module")
def det_zero_point(robot):
    """A pose on det A = 0 in working mode (+,-), on FG where (+,-) det- leaves EFG."""
    point = bisect_det_zero(robot, (1, -1), F_POINT, G_POINT)
    # reachable and collision-free there: only det A vanishes
    q, valid = robot.inverse(point[None], (1, -1))
    assert valid[0] and CollisionChecker(robot).collision_free(point[None], q)[0]
    assert abs(robot.det_A(point[None], q)[0]) < 1e-9
    return point


def test_path_starting_on_det_zero(robot, det_zero_point):
    path = np.array([det_zero_point, F_POINT])  # det A < 0 in (+,-) after the start
    cert = certify_path(robot, path)
    for sign in (1, -1):
        v = verdict(cert, ((1, -1), sign))
        assert not v.feasible
        assert v.violation.t <= EPS_T
        assert v.violation.reason == "parallel_singularity"


def test_path_ending_on_det_zero(robot, det_zero_point):
    path = np.array([F_POINT, det_zero_point])
    cert = certify_path(robot, path)
    v = verdict(cert, ((1, -1), -1))  # holds F and the whole way up to the end point
    assert not v.feasible
    assert v.violation.t >= 1 - EPS_T
    assert v.violation.reason == "parallel_singularity"
    assert verdict(cert, ((1, -1), 1)).violation.t == 0.0  # det A < 0 at F


def test_path_starting_on_the_reach_boundary(robot):
    assert np.linalg.norm(np.subtract(REACH_POINT, robot.base_points[1])) == 10.0
    cert = certify_path(robot, np.array([REACH_POINT, REACH_INSIDE]))
    assert not cert.feasible
    for v in cert.candidates:
        assert v.violation.t == 0.0
        assert v.violation.reason in ("unreachable", "serial_singularity")


def test_path_ending_on_the_reach_boundary(robot):
    path = np.array([REACH_INSIDE, REACH_POINT])
    inside, _, _ = reference(robot, path[:1])
    holding = np.flatnonzero(inside[:, 0])
    assert holding.size >= 1
    cert = certify_path(robot, path)
    assert not cert.feasible
    for c in holding:
        v = cert.candidates[c]
        assert v.violation.t >= 1 - EPS_T
        assert v.violation.reason in ("unreachable", "serial_singularity")


# ---------------------------------------------------------------------- tangential contact
@pytest.fixture(scope="module")
def disk_robot():
    return FiveBar(obstacles=(Obstacle("circle", center=DISK_CENTER, radius=DISK_RADIUS,
                                       name="disk"),))


def test_tangent_setup_is_clean(robot, disk_robot):
    """Before the contact test: without the disk TANGENT_CHART holds the path, and with it no
    link comes near the disk away from the tangency point."""
    path = np.array(TANGENT_PATH)
    assert verdict(certify_path(robot, path), TANGENT_CHART).feasible
    xs = np.linspace(2.0, 4.0, 4001)
    X = np.column_stack([xs, np.full_like(xs, 7.0)])
    q, valid = disk_robot.inverse(X, TANGENT_CHART[0])
    assert valid.all()
    report = CollisionChecker(disk_robot).check(X, q)
    disk = [i for i, pair in enumerate(report.pairs) if pair[1] == "disk"]
    internal = [i for i, pair in enumerate(report.pairs) if pair[1] != "disk"]
    assert report.clearance[:, internal].min() > 1.0
    away = np.abs(xs - DISK_CENTER[0]) > 0.05
    assert report.clearance[away][:, disk].min() > 1e-3
    assert report.clearance[~away][:, disk].min() <= 1e-12  # the touch itself


@pytest.mark.parametrize("start_x, t_touch", [(2.0, 0.5), (2.4, 0.3)])
def test_tangential_touch_is_a_collision(disk_robot, start_x, t_touch):
    path = np.array([[start_x, 7.0], [start_x + 2.0, 7.0]])
    cert = certify_path(disk_robot, path)
    v = verdict(cert, TANGENT_CHART)
    assert not v.feasible
    assert v.violation.reason == "collision"
    assert v.violation.t == pytest.approx(t_touch, abs=1e-3)
    assert ("platform", "disk") in v.violation.bodies
    np.testing.assert_allclose(v.violation.X, [3.0, 7.0], atol=2e-3)


@pytest.mark.parametrize("depth", [1e-2, 1e-4, 1e-6])
def test_shallow_dip_between_samples_is_found(disk_robot, depth):
    """The path y = 7 + depth enters the disk for |x - 3| < w = sqrt(r^2 - (r - depth)^2)
    (w = 1e-3 for depth 1e-6), far shorter than certify's first sampling step (~0.13); the
    start x = 2.013 keeps every initial sample off the dip."""
    x0, y = 2.013, 7.0 + depth
    cert = certify_path(disk_robot, np.array([[x0, y], [x0 + 2.0, y]]))
    v = verdict(cert, TANGENT_CHART)
    assert not v.feasible and v.violation.reason == "collision"
    half = np.sqrt(DISK_RADIUS**2 - (DISK_RADIUS - depth) ** 2)
    assert v.violation.t == pytest.approx((DISK_CENTER[0] - half - x0) / 2.0, abs=1e-6)


@pytest.mark.parametrize("gap", [1e-3, 1e-6])
def test_near_miss_is_feasible(disk_robot, gap):
    y = 7.0 - gap
    cert = certify_path(disk_robot, np.array([[2.0, y], [4.0, y]]))
    v = verdict(cert, TANGENT_CHART)
    assert v.feasible
    assert v.min_clearance == pytest.approx(gap, rel=1e-6)
    assert cert.feasible


# ---------------------------------------------------------------------------- input handling
def test_one_point_path(robot, amap):
    cert = certify_path(robot, np.array([C_POINT]), aspect_map=amap)
    assert cert.feasible and cert.path_length == 0.0
    assert cert.aspect == amap.aspect_ids(np.array([C_POINT]))[0][0]
    inside, _, _ = reference(robot, np.array([C_POINT]))
    assert [v.feasible for v in cert.candidates] == inside[:, 0].tolist()
    outside = certify_path(robot, np.array([[13.9, 9.9]]))  # no leg reaches the box corner
    assert not outside.feasible
    assert all(v.violation.t == 0.0 for v in outside.candidates)
    single = certify_path(robot, np.array(C_POINT))  # a bare (2,) pose is one point
    assert [v.feasible for v in single.candidates] == [v.feasible for v in cert.candidates]


def test_repeated_points(robot):
    plain = certify_path(robot, np.array([C_POINT, D_POINT]))
    repeated = certify_path(robot, np.array([C_POINT, C_POINT, D_POINT, D_POINT, D_POINT]))
    assert [v.feasible for v in repeated.candidates] == [v.feasible for v in plain.candidates]
    assert repeated.chart_index == plain.chart_index
    assert repeated.path_length == pytest.approx(plain.path_length)
    still = certify_path(robot, np.array([C_POINT, C_POINT]))
    assert still.feasible and still.path_length == 0.0
    ab = certify_path(robot, np.array([A_POINT, A_POINT, B_POINT]))
    assert not ab.feasible


@pytest.mark.parametrize("path", [
    [[3.0, 5.0], [np.nan, 5.0]],
    [[3.0, 5.0], [np.inf, 5.0]],
    [[3.0, 5.0, 0.0], [4.0, 5.0, 0.0]],
    [3.0, 5.0, 1.0],
    np.empty((0, 2)),
    [],
    [[[3.0, 5.0]]],
])
def test_bad_paths_are_input_errors(robot, path):
    with pytest.raises(InputError) as info:
        certify_path(robot, np.asarray(path, dtype=float))
    assert isinstance(info.value, MoveplanError)


def test_bad_options_are_input_errors(robot):
    path = np.array([C_POINT, D_POINT])
    for options in ({"max_step": 0.0}, {"max_step": np.nan}, {"tolerance": 0.5},
                    {"safety": 0.5}, {"charts": [((1, 0), 1)]}, {"charts": [((1, 1), 0)]}):
        with pytest.raises(InputError):
            certify_path(robot, path, **options)


# ------------------------------------------------------------------------------------- CLI
def run_cli(*args: str, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "moveplan", "certify", "fivebar", *args],
                          capture_output=True, text=True, timeout=120, cwd=cwd)


def check_design_document(doc: dict) -> None:
    assert {"feasible", "aspect", "working_mode", "det_sign", "candidates"} <= set(doc)
    assert isinstance(doc["feasible"], bool)
    assert len(doc["candidates"]) == 8
    for entry in doc["candidates"]:
        assert {"working_mode", "det_sign", "feasible", "violation"} <= set(entry)
        assert entry["det_sign"] in (1, -1)
        if entry["feasible"]:
            assert entry["violation"] is None
        else:
            violation = entry["violation"]
            assert {"t", "X", "reason", "detail"} <= set(violation)
            assert 0.0 <= violation["t"] <= 1.0
            assert len(violation["X"]) == 2
            assert violation["reason"] in REASONS
            assert isinstance(violation["detail"], str)
    if doc["feasible"]:
        assert doc["working_mode"] in [e["working_mode"] for e in doc["candidates"]
                                       if e["feasible"]]
        assert doc["det_sign"] in (1, -1)
    else:
        assert doc["aspect"] is None and doc["working_mode"] is None and doc["det_sign"] is None


def points_text(*points) -> str:
    return " ".join(f"{x},{y}" for x, y in points)


def test_cli_feasible_json():
    result = run_cli("--path", points_text(C_POINT, D_POINT), "--json", "-")
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)
    check_design_document(doc)
    assert doc["feasible"] and doc["aspect"] is None  # no --aspects map given
    assert doc["working_mode"] == [1, -1] and doc["det_sign"] == -1


def test_cli_infeasible_json_and_path_file(tmp_path):
    csv = tmp_path / "ab.csv"
    csv.write_text("x,y\n# the paper's AB\n4,0.5\n4,-0.5\n")
    result = run_cli("--path-file", str(csv), "--json", "-")
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)
    check_design_document(doc)
    assert not doc["feasible"]
    reasons = {e["violation"]["reason"] for e in doc["candidates"]}
    assert "collision" in reasons
    same = json.loads(run_cli("--path", points_text(A_POINT, B_POINT), "--json", "-").stdout)
    assert same["candidates"] == doc["candidates"]


def test_cli_names_the_aspect_with_a_map(tmp_path):
    robot = load_robot("fivebar")
    amap = free_aspects(robot, depth=8, joint_space=False)
    amap.save(tmp_path / "map.npz")
    result = run_cli("--path", points_text(C_POINT, D_POINT), "--aspects",
                     str(tmp_path / "map.npz"), "--json", "-")
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)
    check_design_document(doc)
    assert doc["aspect"] == amap.aspect_ids(np.array([C_POINT]))[0][0]


@pytest.mark.parametrize("args", [
    ("--path", "3,5 nan,5"),
    ("--path", "3,5 inf,5"),
    ("--path", "3,5,1 4,5,1"),
    ("--path", "3,5 4"),
    ("--path", ""),
    ("--path", "3,5 x,5"),
    (),
    ("--path", "3,5", "--path-file", "p.csv"),
])
def test_cli_bad_path(args):
    result = run_cli(*args, "--json", "-")
    assert result.returncode == 2, result
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr


@pytest.mark.parametrize("content", ["3,5\nnan,5\n", "3,5\ninf,5\n", "3,5,1\n4,5,1\n", "",
                                     "# nothing\n", "3,5\n4;5\n", None])
def test_cli_bad_path_file(tmp_path, content):
    csv = tmp_path / "bad.csv"
    if content is not None:  # None: the file does not exist
        csv.write_text(content)
    result = run_cli("--path-file", str(csv), "--json", "-")
    assert result.returncode == 2, result
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr
