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


@pytest.mark.parametrize("name", [pytest.param(name, marks=pytest.mark.slow) if name == "delta"
                                  else name for name in ROBOTS])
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


def test_ranges_on_a_spatial_platform_say_so():
    data = preset("gough")
    data["legs"][0]["base"][0] = [0.96, 0.97]
    with pytest.raises(InputError, match="not yet"):
        load_robot(data).design_box.interval_robot()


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
