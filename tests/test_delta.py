"""Tests of the Delta robot: kinematics, chart terms and their enclosures, 3-D separations and
collisions (numpy vs python-fcl), robot files, aspects, certification and planning."""

from __future__ import annotations

import json
import zlib

import numpy as np
import pytest

from moveplan.core import arith
from moveplan.errors import RobotDefinitionError
from moveplan.geometry.charts import ChartFunctions
from moveplan.geometry.collision import CollisionChecker
from moveplan.geometry.collision3d import FCLCollisionChecker3D, SpatialCollisionChecker
from moveplan.geometry.separation3d import pair_terms
from moveplan.robots import load_robot
from moveplan.robots.base import Body
from moveplan.robots.delta import Delta

ROBOT = Delta.preset()
BOXES = {"type": "delta", "obstacles": [
    {"type": "box", "name": "crate", "center": [0.0, -0.05, -0.93], "size": [0.16, 0.3, 0.2]},
    {"type": "box", "name": "shelf", "center": [-0.3, 0.25, -0.8], "size": [0.2, 0.2, 0.3],
     "rotation": [[0.8, -0.6, 0.0], [0.6, 0.8, 0.0], [0.0, 0.0, 1.0]]}]}
FD_STEP = 1e-6
FD_TOL = 1e-7  # central differences: O(h^2) truncation, O(eps / h) rounding, on O(1) values


def configurations(robot, count: int, seed: int):
    """Random joint vectors within the limits and every assembly mode of each: (X, q)."""
    rng = np.random.default_rng(seed)
    bounds = robot.joint_bounds
    q = rng.uniform(bounds[:, 0], bounds[:, 1], (count, 3))
    X, valid = robot.direct(q)
    rows, cols = np.nonzero(valid)
    return X[rows, cols], q[rows]


def reachable(robot, count: int, seed: int):
    """Random poses reached in some working mode: (X, q, mode index)."""
    X, q = configurations(robot, count, seed)
    _, B = robot.jacobians(X, q)
    return X, q, np.sign(B).astype(int)


# ---------------------------------------------------------------------------------- kinematics
def test_preset_dimensions_and_bounds():
    assert (ROBOT.R, ROBOT.r, ROBOT.L_a, ROBOT.L_b) == (0.20, 0.05, 0.30, 0.80)
    np.testing.assert_allclose(ROBOT.joint_bounds, [[-np.pi / 2, np.pi / 2]] * 3)
    assert ROBOT.joint_periodic == (False, False, False)
    assert ROBOT.pose_periodic == (False, False, False)
    assert len(ROBOT.working_modes()) == 8
    X, _ = configurations(ROBOT, 2000, 0)
    bounds = ROBOT.workspace_bounds
    assert np.all((X >= bounds[:, 0]) & (X <= bounds[:, 1]))


def test_inverse_of_direct_gives_the_joints_back():
    X, q, modes = reachable(ROBOT, 1500, 1)
    for mode in np.unique(modes, axis=0):
        rows = np.all(modes == mode, axis=1)
        q_back, valid = ROBOT.inverse(X[rows], mode)
        assert valid.all()
        np.testing.assert_allclose(q_back, q[rows], atol=1e-9)
        for x, expected in zip(X[rows][:20], q_back[:20]):
            np.testing.assert_allclose(ROBOT.inverse_one(x, mode), expected, atol=1e-12)


def test_direct_of_inverse_contains_the_pose():
    rng = np.random.default_rng(2)
    bounds = ROBOT.workspace_bounds
    X = rng.uniform(bounds[:, 0], bounds[:, 1], (20000, 3))
    for mode in ROBOT.working_modes():
        q, valid = ROBOT.inverse(X, mode)
        if not valid.any():
            continue
        assert np.abs(ROBOT.constraint(X[valid], q[valid])).max() < 1e-12
        _, B = ROBOT.jacobians(X[valid], q[valid])
        assert np.all(np.sign(B) == mode)  # sign B_jj = s_j
        solutions, _ = ROBOT.direct(q[valid])
        distance = np.nanmin(np.linalg.norm(solutions - X[valid][:, None], axis=2), axis=1)
        assert np.all(distance < 1e-9)
    assert ROBOT.inverse(np.array([[0.0, 0.0, 0.5]]), (-1, -1, -1))[1][0] == np.False_


def test_jacobians_match_finite_differences():
    X, q, _ = reachable(ROBOT, 300, 3)
    A, B = ROBOT.jacobians(X, q)
    for k in range(3):
        step = np.zeros(3)
        step[k] = FD_STEP
        dX = (ROBOT.constraint(X + step, q) - ROBOT.constraint(X - step, q)) / (2 * FD_STEP)
        np.testing.assert_allclose(A[:, :, k], dX, atol=FD_TOL)
        dq = (ROBOT.constraint(X, q + step) - ROBOT.constraint(X, q - step)) / (2 * FD_STEP)
        np.testing.assert_allclose(B[:, k], dq[:, k], atol=FD_TOL)


def test_chart_terms_agree_with_the_model():
    X, q, modes = reachable(ROBOT, 600, 4)
    for mode in np.unique(modes, axis=0):
        rows = np.all(modes == mode, axis=1)
        terms = ROBOT.chart_terms(tuple(X[rows].T), mode)
        assert all(np.all(r > 0) for r in terms.reach)
        np.testing.assert_allclose(terms.det, ROBOT.det_A(X[rows], q[rows]), rtol=1e-9,
                                   atol=1e-12)
        _, B = ROBOT.jacobians(X[rows], q[rows])
        # serial terms are (s_j B_jj)^2 = Delta_j: > 0 exactly off the serial singularities
        np.testing.assert_allclose(np.stack(terms.serial, axis=1), B ** 2, rtol=1e-8,
                                   atol=1e-14)
        arrays = ROBOT.bodies(X[rows], q[rows])
        for body, array in zip(terms.bodies, arrays):
            np.testing.assert_allclose(body.array(int(rows.sum())), array.vertices, atol=1e-12)


@pytest.mark.slow
def test_enclosures_contain_the_float_values():
    """Kinematic terms: every enclosure holds the float values of its box. Separation terms
    are read by sign only (far-apart bodies get a positive stand-in, see separation3d._lazy):
    a sign proven on a box holds at its points."""
    robot = load_robot({"type": "delta", "obstacles": BOXES["obstacles"][:1]})
    functions = ChartFunctions(robot)
    X, _, _ = reachable(robot, 120, 5)
    rng = np.random.default_rng(6)
    width = rng.uniform(0.002, 0.04, (len(X), 1)) * np.array([1.0, 1.0, 1.5])
    lower = X - rng.uniform(0, 1, X.shape) * width
    upper = lower + width
    points = lower + rng.uniform(0, 1, (4, *X.shape)) * width
    below = X[:, 2] < 0  # the lower assembly mode: working mode (-,-,-)
    lower, upper, points, X = lower[below], upper[below], points[:, below], X[below]
    mode = (-1, -1, -1)
    m = functions.modes.index(mode)
    boxes = arith.box(lower, upper)
    with np.errstate(invalid="ignore", divide="ignore"):
        for coordinates in (boxes, arith.Dual.variables(boxes)):
            terms = robot.chart_terms(coordinates, mode)
            enclosures = [*terms.reach, *terms.serial, terms.det]
            for sample in points:
                exact = robot.chart_terms(tuple(sample.T), mode)
                for value, enclosure in zip([*exact.reach, *exact.serial, exact.det],
                                            enclosures):
                    lo, hi = arith.lower(enclosure), arith.upper(enclosure)
                    ok = (value >= lo - 1e-12) & (value <= hi + 1e-12)
                    assert np.all(ok | ~np.isfinite(value) | np.isnan(lo))
    status, _ = functions.box_statuses(lower, upper, np.full(len(lower), m))
    assert (status[:, functions.first_collision:] == 1).mean() > 0.5  # most are proven
    for sample in points:  # a proven sign never contradicts a reachable point
        values = functions.point_values(sample, m)
        exists = np.all(values[:functions.n_reach] > 0, axis=0)
        wrong = ((status == 1) & ~(values.T > 0)) | ((status == -1) & (values.T > 0))
        assert not wrong[exists].any()


# ---------------------------------------------------------------------- separations, collisions
def _random_body(kind: str, rng) -> Body:
    if kind == "point":
        return Body("s", "point", (tuple(rng.normal(size=3) * 0.5),), rng.uniform(0.01, 0.3))
    if kind == "segment":
        return Body("c", "segment", (tuple(rng.normal(size=3) * 0.5),
                                     tuple(rng.normal(size=3) * 0.5)), rng.uniform(0.0, 0.2))
    rotation, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    centre = rng.normal(size=3) * 0.5
    if kind == "boxes":
        half = rotation * rng.uniform(0.05, 0.4, 3)
        return Body("b", "boxes", (tuple(centre), *(tuple(half[:, k]) for k in range(3))))
    k = 6 if kind == "plate" else 3
    angle = np.arange(k) * 2 * np.pi / k if k == 6 else np.sort(rng.uniform(0, 2 * np.pi, 3))
    local = np.column_stack([np.cos(angle), np.sin(angle), np.zeros(k)]) * rng.uniform(0.1, 0.5)
    vertices = tuple(tuple(v) for v in centre + local @ rotation.T)
    return Body("p", kind, vertices, rng.uniform(0.01, 0.1) if kind == "plate" else 0.0)


KINDS = [("point", "point"), ("point", "segment"), ("segment", "segment"), ("point", "boxes"),
         ("segment", "boxes"), ("boxes", "boxes"), ("point", "plate"), ("segment", "plate"),
         ("boxes", "plate"), ("plate", "plate"), ("segment", "triangle"),
         ("boxes", "triangle"), ("plate", "triangle"), ("point", "triangle")]


#: the pairs of plates take a second or two each: the slow profile runs them
_SLOW_KINDS = {("plate", "plate"), ("plate", "triangle"), ("boxes", "plate")}


@pytest.mark.parametrize(("first", "second"), [
    pytest.param(*kinds, marks=pytest.mark.slow) if kinds in _SLOW_KINDS else kinds
    for kinds in KINDS])
def test_separation_signs_match_the_distances(first, second):
    """separation3d's functions are all > 0 exactly where the numpy distance is > 0 (pairs
    within 1e-9 of contact are left out), and that distance is fcl's."""
    import fcl

    from moveplan.geometry.collision3d import distance

    # a seed per case that does not change with the interpreter's hash seed
    rng = np.random.default_rng(zlib.crc32(f"{first}-{second}".encode()))
    checker_bodies = []
    agree = 0
    for _ in range(70):
        a, b = _random_body(first, rng), _random_body(second, rng)
        d = float(distance(a, b, 1)[0])
        if abs(d) < 1e-9:
            continue
        free = all(float(np.asarray(t)) > 0 for t in pair_terms(a, b))
        assert free == (d > 0), (a, b, d)
        agree += 1
        checker_bodies.append((a, b, d))
    assert agree > 50
    # fcl on the same primitives (plates: their core polygon, less the radius)
    reference = FCLCollisionChecker3D.__new__(FCLCollisionChecker3D)
    reference._fcl = fcl
    reference._owner, reference._by_geometry, reference._cores, reference._keep = {}, {}, {}, []
    for a, b, d in checker_bodies[:25]:
        oa, ob = reference._build(a, True), reference._build(b, True)
        best = np.inf
        for x in oa:
            for y in ob:
                cx, rx = reference._cores.get(id(x), (x, 0.0))
                cy, ry = reference._cores.get(id(y), (y, 0.0))
                best = min(best, fcl.distance(cx, cy, fcl.DistanceRequest(),
                                              fcl.DistanceResult()) - rx - ry)
        if d > 1e-6 and best > 1e-6:
            # fcl's GJK distances are good to about 1e-5, but one segment-triangle pair
            # was 2.5e-4 too long in fcl (a dense sampling agreed with moveplan to 4e-6)
            assert abs(best - d) < 1e-3
        elif d < -1e-6:
            assert best < 1e-6


def test_fcl_and_numpy_agree_on_the_robot():
    robot = load_robot({**BOXES, "obstacles": [*BOXES["obstacles"], {
        "type": "sphere", "center": [0.25, 0.25, -0.75], "radius": 0.08}, {
        "type": "cylinder", "center": [0.3, -0.3, -0.9], "radius": 0.06, "height": 0.3}]})
    X, q = configurations(robot, 350, 7)
    numpy_checker = CollisionChecker(robot)
    assert isinstance(numpy_checker, SpatialCollisionChecker)
    report = numpy_checker.check(X, q)
    hits = FCLCollisionChecker3D(robot).check(X, q)
    clear = np.abs(report.clearance) > 1e-6
    assert np.array_equal(hits[clear], report.colliding[clear])
    assert 0.02 < report.colliding.any(axis=1).mean() < 0.98  # both verdicts occur
    np.testing.assert_array_equal(numpy_checker.collision_free(X, q), report.collision_free)
    # the chart functions' float verdict is the same
    functions = ChartFunctions(robot)
    _, B = robot.jacobians(X, q)
    modes = np.sign(B).astype(int)
    for mode in np.unique(modes, axis=0):
        rows = np.all(modes == mode, axis=1)
        values = functions.point_values(X[rows], functions.modes.index(tuple(mode)))
        free = np.all(values[functions.first_collision:] > 0, axis=0)
        np.testing.assert_array_equal(free, report.collision_free[rows])


def test_meshes_are_checked_as_their_triangles(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    mesh = trimesh.creation.box(extents=(0.2, 0.3, 0.2))
    mesh.apply_translation((0.0, -0.05, -0.93))
    mesh.export(tmp_path / "crate.stl")
    spec = {"type": "delta", "obstacles": [{"type": "mesh", "file": "crate.stl"}]}
    (tmp_path / "robot.json").write_text(json.dumps(spec))
    from_file = load_robot(str(tmp_path / "robot.json"))
    inline = load_robot({"type": "delta", "obstacles": [{
        "type": "mesh", "vertices": mesh.vertices.tolist(), "triangles": mesh.faces.tolist()}]})
    X, q = configurations(from_file, 150, 8)
    for robot in (from_file, inline):
        hits = FCLCollisionChecker3D(robot).check(X, q)
        assert 0.01 < hits.any(axis=1).mean() < 0.99  # both verdicts occur
        functions = ChartFunctions(robot)
        _, B = robot.jacobians(X, q)
        modes = np.sign(B).astype(int)
        for mode in np.unique(modes, axis=0):
            rows = np.all(modes == mode, axis=1)
            values = functions.point_values(X[rows], functions.modes.index(tuple(mode)))
            free = np.all(values[functions.first_collision:] > 0, axis=0)
            assert np.array_equal(free, ~hits[rows].any(axis=1))
    assert load_robot(from_file.to_json() | {"obstacles": [inline.obstacles[0].to_json()]})


# ------------------------------------------------------------------------------- robot files
def test_robot_file_round_trip_and_errors():
    robot = load_robot(BOXES)
    again = load_robot(json.loads(json.dumps(robot.to_json())))
    assert again.to_json() == robot.to_json()
    assert [o.name for o in again.obstacles] == ["crate", "shelf"]
    with pytest.raises(RobotDefinitionError, match="takes 3-D obstacles"):
        load_robot({"type": "delta", "obstacles": [{"type": "circle", "center": [0, 0],
                                                    "radius": 1}]})
    with pytest.raises(RobotDefinitionError, match="takes planar obstacles"):
        load_robot({"type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 5, "L4": 5,
                    "obstacles": [{"type": "sphere", "center": [0, 0, 0], "radius": 1}]})
    for bad, message in (({"R": 0.04}, "r < R"), ({"joint_limits": [[-3, 3]] * 3}, "at most pi"),
                         ({"base_thickness": 0.5}, "half the"), ({"L_b": -1}, "L_b"),
                         ({"obstacles": [{"type": "box", "center": [0, 0, 0], "size": [1, 0, 1]}]},
                          "size"),
                         ({"obstacles": [{"type": "box", "center": [0, 0, 0], "size": [1, 1, 1],
                                          "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 2]]}]},
                          "rotation"),
                         ({"obstacles": [{"type": "cylinder", "center": [0, 0, 0], "radius": 1,
                                          "height": 1, "sides": 5}]}, "sides"),
                         ({"obstacles": [{"type": "mesh", "vertices": [[0, 0, 0]],
                                          "triangles": [[0, 1, 2]]}]}, "indices"),
                         ({"colour": "red"}, "unknown key")):
        with pytest.raises(RobotDefinitionError, match=message):
            load_robot({"type": "delta", **bad})


# ------------------------------------------------------------------- aspects, paths, planning
@pytest.mark.slow  # (two Delta maps; every line also run by the fast tests)
def test_aspect_counts_are_stable_across_two_depths():
    counts = [{k: v for k, v in load_aspects(depth).counts().items() if v} for depth in (4, 5)]
    assert counts[0] == counts[1] == {((1, 1, 1), 1): 1, ((-1, -1, -1), -1): 1}


_MAPS: dict = {}


def load_aspects(depth: int):
    """Sampled maps of the preset (the certified ones take about a minute: benchmarks)."""
    from moveplan.aspects import free_aspects

    if depth not in _MAPS:
        _MAPS[depth] = free_aspects(ROBOT, depth=depth, method="sampled", joint_space=False)
    return _MAPS[depth]


def test_a_path_through_a_parallel_singularity_is_certified_infeasible():
    from moveplan.certify import certify_path

    robot = load_robot({"type": "delta", "joint_limits": None})
    start, end = np.array([0.65, 0.0, -0.70]), np.array([0.76, 0.0, -0.52])
    mode = (-1, -1, -1)
    q, valid = robot.inverse(np.linspace(start, end, 200), mode)
    assert valid.all()
    det = robot.det_A(np.linspace(start, end, 200), q)
    assert det[0] < 0 < det[-1]  # det A changes sign on the way
    cert = certify_path(robot, np.array([start, end]), charts=[(mode, -1)], collisions=False)
    assert not cert.feasible and cert.proof
    violation = cert.candidates[0].violation
    assert violation.reason == "parallel_singularity"
    crossing = np.flatnonzero(np.diff(np.sign(det)))[0] / 199
    assert abs(violation.t - crossing) < 0.01


@pytest.mark.slow
def test_planning_succeeds_and_is_certified():
    from moveplan.certify import certify_path
    from moveplan.planning import plan

    amap = load_aspects(5)
    start, goal = (-0.2, 0.05, -0.8), (0.2, -0.1, -0.9)
    result = plan(ROBOT, start, goal, aspect_map=amap, seed=2, time=1.0)
    assert result.solved and result.proof
    assert tuple(result.working_mode) == (-1, -1, -1) and result.det_sign == -1
    np.testing.assert_allclose(result.X[0], start, atol=1e-9)
    np.testing.assert_allclose(result.X[-1], goal, atol=1e-9)
    assert np.abs(ROBOT.constraint(result.X, result.q)).max() < 1e-9
    cert = certify_path(ROBOT, result.X, charts=[(result.working_mode, result.det_sign)])
    assert cert.feasible and cert.proof


def test_every_command_takes_the_delta(tmp_path, capsys):
    from moveplan.cli import main

    out = tmp_path / "pose.json"
    assert main(["pose", "delta", "--X", "0.05,0.02,-0.7", "--json", str(out)]) == 0
    document = json.loads(out.read_text())
    assert [c["working_mode"] for c in document["configurations"]] == [[-1, -1, -1]]
    assert document["configurations"][0]["collision_free"]
    out = tmp_path / "certify.json"
    assert main(["certify", "delta", "--path", "0,0,-0.7 0.2,0,-0.8", "--json", str(out)]) == 0
    assert json.loads(out.read_text())["feasible"]
    assert main(["pose", "delta", "--X", "0.1,0.2"]) == 2
    assert "x,y,z" in capsys.readouterr().err
