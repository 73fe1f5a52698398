"""The one conformance suite every robot runs: the presets, and a random description per leg
kind and platform kind.

Each check is written apart from the leg library (plain numpy, finite differences, mpmath), so
that a robot that passes them honours the contract the layers above rely on:

- F(X, q_s(X)) = 0 and sign B_ii = s_i for every working mode that reaches X;
- A and B agree with central differences of F;
- direct(inverse(X)) holds X;
- the chart terms on floats agree with pointwise validity (reach, det A and its sign,
  collisions from the numpy checker);
- every enclosure (natural and centred) contains the mpmath value at random points of random
  boxes;
- ``to_json`` round trips to the same robot (fingerprint and values);
- the bodies of the float path (X, q) and of the protocol path (chart terms) agree.
"""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest

from moveplan.core import arith
from moveplan.errors import RobotDefinitionError
from moveplan.geometry.charts import ChartFunctions
from moveplan.geometry.collision import CollisionChecker
from moveplan.robots import PRESETS, fingerprint, load_robot, robot_from_dict

mpmath.mp.dps = 40

#: the leg kinds of each platform kind (a random description draws its legs among them)
KINDS = {"point": ("RR", "RP", "PR"), "planar": ("RR", "RP", "PR"),
         "translation": ("RUS", "PUS", "UPS")}


def _unit(rng, dim):
    v = rng.normal(size=dim)
    return (v / np.linalg.norm(v)).tolist()


def _leg(kind: str, base, rng, scale: float) -> dict:
    dim = len(base)
    leg = {"kind": kind, "base": [float(c) for c in base]}
    if kind == "RR":
        leg.update(proximal=scale * rng.uniform(0.5, 1.0), distal=scale * rng.uniform(0.5, 1.0))
        if rng.random() < 0.3:
            low = rng.uniform(-math.pi, 0.0)
            leg["limits"] = [low, low + rng.uniform(1.5, 2 * math.pi - 0.1)]
            leg["limits"][1] = min(leg["limits"][1], math.pi)
    elif kind in ("RP", "UPS"):
        low = scale * rng.uniform(0.2, 0.6)
        leg["limits"] = [low, low + scale * rng.uniform(0.6, 1.2)]
    elif kind in ("PR", "PUS"):
        radial = -np.asarray(base) / max(np.linalg.norm(base), 1e-9)
        axis = np.asarray(_unit(rng, dim))
        axis = axis - 0.5 * (axis @ radial) * radial  # not along the radius, mostly
        leg["axis"] = (axis / np.linalg.norm(axis)).tolist()
        leg["limits"] = [-scale * rng.uniform(0.3, 0.8), scale * rng.uniform(0.3, 0.8)]
        leg["distal" if kind == "PR" else "rod"] = scale * rng.uniform(0.7, 1.2)
    else:  # RUS: arm in a vertical plane through the base, Delta-like
        radial = np.asarray(base) / np.linalg.norm(base)
        tangent = np.cross([0.0, 0.0, 1.0], radial)
        tilt = rng.uniform(-0.3, 0.3)
        zero = math.cos(tilt) * radial + math.sin(tilt) * np.array([0.0, 0.0, 1.0])
        zero = zero - (zero @ tangent) * tangent
        leg.update(axis=tangent.tolist(), zero=(zero / np.linalg.norm(zero)).tolist(),
                   arm=scale * rng.uniform(0.4, 0.8), rod=scale * rng.uniform(1.2, 1.8))
    return leg


def random_description(platform: str, kinds: tuple[str, ...], seed: int) -> dict:
    """A closable robot description with the given leg kinds (retrying until one builds and
    reaches some pose)."""
    rng = np.random.default_rng(seed)
    n = {"point": 2, "planar": 3, "translation": 3}[platform]
    for _ in range(200):
        scale = rng.uniform(0.5, 2.0)
        angles = np.arange(n) * 2 * math.pi / n + rng.uniform(-0.3, 0.3, n)
        radius = scale * rng.uniform(0.6, 1.2)
        legs = []
        for i, kind in enumerate(kinds):
            if platform == "point":
                base = [radius * (i - 0.5) * 2, 0.0]
            elif platform == "planar":
                base = [radius * math.cos(angles[i]), radius * math.sin(angles[i])]
            else:
                base = [radius * math.cos(angles[i]), radius * math.sin(angles[i]), 0.0]
            leg = _leg(kind, base, rng, scale)
            if platform != "point":
                r = scale * rng.uniform(0.1, 0.4)
                leg["attach"] = [r * math.cos(angles[i] + 0.2), r * math.sin(angles[i] + 0.2)]
                if platform == "translation":
                    leg["attach"].append(0.0)
            legs.append(leg)
        data = {"type": "parallel", "platform": platform, "legs": legs,
                "link_radius": float(scale * rng.uniform(0.0, 0.02))}
        try:
            robot = robot_from_dict(data)
        except RobotDefinitionError:
            continue
        X, _, _ = reachable(robot, 300, seed)
        if len(X) >= 40:
            return data
    raise AssertionError(f"no closable {platform} robot with legs {kinds}")


def reachable(robot, count: int, seed: int):
    """Poses of the workspace box reached in some working mode: X, q, modes (one row each).
    Uniform in the box, then (where that finds few, as in a 6-D box) around those found."""
    rng = np.random.default_rng(seed)
    box = robot.workspace_bounds
    X = rng.uniform(box[:, 0], box[:, 1], size=(40 * count, robot.dof))
    for _ in range(6):
        rows, joints, modes = [], [], []
        for mode in robot.working_modes():
            q, valid = robot.inverse(X, mode)
            rows.append(X[valid])
            joints.append(q[valid])
            modes.append(np.tile(mode, (int(valid.sum()), 1)))
        found, q, modes = np.concatenate(rows), np.concatenate(joints), np.concatenate(modes)
        if len(found) >= count:
            break
        if not len(found):  # start from poses the direct kinematics finds for mid-range joints
            joints = robot.joint_bounds
            assembled, ok = robot.direct(rng.uniform(joints[:, 0] * 0.7 + joints[:, 1] * 0.3,
                                                     joints[:, 0] * 0.3 + joints[:, 1] * 0.7,
                                                     size=(8, robot.dof)))
            found = assembled[ok]
        width = 0.05 * (box[:, 1] - box[:, 0])
        X = np.clip(found[rng.integers(len(found), size=40 * count)]
                    + rng.normal(size=(40 * count, robot.dof)) * width, box[:, 0], box[:, 1])
    pick = rng.permutation(len(found))[:count]
    return found[pick], q[pick], modes[pick]


def _cases() -> dict[str, dict | str]:
    cases: dict[str, dict | str] = {name: name for name in PRESETS}
    seed = 100
    for platform, kinds in KINDS.items():
        n = 2 if platform == "point" else 3
        mixes = [(kind,) * n for kind in kinds] + [tuple(kinds[(i + 1) % len(kinds)]
                                                           for i in range(n))]
        for mix in mixes:
            seed += 1
            cases[f"{platform}-{'-'.join(mix)}"] = (platform, mix, seed)
    return cases


CASES = _cases()
_ROBOTS: dict = {}


def robot_of(case: str):
    if case not in _ROBOTS:
        spec = CASES[case]
        if isinstance(spec, tuple):
            _ROBOTS[case] = load_robot(random_description(*spec))
        else:
            _ROBOTS[case] = load_robot(spec)
    return _ROBOTS[case]


def _tol(robot) -> float:
    return 1e-9 * robot.length_scale**2


# -------------------------------------------------------------------------------- the checks
@pytest.mark.parametrize("case", sorted(CASES))
def test_closure_and_working_modes(case):
    robot = robot_of(case)
    X, q, modes = reachable(robot, 200, 1)
    assert len(X) >= 20, "too few reachable poses to check"
    np.testing.assert_allclose(robot.constraint(X, q), 0.0, atol=_tol(robot))
    _, B = robot.jacobians(X, q)
    assert np.all(np.sign(B) == modes), "sign B_ii must be the working mode"
    assert robot.within_joint_limits(q).all()


@pytest.mark.parametrize("case", sorted(CASES))
def test_jacobians_are_the_derivatives_of_F(case):
    robot = robot_of(case)
    X, q, _ = reachable(robot, 60, 2)
    A, B = robot.jacobians(X, q)
    h = 1e-6 * robot.length_scale
    for k in range(robot.dof):
        step = np.zeros(robot.dof)
        step[k] = h
        numeric = (robot.constraint(X + step, q) - robot.constraint(X - step, q)) / (2 * h)
        np.testing.assert_allclose(A[:, :, k], numeric, rtol=1e-5,
                                   atol=1e-6 * robot.length_scale)
        numeric = (robot.constraint(X, q + step) - robot.constraint(X, q - step)) / (2 * h)
        np.testing.assert_allclose(B[:, k], numeric[:, k], rtol=1e-5,
                                   atol=1e-6 * robot.length_scale)


@pytest.mark.parametrize("case", sorted(CASES))
def test_direct_kinematics_finds_the_pose_back(case):
    robot = robot_of(case)
    X, q, _ = reachable(robot, 150, 3)
    solutions, valid = robot.direct(q)
    delta = solutions - X[:, None, :]
    for k, periodic in enumerate(robot.pose_periodic):
        if periodic:
            delta[..., k] = np.angle(np.exp(1j * delta[..., k]))
    scale = np.where(robot.pose_periodic, 1.0, robot.length_scale)
    error = np.where(valid, np.max(np.abs(delta) / scale, axis=2), np.inf).min(axis=1)
    found = error < 1e-7
    # a pose on (or within rounding of) a singularity may have lost its root: rare
    assert found.mean() > 0.99, f"{(~found).sum()} of {len(X)} poses not found back"
    np.testing.assert_allclose(
        robot.constraint(solutions[valid], np.repeat(q, valid.shape[1], axis=0)[
            valid.ravel()]), 0.0, atol=_tol(robot))


@pytest.mark.parametrize("case", sorted(CASES))
def test_chart_terms_agree_with_pointwise_validity(case):
    robot = robot_of(case)
    box = robot.workspace_bounds
    rng = np.random.default_rng(4)
    X = rng.uniform(box[:, 0], box[:, 1], size=(3000, robot.dof))
    functions = ChartFunctions(robot)
    checker = CollisionChecker(robot)
    for m, mode in enumerate(functions.modes):
        q, valid = robot.inverse(X, mode)
        values = functions.point_values(X, m)
        reach = values[:functions.n_reach]
        with np.errstate(invalid="ignore"):
            margin = np.min(reach, axis=0)
        clear = np.abs(margin) > 1e-9 * robot.length_scale**2  # not within rounding
        assert np.array_equal((margin > 0)[clear], valid[clear])
        if not valid.any():
            continue
        det = values[functions.n_reach + functions.n_serial]
        A, B = robot.jacobians(X[valid], q[valid])
        reference = np.linalg.det(A)
        np.testing.assert_allclose(det[valid], reference,
                                   atol=1e-9 * robot.length_scale ** (2 * robot.dof),
                                   rtol=1e-7)
        serial = values[functions.n_reach: functions.n_reach + functions.n_serial][:, valid]
        assert np.all((serial > 0) == (B.T * np.asarray(mode)[:, None] > 0))
        if functions.pairs:
            report = checker.check(X[valid], q[valid])
            separation = values[functions.first_collision:][:, valid]
            free = np.all(separation > 0, axis=0)
            near = np.nanmin(np.abs(report.clearance), axis=1) < 1e-6 * robot.length_scale
            assert np.array_equal(free[~near], report.collision_free[~near])


def _mp(values: np.ndarray) -> np.ndarray:
    out = np.empty(values.shape, dtype=object)
    for index, value in np.ndenumerate(values):
        out[index] = mpmath.mpf(float(value))
    return out


def _kinematic(terms) -> list:
    """The reach, serial and det terms, then every body vertex coordinate."""
    out = [*terms.reach, *terms.serial, terms.det]
    for body in terms.bodies:
        out.extend(c for point in body.vertices for c in point)
    return out


def _ends(value):
    if isinstance(value, arith.Dual):
        value = value._tight(value.value, value.center, value.grad).value
    if not arith.is_interval(value):
        return None  # a constant
    return float(np.ravel(value.lo)[0]), float(np.ravel(value.hi)[0])


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(CASES))
def test_enclosures_contain_the_mpmath_values(case):
    """Reach, serial, det and body coordinates: the natural and the centred enclosures on a
    box hold the 40-digit value at points of it. Separation terms are read by sign: a sign
    proven on a box holds at the float value of each of its points."""
    robot = robot_of(case)
    functions = ChartFunctions(robot)
    X, _, modes = reachable(robot, 12, 5)
    rng = np.random.default_rng(6)
    width = (robot.workspace_bounds[:, 1] - robot.workspace_bounds[:, 0]) * rng.uniform(
        1e-4, 0.03, (len(X), 1))
    lower = X - rng.uniform(0, 1, X.shape) * width
    upper = lower + width
    points = lower + rng.uniform(0, 1, (2, *X.shape)) * width
    for i, mode in enumerate(modes):
        box = arith.box(lower[i:i + 1], upper[i:i + 1])
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            natural = _kinematic(robot.chart_terms(box, mode))
            centred = _kinematic(robot.chart_terms(arith.Dual.variables(box), mode))
        for point in points[:, i]:
            try:
                with mpmath.workdps(40):
                    exact = _kinematic(robot.chart_terms(
                        tuple(_mp(point[None])[:, k] for k in range(robot.dof)), mode))
            except (ValueError, ZeroDivisionError):  # outside a formula's domain
                continue
            for f, (value, a, d) in enumerate(zip(exact, natural, centred)):
                v = mpmath.mpmathify(np.asarray(value, dtype=object).ravel()[0])
                if not (mpmath.isfinite(v) and mpmath.im(v) == 0):
                    continue
                for ends in (_ends(a), _ends(d)):
                    if ends is None or math.isnan(ends[0]):
                        continue  # a constant, or undefined on the whole box
                    assert ends[0] <= mpmath.re(v) <= ends[1], (case, f, ends, float(v))
    # separation terms: proven signs on the boxes hold at the points' float values
    if not functions.pairs:
        return
    first = functions.first_collision
    for m, mode in enumerate(functions.modes):
        rows = np.flatnonzero(np.all(modes == mode, axis=1))
        if not rows.size:
            continue
        status, _ = functions.box_statuses(lower[rows], upper[rows], np.full(rows.size, m))
        for point in points[:, rows]:
            values = functions.point_values(point, m)[first:].T
            proven = status[:, first:]
            defined = ~np.isnan(values)  # (where the pose is out of reach, no body exists)
            assert np.all(values[(proven == arith.POSITIVE) & defined] > 0)
            assert not np.any(values[(proven == arith.NEGATIVE) & defined] > 0)


@pytest.mark.parametrize("case", sorted(CASES))
def test_robot_file_round_trip(case):
    robot = robot_of(case)
    again = robot_from_dict(robot.to_json())
    assert fingerprint(again) == fingerprint(robot)
    assert type(again) is type(robot)
    X, q, modes = reachable(robot, 50, 7)
    np.testing.assert_array_equal(again.constraint(X, q), robot.constraint(X, q))
    for mode in np.unique(modes, axis=0):
        np.testing.assert_array_equal(again.inverse(X, mode)[0], robot.inverse(X, mode)[0])


@pytest.mark.parametrize("case", sorted(CASES))
def test_bodies_agree_between_the_float_and_protocol_paths(case):
    robot = robot_of(case)
    X, q, modes = reachable(robot, 80, 8)
    for mode in np.unique(modes, axis=0):
        rows = np.all(modes == mode, axis=1)
        terms = robot.chart_terms(tuple(X[rows].T), mode)
        arrays = robot.bodies(X[rows], q[rows])
        assert [b.name for b in terms.bodies] == [b.name for b in arrays]
        for body, array in zip(terms.bodies, arrays):
            assert (body.kind, body.radius, body.joints, body.fixed) == (
                array.kind, array.radius, array.joints, array.fixed)
            np.testing.assert_allclose(body.array(int(rows.sum())), array.vertices,
                                       atol=1e-9 * robot.length_scale)
