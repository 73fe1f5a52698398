"""Aspect maps under tolerance (issue 26, item 3): the robust region (cells proven in W_F for
every design of a box of designs) and what is outside W_F for every design, checked pose by
pose against the plain-numpy five-bar of test_tolerance at corner and random designs; the
measures as bounds that hold for every design; the command."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pytest
from cli_run import run_in_process
from test_tolerance import independent_margins

from moveplan.aspects.tolerance import design_aspects
from moveplan.errors import InputError
from moveplan.regions import INSIDE, OUTSIDE
from moveplan.robots import load_robot

ROBOT_FILE = str(Path(__file__).parent.parent / "examples" / "fivebar_tol.json")
CHARTS = [(m, s) for m in itertools.product((1, -1), repeat=2) for s in (1, -1)]
LENGTHS = ("L1", "L2", "L3", "L4")


@pytest.fixture(scope="module")
def answer():
    return design_aspects(ROBOT_FILE, depth=7)


def _designs(count=4, seed=3):
    box = load_robot(ROBOT_FILE).design_box
    rng = np.random.default_rng(seed)
    for values in itertools.chain(box.corners(), box.sample(count, rng)):
        yield (8.0, *values)


def _all(tree, channel, poses, label):
    """Poses every leaf of whose closed box holding them has ``label``."""
    rows = tree.holding(poses)
    cls = tree.leaf_class(channel)
    held = rows >= 0
    ok = np.where(held, cls[np.maximum(rows, 0)] == label, True)
    return held.any(axis=1) & ok.all(axis=1)


@pytest.mark.slow  # (a cross-check of sampled designs: CI's profile)
def test_the_robust_region_is_free_at_every_design_and_the_outside_at_none(answer):
    """3000 random poses: those in cells proven in W_F for every design are in some chart at
    every corner and random design (plain numpy, collisions included); those in cells proven
    outside W_F are in no chart at any of them."""
    tree = answer.outer.w_tree
    rng = np.random.default_rng(11)
    poses = tree.box[:, 0] + (tree.box[:, 1] - tree.box[:, 0]) * rng.random((3000, 2))
    free = answer.outer.layout.free_workspace
    robust = _all(tree, free, poses, INSIDE)
    outside = _all(tree, free, poses, OUTSIDE)
    assert robust.sum() > 1500 and outside.sum() > 300
    for lengths in _designs():
        best = np.max([independent_margins(lengths, poses, m, s) for m, s in CHARTS], axis=0)
        assert np.all(best[robust] > 0), lengths
        assert np.all(best[outside] <= 0), lengths


@pytest.mark.slow
def test_every_design_s_measures_lie_in_the_bounds(answer):
    """A Monte Carlo estimate of W and W_F (20000 poses, plain numpy) at each corner design
    lies within the proven bounds, up to 4 standard errors."""
    m = answer.measures()
    tree = answer.outer.w_tree
    area = float(np.prod(tree.box[:, 1] - tree.box[:, 0]))
    rng = np.random.default_rng(5)
    poses = tree.box[:, 0] + (tree.box[:, 1] - tree.box[:, 0]) * rng.random((20000, 2))
    for lengths in itertools.islice(_designs(count=0), 0, 16, 5):
        for name, collisions in (("W", False), ("W_F", True)):
            inside = np.max([independent_margins(lengths, poses, mo, s, collisions)
                             for mo, s in CHARTS], axis=0) > 0
            p = inside.mean()
            slack = 4 * area * np.sqrt(p * (1 - p) / len(poses))
            lo, hi = m[name]
            assert lo - slack <= area * p <= hi + slack, (name, lengths, lo, area * p, hi)
    assert m["W_F"][0] <= m["W"][1] and m["W"][0] <= m["W"][1]
    assert "not a count of any design's aspects" in answer.summary()


def test_a_range_on_a_body_builds_the_inner_map_too():
    data = {"type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 5, "L4": 5,
            "obstacles": [{"type": "circle", "center": [4, 6], "radius": [0.5, 1.0]}]}
    both = design_aspects(data, depth=6)
    assert both.inner is not None
    lo, hi = both.measures()["W_F"]
    assert hi == both.inner.free_workspace_measure[2] and lo < hi
    # the obstacle's disc of radius 0.5 is outside W_F for every design; of radius 1.0, not
    small = np.pi * 0.5 ** 2
    assert hi <= both.measures()["W"][1] - small + 1e-9
    # the figure: the robust region and the band from the outer map, what the inner map
    # proves outside drawn over them (blank)
    from moveplan.aspects.tolerance import design_figure

    axes = design_figure(both).axes[0]
    assert [len(c.get_paths()) for c in axes.collections] == [
        both.outer.w_tree.n_leaves, int((both.inner.w_tree.leaf_class(
            both.inner.layout.free_workspace) == OUTSIDE).sum())]
    with pytest.raises(InputError, match="gives no ranges"):
        design_aspects("fivebar")


def test_the_aspects_command_on_a_file_with_ranges(tmp_path):
    out = tmp_path / "maps"
    run = run_in_process("aspects", ROBOT_FILE, "--depth", "6", "--quiet", "--out", str(out))
    assert run.returncode == 0, run.stderr
    assert run.stdout.startswith("ASPECT MAP FOR EVERY DESIGN (L1 in [6.95, 7.05]")
    assert "nominal design only" not in run.stderr
    assert sorted(p.name for p in out.iterdir()) == [
        "designs.json", "free_workspace_every_design.png", "manifest.json"]
    document = json.loads((out / "designs.json").read_text())
    assert document["for_every_design"] and document["W_F"]["proof"]
    refused = run_in_process("aspects", ROBOT_FILE, "--q-depth", "4")
    assert refused.returncode == 2 and "joint space" in refused.stderr
