"""Tests of moveplan.certify: the paper's trajectories with proofs, paths that graze a singularity
or a reach boundary between two vertices, thin collision strips, contacts, agreement with an
independent geometric reference and with the floating-point predicate on random paths, periodic
coordinates, input handling and the command line.

The paper's trajectories are those of the demo (moveplan.cli.demo_run.TRAJECTORIES) on the preset
five-bar (L0 = 8, L1 = L2 = 7, L3 = L4 = 5): AB (P crosses the base: infeasible), CD (inside free
aspects of (+,+) and (+,-), det A > 0: feasible), EFG (in W_F all along, but no chart holds it).
"""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest
from cli_run import run_in_process
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from moveplan.aspects import free_aspects
from moveplan.certify import REASONS, certify_path, unwrap_path
from moveplan.cli.demo_run import TRAJECTORIES
from moveplan.errors import InputError, MoveplanError
from moveplan.geometry.charts import ChartFunctions
from moveplan.geometry.collision import CollisionChecker
from moveplan.robots import FiveBar, Obstacle, load_robot
from moveplan.robots.base import ParallelManipulator

AB, CD, EFG = (np.array(TRAJECTORIES[k]["points"]) for k in ("AB", "CD", "EFG"))
# two poses on either side of the det A = 0 curve of working mode (+,-) (det A < 0 at the first)
DET_SIDE_NEGATIVE, DET_SIDE_POSITIVE = (7.5, 4.2), (4.7, 6.6)
# the reach boundary of leg 2: |R - A2| = L3 + L4 = 10 exactly in floating point
REACH_POINT, REACH_INSIDE = (8.0, 10.0), (8.0, 9.0)
# a disk touching the horizontal line y = 7 at (3, 7) from above; in (+,-) det+ both elbows are
# below the line, so only P and the distal links' ends at P reach the disk, at the tangency
DISK_CENTER, DISK_RADIUS = (3.0, 7.5), 0.5
TANGENT_PATH = ((2.0, 7.0), (4.0, 7.0))
TANGENT_CHART = ((1, -1), 1)
TOLERANCE = 1e-9  # certify_path's default relative tolerance
EPS_T = 1e-6  # slack on reported parameters t in the tests that compare with other geometry


# ----------------------------------------------------------------------------------- helpers
def charts_of(robot) -> list[tuple[tuple[int, ...], int]]:
    """The charts in certify_path's order: every working mode with det A > 0, then < 0."""
    return [(tuple(int(s) for s in mode), sign)
            for sign in (1, -1) for mode in robot.working_modes()]


def verdict(cert, chart):
    return cert.candidates[[(v.working_mode, v.det_sign) for v in cert.candidates].index(chart)]


def sample_path(path: np.ndarray, count: int = 2001) -> tuple[np.ndarray, np.ndarray]:
    """(t, X): ``count`` poses evenly spread in arc length along a polyline."""
    lengths = np.linalg.norm(np.diff(path, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(lengths)])
    if arc[-1] == 0:
        return np.zeros(1), path[:1]
    s = np.linspace(0.0, arc[-1], count)
    k = np.clip(np.searchsorted(arc, s, side="right") - 1, 0, len(path) - 2)
    with np.errstate(invalid="ignore", divide="ignore"):
        w = np.where(lengths[k] > 0, (s - arc[k]) / lengths[k], 0.0)
    return s / arc[-1], path[k] + w[:, None] * (path[k + 1] - path[k])


def chart_inside(functions: ChartFunctions, chart, X: np.ndarray,
                 collisions: bool = True) -> np.ndarray:
    """(N,) the floating-point chart predicate: every watched function > 0."""
    mode, sign = chart
    values = functions.point_values(X, functions.modes.index(mode), collisions)
    return (values[functions.chart_functions(sign, collisions)] > 0).all(axis=0)


def function_value(functions: ChartFunctions, chart, name: str, X: np.ndarray) -> float:
    values = functions.point_values(X[None], functions.modes.index(chart[0]))
    return float(values[functions.names.index(name), 0])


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
    cross (0 when they touch), minus the crossing depth when they cross properly."""
    d1, d2 = q1 - p1, q2 - p2
    o1, o2 = _cross(d1, p2 - p1), _cross(d1, q2 - p1)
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
    """(N,) smallest signed clearance over every pair of bodies that share no joint and are not
    both fixed, from the bodies' end points, independently of moveplan.geometry.collision and of the
    separation functions. Collision-free exactly when > 0 (touching is a collision)."""
    assert not robot.obstacles and robot.link_radius == 0 and robot.platform_radius == 0
    bodies = robot.bodies(X, q)
    pairs = [(a, b) for i, a in enumerate(bodies) for b in bodies[i + 1:]
             if not a.joints & b.joints and not (a.fixed and b.fixed)]
    ends = [np.stack([np.broadcast_to(body.array()[:, k], (len(X), 2)) for body in column],
                     axis=1)
            for column in zip(*pairs) for k in (0, -1)]
    return signed_segment_clearance(*ends).min(axis=1)


def reference(robot, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Chart membership at poses X (N, 2) from the model (inverse kinematics, det A) and the
    geometry above: inside (C, N) bool, and a margin g (C, N), > 0 exactly inside the chart and
    continuous there (the smallest of the reach margin, sigma det A / (4 max L_distal) and the
    signed clearance)."""
    charts = charts_of(robot)
    reach = reach_margin(robot, X)
    margin = np.zeros((len(charts), len(X)))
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
            if chart_mode == tuple(mode):
                with np.errstate(invalid="ignore"):
                    g = np.minimum(np.minimum(reach, sign * det / det_length), clearance)
                margin[c] = np.where(valid, g, np.minimum(reach, 0.0))
    return margin > 0, margin


@pytest.fixture(scope="module")
def functions(robot):
    return ChartFunctions(robot)


# ------------------------------------------- tests (robot and amap fixtures: tests/conftest.py)
def test_reference_geometry_matches_the_collision_checker(robot):
    """The reference's own signed clearance says "free" exactly where CollisionChecker does."""
    rng = np.random.default_rng(5)
    box = robot.workspace_bounds
    X = rng.uniform(box[:, 0], box[:, 1], size=(20_000, 2))
    checker = CollisionChecker(robot)
    for mode in robot.working_modes():
        q, valid = robot.inverse(X, mode)
        rows = np.flatnonzero(valid)
        ours = signed_clearance(robot, X[rows], q[rows])
        assert np.array_equal(ours > 0, checker.collision_free(X[rows], q[rows]))


# --------------------------------------------------------------------- the paper's examples
def test_ab_crosses_the_base(robot, amap, functions):
    cert = certify_path(robot, AB, aspect_map=amap)
    assert not cert.feasible and cert.proof
    assert cert.aspect is None and cert.working_mode is None
    holding = np.flatnonzero([chart_inside(functions, c, AB[:1])[0] for c in charts_of(robot)])
    assert holding.size == 1
    for c, v in enumerate(cert.candidates):
        assert not v.feasible and v.proof and not v.violation.contact
        if c in holding:  # P meets the base at (4, 0), halfway
            assert v.violation.reason == "collision"
            assert v.violation.t == pytest.approx(0.5, abs=TOLERANCE)
            assert 0.5 - TOLERANCE <= v.violation.t_ok <= v.violation.t
            assert all("base" in pair for pair in v.violation.bodies)
            np.testing.assert_allclose(v.violation.X, [4.0, 0.0], atol=1e-8)
        else:
            assert v.violation.t == 0.0
    # A and B lie in free aspects (mirror images of each other), just not in a common one
    assert cert.aspects_at_start and cert.aspects_at_end
    assert not set(cert.aspects_at_start) & set(cert.aspects_at_end)


def test_cd_feasible_with_proof(robot, amap):
    cert = certify_path(robot, CD, aspect_map=amap)
    assert cert.feasible and cert.proof
    assert cert.det_sign == 1 and cert.working_mode in ((1, 1), (1, -1))
    chosen = cert.candidates[cert.chart_index]
    assert chosen.feasible and chosen.proof and chosen.violation is None
    assert chosen.min_det > 0 and chosen.min_clearance > 0
    aspect = amap.aspects[cert.aspect]
    assert (aspect.working_mode, aspect.det_sign) == (cert.working_mode, cert.det_sign)
    # the joint trajectory solves the loop closure and stays in the working mode
    assert cert.q.shape == cert.X.shape
    np.testing.assert_allclose(robot.constraint(cert.X, cert.q), 0.0, atol=1e-9)
    assert np.all(robot.working_mode_of(cert.X, cert.q) == np.array(cert.working_mode))
    assert np.all(np.sign(robot.det_A(cert.X, cert.q)) == cert.det_sign)
    assert cert.t[0] == 0.0 and cert.t[-1] == 1.0 and np.all(np.diff(cert.t) > 0)


def test_efg_infeasible_with_proof(robot, amap, functions):
    cert = certify_path(robot, EFG, aspect_map=amap)
    assert not cert.feasible and cert.proof and cert.aspect is None
    assert all(v.proof and not v.violation.contact for v in cert.candidates)
    # every pose lies in W_F, so each leg of the polyline is feasible on its own
    _, X = sample_path(EFG)
    assert np.logical_or.reduce([chart_inside(functions, c, X) for c in charts_of(robot)]).all()
    legs = [certify_path(robot, EFG[i:i + 2]) for i in range(2)]
    assert all(leg.feasible and leg.proof for leg in legs)
    # the chart that holds E leaves on FG, at det A = 0
    holding = [v for v in cert.candidates if v.violation.t > 0]
    assert len(holding) == 1
    v = holding[0]
    t_f = np.linalg.norm(EFG[1] - EFG[0]) / np.linalg.norm(np.diff(EFG, axis=0), axis=1).sum()
    assert v.violation.reason == "parallel_singularity" and v.violation.t > t_f
    assert abs(function_value(functions, (v.working_mode, v.det_sign), "det",
                              v.violation.X)) < 1e-6


def test_json_document(robot):
    doc = json.loads(json.dumps(certify_path(robot, EFG).to_json()))
    assert doc["proof"] is True and doc["feasible"] is False
    for entry in doc["candidates"]:
        assert entry["proof"] is True
        assert {"t", "X", "reason", "detail", "contact", "function", "t_ok"} <= set(
            entry["violation"])


# ---------------------------------------------------------- grazing between two vertices
def det_zero_point(robot, mode=(1, -1)) -> np.ndarray:
    """A pose on det A = 0 in ``mode`` between DET_SIDE_NEGATIVE and DET_SIDE_POSITIVE."""
    a, b = np.array(DET_SIDE_NEGATIVE), np.array(DET_SIDE_POSITIVE)

    def det(p):
        q, valid = robot.inverse(p[None], mode)
        assert valid[0]
        return robot.det_A(p[None], q)[0]

    assert det(a) < 0 < det(b)
    for _ in range(200):
        m = 0.5 * (a + b)
        if np.array_equal(m, a) or np.array_equal(m, b):
            break
        a, b = (m, b) if det(m) < 0 else (a, m)
    return 0.5 * (a + b)


@pytest.fixture(scope="module")
def det_tangent(robot):
    """A pose X0 on det A = 0 in (+,-), the unit tangent of that curve and its unit normal
    (towards det A > 0), from finite differences of det A."""
    X0 = det_zero_point(robot)

    def det(p):
        q, _ = robot.inverse(p[None], (1, -1))
        return robot.det_A(p[None], q)

    h = 1e-6
    gradient = np.array([det(X0 + d)[0] - det(X0 - d)[0] for d in h * np.eye(2)]) / (2 * h)
    normal = gradient / np.linalg.norm(gradient)
    return X0, np.array([-normal[1], normal[0]]), normal


@pytest.mark.parametrize("offset", [0.0, -1e-7, -1e-5, 1e-5])
def test_segment_tangent_to_det_zero(robot, functions, det_tangent, offset):
    """A segment tangent to det A = 0 (the curve bends away, so det A > 0 at both ends): moved
    by ``offset`` along the normal it touches (0), dips across (< 0) or stays clear (> 0), all in
    the middle, far from both vertices. Only the clear one is certified, with a proof; a dip is
    a proven violation located between the vertices; the touch is a contact, not certified."""
    X0, tangent, normal = det_tangent
    path = np.array([X0 - 0.3 * tangent, X0 + 0.3 * tangent]) + offset * normal
    chart = ((1, -1), 1)
    assert chart_inside(functions, chart, path, collisions=False).all()
    v = verdict(certify_path(robot, path, collisions=False), chart)
    if offset > 0:
        assert v.feasible and v.proof
        return
    assert not v.feasible
    assert v.violation.reason == "parallel_singularity"
    assert 0.45 < v.violation.t < 0.55
    if offset == 0.0:
        return  # a touch: a contact, or a proof if a pose with det A <= 0 turned up
    assert v.proof and not v.violation.contact
    assert function_value(functions, chart, "det", v.violation.X) <= 0
    assert v.violation.t - v.violation.t_ok <= TOLERANCE * 1.001
    # just before the violation the chart still holds, in floating point too
    _, before = sample_path(np.array([path[0], path[0] + v.violation.t_ok * (path[1] - path[0])]))
    assert chart_inside(functions, chart, before, collisions=False).all()


@pytest.mark.parametrize("y, feasible", [(2.0, False), (2.0 - 1e-9, False), (2.0 + 1e-9, True)])
def test_segment_touching_a_reach_boundary_in_the_middle(y, feasible):
    """A five-bar with L1 = 7, L2 = 5 cannot bring P within 2 of A1; the segment y = 2 from
    x = -0.6 to 0.6 has both ends well outside that circle (reach margin 0.36) and touches it
    at (0, 2), its middle. Touching is not certified; 1e-9 inside is a proven violation; 1e-9
    outside is proven feasible."""
    robot = FiveBar(L0=8, L1=7, L2=5, L3=7, L4=5)
    chart = ((1, -1), -1)
    cert = certify_path(robot, np.array([(-0.6, y), (0.6, y)]), charts=[chart],
                        collisions=False)
    v = cert.candidates[0]
    assert v.feasible is feasible and cert.proof is (feasible or y < 2.0)
    if not feasible:
        assert v.violation.reason in ("unreachable", "serial_singularity")
        assert v.violation.t == pytest.approx(0.5, abs=1e-3)


def test_thin_collision_strip_between_two_distant_vertices(robot, functions):
    """A post of radius 0.03 where leg 1's proximal link passes halfway along CD: the link sweeps
    across it in a short stretch of the 6.3-long segment, which certification finds and proves.
    """
    plain = certify_path(robot, CD)
    chart = (plain.working_mode, plain.det_sign)
    middle = 0.5 * (CD[0] + CD[1])
    q, _ = robot.inverse(middle[None], chart[0])
    link = next(b for b in robot.bodies(middle[None], q) if b.name == "leg1.proximal")
    center = link.array()[0].mean(axis=0)
    post = FiveBar(obstacles=(Obstacle("circle", center=tuple(center), radius=0.03,
                                       name="post"),))
    post_functions = ChartFunctions(post)
    assert chart_inside(post_functions, chart, CD).all()  # both vertices are clear
    cert = certify_path(post, CD, charts=[chart])
    v = cert.candidates[0]
    assert not v.feasible and v.proof and not v.violation.contact
    assert v.violation.reason == "collision"
    assert v.violation.bodies == (("leg1.proximal", "post"),)
    assert 0.3 < v.violation.t < 0.5
    assert function_value(post_functions, chart, v.violation.function, v.violation.X) <= 0
    _, before = sample_path(np.array([CD[0], CD[0] + v.violation.t_ok * (CD[1] - CD[0])]))
    assert chart_inside(post_functions, chart, before).all()


# ---------------------------------------------------------------------- singular end points
def test_path_starting_on_det_zero(robot):
    point = det_zero_point(robot)
    cert = certify_path(robot, np.array([point, DET_SIDE_NEGATIVE]))
    for sign in (1, -1):
        v = verdict(cert, ((1, -1), sign))
        assert not v.feasible
        assert v.violation.t <= EPS_T
        assert v.violation.reason == "parallel_singularity"
    # det A > 0 is left at once, provably; det A < 0 holds after the start, which is a contact
    assert verdict(cert, ((1, -1), 1)).proof
    assert verdict(cert, ((1, -1), -1)).violation.contact


def test_path_ending_on_det_zero(robot):
    cert = certify_path(robot, np.array([DET_SIDE_NEGATIVE, det_zero_point(robot)]))
    v = verdict(cert, ((1, -1), -1))  # holds the start and the whole way up to the end point
    assert not v.feasible
    assert v.violation.t >= 1 - EPS_T
    assert v.violation.reason == "parallel_singularity"
    assert verdict(cert, ((1, -1), 1)).violation.t == 0.0


def test_path_starting_on_the_reach_boundary(robot):
    assert np.linalg.norm(np.subtract(REACH_POINT, robot.base_points[1])) == 10.0
    cert = certify_path(robot, np.array([REACH_POINT, REACH_INSIDE]))
    assert not cert.feasible and cert.proof
    for v in cert.candidates:
        assert v.violation.t == 0.0 and v.proof
        assert v.violation.reason in ("unreachable", "serial_singularity", "collision")


def test_path_ending_on_the_reach_boundary(robot, functions):
    path = np.array([REACH_INSIDE, REACH_POINT])
    holding = [c for c in charts_of(robot) if chart_inside(functions, c, path[:1])[0]]
    assert holding
    cert = certify_path(robot, path)
    assert not cert.feasible
    for chart in holding:
        v = verdict(cert, chart)
        assert v.violation.t >= 1 - EPS_T
        assert v.violation.reason in ("unreachable", "serial_singularity")


# ---------------------------------------------------------------------- tangential contact
@pytest.fixture(scope="module")
def disk_robot():
    return FiveBar(obstacles=(Obstacle("circle", center=DISK_CENTER, radius=DISK_RADIUS,
                                       name="disk"),))


def test_tangent_setup_is_clean(robot, disk_robot):
    """Without the disk TANGENT_CHART holds the path; with it no link comes near the disk away
    from the tangency point."""
    assert verdict(certify_path(robot, np.array(TANGENT_PATH)), TANGENT_CHART).feasible
    xs = np.linspace(2.0, 4.0, 4001)
    X = np.column_stack([xs, np.full_like(xs, 7.0)])
    q, valid = disk_robot.inverse(X, TANGENT_CHART[0])
    assert valid.all()
    report = CollisionChecker(disk_robot).check(X, q)
    disk = [i for i, pair in enumerate(report.pairs) if pair[1] == "disk"]
    away = np.abs(xs - DISK_CENTER[0]) > 0.05
    assert report.clearance[away][:, disk].min() > 1e-3
    assert report.clearance[~away][:, disk].min() <= 1e-12  # the touch itself


@pytest.mark.parametrize("start_x, t_touch", [(2.0, 0.5), (2.4, 0.3)])
def test_tangential_touch_is_a_collision(disk_robot, start_x, t_touch):
    path = np.array([[start_x, 7.0], [start_x + 2.0, 7.0]])
    v = verdict(certify_path(disk_robot, path), TANGENT_CHART)
    assert not v.feasible
    assert v.violation.reason == "collision"
    assert v.violation.t == pytest.approx(t_touch, abs=1e-3)
    # P touches the disk, and with it the ends of the distal links
    assert {a for a, _ in v.violation.bodies} <= {"platform", "leg1.distal", "leg2.distal"}
    assert {b for _, b in v.violation.bodies} == {"disk"}
    np.testing.assert_allclose(v.violation.X, [3.0, 7.0], atol=2e-3)


@pytest.mark.parametrize("depth", [1e-2, 1e-4, 1e-6, 1e-9])
def test_shallow_dip_between_vertices_is_proven(disk_robot, depth):
    """The path y = 7 + depth enters the disk for |x - 3| < w = sqrt(r^2 - (r - depth)^2)
    (w = 1e-3 for depth 1e-6, 3e-5 for 1e-9), between two vertices 2 apart."""
    x0, y = 2.013, 7.0 + depth
    cert = certify_path(disk_robot, np.array([[x0, y], [x0 + 2.0, y]]))
    v = verdict(cert, TANGENT_CHART)
    assert not v.feasible and v.proof and not v.violation.contact
    assert v.violation.reason == "collision"
    half = np.sqrt(DISK_RADIUS**2 - (DISK_RADIUS - depth) ** 2)
    assert v.violation.t == pytest.approx((DISK_CENTER[0] - half - x0) / 2.0, abs=2e-9)


def test_out_of_rounds_is_a_contact_not_a_verdict(disk_robot):
    """With a single round of enclosures a dip 6e-5 wide (too narrow for the floating-point
    probes that place the first pieces) cannot be located: the chart is not certified, the
    undecided stretch is a contact, and nothing is claimed as proven."""
    x0, y = 2.013, 7.0 + 1e-9
    cert = certify_path(disk_robot, np.array([[x0, y], [x0 + 2.0, y]]), max_rounds=1)
    v = verdict(cert, TANGENT_CHART)
    assert not v.feasible and not v.proof and v.violation.contact
    assert not cert.proof
    assert v.violation.t <= (DISK_CENTER[0] - x0) / 2.0


@pytest.mark.parametrize("gap", [1e-3, 1e-6])
def test_near_miss_is_proven_feasible(disk_robot, gap):
    y = 7.0 - gap
    cert = certify_path(disk_robot, np.array([[2.0, y], [4.0, y]]))
    v = verdict(cert, TANGENT_CHART)
    assert v.feasible and v.proof
    assert v.min_clearance == pytest.approx(gap, rel=1e-6)


# ---------------------------------------------------------------- random paths, two oracles
@pytest.mark.slow
def test_random_paths_agree_with_an_independent_reference(robot):
    """On random paths of 2-4 vertices, per chart: proven feasible => every one of 2001 samples
    is inside by the reference geometry (inverse kinematics, det A, segment crossings); a proven
    violation => the reference has the pose outside (or within 1e-9 of a boundary) and the
    samples before t_ok inside; and where the reference margin along the samples is far from 0,
    the verdicts agree."""
    rng = np.random.default_rng(2024)
    box = robot.workspace_bounds
    charts = charts_of(robot)
    agreed = feasible_count = proven_violations = 0
    for _ in range(40):
        start = rng.uniform(box[:, 0], box[:, 1])
        steps = rng.normal(scale=1.5, size=(int(rng.integers(1, 4)), 2))
        path = np.clip(np.vstack([start, start + np.cumsum(steps, axis=0)]), box[:, 0],
                       box[:, 1])
        cert = certify_path(robot, path)
        t, X = sample_path(path)
        inside, margin = reference(robot, X)
        clear = np.where(inside.all(axis=1), margin.min(axis=1), -margin.min(axis=1))
        for c, v in enumerate(cert.candidates):
            where = (path.tolist(), charts[c], v.describe())
            if v.feasible:
                assert inside[c].all(), where
                feasible_count += 1
            elif not v.violation.contact:
                proven_violations += 1
                _, at = reference(robot, v.violation.X[None])
                assert at[c, 0] <= 1e-9, where
                assert inside[c, t < v.violation.t_ok].all(), where
            if clear[c] > 1e-3:
                assert v.feasible == inside[c].all(), where
                agreed += 1
    print(f"random paths: {feasible_count} proven feasible, {proven_violations} proven "
          f"violations, {agreed} verdicts compared")
    assert feasible_count >= 10 and proven_violations >= 100 and agreed >= 200


@pytest.mark.slow
@settings(max_examples=30, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_proofs_hold_at_dense_samples(robot, functions, data):
    """For random short paths (hypothesis): a chart proven to hold the path has every one of 2001
    samples satisfying the floating-point predicate, a proven violation's pose fails it in the
    function named, and the samples before t_ok satisfy it."""
    box = robot.workspace_bounds
    count = data.draw(st.integers(2, 3))
    coordinate = [st.floats(float(lo), float(hi)) for lo, hi in box]
    start = np.array([data.draw(c) for c in coordinate])
    steps = np.array([[data.draw(st.floats(-2.0, 2.0)) for _ in range(2)]
                      for _ in range(count - 1)])
    path = np.clip(np.vstack([start, start + np.cumsum(steps, axis=0)]), box[:, 0], box[:, 1])
    cert = certify_path(robot, path)
    t, X = sample_path(path)
    for v in cert.candidates:
        chart = (v.working_mode, v.det_sign)
        if v.feasible:
            assert chart_inside(functions, chart, X).all()
        elif not v.violation.contact:
            # NaN (undefined in floating point) fails the predicate too
            value = function_value(functions, chart, v.violation.function, v.violation.X)
            assert not value > 0
            assert chart_inside(functions, chart, X[t < v.violation.t_ok]).all()


# ---------------------------------------------------------------------- periodic coordinates
def test_unwrap_takes_the_short_way():
    rpr3 = load_robot("rpr3")
    deg = np.pi / 180
    path = np.array([[28.0, 15.0, 179 * deg], [28.0, 15.0, -179 * deg],
                     [28.0, 15.0, 170 * deg], [28.0, 15.0, 10 * deg]])
    out = unwrap_path(rpr3, path)
    np.testing.assert_allclose(out[:, 2] / deg, [179, 181, 170, 10], atol=1e-9)
    np.testing.assert_array_equal(out[:, :2], path[:, :2])
    assert np.all(np.abs(np.diff(out[:, 2])) <= np.pi)
    five = load_robot("fivebar")  # no periodic coordinate: unchanged
    np.testing.assert_array_equal(unwrap_path(five, CD * 100), CD * 100)


def test_rpr3_turn_through_pi_is_the_short_way():
    rpr3 = load_robot("rpr3")
    if type(rpr3).chart_terms is ParallelManipulator.chart_terms:
        pytest.skip("RPR3 gives no chart_terms yet (being written): its paths cannot be "
                    "certified")
    deg = np.pi / 180
    path = np.array([[28.0, 15.0, 179 * deg], [28.0, 15.0, -179 * deg]])
    cert = certify_path(rpr3, path, collisions=False)
    assert cert.path_length == pytest.approx(2 * deg, rel=1e-9)
    assert cert.feasible and cert.proof
    assert np.all(np.diff(cert.X[:, 2]) > 0)
    assert cert.X[-1, 2] == pytest.approx(181 * deg, rel=1e-12)


# ---------------------------------------------------------------------------- input handling
def test_one_point_path(robot, amap, functions):
    C = CD[:1]
    cert = certify_path(robot, C, aspect_map=amap)
    assert cert.feasible and cert.proof and cert.path_length == 0.0
    assert cert.aspect == amap.aspect_ids(C)[0][0]
    assert [v.feasible for v in cert.candidates] == [
        bool(chart_inside(functions, c, C)[0]) for c in charts_of(robot)]
    outside = certify_path(robot, np.array([[13.9, 9.9]]))  # no leg reaches the box corner
    assert not outside.feasible and outside.proof
    assert all(v.violation.t == 0.0 for v in outside.candidates)
    single = certify_path(robot, CD[0])  # a bare (2,) pose is one point
    assert [v.feasible for v in single.candidates] == [v.feasible for v in cert.candidates]


def test_repeated_points(robot):
    plain = certify_path(robot, CD)
    repeated = certify_path(robot, np.array([CD[0], CD[0], CD[1], CD[1], CD[1]]))
    assert [v.feasible for v in repeated.candidates] == [v.feasible for v in plain.candidates]
    assert repeated.chart_index == plain.chart_index and repeated.proof
    assert repeated.path_length == pytest.approx(plain.path_length)
    still = certify_path(robot, np.array([CD[0], CD[0]]))
    assert still.feasible and still.path_length == 0.0
    assert not certify_path(robot, np.array([AB[0], AB[0], AB[1]])).feasible


def test_many_vertices_agree_with_few(robot):
    """CD given as 5,000 vertices on the same segment gets the same verdicts as CD itself."""
    dense = CD[0] + np.linspace(0, 1, 5000)[:, None] * (CD[1] - CD[0])
    a, b = certify_path(robot, CD), certify_path(robot, dense)
    assert [v.feasible for v in a.candidates] == [v.feasible for v in b.candidates]
    assert b.proof and len(b.t) >= 5000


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
    for options in ({"max_step": 0.0}, {"max_step": np.nan}, {"tolerance": 0.5},
                    {"tolerance": 0.0}, {"max_rounds": 0}, {"charts": [((1, 0), 1)]},
                    {"charts": [((1, 1), 0)]}):
        with pytest.raises(InputError):
            certify_path(robot, CD, **options)


# ------------------------------------------------------------------------------------- CLI
def run_cli(*args: str, cwd=None, input=None) -> subprocess.CompletedProcess:
    return run_in_process("certify", "fivebar", *args, cwd=cwd, input=input)


def check_design_document(doc: dict) -> None:
    assert {"feasible", "proof", "aspect", "working_mode", "det_sign", "candidates"} <= set(doc)
    assert isinstance(doc["feasible"], bool) and isinstance(doc["proof"], bool)
    assert len(doc["candidates"]) == 8
    for entry in doc["candidates"]:
        assert {"working_mode", "det_sign", "feasible", "violation", "proof"} <= set(entry)
        assert entry["det_sign"] in (1, -1)
        if entry["feasible"]:
            assert entry["violation"] is None
        else:
            violation = entry["violation"]
            assert {"t", "X", "reason", "detail", "contact"} <= set(violation)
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


def points_text(points) -> str:
    return " ".join(f"{float(x)!r},{float(y)!r}" for x, y in points)


def test_cli_feasible_json():
    result = run_cli("--path", points_text(CD), "--json", "-")
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)
    check_design_document(doc)
    assert doc["feasible"] and doc["proof"] and doc["aspect"] is None  # no --aspects map
    assert doc["det_sign"] == 1


def test_cli_infeasible_json_and_path_file(tmp_path):
    csv = tmp_path / "ab.csv"
    csv.write_text("x,y\n# the paper's AB\n4,0.5\n4,-0.5\n")
    result = run_cli("--path-file", str(csv), "--json", "-")
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)
    check_design_document(doc)
    assert not doc["feasible"] and doc["proof"]
    assert "collision" in {e["violation"]["reason"] for e in doc["candidates"]}
    same = json.loads(run_cli("--path", points_text(AB), "--json", "-").stdout)
    assert same["candidates"] == doc["candidates"]


def test_cli_names_the_aspect_with_a_map(tmp_path):
    robot = load_robot("fivebar")
    amap = free_aspects(robot, depth=8, joint_space=False)
    amap.save(tmp_path / "map.npz")
    result = run_cli("--path", points_text(CD), "--aspects", str(tmp_path / "map.npz"),
                     "--json", "-")
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)
    check_design_document(doc)
    assert doc["aspect"] == amap.aspect_ids(CD[:1])[0][0]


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


# ------------------------------------------------ issue 27.11: the screen and the JSON agree
def _certify_cli(argv, tmp_path, capsys):
    from moveplan.cli import main

    out = tmp_path / "answer.json"
    assert main(["certify", "fivebar", *argv, "--json", str(out)]) == 0
    return capsys.readouterr().out, json.loads(out.read_text())


def test_no_body_pair_checked_reads_the_same_on_screen_and_in_json(tmp_path, capsys):
    """'min clearance inf' on screen was null in JSON: both now say no pair was checked."""
    screen, document = _certify_cli(["--path", "4,6 10,4", "--ignore-collisions"], tmp_path,
                                    capsys)
    assert "inf" not in screen and screen.count("no body pair checked") == sum(
        c["feasible"] for c in document["candidates"]) > 0
    assert document["margins"]["min_clearance"] is None
    assert all(c["min_clearance"] is None for c in document["candidates"])
    screen, document = _certify_cli(["--path", "4,6 10,4"], tmp_path, capsys)
    clearance = document["margins"]["min_clearance"]
    assert clearance > 0 and "no body pair checked" not in screen
    from moveplan.core.fmt import number

    assert f"min clearance {number(clearance)}" in screen


def test_the_trajectory_key_is_kept_when_no_chart_holds_the_path(tmp_path, capsys):
    """--trajectory vanished from the JSON of an infeasible path."""
    _, infeasible = _certify_cli(["--path", " ".join(f"{x},{y}" for x, y in EFG),
                                  "--trajectory"], tmp_path, capsys)
    assert infeasible["feasible"] is False
    assert "trajectory" in infeasible and infeasible["trajectory"] is None
    assert "no chart holds the whole path" in infeasible["trajectory_reason"]
    _, feasible = _certify_cli(["--path", "4,6 10,4", "--trajectory"], tmp_path, capsys)
    trajectory = feasible["trajectory"]
    assert feasible["trajectory_reason"] is None
    assert len(trajectory["t"]) == len(trajectory["X"]) == len(trajectory["q"]) > 2
    _, plain = _certify_cli(["--path", "4,6 10,4"], tmp_path, capsys)
    assert "trajectory" not in plain and "trajectory_reason" not in plain
