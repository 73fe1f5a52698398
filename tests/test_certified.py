"""Certified verdicts end to end: proven labels, proven counts, exact point location, proven
answers of plan(), checked against independent dense evaluations."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from moveplan.aspects import free_aspects
from moveplan.core.arith import NEGATIVE, POSITIVE
from moveplan.geometry.charts import ChartFunctions
from moveplan.planning import plan
from moveplan.regions import INSIDE, OUTSIDE
from moveplan.robots import FiveBar, Obstacle, load_robot


def chart_truth(robot, functions, chart, X, free=True):
    """(N,) bool: X lies in the chart, from the floating-point watched functions."""
    m = functions.modes.index(tuple(chart.working_mode))
    values = functions.point_values(X, m, collisions=free)
    return np.all(values[functions.chart_functions(chart.det_sign, free)] > 0, axis=0)


@pytest.fixture(scope="module")
def rpr3_map():
    return free_aspects(load_robot("rpr3"), depth=5, joint_space=False)


@pytest.fixture(scope="module")
def crowded_map():
    """A five-bar among four obstacles: 66 watched functions per mode, more than one 64-bit
    word of the classifier's state."""
    pieces = tuple(Obstacle("polygon", points=((x, -3.0), (x + 1.0, -3.0), (x + 0.5, -1.5),
                                               (x + 0.2, -2.0), (x + 0.8, -1.2), (x, -1.0)))
                   for x in (-4.0, 6.0))
    disks = (Obstacle("circle", center=(4.0, 9.0), radius=0.7),
             Obstacle("circle", center=(-2.0, 5.0), radius=0.5))
    return free_aspects(FiveBar(obstacles=pieces + disks), depth=6, joint_space=False)


@pytest.mark.parametrize("name", ["fivebar", "rpr3", "crowded"])
def test_dense_points_agree_with_every_proven_cell(name, amap, rpr3_map, crowded_map):
    """Dense random poses inside INSIDE cells all lie in the chart; inside OUTSIDE cells none
    do (every chart channel, free and plain)."""
    amap = {"fivebar": amap, "rpr3": rpr3_map, "crowded": crowded_map}[name]
    if name == "crowded":
        assert ChartFunctions(amap.robot).n_functions > 64
    robot = amap.robot
    functions = ChartFunctions(robot)
    tree = amap.w_tree
    boxes = tree.leaf_boxes()
    rng = np.random.default_rng(1)
    for _ in range(3):
        X = boxes[:, :, 0] + (boxes[:, :, 1] - boxes[:, :, 0]) * rng.random(boxes.shape[:2])
        for c, chart in enumerate(amap.charts):
            for free in (True, False):
                cls = tree.leaf_class(amap.layout.chart_channel(c, free))
                truth = chart_truth(robot, functions, chart, X, free)
                assert np.all(truth[cls == INSIDE]), (name, c, free)
                assert not np.any(truth[cls == OUTSIDE]), (name, c, free)


@pytest.mark.slow
def test_every_pose_in_a_free_chart_is_located_in_one_of_its_aspects(amap):
    """Exact point location: 400,000 random poses, none in a free chart but in no aspect of
    it (the corner-sampled map missed a few hundred), and never in two aspects of a chart."""
    robot = amap.robot
    functions = ChartFunctions(robot)
    rng = np.random.default_rng(4)
    box = robot.workspace_bounds
    X = rng.uniform(box[:, 0], box[:, 1], size=(400_000, 2))
    hits = amap.locate(X)
    for c, chart in enumerate(amap.charts):
        columns = [k for k, a in enumerate(amap.aspects) if a.chart == c]
        located = hits[:, columns].sum(axis=1)
        truth = chart_truth(robot, functions, chart, X)
        assert np.array_equal(located >= 1, truth), c
        assert located.max() <= 1, c


def test_proven_chart_status_matches_the_floating_point_verdict(amap):
    rng = np.random.default_rng(8)
    box = amap.robot.workspace_bounds
    X = rng.uniform(box[:, 0], box[:, 1], size=(20_000, 2))
    status = amap.chart_status(X)
    functions = ChartFunctions(amap.robot)
    for c, chart in enumerate(amap.charts):
        truth = chart_truth(amap.robot, functions, chart, X)
        assert np.all(truth[status[:, c] == POSITIVE]) and not np.any(
            truth[status[:, c] == NEGATIVE])
        assert np.mean(status[:, c] != 0) > 0.999  # points are decided, not left open


@pytest.mark.slow
def test_thin_collision_strips_are_never_stepped_over():
    """A circle of radius 0.03 where the links sweep past it cuts thin strips through W. The
    corner-sampled map steps over them and reports too few aspects, silently; the certified
    map's range always holds the true count (from a dense grid, components over 0.05)."""
    robot = FiveBar(obstacles=(Obstacle("circle", center=(9.0, 1.0), radius=0.03),))
    certified = free_aspects(robot, depth=8, joint_space=False)
    sampled = free_aspects(robot, depth=8, joint_space=False, method="sampled")
    assert not certified.certified
    functions = ChartFunctions(robot)
    box = robot.workspace_bounds
    shape = (1600, 2000)
    xs = np.linspace(box[0, 0], box[0, 1], shape[0])
    ys = np.linspace(box[1, 0], box[1, 1], shape[1])
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    grid = np.column_stack([gx.ravel(), gy.ravel()])
    pixel = (xs[1] - xs[0]) * (ys[1] - ys[0])
    undercounted = 0
    for c in (1, 6):  # (+,-) det+ and (-,+) det-: the strips split them
        mask = chart_truth(robot, functions, certified.charts[c], grid).reshape(shape)
        labels, _ = ndimage.label(mask)
        areas = np.bincount(labels.ravel())[1:] * pixel
        truth = int((areas > 0.05).sum())
        lo, hi = certified.chart_count(c).count_range
        assert hi >= truth, (c, lo, hi, truth)
        undercounted += sampled.chart_count(c).count < truth
    assert undercounted >= 1  # the failure the certified map guards against


def test_plan_solves_the_queries_the_sampled_map_refused(amap):
    robot = amap.robot
    for start, goal in (((-0.0375, -0.0622), (-0.0518, -0.1470)),
                        ((-0.00114, 2.86703), (-0.01948, 2.81618))):
        result = plan(robot, start, goal, aspect_map=amap, seed=3, time=2.0)
        assert result.status == "solved", result.reason
        assert result.proof and result.verification["certified"]


def test_negative_answers_carry_their_proofs(amap):
    robot = amap.robot
    infeasible = plan(robot, (3, 5), (10, 4), aspect_map=amap)  # trajectory E -> G
    assert infeasible.status == "infeasible" and infeasible.proof
    assert len(infeasible.exclusions) == len(amap.charts)
    assert all(e["excluded"] and e["reason"] for e in infeasible.exclusions)
    assert infeasible.planner_time_s == 0.0
    invalid = plan(robot, (4, 0), (4, 6), aspect_map=amap)  # P on the base
    assert invalid.status == "invalid_start" and invalid.proof
    far = plan(robot, (30, 30), (4, 6), aspect_map=amap)
    assert far.status == "invalid_start" and far.proof


def test_map_json_says_what_is_proven(amap):
    doc = amap.to_json()
    assert doc["method"] == "certified"
    for entry in doc["aspect_counts"]:
        lo, hi = entry["count_range"]
        assert lo <= entry["free_aspects"] == hi
        assert isinstance(entry["resolved"], bool) and entry["unresolved_cells"] >= 0


def test_aspect_estimates_hold_where_bounds_are_wide(rpr3_map):
    """The 3-RPR's coarse octree leaves wide bounds, yet each plain aspect's estimate (its
    proven cells plus the sampled share of the undecided cells attributed to it) lands within
    2 % of a dense Monte-Carlo reference, and the aspects add up to W."""
    robot = rpr3_map.robot
    functions = ChartFunctions(robot)
    rng = np.random.default_rng(12)
    box = robot.workspace_bounds
    X = rng.uniform(box[:, 0], box[:, 1], size=(300_000, robot.dof))
    volume = float(np.prod(box[:, 1] - box[:, 0]))
    total = 0.0
    for c, chart in enumerate(rpr3_map.charts):
        reference = chart_truth(robot, functions, chart, X, free=False).mean() * volume
        estimates = [a.w_measure for a in rpr3_map.plain_aspects if a.chart == c]
        assert len(estimates) == 1  # one aspect per sign of det A, proven
        assert abs(estimates[0] - reference) <= 0.02 * reference, (chart, estimates, reference)
        inner, outer = next(a.w_measure_bounds for a in rpr3_map.plain_aspects if a.chart == c)
        assert inner <= reference <= outer
        total += estimates[0]
    w = rpr3_map.workspace_measure[0]
    assert abs(total - w) <= 0.01 * w


@pytest.mark.parametrize("name", ["fivebar", "rpr3"])
def test_the_corner_probe_skips_only_entries_no_enclosure_decides(name):
    # box_statuses(probe=True) does not enclose the functions that take both signs at a
    # box's corners. On boxes the size of tree cells it must decide exactly what the
    # mean-value form decides without the probe (a skipped entry the form would decide costs
    # a refinement; a decision the form would not make would be a bug), and every decision
    # must hold at the box's corners and centre (checked in floating point, with a margin)
    robot = load_robot(name)
    functions = ChartFunctions(robot)
    box = robot.workspace_bounds
    rng = np.random.default_rng(7)
    n = functions.n
    lows, highs, modes = [], [], []
    for level in (6, 7, 8, 9):
        width = (box[:, 1] - box[:, 0]) / 2.0 ** level
        cells = rng.integers(0, 2 ** level, size=(600, n))
        lows.append(box[:, 0] + cells * width)
        highs.append(box[:, 0] + (cells + 1) * width)
        modes.append(rng.integers(0, len(functions.modes), size=600))
    lower, upper, mode = np.vstack(lows), np.vstack(highs), np.concatenate(modes)
    plain, _ = functions.box_statuses(lower, upper, mode)
    probed, _ = functions.box_statuses(lower, upper, mode, probe=True)
    decided = probed != 0
    assert np.array_equal(probed[decided], plain[decided])
    assert np.mean(probed != plain) < 1e-3  # (a rounding may fake a sign change, rarely)
    corners = ((np.arange(1 << n)[:, None] >> np.arange(n)) & 1).astype(bool)
    for m in range(len(functions.modes)):
        rows = np.flatnonzero(mode == m)
        points = [np.where(c, upper[rows], lower[rows]) for c in corners]
        points.append(0.5 * (lower[rows] + upper[rows]))
        for X in points:
            values = functions.point_values(X, m).T  # (R, F)
            status = probed[rows]
            defined = np.isfinite(values)
            assert np.all(values[(status == POSITIVE) & defined] > -1e-9)
            assert np.all(values[(status == NEGATIVE) & defined] <= 1e-9)


def test_classifier_bitmasks_pack_flag_k_as_bit_k():
    # the classifier's state words: flag k is bit k % 64 of word k // 64, for any number of
    # flags (not a multiple of 8 included), any leading shape and empty batches
    from moveplan.aspects.channels import _words

    rng = np.random.default_rng(5)
    for shape in ((7, 3), (100, 64), (10, 2, 65), (3, 130), (0, 16), (0, 2, 18)):
        flags = rng.random(shape) < 0.5
        words = (shape[-1] + 63) // 64
        reference = np.zeros((*shape[:-1], words), dtype=np.uint64)
        for k in range(shape[-1]):
            reference[..., k // 64] |= flags[..., k].astype(np.uint64) << np.uint64(k % 64)
        packed = _words(flags, words)
        assert packed.dtype == np.uint64 and np.array_equal(packed, reference)
