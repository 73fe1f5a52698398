"""Ranges on every leg kind and platform the proofs enclose (issue 26, item 1): the Delta's R, r,
L_a and L_b, a leg's base and attach points and its lengths on point, planar and translation
platforms. The interval robot's enclosures are checked against point designs drawn from the box,
and the Delta's against the hand-written Delta of tests/reference (plain numpy, written apart
from the library)."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest
from enclosure_check import check_enclosures
from reference.delta import Delta as HandDelta

from moveplan.certify.tolerance import certify_designs
from moveplan.errors import InputError
from moveplan.geometry.charts import ChartFunctions
from moveplan.robots import load_robot

PRESETS = Path(__file__).resolve().parents[1] / "moveplan" / "robots" / "presets"
EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
CRATE = {"type": "box", "name": "crate", "center": [[-0.01, 0.01], -0.05, [-0.94, -0.92]],
         "size": [0.16, 0.3, 0.2]}
DELTA = {"type": "delta", "R": [0.195, 0.205], "r": {"nominal": 0.05, "tol": 0.002},
         "L_a": [0.297, 0.303], "L_b": {"nominal": 0.8, "tol": 0.005}, "obstacles": [CRATE]}


def preset(name: str) -> dict:
    return json.loads((PRESETS / f"{name}.json").read_text())


def ranged(name: str, tol: float) -> dict:
    """A shipped description with ranges on its first leg's base and lengths and on its second
    leg's attach point (where it has one)."""
    data = preset(name)
    first, second = data["legs"][0], data["legs"][1]
    first["base"] = [[first["base"][0] - tol, first["base"][0] + tol], *first["base"][1:]]
    for key in ("proximal", "distal", "arm", "rod"):
        if key in first:
            first[key] = {"nominal": first[key], "tol": tol}
    if "attach" in second:
        a = second["attach"]
        second["attach"] = [a[0], [a[1] - tol, a[1] + tol], *a[2:]]
    return data


def rpr3() -> dict:
    """The 3-RPR as a leg-library description: RP legs on a planar platform, ranges on a base
    point and on two attach points."""
    base = [[0.0, 0.0], [15.91, 0.0], [0.0, 10.0]]
    attach = [[0.0, 0.0], [17.04, 0.0], [13.0, 16.54]]  # (the platform triangle, scaled)
    data = {"type": "parallel", "platform": "planar", "platform_body": "polygon",
            "legs": [{"kind": "RP", "base": b, "attach": a, "limits": [10.0, 32.0]}
                     for b, a in zip(base, attach)]}
    data["legs"][1]["base"] = [[15.86, 15.96], 0.0]
    data["legs"][1]["attach"] = [[16.99, 17.09], 0.0]
    data["legs"][2]["attach"] = [13.0, {"nominal": 16.54, "tol": 0.05}]
    return data


ROBOTS = {"delta": DELTA, "biglide": ranged("biglide", 0.01),
          "lineardelta": ranged("lineardelta", 0.005), "prr3": ranged("prr3", 0.01),
          "rrr3": ranged("rrr3", 0.01), "rpr3": rpr3()}


def pose_boxes(robot, count: int, rng, width: float = 0.04):
    bounds = robot.workspace_bounds
    span = bounds[:, 1] - bounds[:, 0]
    lower = bounds[:, 0] + rng.random((count, len(bounds))) * span * (1 - width)
    upper = lower + rng.uniform(0.0, width, (count, len(bounds))) * span
    upper[: count // 6] = lower[: count // 6]  # boxes of width zero
    return lower, upper


@pytest.mark.parametrize("name", [pytest.param(name, marks=pytest.mark.slow)
                                  if name in ("delta", "lineardelta") else name
                                  for name in ROBOTS])
def test_enclosures_hold_every_design_and_pose(name):
    """On boxes of poses, every watched function of every point design drawn from the box (its
    corners and random designs) at poses drawn from the pose box lies in the interval robot's
    enclosure (relative slack 1e-9 for the point designs' rounding), and a pair proven apart is
    apart for each of them where it reaches the pose."""
    robot = load_robot(ROBOTS[name])
    box = robot.design_box
    functions = ChartFunctions(box.interval_robot("outer"))
    rng = np.random.default_rng(sum(map(ord, name)))
    lower, upper = pose_boxes(box.interval_robot(), 120, rng)
    designs = np.vstack([box.corner(0), box.corner((1 << len(box)) - 1), box.sample(4, rng)])
    points = [ChartFunctions(box.design(values)) for values in designs]
    modes = range(len(functions.modes))
    if len(modes) > 2:  # (the Delta's 8: two of them, one per leg sign of leg 1)
        modes = [0, len(functions.modes) - 1]
    inside, apart_checked = check_enclosures(functions, points, lower, upper, modes, rng)
    assert inside > 500
    assert apart_checked > 100 or not functions.pairs


def test_the_delta_s_proven_signs_hold_on_the_hand_written_delta():
    """Where the interval Delta proves a leg reaches (and within its limit) and det A's sign on
    a box of poses, the hand-written Delta of each design drawn from the box reaches every pose
    drawn from it in that working mode, with B_ii of the mode's sign and det A of that sign."""
    box = load_robot(DELTA).design_box
    functions = ChartFunctions(box.interval_robot(), collisions=False)
    rng = np.random.default_rng(26)
    lower, upper = pose_boxes(box.interval_robot(), 300, rng, width=0.03)
    reach = functions.n_reach
    det = functions.n_reach + functions.n_serial
    designs = np.vstack([box.corners()[[0, 5, 10, 15]], box.sample(4, rng)])
    checked = signed = 0
    for m, mode in enumerate(functions.modes):
        lo, hi = functions.enclosures(lower, upper, m)
        reached = np.all(lo[:reach] > 0, axis=0)
        sign = np.where(lo[det] > 0, 1, np.where(hi[det] < 0, -1, 0))
        for values in designs:
            R, r, L_a, L_b = values[:4]
            hand = HandDelta(R, r, L_a, L_b)
            X = (lower + rng.random(lower.shape) * (upper - lower))[reached]
            q, valid = hand.inverse(X, mode)
            assert valid.all()
            A, B = hand.jacobians(X, q)
            assert np.all(np.sign(B) == mode)  # (B's diagonal, (N, 3))
            proven = sign[reached] != 0
            assert np.all(np.sign(np.linalg.det(A[proven])) == sign[reached][proven])
            checked += len(X)
            signed += int(proven.sum())
    assert checked > 300 and signed > 300


def test_the_delta_s_plates_follow_its_ranged_r_and_r():
    """The Delta's base plate is R + 0.02 and its platform plate r when the file leaves them
    out: a range on R or r then changes a body, and the outer and inner interval robots bound
    the plates of every design."""
    box = load_robot(DELTA).design_box
    assert box.changes_bodies
    outer, inner = box.interval_robot("outer").point, box.interval_robot("inner").point
    assert outer.base_radius >= 0.205 + 0.02 and inner.base_radius <= 0.195 + 0.02
    assert outer.platform_radius >= box.upper[1] and inner.platform_radius <= box.lower[1]
    assert outer.base_radius - (0.205 + 0.02) < 1e-15
    fixed = load_robot({"type": "delta", "L_b": [0.79, 0.81], "base_radius": 0.3,
                        "platform_radius": 0.06}).design_box
    assert not fixed.changes_bodies


@pytest.mark.slow
def test_the_delta_crate_cycle_is_feasible_for_every_design():
    """A short move above the crate is certified for every Delta within millimetres of R, r,
    L_a and L_b, with a crate placed within a centimetre; each corner design, alone, agrees."""
    data = copy.deepcopy(DELTA)
    path = np.array([[-0.1, 0.05, -0.62], [0.1, 0.05, -0.62]])
    result = certify_designs(data, path)
    assert result.verdict == "feasible", result.summary()
    box = load_robot(data).design_box
    from moveplan.certify import certify_path

    for values in box.corners()[[0, 15]]:
        assert certify_path(box.design(values), path).feasible


def test_a_platform_polygon_that_flips_is_refused():
    data = preset("rrr3")
    a = data["legs"][2]["attach"]
    data["legs"][2]["attach"] = [a[0], [-abs(a[1]) - 1.0, abs(a[1]) + 1.0]]
    with pytest.raises(InputError, match="flips over"):
        load_robot(data).design_box.interval_robot()


def gough() -> dict:
    """The README's Gough-Stewart platform with two base joints and an attach point within
    1 mm (examples/gough_tol.json)."""
    return json.loads((EXAMPLES / "gough_tol.json").read_text())


def _rotation(angles: np.ndarray) -> tuple[np.ndarray, list[np.ndarray]]:
    """R = Rz(yaw) Ry(pitch) Rx(roll) of (N, 3) angles and its three partial derivatives."""
    def rx(a, d=False):
        c, s = np.cos(a), np.sin(a)
        o, z = np.ones_like(a), np.zeros_like(a)
        rows = ([[z, z, z], [z, -s, -c], [z, c, -s]] if d else
                [[o, z, z], [z, c, -s], [z, s, c]])
        return np.moveaxis(np.array(rows), -1, 0)

    def ry(a, d=False):
        c, s = np.cos(a), np.sin(a)
        o, z = np.ones_like(a), np.zeros_like(a)
        rows = ([[-s, z, c], [z, z, z], [-c, z, -s]] if d else
                [[c, z, s], [z, o, z], [-s, z, c]])
        return np.moveaxis(np.array(rows), -1, 0)

    def rz(a, d=False):
        c, s = np.cos(a), np.sin(a)
        o, z = np.ones_like(a), np.zeros_like(a)
        rows = ([[-s, -c, z], [c, -s, z], [z, z, z]] if d else
                [[c, -s, z], [s, c, z], [z, z, o]])
        return np.moveaxis(np.array(rows), -1, 0)

    r, p, y = angles.T
    R = rz(y) @ ry(p) @ rx(r)
    return R, [rz(y) @ ry(p) @ rx(r, True), rz(y) @ ry(p, True) @ rx(r),
               rz(y, True) @ ry(p) @ rx(r)]


@pytest.mark.slow  # (the hexapod near Fichter's singularity, fast, faces the same numpy check)
def test_the_gough_platform_s_enclosures_hold_every_design():
    """Ranges on a spatial platform: on boxes of poses about home, the interval robot's
    enclosures hold every point design's watched functions, and where it proves the legs within
    their strokes and det A's sign, a hexapod written here in plain numpy (leg i: p + R a_i -
    b_i; A = dF/dX of F_i = |p + R a_i - b_i|^2 - q_i^2) agrees for each design."""
    box = load_robot(gough()).design_box
    robot = box.interval_robot("outer")
    functions = ChartFunctions(robot)
    rng = np.random.default_rng(6)
    count = 100
    centre = np.column_stack([rng.uniform(-0.1, 0.1, (count, 2)), rng.uniform(0.95, 1.3, count),
                              rng.uniform(-0.15, 0.15, (count, 3))])
    half = rng.uniform(0.0, 1.0, (count, 6)) * [0.004, 0.004, 0.004, 0.008, 0.008, 0.008]
    half[: count // 6] = 0.0
    lower, upper = centre - half, centre + half
    designs = np.vstack([box.corners()[[0, 3, 5, 6]], box.sample(2, rng)])
    points = [ChartFunctions(box.design(values)) for values in designs]
    inside, apart_checked = check_enclosures(functions, points, lower, upper, [0], rng)
    assert inside > 1000 and apart_checked > 100
    kinematic = ChartFunctions(robot, collisions=False)  # (the same terms, no pairs)
    lo, hi = kinematic.enclosures(lower, upper, 0)
    reach, det = kinematic.n_reach, kinematic.n_reach + kinematic.n_serial
    within = np.all(lo[:reach] > 0, axis=0)
    sign = np.where(lo[det] > 0, 1, np.where(hi[det] < 0, -1, 0))
    assert within.sum() > 60 and (sign[within] != 0).sum() > 60
    limits = np.array([leg["limits"] for leg in preset("gough")["legs"]])
    signed = 0
    for values in designs:
        data = box.design_data(values)
        base = np.array([leg["base"] for leg in data["legs"]], dtype=float)
        attach = np.array([leg["attach"] for leg in data["legs"]], dtype=float)
        X = (lower + rng.random(lower.shape) * (upper - lower))[within]
        R, rates = _rotation(X[:, 3:])
        v = X[:, None, :3] + np.einsum("nij,kj->nki", R, attach) - base  # (N, 6, 3)
        length = np.linalg.norm(v, axis=2)
        assert np.all((length > limits[:, 0]) & (length < limits[:, 1]))
        angular = [np.einsum("nki,nki->nk", v, np.einsum("nij,kj->nki", d, attach))
                   for d in rates]
        A = 2.0 * np.concatenate([v, np.stack(angular, axis=2)], axis=2)
        proven = sign[within] != 0
        assert np.all(np.sign(np.linalg.det(A[proven])) == sign[within][proven])
        signed += int(proven.sum())
    assert signed > 300


def _hand_det(X: np.ndarray, base: np.ndarray, attach: np.ndarray) -> np.ndarray:
    """det A of the plain-numpy hexapod (see the test above) at poses X (N, 6)."""
    R, rates = _rotation(X[:, 3:])
    v = X[:, None, :3] + np.einsum("nij,kj->nki", R, attach) - base
    angular = [np.einsum("nki,nki->nk", v, np.einsum("nij,kj->nki", d, attach)) for d in rates]
    return np.linalg.det(2.0 * np.concatenate([v, np.stack(angular, axis=2)], axis=2))


def test_det_a_s_sign_near_fichter_s_singularity_holds_every_design():
    """Adversarial: with strokes wide enough, the hexapod turned about z at home height is
    singular near 90 deg (Fichter), at a yaw that moves by about 0.6 deg over the box of designs
    (an attach point within 3 cm, a base joint within 1 mm). On small pose boxes across that
    band, a sign proven for every design is each design's (corners and random designs, plain
    numpy); and none is proven on boxes where two corner designs disagree. (An enclosure that
    took one end of the attach range instead of the range proves wrong signs here.)"""
    data = preset("gough")
    for leg in data["legs"]:
        leg["limits"] = [0.5, 3.0]
        leg.pop("cone_deg")
    data["legs"][0]["base"][0] = [0.9649, 0.9669]
    data["legs"][1]["attach"][1] = {"nominal": data["legs"][1]["attach"][1], "tol": 0.03}
    box = load_robot(data).design_box
    functions = ChartFunctions(box.interval_robot(), collisions=False)
    rng = np.random.default_rng(90)
    count = 400
    lower = np.zeros((count, 6))
    lower[:, 2] = rng.uniform(0.99, 1.01, count)
    lower[:, 5] = np.radians(rng.uniform(80.0, 100.0, count))
    lower[:, 3:5] = np.radians(rng.uniform(-0.1, 0.1, (count, 2)))
    upper = lower + rng.uniform(0.0, 1.0, (count, 6)) * [1e-5, 1e-5, 1e-5, 2e-5, 2e-5, 2e-5]
    lo, hi = functions.enclosures(lower, upper, 0)
    det = functions.n_reach + functions.n_serial
    sign = np.where(lo[det] > 0, 1, np.where(hi[det] < 0, -1, 0))
    corner_signs = []
    for values in np.vstack([box.corners(), box.sample(6, rng)]):
        design = box.design_data(values)
        base = np.array([leg["base"] for leg in design["legs"]], dtype=float)
        attach = np.array([leg["attach"] for leg in design["legs"]], dtype=float)
        for X in (lower, upper, lower + rng.random(lower.shape) * (upper - lower)):
            hand = np.sign(_hand_det(X, base, attach))
            assert np.all(hand[sign != 0] == sign[sign != 0])
        corner_signs.append(np.sign(_hand_det(lower, base, attach)))
    disagree = np.ptp(np.array(corner_signs), axis=0) > 0
    assert disagree.sum() > 5 and np.all(sign[disagree] == 0)
    assert (sign == 1).sum() > 50 and (sign == -1).sum() > 50


@pytest.mark.slow  # (every line also run by the fast tests)
def test_the_gough_platform_s_verdicts_for_every_design():
    """The README's: a yaw and lift within the strokes is feasible for every design, the 90 deg
    yaw at home height (strokes met near 78 deg) infeasible for every design; corner designs
    agree."""
    from moveplan.certify import certify_path

    deg = np.pi / 180
    data = gough()
    box = load_robot(data).design_box
    for path, verdict in (([[0, 0, 1.0, 0, 0, 0], [0.05, 0, 1.1, 0, 5 * deg, 30 * deg]],
                           "feasible"),
                          ([[0, 0, 1.0, 0, 0, 0], [0, 0, 1.0, 0, 0, 90 * deg]], "infeasible")):
        path = np.array(path)
        cert = certify_designs(data, path)
        assert cert.verdict == verdict and cert.proof, cert.summary()
        for values in box.corners()[[0, 7]]:
            assert certify_path(box.design(values), path).feasible == (verdict == "feasible")


def test_the_gough_platform_s_box_of_poses_is_proven_for_every_design():
    """The README's: a box of poses about home proven in one chart for every design, and at
    corner designs alone."""
    from moveplan.verification import verify
    from moveplan.verification.tolerance import verify_designs

    deg = np.pi / 180
    poses = [[-0.05, 0.05], [-0.05, 0.05], [1.0, 1.1], [-2 * deg, 2 * deg], [-2 * deg, 2 * deg],
             [-5 * deg, 5 * deg]]
    answer = verify_designs(gough(), poses)
    assert answer.status == "proven", answer.headline()
    box = load_robot(gough()).design_box
    for values in box.corners()[[0, 7]]:
        assert verify(box.design(values), poses).status == "proven"


@pytest.mark.parametrize("name", ROBOTS)
def test_the_interval_robot_s_workspace_holds_every_design_s(name):
    """Random designs' workspace boxes (and the corners') lie in the interval robot's, also
    where one range moves several legs (the Delta's R and r)."""
    box = load_robot(ROBOTS[name]).design_box
    bounds = box.interval_robot().workspace_bounds
    rng = np.random.default_rng(3)
    for values in np.vstack([box.corners(), box.sample(30, rng)]):
        inner = box.design(values).workspace_bounds
        assert np.all(bounds[:, 0] <= inner[:, 0]) and np.all(inner[:, 1] <= bounds[:, 1])


@pytest.mark.slow
def test_a_delta_plan_for_every_design_is_followed_by_each_design():
    """plan_designs on the Delta with its lengths and the crate within tolerances: the path it
    returns, certified alone at corner designs in the chart the plan names, is feasible, and the
    hand-written Delta of each reaches every pose of it densely in that working mode."""
    from moveplan.certify import certify_path
    from moveplan.planning.tolerance import plan_designs

    data = {**DELTA, "r": 0.05}  # (four ranges: R, L_a, L_b and the crate's centre)
    answer = plan_designs(data, (-0.1, 0.05, -0.62), (0.1, 0.05, -0.75), seed=2, time=1.0)
    assert answer.status == "solved" and answer.proof, answer.result.reason
    result = answer.result
    chart = (result.working_mode, result.det_sign)
    box = load_robot(data).design_box
    t = np.linspace(0.0, 1.0, 101)[:, None]
    poses = np.concatenate([a + t * (b - a) for a, b in zip(result.X[:-1], result.X[1:])])
    for values in box.corners()[[0, (1 << len(box)) - 1]]:
        design = box.design(values)
        cert = certify_path(design, result.X, charts=[chart])
        assert cert.feasible and cert.proof, values
        R, L_a, L_b = values[:3]
        _, valid = HandDelta(R, 0.05, L_a, L_b).inverse(poses, result.working_mode)
        assert valid.all(), values
