"""No two proofs of the library contradict each other (issue 27, item 3).

On random designs of every robot (five-bar, 3-RPR, Delta: random lengths, random obstacles where
the robot takes them, small depths), pose pairs are drawn at the centres of cells proven inside,
on cell faces and corners exactly, a few ulps either side of them, and (3-RPR) with phi a few
turns away. Whenever ``certify_path`` proves the straight segment between two poses feasible in
a chart, the two poses lie in one aspect of that chart, so:

- ``chart_status`` proves neither out of the chart;
- ``locate(proven=True)`` never proves one in an aspect and the other out of it (nor, where the
  chart's count is exact, the two in two different aspects);
- ``outer_component`` never says -1 (proven out of the chart) for either, and gives both the
  same outer component;
- ``plan`` never answers a proven ``infeasible``, ``invalid_start`` or ``invalid_goal``.

Independently of the location code, every pose's leaves are recomputed by comparing it with
every leaf box (plain numpy), and the chart statuses are checked against them: a pose in a
closed cell proven inside (outside) a chart is never proven out of (in) it. Independently of
the components' numbering, every attached leaf's proven destination is checked against the
INSIDE leaves it touches (its points on their shared face lie in their closed cells).

Two hypothesis profiles, as in ``test_fuzz.py``: ``proofs`` (the default: a few derandomized
designs per robot, bounded) and ``long`` (on demand, random, many more)::

    HYPOTHESIS_PROFILE=long python -m pytest tests/test_proofs_agree.py
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, assume, event, given, settings
from hypothesis import strategies as st

from moveplan.aspects import free_aspects
from moveplan.certify import certify_path
from moveplan.errors import RobotDefinitionError
from moveplan.planning import plan
from moveplan.regions import INSIDE, OUTSIDE
from moveplan.robots.base import Obstacle
from moveplan.robots.delta import Delta
from moveplan.robots.fivebar import FiveBar
from moveplan.robots.rpr3 import RPR3

LONG = os.environ.get("HYPOTHESIS_PROFILE") == "long"
_CHECKS = [HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much]
# (no shrinking: every example builds a map; the failing one is printed as drawn)
_PHASES = [Phase.explicit, Phase.reuse, Phase.generate]
settings.register_profile("proofs", max_examples=2, deadline=None, derandomize=True,
                          database=None, suppress_health_check=_CHECKS, phases=_PHASES)
settings.register_profile("proofs-long", max_examples=30, deadline=None,
                          suppress_health_check=_CHECKS, phases=_PHASES)
PROFILE = settings.get_profile("proofs-long" if LONG else "proofs")
PROOF_FAILURES = ("infeasible", "invalid_start", "invalid_goal")


# ------------------------------------------------------------------------------ designs
def _circle(data, box, small):
    centre = [data.draw(st.floats(lo, hi)) for lo, hi in box]
    return Obstacle("circle", center=tuple(centre), radius=data.draw(st.floats(*small)))


def _triangle(data, box, size):
    x = data.draw(st.floats(box[0][0], box[0][1]))
    y = data.draw(st.floats(box[1][0], box[1][1]))
    return Obstacle("polygon", points=((x, y), (x + size, y), (x + 0.5 * size, y + size)))


@st.composite
def fivebars(draw):
    lengths = {name: draw(st.floats(3.0, 9.0)) for name in ("L1", "L2", "L3", "L4")}
    L0 = draw(st.floats(2.0, 10.0))
    obstacles = []
    kind = draw(st.sampled_from(["none", "circle", "triangle", "base box"]))
    if kind == "circle":
        obstacles.append(_circle(_Drawer(draw), [(-2.0, 12.0), (-8.0, 8.0)], (0.3, 1.5)))
    elif kind == "triangle":
        obstacles.append(_triangle(_Drawer(draw), [(-2.0, 12.0), (-8.0, 8.0)], 1.5))
    elif kind == "base box":  # a box just below the base, whose upper face is a cell face
        top = -draw(st.sampled_from([0.0, 1e-16, 0.625]))
        obstacles.append(Obstacle("polygon", points=((2.0, top - 1.0), (6.0, top - 1.0),
                                                     (6.0, top), (2.0, top))))
    try:
        return FiveBar(L0, lengths["L1"], lengths["L2"], lengths["L3"], lengths["L4"],
                       obstacles=tuple(obstacles))
    except RobotDefinitionError:
        assume(False)


class _Drawer:
    """``data.draw`` for the helpers above, from a composite strategy's ``draw``."""

    def __init__(self, draw):
        self._draw = draw

    def draw(self, strategy):
        return self._draw(strategy)


@st.composite
def rpr3s(draw):
    # (the lower ends of the ranges, hypothesis's first draws, give a design with aspects)
    scale = draw(st.floats(1.0, 1.25))
    base = ((0.0, 0.0), (15.91 * scale, 0.0), (draw(st.floats(-3.0, 3.0)), 10.0 * scale))
    low = draw(st.floats(8.0, 12.0))
    limits = ((low, low + draw(st.floats(20.0, 26.0))),) * 3
    obstacles = ()
    if draw(st.booleans()):
        obstacles = (_circle(_Drawer(draw), [(-10.0, 25.0), (-15.0, 20.0)], (0.5, 2.0)),)
    try:
        return RPR3(base=base, joint_limits=limits, obstacles=obstacles)
    except RobotDefinitionError:
        assume(False)


@st.composite
def deltas(draw):
    try:
        return Delta(R=draw(st.floats(0.16, 0.24)), r=draw(st.floats(0.04, 0.07)),
                     L_a=draw(st.floats(0.26, 0.34)), L_b=draw(st.floats(0.7, 0.9)))
    except RobotDefinitionError:
        assume(False)


# ------------------------------------------------------------------------------ poses
def brute_holding(tree, points: np.ndarray) -> list[np.ndarray]:
    """Independent of the location code: per point, the leaves whose closed box holds it
    (plain comparisons with every leaf box; the glued faces of a periodic axis are one)."""
    boxes = tree.leaf_boxes()
    lo, hi = tree.box[:, 0], tree.box[:, 1]
    out = []
    for p in points:
        inside = (boxes[:, :, 0] <= p) & (p <= boxes[:, :, 1])
        glued = tree.periodic & (((p == lo) & (boxes[:, :, 1] == hi))
                                 | ((p == hi) & (boxes[:, :, 0] == lo)))
        out.append(np.flatnonzero(np.all(inside | glued, axis=1)))
    return out


def special_points(box: np.ndarray, rng) -> np.ndarray:
    """The corners of a leaf box (n, 2), the centres of its faces, and those points moved a
    few ulps out or in along every axis at once."""
    n = len(box)
    corners = np.array([[box[i, (k >> i) & 1] for i in range(n)] for k in range(1 << n)])
    centre = box.mean(axis=1)
    faces = []
    for i in range(n):
        for side in (0, 1):
            face = centre.copy()
            face[i] = box[i, side]
            faces.append(face)
    points = np.vstack([corners, faces])
    ulps = rng.integers(-3, 4, size=points.shape)
    moved = points.copy()
    for _ in range(3):
        step = np.sign(ulps)
        moved = np.where(ulps != 0, np.nextafter(moved, moved + step), moved)
        ulps = ulps - step
    return np.vstack([points, moved])


def pose_pairs(amap, rng, count: int, plain: bool) -> list[tuple[np.ndarray, np.ndarray]]:
    """Short pairs: the centre of a leaf proven inside some chart (the anchor), and a pose of a
    leaf at most two faces away (any label: inside, undecided, attached or not, next to an
    outside one): its centre, a point inside it, or a special point of its box; a third of the
    pairs start from a leaf that borders an OUTSIDE one. Five-bars also get poses on and a few
    ulps off the base line y = 0, a cell face that is a chart boundary on every five-bar."""
    tree = amap.w_tree
    channels = [amap.layout.chart_channel(c, not plain) for c in range(len(amap.charts))]
    classes = np.array([tree.leaf_class(ch) for ch in channels])  # (C, L)
    inside = np.flatnonzero((classes == INSIDE).any(axis=0))
    if not inside.size:  # nothing proven inside: faces of undecided leaves still count
        inside = np.arange(tree.n_leaves)
    boxes = tree.leaf_boxes()
    adjacency = tree.adjacency()
    # leaves next to a leaf outside some chart they are not outside of
    edge = adjacency.tocoo()
    bordering = np.unique(edge.row[((classes[:, edge.col] == OUTSIDE)
                                    & (classes[:, edge.row] != OUTSIDE)).any(axis=0)])
    periodic = np.asarray(amap.robot.pose_periodic, dtype=bool)
    pairs = []
    for index in range(count):
        if index % 3 == 2 and bordering.size:
            other = rng.choice(bordering)
            near = adjacency[other].indices
            near = near[np.isin(near, inside)]
            leaf = rng.choice(near) if near.size else rng.choice(inside)
        else:
            leaf = rng.choice(inside)
            other = leaf
            for _ in range(rng.integers(0, 3)):  # zero, one or two faces away
                step = adjacency[other].indices
                other = rng.choice(step) if step.size else other
        box = boxes[other]
        kind = rng.integers(3)
        if kind == 0:
            a = box.mean(axis=1)
        elif kind == 1:
            a = box[:, 0] + rng.random(tree.n) * (box[:, 1] - box[:, 0])
        else:
            points = special_points(box, rng)
            a = points[rng.integers(len(points))]
        b = boxes[leaf].mean(axis=1)
        if rng.random() < 0.5:
            a, b = b, a
        if periodic.any() and rng.random() < 0.3:  # a few turns away (wrapped with rounding)
            b = b + np.where(periodic, 2 * math.pi * rng.integers(-3, 4), 0.0)
        pairs.append((a, b))
    if amap.robot.type_name == "fivebar":
        cell = (tree.box[1, 1] - tree.box[1, 0]) / (1 << tree.max_depth)
        for _ in range(max(count // 4, 2)):
            x = rng.uniform(0.0, amap.robot.L0)
            y = rng.choice([0.0, 5e-324, 1e-16, 2e-16, 8e-16]) * rng.choice([-1, 1])
            pairs.append((np.array([x, y]), np.array([x, np.copysign(3 * cell, y)])))
    return pairs


# ------------------------------------------------------------------------------ the check
def chart_index(amap, verdict) -> int:
    return next(c for c, chart in enumerate(amap.charts)
                if (chart.working_mode, chart.det_sign) == (verdict.working_mode,
                                                            verdict.det_sign))


def check_statuses_against_cells(amap, points: np.ndarray, plain: bool) -> None:
    """A pose in a closed leaf proven inside (outside) a chart is never proven out (in)."""
    tree = amap.w_tree
    wrapped = amap.robot.wrap_poses(points)
    exact = np.all(wrapped == points, axis=1)
    status = amap.chart_status(points, collisions=not plain)
    for i, leaves in enumerate(brute_holding(tree, wrapped)):
        if not exact[i] or not leaves.size:
            continue
        for c in range(len(amap.charts)):
            cls = tree.leaf_class(amap.layout.chart_channel(c, not plain))[leaves]
            if (cls == INSIDE).any():
                assert status[i, c] != -1, (points[i], c)
            if (cls == OUTSIDE).any():
                assert status[i, c] != 1, (points[i], c)


def check_destinations(amap) -> None:
    """Independent of the components code's numbering: an attached leaf's points on a face it
    shares with an INSIDE leaf lie in that leaf's closed cell, so its proven destination is
    that leaf's component (recomputed from the face adjacency, every channel)."""
    tree = amap.w_tree
    adjacency = tree.adjacency().tocoo()
    a, b = adjacency.row, adjacency.col
    for channel in range(amap.layout.channels):
        comps = amap.components(channel)
        cls = tree.leaf_class(channel)
        touching = (cls[a] != INSIDE) & (cls[a] != OUTSIDE) & (comps.destination[a] >= 0) \
            & (cls[b] == INSIDE)
        assert np.array_equal(comps.destination[a[touching]], comps.labels[b[touching]]), \
            channel


def check_pair(amap, a: np.ndarray, b: np.ndarray, plain: bool, planned: list) -> int:
    """The checks of the module docstring for one pair; returns how many charts the segment
    was proven feasible in."""
    robot = amap.robot
    cert = certify_path(robot, np.stack([a, b]), collisions=not plain)
    proven = [v for v in cert.candidates if v.feasible and v.proof]
    if not proven:
        return 0
    both = np.stack([a, b])
    status = amap.chart_status(both, collisions=not plain)
    hits, sure = amap.locate(both, collisions=not plain, proven=True)
    aspects = amap.plain_aspects if plain else amap.aspects
    for verdict in proven:
        c = chart_index(amap, verdict)
        where = (a.tolist(), b.tolist(), amap.charts[c].label())
        assert status[0, c] != -1 and status[1, c] != -1, where
        outer = amap.outer_component(both, c, collisions=not plain)
        assert -1 not in outer.tolist(), (where, outer)
        if np.all(outer >= 0):
            assert outer[0] == outer[1], (where, outer)
        columns = [k for k, aspect in enumerate(aspects) if aspect.chart == c]
        proven_in = hits[:, columns] & sure[:, columns]
        proven_out = ~hits[:, columns] & sure[:, columns]
        assert not np.any(proven_in[0] & proven_out[1]), where
        assert not np.any(proven_in[1] & proven_out[0]), where
        if amap.chart_count(c, collisions=not plain).exact:
            assert not np.any(proven_in[0] & proven_in[1].any() & ~proven_in[1]), where
    if planned is not None:
        result = plan(robot, a, b, aspect_map=amap, time=0.05, seed=1, attempts=1,
                      collisions=not plain)
        assert result.status not in PROOF_FAILURES or not result.proof, \
            (a.tolist(), b.tolist(), result.status, result.reason)
        planned.append(result.status)
    return len(proven)


def check_map(amap, seed: int, pairs: int, plans: int, plain: bool = False) -> dict:
    rng = np.random.default_rng(seed)
    tree = amap.w_tree
    assert tree.certified
    check_destinations(amap)
    chosen = pose_pairs(amap, rng, pairs, plain)
    check_statuses_against_cells(amap, np.array([p for pair in chosen for p in pair]), plain)
    planned: list = []
    feasible = 0
    for index, (a, b) in enumerate(chosen):
        feasible += check_pair(amap, a, b, plain, planned if index < plans else None) > 0
    return {"feasible": feasible, "planned": planned}


# ------------------------------------------------------------------------------ the tests
@pytest.mark.slow
@PROFILE
@given(robot=fivebars(), depth=st.sampled_from([7, 6]), seed=st.integers(0, 2**31))
def test_no_two_proofs_contradict_on_five_bars(robot, depth, seed):
    amap = free_aspects(robot, depth=depth, joint_space=False)
    found = check_map(amap, seed, pairs=40 if LONG else 16, plans=8 if LONG else 3)
    event(f"five-bar pairs certified: {found['feasible'] > 0}")


@pytest.mark.slow
@PROFILE
@given(robot=rpr3s(), depth=st.sampled_from([5, 4]), seed=st.integers(0, 2**31))
def test_no_two_proofs_contradict_on_3rprs(robot, depth, seed):
    amap = free_aspects(robot, depth=depth, joint_space=False)
    found = check_map(amap, seed, pairs=30 if LONG else 10, plans=6 if LONG else 2)
    event(f"3-RPR pairs certified: {found['feasible'] > 0}")


@pytest.mark.slow
@settings(PROFILE, max_examples=8 if LONG else 1)
@given(robot=deltas(), seed=st.integers(0, 2**31))
def test_no_two_proofs_contradict_on_deltas(robot, seed):
    # the Delta's collision functions cost seconds per batch: its plain charts (kinematics
    # only) are checked in the default run, its free charts in the long one
    amap = free_aspects(robot, depth=4, joint_space=False)
    check_map(amap, seed, pairs=8, plans=2, plain=True)
    if LONG:
        check_map(amap, seed + 1, pairs=3, plans=1, plain=False)


@pytest.mark.slow  # (a cross-check of two proofs: CI's profile)
def test_the_issue_pairs_agree(robot, amap):
    """The starts of the issue: (4, y) for y in [-8e-16, -1e-16] and the goal (4, -3)."""
    planned: list = []
    for y in np.linspace(-8e-16, -1e-16, 12):
        assert check_pair(amap, np.array([4.0, y]), np.array([4.0, -3.0]), False, planned)
    assert set(planned) == {"solved"}


@pytest.mark.slow
@pytest.mark.parametrize("top", [0.0, -1e-16])
def test_a_box_just_below_the_base_agrees(top):
    box = Obstacle("polygon", points=((2.0, top - 1.0), (6.0, top - 1.0), (6.0, top),
                                      (2.0, top)))
    robot = FiveBar(obstacles=(box,))
    amap = free_aspects(robot, depth=7, joint_space=False)
    planned: list = []
    for y in (-1e-16, -4e-16, 1e-16):
        check_pair(amap, np.array([1.0, y]), np.array([1.0, -2.0]), False, planned)
        check_pair(amap, np.array([7.0, y]), np.array([7.0, -2.5]), False, planned)
    check_map(amap, 7, pairs=10, plans=2)
