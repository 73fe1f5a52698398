"""Tests of moveplan.geometry.collision: verdicts against shapely, kernels against brute force, and
the numpy backend against the python-fcl backend.

Tolerances:

- ``TANGENCY = 1e-9``: a pair whose exact (shapely) distance is within this of the contact
  threshold (sum of the radii) is a tangency and is not compared; bodies are closed sets, so at a
  tangency the answer depends on rounding. For zero radii a crossing is also a near-tangency when
  a vertex of one body is within TANGENCY of the other's outline (T-junctions, grazing ends).
- shapely buffers a disk by a polygon with ``QUAD_SEGS`` segments per quarter circle, inscribed
  in the true disk: its boundary is inside by at most r (1 - cos(pi / (4 QUAD_SEGS))), which is
  added to the tangency band (``buffer_error``).
- ``EXACT_REL = 1e-9``: segment_distance against exact references, relative (plus an absolute
  ``EXACT_ABS = 1e-12`` for distances near 0).
- the sampled brute force with M points per segment overestimates the distance by at most half
  the sample spacing of each segment (distance is 1-Lipschitz), and never underestimates it.
- ``FCL_BAND = 1e-6``: fcl's GJK/EPA solvers and its 1e-12 stand-in radius for radius-0 bodies
  are not exact, so pairs within this clearance of contact are not compared between backends.
"""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from moveplan.geometry.collision import (
    CollisionChecker,
    FCLCollisionChecker,
    points_in_polygon,
    segment_distance,
    segments_intersect_2d,
)
from moveplan.geometry.pose import configurations_at
from moveplan.robots import FiveBar, Obstacle

TANGENCY = 1e-9
QUAD_SEGS = 32
EXACT_REL = 1e-9
EXACT_ABS = 1e-12
FCL_BAND = 1e-6
HYP = settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow])

PILLAR = Obstacle("circle", center=(2.0, 5.0), radius=1.5, name="pillar")
# a non-convex (L-shaped) polygon obstacle
WALL = Obstacle("polygon", points=((6.0, 3.0), (10.0, 3.0), (10.0, 7.0), (9.0, 7.0), (9.0, 4.0),
                                   (6.0, 4.0)), name="wall")
# below the base, so that it is hit by links that swing down; slanted edges, so that the
# bounding box of an edge is not the edge
BLOCK = Obstacle("polygon", points=((1.0, -6.0), (5.0, -7.0), (6.0, -3.0), (2.0, -2.5)),
                 name="block")

NO_JOINT_PAIRS = {
    ("base", "leg1.distal"), ("base", "leg2.distal"), ("base", "platform"),
    ("leg1.proximal", "leg2.proximal"), ("leg1.proximal", "leg2.distal"),
    ("leg1.proximal", "platform"), ("leg1.distal", "leg2.proximal"),
    ("leg2.proximal", "platform"),
}
BODY_JOINTS = {"base": {"A1", "A2"}, "leg1.proximal": {"A1", "B1"}, "leg1.distal": {"B1", "P"},
               "leg2.proximal": {"A2", "B2"}, "leg2.distal": {"B2", "P"}, "platform": {"P"}}


def buffer_error(radius: float) -> float:
    return radius * (1 - np.cos(np.pi / (4 * QUAD_SEGS)))


def random_configurations(robot: FiveBar, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """About n valid configurations: half from inverse kinematics of random poses in random
    working modes, half from direct kinematics of random joints in random assembly modes."""
    rng = np.random.default_rng(seed)
    b = robot.workspace_bounds
    X = rng.uniform(b[:, 0], b[:, 1], size=(n, 2))
    q = np.full_like(X, np.nan)
    pick = rng.integers(0, 4, n)
    for k, mode in enumerate(robot.working_modes()):
        q_mode, _ = robot.inverse(X, mode)
        q[pick == k] = q_mode[pick == k]
    keep = np.isfinite(q).all(axis=1)
    X1, q1 = X[keep][: n // 2], q[keep][: n // 2]
    q2 = rng.uniform(-np.pi, np.pi, size=(2 * n, 2))
    poses, valid = robot.direct(q2)
    assembly = rng.integers(0, 2, len(q2))
    X2 = poses[np.arange(len(q2)), assembly]
    keep = valid[np.arange(len(q2)), assembly]
    X2, q2 = X2[keep][: n - len(X1)], q2[keep][: n - len(X1)]
    return np.vstack([X1, X2]), np.vstack([q1, q2])


def shapely_bodies(robot: FiveBar, X: np.ndarray, q: np.ndarray) -> dict:
    """name -> (geometries (N,), radius), built from the docs/design.md conventions (not
    robot.bodies)."""
    n = len(X)
    a1 = np.zeros((n, 2))
    a2 = np.tile([robot.L0, 0.0], (n, 1))
    b1 = robot.L1 * np.column_stack([np.cos(q[:, 0]), np.sin(q[:, 0])])
    b2 = a2 + robot.L3 * np.column_stack([np.cos(q[:, 1]), np.sin(q[:, 1])])

    def lines(p, r):
        return shapely.linestrings(np.stack([p, r], axis=1))

    r = robot.link_radius
    return {
        "base": (lines(a1, a2), 0.0),
        "leg1.proximal": (lines(a1, b1), r),
        "leg1.distal": (lines(b1, X), r),
        "leg2.proximal": (lines(a2, b2), r),
        "leg2.distal": (lines(b2, X), r),
        "platform": (shapely.points(X), robot.platform_radius),
    }


def shapely_obstacles(robot: FiveBar) -> dict:
    out = {}
    for o in robot.obstacles:
        if o.kind == "circle":
            out[o.name] = (shapely.Point(o.center), o.radius)
        else:
            out[o.name] = (shapely.Polygon(o.points), 0.0)
    return out


def outline(geometry):
    """The boundary curve of a polygon; lines and points are their own outline."""
    return np.where(shapely.get_type_id(geometry) == 3, shapely.boundary(geometry), geometry)


def shapely_verdicts(robot: FiveBar, X, q, pairs):
    """(expected collision (N, P), comparable (N, P)) from shapely ``intersects``."""
    shapes = shapely_bodies(robot, X, q) | shapely_obstacles(robot)
    expected = np.zeros((len(X), len(pairs)), dtype=bool)
    comparable = np.zeros_like(expected)
    for p, (name_a, name_b) in enumerate(pairs):
        (ga, ra), (gb, rb) = shapes[name_a], shapes[name_b]
        ga, gb = np.broadcast_arrays(np.asarray(ga, dtype=object), np.asarray(gb, dtype=object))
        threshold = ra + rb
        distance = shapely.distance(ga, gb)
        fat_a = shapely.buffer(ga, ra, quad_segs=QUAD_SEGS) if ra > 0 else ga
        fat_b = shapely.buffer(gb, rb, quad_segs=QUAD_SEGS) if rb > 0 else gb
        expected[:, p] = shapely.intersects(fat_a, fat_b)
        band = TANGENCY + buffer_error(ra) + buffer_error(rb)
        near = np.abs(distance - threshold) <= band
        if threshold == 0:  # then distance 0 is a crossing, unless a vertex grazes the other
            near &= distance > 0
            grazing = np.minimum(
                shapely.distance(shapely.extract_unique_points(ga), outline(gb)),
                shapely.distance(shapely.extract_unique_points(gb), outline(ga)))
            near |= (distance == 0) & (grazing <= TANGENCY)
        comparable[:, p] = ~near
    return expected, comparable


# ---------------------------------------------------------------------------- the pair list
def test_the_preset_checks_exactly_the_pairs_that_share_no_joint():
    pairs = CollisionChecker(FiveBar.preset()).pairs
    assert len(pairs) == 8 and set(pairs) == NO_JOINT_PAIRS
    # by construction: every pair of bodies sharing no joint, nothing else
    names = list(BODY_JOINTS)
    derived = {(a, b) for i, a in enumerate(names) for b in names[i + 1:]
               if not BODY_JOINTS[a] & BODY_JOINTS[b]}
    assert derived == NO_JOINT_PAIRS
    robot = FiveBar(obstacles=(PILLAR, WALL))
    pairs = CollisionChecker(robot).pairs
    # the base is fixed: part of the environment, so it is not checked against obstacles
    obstacle_pairs = {(body, o) for body in BODY_JOINTS if body != "base"
                      for o in ("pillar", "wall")}
    assert set(pairs) == NO_JOINT_PAIRS | obstacle_pairs and len(pairs) == 8 + 10


def test_bodies_match_the_design_conventions():
    robot = FiveBar(link_radius=0.2, platform_radius=0.4)
    X = np.array([[4.0, 6.0]])
    q, _ = robot.inverse(X, (1, -1))
    bodies = {b.name: b for b in robot.bodies(X, q)}
    assert set(bodies) == set(BODY_JOINTS)
    for name, joints in BODY_JOINTS.items():
        assert bodies[name].joints == joints
    assert bodies["base"].radius == 0.0 and bodies["platform"].radius == 0.4
    assert bodies["leg2.distal"].radius == 0.2 and bodies["platform"].kind == "point"
    np.testing.assert_allclose(bodies["platform"].vertices[0, 0], X[0])


# --------------------------------------------------------------------- shapely agreement
SCENARIOS = {
    "preset": FiveBar(),
    "radii": FiveBar(link_radius=0.3, platform_radius=0.6),
    "obstacles": FiveBar(obstacles=(PILLAR, WALL, BLOCK)),
    "radii+obstacles": FiveBar(link_radius=0.3, platform_radius=0.6,
                               obstacles=(PILLAR, WALL, BLOCK)),
}


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_verdicts_agree_with_shapely(name):
    robot = SCENARIOS[name]
    X, q = random_configurations(robot, 2500, seed=sorted(SCENARIOS).index(name))
    assert len(X) == 2500
    checker = CollisionChecker(robot)
    report = checker.check(X, q)
    pairs = checker.pairs
    assert report.pairs == pairs and report.clearance.shape == (len(X), len(pairs))
    expected, comparable = shapely_verdicts(robot, X, q, pairs)
    assert comparable.mean() > 0.99  # tangencies are rare; the test compares almost all
    got = report.colliding
    bad = np.argwhere(comparable & (got != expected))
    assert len(bad) == 0, [(pairs[p], X[i].tolist(), q[i].tolist()) for i, p in bad[:5]]
    # and the per-configuration verdict, from the report and from the fast path
    rows = comparable.all(axis=1)
    assert np.array_equal(report.collision_free[rows], ~expected[rows].any(axis=1))
    fast = checker.collision_free(X, q)
    assert np.array_equal(fast[rows], ~expected[rows].any(axis=1))
    # the comparison is not vacuous: both verdicts are common
    assert 0.05 < expected[rows].any(axis=1).mean() < 0.95
    assert expected.sum(axis=0).min() >= 0  # (some pairs, e.g. base/platform, rarely meet)
    assert np.count_nonzero(expected.any(axis=0)) >= len(pairs) // 2


# ------------------------------------------------------------------------- hand-built cases
def colliding(robot, X, q) -> list[set]:
    report = CollisionChecker(robot).check(np.atleast_2d(X), np.atleast_2d(q))
    return [set(report.colliding_pairs(i)) for i in range(len(report.clearance))]


def pose_with(robot, X, want):
    """The configuration at X whose elbows satisfy ``want(B1, B2)``."""
    for c in configurations_at(robot, X):
        b = robot.elbows(c.q[None])[0]
        if want(b[0], b[1]):
            return c
    raise AssertionError("no such configuration")


def test_platform_just_below_the_base_with_an_elbow_above_hits_the_base():
    robot = FiveBar()
    c = pose_with(robot, [4.0, -0.01], lambda b1, b2: b1[1] > 0 and b2[1] < 0)
    assert ("base", "leg1.distal") in c.collisions
    assert not c.collision_free
    assert "base" in {name for pair in c.collisions for name in pair}


def test_platform_crossing_the_base():
    # Both elbows above, P moving down through the base: free above, colliding on and below.
    robot = FiveBar()
    for y in [0.5, 0.01, 1e-6]:
        c = pose_with(robot, [4.0, y], lambda b1, b2: b1[1] > 0 and b2[1] > 0)
        assert c.collision_free, (y, c.collisions)
    on = pose_with(robot, [4.0, 0.0], lambda b1, b2: b1[1] > 0 and b2[1] > 0)
    assert ("base", "platform") in on.collisions  # closed sets: P on the base collides
    for y in [-1e-6, -0.01, -0.5]:
        c = pose_with(robot, [4.0, y], lambda b1, b2: b1[1] > 0 and b2[1] > 0)
        assert {("base", "leg1.distal"), ("base", "leg2.distal")} <= set(c.collisions), y


def test_two_links_crossing():
    # theta1 = 20 deg and theta2 = 150 deg: A1B1 and A2B2 cross at about (4.9, 1.8).
    robot = FiveBar()
    q = np.radians([[20.0, 150.0]])
    poses, valid = robot.direct(q)
    assert valid.all()
    for k in range(2):
        assert ("leg1.proximal", "leg2.proximal") in colliding(robot, poses[0, k], q[0])[0]
    # with P above (assembly mode 2) that is the only collision
    assert colliding(robot, poses[0, 1], q[0]) == [{("leg1.proximal", "leg2.proximal")}]
    # leg 2 turned to 60 deg: the proximal links no longer cross, and nothing collides
    q = np.radians([[20.0, 60.0]])
    poses, valid = robot.direct(q)
    assert valid.all()
    assert colliding(robot, poses[0, 0], q[0]) == [set()]


def test_links_touching_only_at_their_own_joints_do_not_collide():
    robot = FiveBar()
    X = np.array([4.0, 6.0])
    c = pose_with(robot, X, lambda b1, b2: b1[0] < 4)  # the (+, +) configuration
    assert c.collision_free
    # ... although the bodies do touch: at A1, B1, P, B2, A2
    shapes = shapely_bodies(robot, X[None], c.q[None])
    for a, b in [("base", "leg1.proximal"), ("leg1.proximal", "leg1.distal"),
                 ("leg1.distal", "leg2.distal"), ("leg2.distal", "leg2.proximal"),
                 ("leg2.proximal", "base"), ("platform", "leg1.distal")]:
        assert shapely.distance(shapes[a][0][0], shapes[b][0][0]) == 0
    # a proximal link nearly along the base meets it only at A1: no collision either
    q = np.array([[1e-3, np.radians(90.0)]])
    poses, valid = robot.direct(q)
    assert valid.all() and poses[0, 0, 1] > 0  # assembly mode 1: P = (3.06, 5.80)
    assert colliding(robot, poses[0, 0], q[0]) == [set()]
    assert shapely.distance(shapely.LineString([(0, 0), robot.elbows(q)[0, 0]]),
                            shapely.LineString([(0, 0), (8, 0)])) == 0


def test_tangent_platform_disk_collides_with_an_obstacle():
    # P = (4, 6), platform radius 0.5: a circle of radius 1 centred at (5.5, 6) is tangent.
    X = np.array([[4.0, 6.0]])
    for kind, obstacle in [
        ("circle", Obstacle("circle", center=(5.5, 6.0), radius=1.0, name="pin")),
        ("polygon", Obstacle("polygon", points=((4.5, 5.0), (5.5, 5.0), (5.5, 7.0), (4.5, 7.0)),
                             name="pin")),
    ]:
        robot = FiveBar(platform_radius=0.5, obstacles=(obstacle,))
        q, _ = robot.inverse(X, (1, 1))
        assert ("platform", "pin") in colliding(robot, X, q)[0], kind
        # moved 1e-6 away it no longer touches
        if kind == "circle":
            apart = Obstacle("circle", center=(5.5 + 1e-6, 6.0), radius=1.0, name="pin")
        else:
            apart = Obstacle("polygon", points=tuple((x + 1e-6, y) for x, y in obstacle.points),
                             name="pin")
        robot = FiveBar(platform_radius=0.5, obstacles=(apart,))
        assert ("platform", "pin") not in colliding(robot, X, q)[0], kind


def test_a_point_inside_the_bounding_box_of_a_slanted_edge_does_not_touch_it():
    # P = (10.5, 3.5) lies outside the triangle, inside the bounding box of its edge (12,4)-(10,2)
    robot = FiveBar(obstacles=(Obstacle("polygon", points=((10, 2), (12, 2), (12, 4)),
                                        name="tri"),))
    X = np.array([[10.5, 3.5]])
    checker = CollisionChecker(robot)
    for mode in [(1, 1), (-1, 1)]:
        q, _ = robot.inverse(X, mode)
        assert checker.check(X, q).colliding_pairs(0) == []
        assert checker.collision_free(X, q)[0]
    assert not segments_intersect_2d(np.array([10.5, 3.5]), np.array([10.5, 3.5]),
                                     np.array([12.0, 4.0]), np.array([10.0, 2.0]))


def test_invalid_configurations_are_not_collision_free():
    far = Obstacle("circle", center=(12.0, -8.0), radius=0.5, name="far")
    robot = FiveBar(obstacles=(far,))
    X = np.array([[4.0, 6.0], [np.nan, 6.0], [4.0, 6.0], [4.0, 6.0]])
    q0, _ = robot.inverse(X[:1], (1, 1))
    q = np.vstack([q0, q0, [np.nan, q0[0, 1]], [np.inf, 0.0]])
    with np.errstate(invalid="ignore"):  # cos/sin of inf
        report = CollisionChecker(robot).check(X, q)
        fast = CollisionChecker(robot).collision_free(X, q)
        hits = FCLCollisionChecker(robot).check(X, q)
    assert fast.tolist() == [True, False, False, False]
    assert report.collision_free.tolist() == [True, False, False, False]
    assert report.valid.tolist() == [True, False, False, False]
    assert report.colliding[1:].all() and np.isnan(report.clearance[1:3]).all()
    assert not hits[0].any() and hits[1:].all()


# --------------------------------------------------------------------------------- kernels
def exact_segment_distance(p1, q1, p2, q2) -> float:
    """An independent reference: the closest pair has an endpoint, or is interior to both (then
    it solves the 2 x 2 normal equations); in 2-D a proper crossing gives 0 (via shapely)."""
    p1, q1, p2, q2 = (np.asarray(v, dtype=float) for v in (p1, q1, p2, q2))
    if len(p1) == 2:
        a = shapely.LineString([p1, q1]) if np.any(p1 != q1) else shapely.Point(p1)
        b = shapely.LineString([p2, q2]) if np.any(p2 != q2) else shapely.Point(p2)
        with np.errstate(invalid="ignore"):  # GEOS on segments of length ~1e-180
            distance = float(shapely.distance(a, b))
        assert np.isfinite(distance)
        return distance

    def to_segment(point, start, end):
        d = end - start
        t = 0.0 if not d.any() else np.clip((point - start) @ d / (d @ d), 0, 1)
        return float(np.linalg.norm(point - start - t * d))

    best = min(to_segment(p1, p2, q2), to_segment(q1, p2, q2), to_segment(p2, p1, q1),
               to_segment(q2, p1, q1))
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    m = np.array([[d1 @ d1, -(d1 @ d2)], [-(d1 @ d2), d2 @ d2]])
    if abs(np.linalg.det(m)) > 1e-9 * (d1 @ d1) * (d2 @ d2):
        s, t = np.linalg.solve(m, [-(d1 @ r), d2 @ r])
        if 0 <= s <= 1 and 0 <= t <= 1:
            best = min(best, float(np.linalg.norm(p1 + s * d1 - p2 - t * d2)))
    return best


def sampled_segment_distance(p1, q1, p2, q2, m: int = 201) -> tuple[float, float]:
    """Brute force over m x m sample pairs: (distance, resolution) with
    true <= distance <= true + resolution."""
    s = np.linspace(0, 1, m)[:, None]
    a = p1 + s * (q1 - p1)
    b = p2 + s * (q2 - p2)
    distance = np.sqrt(((a[:, None] - b[None]) ** 2).sum(axis=-1)).min()
    spacing = (np.linalg.norm(q1 - p1) + np.linalg.norm(q2 - p2)) / (m - 1)
    return float(distance), 0.5 * spacing + 1e-12


def random_segments(rng, count: int, dim: int) -> np.ndarray:
    """(count, 4, dim): p1, q1, p2, q2, with every kind of degenerate case mixed in."""
    seg = rng.uniform(-3, 3, size=(count, 4, dim))
    kinds = rng.integers(0, 6, count)
    seg[kinds == 1, 1] = seg[kinds == 1, 0]  # first segment a point
    seg[kinds == 2, 3] = seg[kinds == 2, 2]  # second segment a point
    seg[kinds == 3, 1] = seg[kinds == 3, 0]  # both points
    seg[kinds == 3, 3] = seg[kinds == 3, 2]
    par = kinds == 4  # parallel (collinear half the time)
    direction = seg[par, 1] - seg[par, 0]
    seg[par, 3] = seg[par, 2] + rng.uniform(-2, 2, size=(par.sum(), 1)) * direction
    col = par & (rng.random(count) < 0.5)
    seg[col, 2] = seg[col, 0] + rng.uniform(-1, 2, size=(col.sum(), 1)) * (seg[col, 1] -
                                                                            seg[col, 0])
    seg[col, 3] = seg[col, 0] + rng.uniform(-1, 2, size=(col.sum(), 1)) * (seg[col, 1] -
                                                                            seg[col, 0])
    share = kinds == 5  # sharing an endpoint
    seg[share, 2] = seg[share, 1]
    return seg


@pytest.mark.parametrize("dim", [2, 3])
def test_segment_distance_against_exact_and_sampled_references(dim):
    rng = np.random.default_rng(10 + dim)
    seg = random_segments(rng, 300, dim)
    got = segment_distance(seg[:, 0], seg[:, 1], seg[:, 2], seg[:, 3])
    assert got.shape == (300,)
    for k, (p1, q1, p2, q2) in enumerate(seg):
        exact = exact_segment_distance(p1, q1, p2, q2)
        assert abs(got[k] - exact) <= EXACT_REL * exact + EXACT_ABS, (k, seg[k], got[k], exact)
        sampled, resolution = sampled_segment_distance(p1, q1, p2, q2)
        assert got[k] - EXACT_ABS <= sampled <= got[k] + resolution, (k, seg[k])
        if not (p1 - q1).any() and not (p2 - q2).any():  # both points: brute force is exact
            assert abs(got[k] - sampled) <= EXACT_REL * sampled + EXACT_ABS
    assert np.count_nonzero(got == 0) >= 10  # crossings and shared endpoints occur


def test_segment_distance_special_cases():
    # proper crossing in 2-D is an exact 0
    assert segment_distance([0, 0], [2, 2], [0, 2], [2, 0]) == 0.0
    # touching at an endpoint (T-junction) is 0, collinear overlap is 0
    assert segment_distance([0, 0], [2, 0], [1, 0], [1, 5]) == 0.0
    assert segment_distance([0, 0], [2, 0], [1, 0], [3, 0]) == 0.0
    # points
    assert segment_distance([1, 1], [1, 1], [4, 5], [4, 5]) == pytest.approx(5.0, rel=1e-15)
    assert segment_distance([0, 3], [0, 3], [-1, 0], [1, 0]) == pytest.approx(3.0, rel=1e-15)
    # 3-D skew segments: distance 1 between the x-axis and a line along y at height 1
    assert segment_distance([-1, 0, 0], [1, 0, 0], [0, -1, 1], [0, 1, 1]) == pytest.approx(1.0)
    # nearly parallel segments (angle 1e-8) meeting at an endpoint, and 1e-7 apart
    assert segment_distance([0, 0], [10, 0], [0, 1e-7], [10, 0]) == 0.0
    np.testing.assert_allclose(segment_distance([0, 0], [10, 0], [0, 2e-7], [10, 1e-7]), 1e-7,
                               rtol=EXACT_REL)
    np.testing.assert_allclose(
        segment_distance([0, 0, 0], [10, 0, 0], [0, 2e-7, 0], [10, 1e-7, 0]), 1e-7,
        rtol=EXACT_REL)
    # broadcasting: (3, 1, 2) against (1, 4, 2) -> (3, 4)
    rng = np.random.default_rng(5)
    a, b = rng.normal(size=(3, 1, 2)), rng.normal(size=(3, 1, 2))
    c, d = rng.normal(size=(1, 4, 2)), rng.normal(size=(1, 4, 2))
    out = segment_distance(a, b, c, d)
    assert out.shape == (3, 4)
    assert out[2, 1] == segment_distance(a[2, 0], b[2, 0], c[0, 1], d[0, 1])


def test_segments_intersect_2d_against_shapely():
    rng = np.random.default_rng(12)
    seg = random_segments(rng, 4000, 2)
    p1, q1, p2, q2 = (seg[:, k] for k in range(4))
    got = segments_intersect_2d(p1, q1, p2, q2)
    got_swapped = segments_intersect_2d(p2, q2, p1, q1)

    def geometry(a, b):
        return np.where(np.all(a == b, axis=1), shapely.points(a),
                        shapely.linestrings(np.stack([a, b], axis=1)))

    g1, g2 = geometry(p1, q1), geometry(p2, q2)
    expected = shapely.intersects(g1, g2)
    distance = shapely.distance(g1, g2)
    grazing = np.minimum(shapely.distance(shapely.extract_unique_points(g1), g2),
                         shapely.distance(shapely.extract_unique_points(g2), g1))
    # random cases: compared where shapely's answer is robust (a clear miss, or a crossing
    # with no vertex within TANGENCY of the other segment); shared endpoints meet exactly
    robust = (distance > TANGENCY) | ((distance == 0) & (grazing > TANGENCY))
    shared = np.all(p2 == q1, axis=1)
    assert np.array_equal(got[robust], expected[robust])
    assert np.array_equal(got_swapped[robust], expected[robust])
    assert got[shared].all() and shared.sum() > 100
    assert expected[robust].sum() > 100 and (~expected[robust]).sum() > 100
    # exact contacts on an integer grid (every orientation test is exact there)
    cases = [  # p1, q1, p2, q2, meet
        ((0, 0), (4, 2), (2, 1), (6, 3), True),    # collinear, overlapping
        ((0, 0), (4, 2), (6, 3), (8, 4), False),   # collinear, disjoint
        ((0, 0), (4, 2), (4, 2), (8, 4), True),    # collinear, end to end
        ((0, 0), (4, 2), (2, 1), (2, 1), True),    # a point on the segment
        ((0, 0), (4, 2), (2, 2), (2, 2), False),   # a point in its bounding box, off it
        ((3, 1), (3, 1), (0, 0), (4, 2), False),   # the same, point first
        ((2, 1), (2, 1), (0, 0), (4, 2), True),
        ((1, 1), (1, 1), (1, 1), (1, 1), True),    # equal points
        ((1, 1), (1, 1), (1, 2), (1, 2), False),
        ((0, 0), (4, 0), (2, 0), (2, 3), True),    # T-junction
        ((0, 0), (4, 0), (2, 1), (2, 3), False),
    ]
    for a, b, c, d, meet in cases:
        a, b, c, d = (np.array(v, dtype=float) for v in (a, b, c, d))
        assert bool(segments_intersect_2d(a, b, c, d)) is meet, (a, b, c, d)
        assert bool(segments_intersect_2d(c, d, a, b)) is meet, (a, b, c, d)
        assert bool(segment_distance(a, b, c, d) == 0) is meet, (a, b, c, d)


# Exact quarter-unit grid points (contacts, collinear overlaps: orientation tests are exact
# there) mixed with general floats; magnitudes below 1e-6 are 0, so no segment is so short that
# its squared length underflows (GEOS returns inf for a 1e-180-long segment).
coordinate = st.one_of(
    st.integers(-20, 20).map(lambda k: k / 4),
    st.floats(-5, 5, allow_nan=False, allow_infinity=False).map(
        lambda v: v if abs(v) > 1e-6 else 0.0),
)
point2 = st.tuples(coordinate, coordinate)


@HYP
@given(point2, point2, point2, point2)
def test_segment_distance_is_symmetric_and_orientation_free(p1, q1, p2, q2):
    d = segment_distance(p1, q1, p2, q2)
    exact = exact_segment_distance(p1, q1, p2, q2)
    assert abs(d - exact) <= EXACT_REL * exact + EXACT_ABS
    for other in [(p2, q2, p1, q1), (q1, p1, p2, q2), (p1, q1, q2, p2)]:
        assert abs(segment_distance(*other) - d) <= EXACT_REL * d + EXACT_ABS


def test_points_in_polygon_against_shapely():
    # a non-convex comb with a notch, in both orientations
    comb = np.array([(0, 0), (6, 0), (6, 4), (5, 4), (5, 1), (4, 1), (4, 4), (2, 4), (2, 1),
                     (1, 1), (1, 4), (0, 4)], dtype=float)
    rng = np.random.default_rng(6)
    points = rng.uniform(-1, 7, size=(20000, 2))
    for polygon in (comb, comb[::-1]):
        shape = shapely.Polygon(polygon)
        expected = shapely.contains_xy(shape, points[:, 0], points[:, 1])
        away = shapely.distance(shape.exterior, shapely.points(points)) > TANGENCY
        got = points_in_polygon(points, polygon)
        assert got.shape == (20000,)
        assert np.array_equal(got[away], expected[away])
        assert 0.2 < expected.mean() < 0.8
    # broadcasting: points (N, 2) against polygons (N, k, 2)
    polygons = np.broadcast_to(comb, (len(points), *comb.shape))
    np.testing.assert_array_equal(points_in_polygon(points, polygons),
                                  points_in_polygon(points, comb))


# ---------------------------------------------------------------------- numpy vs fcl backends
def test_numpy_and_fcl_backends_agree():
    robot = FiveBar(link_radius=0.3, platform_radius=0.5, obstacles=(PILLAR, WALL, BLOCK))
    X, q = random_configurations(robot, 800, seed=7)
    planar = CollisionChecker(robot).check(X, q)
    fcl_checker = FCLCollisionChecker(robot)
    assert fcl_checker.pairs == planar.pairs
    hits = fcl_checker.check(X, q)
    assert hits.shape == planar.clearance.shape
    comparable = np.abs(planar.clearance) > FCL_BAND
    assert comparable.mean() > 0.99
    assert np.array_equal(hits[comparable], planar.colliding[comparable])
    assert 0.05 < planar.colliding.mean() < 0.95


LAYERS = {"base": 0.0, "leg1.proximal": 0.0, "leg1.distal": 0.0,
          "leg2.proximal": 1.0, "leg2.distal": 1.0, "platform": 1.0}


def test_bodies_in_different_layers_never_collide():
    robot = FiveBar(link_radius=0.2, platform_radius=0.3, layers=LAYERS, thickness=0.5)
    checker = CollisionChecker(robot)
    # only same-layer pairs (that share no joint) are checked
    same = {(a, b) for a, b in NO_JOINT_PAIRS if LAYERS[a] == LAYERS[b]}
    assert set(checker.pairs) == same == {("base", "leg1.distal"), ("leg2.proximal", "platform")}
    X, q = random_configurations(robot, 2000, seed=8)
    flat = CollisionChecker(FiveBar(link_radius=0.2, platform_radius=0.3))
    flat_report = flat.check(X, q)
    layered = checker.check(X, q)
    for p, pair in enumerate(flat.pairs):
        column = flat_report.colliding[:, p]
        if pair in same:
            assert np.array_equal(layered.colliding[:, checker.pairs.index(pair)], column)
    cross_layer = [p for p, pair in enumerate(flat.pairs) if pair not in same]
    assert flat_report.colliding[:, cross_layer].any(axis=0).all()  # these would collide flat
    # the verdict of a configuration whose only collisions are across layers
    X1 = np.array([[4.0, 6.0]])
    q1, _ = robot.inverse(X1, (-1, 1))  # leg1.distal crosses the base and leg2.proximal
    assert ("leg1.distal", "leg2.proximal") in flat.check(X1, q1).colliding_pairs(0)
    assert checker.check(X1, q1).colliding_pairs(0) == [("base", "leg1.distal")]
    # the fcl backend, which stacks the bodies at their layer heights, agrees
    hits = FCLCollisionChecker(robot).check(X[:300], q[:300])
    comparable = np.abs(layered.clearance[:300]) > FCL_BAND
    assert np.array_equal(hits[comparable], layered.colliding[:300][comparable])


@pytest.mark.parametrize("thickness", [0.0, 0.5])
def test_bodies_in_the_same_layer_do_collide(thickness):
    robot = FiveBar(link_radius=0.2, layers=dict.fromkeys(LAYERS, 2.0), thickness=thickness)
    checker = CollisionChecker(robot)
    assert set(checker.pairs) == NO_JOINT_PAIRS
    X, q = random_configurations(robot, 1000, seed=9)
    flat = CollisionChecker(FiveBar(link_radius=0.2)).check(X, q)
    layered = checker.check(X, q)
    assert np.array_equal(layered.colliding, flat.colliding)
    assert layered.colliding.any()
    hits = FCLCollisionChecker(robot).check(X[:200], q[:200])
    comparable = np.abs(layered.clearance[:200]) > FCL_BAND
    assert np.array_equal(hits[comparable], layered.colliding[:200][comparable])
