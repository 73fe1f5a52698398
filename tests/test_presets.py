"""The presets re-expressed in the leg library give today's answers: held against the
hand-written classes they replaced (tests/reference, commit 337ba1a).

The five-bar and the 3-RPR use the same formulas in the same order, so their watched
functions agree to the bit on floats, intervals and centred forms, and their maps are
identical; the Delta's frame arithmetic is grouped differently, so its values agree within a
few ulps and its maps have the same counts with measures inside each other's proven bounds.
"""

from __future__ import annotations

import numpy as np
import pytest
from reference.delta import Delta as HandDelta
from reference.fivebar import FiveBar as HandFiveBar
from reference.rpr3 import RPR3 as HandRPR3

from moveplan.aspects import free_aspects
from moveplan.core import arith
from moveplan.geometry.pairs import plan_pairs
from moveplan.robots import load_robot

PAIRS = {
    "fivebar": (HandFiveBar(), load_robot("fivebar")),
    "fivebar-limited-obstacle": (
        HandFiveBar(link_radius=0.1, joint_limits=[[-2.5, 2.0], [-3.0, 1.0]],
                    obstacles=load_robot({"type": "fivebar", "L0": 8, "L1": 7, "L2": 7,
                                          "L3": 5, "L4": 5, "obstacles": [
                                              {"type": "circle", "center": [4, -6],
                                               "radius": 1}]}).obstacles),
        load_robot({"type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 5, "L4": 5,
                    "link_radius": 0.1, "joint_limits": [[-2.5, 2.0], [-3.0, 1.0]],
                    "obstacles": [{"type": "circle", "center": [4, -6], "radius": 1}]})),
    "rpr3": (HandRPR3(), load_robot("rpr3")),
    "delta": (HandDelta(), load_robot("delta")),
}
#: the same formulas in the same order, on the same box: equal to the bit (the limited
#: five-bar's box is tighter in the leg library, which bounds each arm's arc, not its circle)
EXACT = {"fivebar", "rpr3"}


def _values(terms) -> list:
    out = [*terms.reach, *terms.serial, terms.det]
    for body in terms.bodies:
        out.extend(c for point in body.vertices for c in point)
    return out


def _ends(value):
    if isinstance(value, arith.Dual):
        value = value._tight(value.value, value.center, value.grad).value
    if arith.is_interval(value):
        return np.asarray(value.lo, dtype=float), np.asarray(value.hi, dtype=float)
    value = np.asarray(value, dtype=float)
    return value, value


@pytest.mark.parametrize("name", sorted(PAIRS))
def test_watched_functions_agree_with_the_hand_written_robot(name):
    hand, library = PAIRS[name]
    assert hand.to_json() == library.to_json()
    if name in EXACT:
        np.testing.assert_array_equal(library.workspace_bounds, hand.workspace_bounds)
    else:  # the same box, or a tighter one
        ours, theirs = library.workspace_bounds, hand.workspace_bounds
        assert np.all(ours[:, 0] >= theirs[:, 0] - 1e-12) and np.all(
            ours[:, 1] <= theirs[:, 1] + 1e-12)
    rng = np.random.default_rng(1)
    box = library.workspace_bounds
    X = rng.uniform(box[:, 0], box[:, 1], size=(2000, library.dof))
    width = (box[:, 1] - box[:, 0]) * rng.uniform(1e-4, 0.02, (len(X), 1))
    boxes = arith.box(X, X + width)
    for mode in library.working_modes():
        for coords in (tuple(X.T), boxes, arith.Dual.variables(boxes)):
            with np.errstate(invalid="ignore", divide="ignore"):
                a = _values(hand.chart_terms(coords, mode))
                b = _values(library.chart_terms(coords, mode))
            assert len(a) == len(b)
            for u, v in zip(a, b):
                (ulo, uhi), (vlo, vhi) = _ends(u), _ends(v)
                if name in EXACT:
                    np.testing.assert_array_equal(np.broadcast_to(ulo, vlo.shape), vlo)
                    np.testing.assert_array_equal(np.broadcast_to(uhi, vhi.shape), vhi)
                elif coords[0].__class__ is np.ndarray:  # floats: equal within rounding
                    p, r = np.broadcast_arrays(ulo, vlo)
                    both = np.isfinite(p) & np.isfinite(r)
                    assert np.max(np.abs(p[both] - r[both]) / (1.0 + np.abs(p[both])),
                                  initial=0) < 1e-13
                else:  # enclosures of the same function (grouped otherwise): they meet
                    lo = np.fmax(*np.broadcast_arrays(ulo, vlo))
                    hi = np.fmin(*np.broadcast_arrays(uhi, vhi))
                    assert not np.any(lo > hi)
        qa, va = hand.inverse(X, mode)
        qb, vb = library.inverse(X, mode)
        assert (va != vb).sum() <= 2  # (the hand 3-RPR's limits were closed, the chart open)
        both = va & vb
        np.testing.assert_allclose(qb[both], qa[both], rtol=0, atol=1e-12)
        hand_bodies, bodies = hand.bodies(X[both], qa[both]), library.bodies(X[both], qa[both])
        # the same bodies, and the same pairs checked (joint names may differ: J_i, B_i)
        assert plan_pairs(hand_bodies, 2) == plan_pairs(bodies, 2)
        for hx, lx in zip(hand_bodies, bodies):
            assert (hx.name, hx.kind, hx.radius, hx.fixed) == (lx.name, lx.kind, lx.radius,
                                                               lx.fixed)
            np.testing.assert_allclose(lx.vertices, hx.vertices, rtol=0, atol=1e-13)
        A1, B1 = hand.jacobians(X[both], qa[both])
        A2, B2 = library.jacobians(X[both], qa[both])
        np.testing.assert_allclose(A2, A1, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(B2, B1, rtol=1e-12, atol=1e-12)
    jb = library.joint_bounds
    q = rng.uniform(jb[:, 0], jb[:, 1], size=(2000, library.dof))
    (Xa, fa), (Xb, fb) = hand.direct(q), library.direct(q)
    assert np.array_equal(fa, fb)
    np.testing.assert_allclose(Xb[fb], Xa[fa], rtol=0, atol=1e-9)


MAPS = {"fivebar": dict(depth=8, q_depth=7), "fivebar-limited-obstacle": dict(depth=9),
        "rpr3": dict(depth=5, q_depth=4), "delta": dict(depth=4, joint_space=False)}


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(MAPS))
def test_aspect_maps_agree_with_the_hand_written_robot(name):
    hand, library = PAIRS[name]
    a, b = free_aspects(hand, **MAPS[name]), free_aspects(library, **MAPS[name])
    if name in EXACT:
        for x, y in zip([a.w_tree, *a.q_trees], [b.w_tree, *b.q_trees]):
            for key, value in x.to_arrays().items():
                np.testing.assert_array_equal(y.to_arrays()[key], value)
    assert [c.count_range for c in map(a.chart_count, range(len(a.charts)))] == [
        c.count_range for c in map(b.chart_count, range(len(b.charts)))]
    assert len(a.aspects) == len(b.aspects) and len(a.plain_aspects) == len(b.plain_aspects)
    for x, y in zip(a.aspects + a.plain_aspects, b.aspects + b.plain_aspects):
        assert (x.working_mode, x.det_sign) == (y.working_mode, y.det_sign)
        assert max(x.w_measure_bounds[0], y.w_measure_bounds[0]) <= min(
            x.w_measure_bounds[1], y.w_measure_bounds[1])
    for m, n in ((a.workspace_measure, b.workspace_measure),
                 (a.free_workspace_measure, b.free_workspace_measure)):
        assert max(m[1], n[1]) <= min(m[2], n[2])
