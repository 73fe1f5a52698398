"""Tests of moveplan.aspects: free aspects of the paper's five-bar, checked against the paper's
facts and against an independent dense uniform-grid reference written here.

Tolerances (all stated where used):

- W_F within 1 % of W; Q_F below 90 % of Q (the paper: "W_F is similar to W, Q_F is clearly
  smaller than Q");
- mirror images (det A < 0 aspects vs det A > 0 ones): measures equal within the sum of the two
  bound widths (outer - inner);
- the grid reference (GRID pixels over the workspace box, 4-connected components, components
  under SLIVER area units dropped): same component count per chart, measures within 1 % for
  aspects over 5 area units and within 10 % below that.

The maps are computed once per module (module-scoped fixtures); the whole file runs in ~15 s.
"""

from __future__ import annotations

import itertools
import json
import subprocess

import numpy as np
import pytest
from cli_run import run_in_process
from scipy import ndimage

from moveplan.aspects import FORMAT_VERSION, AspectMap, free_aspects
from moveplan.errors import FileFormatError, InputError, MoveplanError
from moveplan.geometry.collision import CollisionChecker
from moveplan.regions import BOUNDARY, INSIDE
from moveplan.robots import FiveBar, Obstacle, load_robot

DEPTH = 9  # the map under test (the library default)
GRID = (800, 1000)  # reference pixels: 0.02 x 0.02 over the 16 x 20 box
SLIVER = 0.05  # grid components smaller than this (area units) are resolution slivers
CHUNK = 250_000
DESIGN_ASPECT_KEYS = {"id", "working_mode", "det_sign", "w_measure", "w_measure_bounds",
                      "q_measure"}
DESIGN_KEYS = {"workspace_measure", "free_workspace_measure", "joint_space_measure",
               "free_joint_space_measure", "aspects", "plain_aspects"}


# ----------------------------------------------------------------------------------- helpers
def chart_membership(robot, charts, X: np.ndarray, checker=None) -> np.ndarray:
    """(N, C) bool: X lies in chart c (inverse kinematics in the working mode exists, sign det A
    is the chart's, no collision), evaluated directly from the model, chunk by chunk."""
    checker = checker or CollisionChecker(robot)
    out = np.zeros((len(X), len(charts)), dtype=bool)
    for start in range(0, len(X), CHUNK):
        part = X[start:start + CHUNK]
        for mode in robot.working_modes():
            q, valid = robot.inverse(part, mode)
            rows = np.flatnonzero(valid)
            if not rows.size:
                continue
            sign = np.sign(robot.det_A(part[rows], q[rows]))
            free = checker.collision_free(part[rows], q[rows])
            for c, chart in enumerate(charts):
                if chart.working_mode == tuple(mode):
                    out[start + rows, c] = free & (sign == chart.det_sign)
    return out


def aspects_of_chart(amap, chart_index: int) -> list[int]:
    """Indices in amap.aspects of the free aspects of one chart."""
    return [k for k, a in enumerate(amap.aspects) if a.chart == chart_index]


def mirrored_chart(amap, chart_index: int) -> int:
    """The chart seen in the mirror y -> -y: every working-mode sign and the det sign flip."""
    chart = amap.charts[chart_index]
    target = (tuple(-m for m in chart.working_mode), -chart.det_sign)
    return next(i for i, c in enumerate(amap.charts)
                if (c.working_mode, c.det_sign) == target)


class Grid:
    """The dense uniform-grid reference: pixel centres, chart masks, labelled components."""

    def __init__(self, robot, charts, shape=GRID) -> None:
        box = robot.workspace_bounds
        self.lo = box[:, 0]
        self.h = (box[:, 1] - box[:, 0]) / np.array(shape)
        self.shape = shape
        self.cell = float(np.prod(self.h))
        xs = self.lo[0] + (np.arange(shape[0]) + 0.5) * self.h[0]
        ys = self.lo[1] + (np.arange(shape[1]) + 0.5) * self.h[1]
        gx, gy = np.meshgrid(xs, ys, indexing="ij")
        points = np.column_stack([gx.ravel(), gy.ravel()])
        member = chart_membership(robot, charts, points)
        self.masks = [member[:, c].reshape(shape) for c in range(len(charts))]
        self.labels, self.areas = [], []
        for mask in self.masks:
            raw, count = ndimage.label(mask)  # default structure: 4-connectivity in 2-D
            area = np.bincount(raw.ravel(), minlength=count + 1)[1:] * self.cell
            keep = np.flatnonzero(area >= SLIVER)
            relabel = np.zeros(count + 1, dtype=np.int64)  # 0: background or sliver
            relabel[keep + 1] = np.arange(1, keep.size + 1)
            self.labels.append(relabel[raw])
            self.areas.append(area[keep])

    def pixel(self, X: np.ndarray) -> np.ndarray:
        """(N, 2) pixel indices of points (clipped to the grid)."""
        ij = np.floor((X - self.lo) / self.h).astype(np.int64)
        return np.clip(ij, 0, np.array(self.shape) - 1)

    def interior(self, chart: int, ij: np.ndarray) -> np.ndarray:
        """(N,) bool: the 3 x 3 block of pixels around ij carries a single label."""
        lab = np.pad(self.labels[chart], 1, constant_values=-1)
        centre = lab[ij[:, 0] + 1, ij[:, 1] + 1]
        same = np.ones(len(ij), dtype=bool)
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                same &= lab[ij[:, 0] + 1 + di, ij[:, 1] + 1 + dj] == centre
        return same


# ---------------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def robot():
    return load_robot("fivebar")


@pytest.fixture(scope="module")
def amap(robot):
    return free_aspects(robot, depth=DEPTH)


@pytest.fixture(scope="module")
def maps(robot, amap):
    """Workspace-only maps at depths 7..10 (depth 9 is the full map)."""
    out = {d: free_aspects(robot, depth=d, joint_space=False) for d in (7, 8, 10)}
    out[DEPTH] = amap
    return out


@pytest.fixture(scope="module")
def grid(robot, amap):
    return Grid(robot, amap.charts)


@pytest.fixture(scope="module")
def grid_match(amap, grid):
    """For each chart, grid component label (1..) -> index in amap.aspects, found by locating
    interior pixel centres of every grid component."""
    rng = np.random.default_rng(7)
    match = {}
    for c in range(len(amap.charts)):
        mapping = {}
        for label in range(1, grid.areas[c].size + 1):
            ij = np.argwhere(grid.labels[c] == label)
            ij = ij[grid.interior(c, ij)]
            ij = ij[rng.choice(len(ij), size=min(300, len(ij)), replace=False)]
            X = grid.lo + (ij + 0.5) * grid.h
            hits = amap.locate(X)[:, aspects_of_chart(amap, c)]
            votes = hits.sum(axis=0)
            # the tree may lose the thin tip of a tail (sub-resolution pieces it drops), so a
            # few pixels may be in no aspect; none may be in another aspect of the chart
            assert votes.max() >= 0.95 * len(X), (c, label, votes, len(X))
            assert votes.sum() == votes.max(), (c, label, votes)
            mapping[label] = aspects_of_chart(amap, c)[int(votes.argmax())]
        match[c] = mapping
    return match


# ------------------------------------------------------------------------------ paper facts
def test_four_working_modes_and_eight_charts(robot, amap):
    assert len(robot.working_modes()) == 4
    assert len(amap.charts) == 8
    assert {(c.working_mode, c.det_sign) for c in amap.charts} == {
        (tuple(int(s) for s in m), d) for m in robot.working_modes() for d in (1, -1)}


def test_det_positive_counts(amap):
    counts = amap.counts()
    positive = {mode: n for (mode, sign), n in counts.items() if sign == 1}
    assert sorted(positive.values()) == [1, 1, 1, 2]
    # with this package's sign convention the working mode with two free aspects is (-,+)
    assert positive[(-1, 1)] == 2


def test_ten_free_aspects(amap):
    assert len(amap.aspects) == 10
    assert sum(amap.counts().values()) == 10
    assert all(a.free for a in amap.aspects)
    assert sorted(a.id for a in amap.aspects) == list(range(10))


def test_negative_aspects_mirror_positive_ones(amap):
    counts = amap.counts()
    for c, chart in enumerate(amap.charts):
        m = mirrored_chart(amap, c)
        mirror = amap.charts[m]
        assert counts[(chart.working_mode, chart.det_sign)] == counts[
            (mirror.working_mode, mirror.det_sign)]
        ours = sorted((amap.aspects[k] for k in aspects_of_chart(amap, c)),
                      key=lambda a: a.w_measure)
        theirs = sorted((amap.aspects[k] for k in aspects_of_chart(amap, m)),
                        key=lambda a: a.w_measure)
        for a, b in zip(ours, theirs):
            widths = (a.w_measure_bounds[1] - a.w_measure_bounds[0]
                      + b.w_measure_bounds[1] - b.w_measure_bounds[0])
            assert abs(a.w_measure - b.w_measure) <= widths, (a, b)


def test_mirror_is_geometric(robot, amap):
    """A pose in a free aspect has its mirror image (x, -y) in the mirrored aspect."""
    rng = np.random.default_rng(11)
    box = robot.workspace_bounds
    X = rng.uniform(box[:, 0], box[:, 1], size=(4000, 2))
    Y = X * np.array([1.0, -1.0])
    leaves_x, leaves_y = amap.w_tree.locate(X), amap.w_tree.locate(Y)
    clean = np.ones(len(X), dtype=bool)
    for c in range(len(amap.charts)):
        cls = amap.w_tree.leaf_class(c)
        clean &= (cls[leaves_x] != BOUNDARY) & (cls[leaves_y] != BOUNDARY)
    hx, hy = amap.locate(X[clean]), amap.locate(Y[clean])
    assert hx.any(axis=1).mean() > 0.5  # most of the box is in some free aspect
    for c in range(len(amap.charts)):
        m = mirrored_chart(amap, c)
        ours = sorted(aspects_of_chart(amap, c), key=lambda k: amap.aspects[k].w_measure)
        theirs = sorted(aspects_of_chart(amap, m), key=lambda k: amap.aspects[k].w_measure)
        for k, j in zip(ours, theirs):
            assert np.array_equal(hx[:, k], hy[:, j]), (c, k, j)


def test_free_workspace_is_about_the_workspace(amap):
    w, wf = amap.workspace_measure[0], amap.free_workspace_measure[0]
    assert 0 < wf <= w
    assert (w - wf) / w < 0.01


def test_free_joint_space_is_clearly_smaller(amap):
    q, qf = amap.joint_space_measure[0], amap.free_joint_space_measure[0]
    assert 0 < qf < 0.9 * q
    assert q <= amap.joint_box_measure


# -------------------------------------------------------------------------- grid reference
@pytest.mark.slow
def test_grid_component_counts(amap, grid):
    for c, chart in enumerate(amap.charts):
        assert grid.areas[c].size == len(aspects_of_chart(amap, c)), (chart, grid.areas[c])


def test_grid_measures(amap, grid, grid_match):
    for c in range(len(amap.charts)):
        mapping = grid_match[c]
        assert sorted(mapping.values()) == aspects_of_chart(amap, c)  # one-to-one
        for label, k in mapping.items():
            reference = grid.areas[c][label - 1]
            measure = amap.aspects[k].w_measure
            tolerance = 0.01 if reference > 5 else 0.10
            assert abs(measure - reference) <= tolerance * reference, (k, measure, reference)


def test_grid_free_workspace(amap, grid):
    """W_F (a pose is in W_F when some working mode reaches it collision-free; det A may
    vanish there) agrees with the union of the grid's charts within 1 %: det A = 0 and B_jj = 0
    have no area."""
    union = np.logical_or.reduce(grid.masks)
    reference = union.sum() * grid.cell
    assert abs(amap.free_workspace_measure[0] - reference) <= 0.01 * reference


# -------------------------------------------------------------------------------- obstacles
@pytest.mark.slow
@pytest.mark.parametrize("center", [(4.0, 0.0), (11.0, 0.0)])
def test_obstacle_on_the_base_line(robot, amap, center):
    """A disk of radius 1 on the base line. At (4, 0) it overlaps the base segment, which is a
    body checked against obstacles, so every configuration collides (W_F is empty); at (11, 0),
    beyond A2, only the configurations whose links sweep through it are lost."""
    obstructed = FiveBar(obstacles=(Obstacle("circle", center=center, radius=1.0),))
    omap = free_aspects(obstructed, depth=DEPTH, joint_space=False)
    assert omap.workspace_measure == pytest.approx(amap.workspace_measure)  # W is kinematic
    assert omap.free_workspace_measure[0] < amap.free_workspace_measure[0]
    assert omap.free_workspace_measure[2] <= amap.free_workspace_measure[2]
    # adding an obstacle can only shrink every chart
    for c in range(len(amap.charts)):
        ours = sum(a.w_measure_bounds[0] for a in omap.aspects if a.chart == c)
        preset = sum(a.w_measure_bounds[1] for a in amap.aspects if a.chart == c)
        assert ours <= preset
    counts = [omap.counts()[(ch.working_mode, ch.det_sign)] for ch in omap.charts]
    print(f"obstacle at {center}: W_F {omap.free_workspace_measure[0]:.3f} (preset "
          f"{amap.free_workspace_measure[0]:.3f}), {len(omap.aspects)} free aspects, "
          f"per chart {counts}")
    if center == (11.0, 0.0):
        assert omap.free_workspace_measure[0] > 0.5 * amap.free_workspace_measure[0]


# ------------------------------------------------------------------------------ convergence
@pytest.mark.slow
def test_convergence(maps):
    free = {d: m.free_workspace_measure[0] for d, m in maps.items()}
    total = {d: sum(a.w_measure for a in m.aspects) for d, m in maps.items()}
    largest = {d: max(a.w_measure for a in m.aspects) for d, m in maps.items()}
    for series in (free, total, largest):
        assert abs(series[10] - series[9]) < abs(series[8] - series[7]), series


def test_bounds_bracket_estimates(maps, amap):
    for m in maps.values():
        for estimate, inner, outer in (m.workspace_measure, m.free_workspace_measure):
            assert inner <= estimate <= outer
        for a in m.aspects + m.plain_aspects:
            inner, outer = a.w_measure_bounds
            assert inner <= a.w_measure <= outer, a
    for estimate, inner, outer in (amap.joint_space_measure, amap.free_joint_space_measure):
        assert inner <= estimate <= outer
    for a in amap.aspects + amap.plain_aspects:
        inner, outer = a.q_measure_bounds
        assert inner <= a.q_measure <= outer, a


def test_bounds_shrink_with_depth(maps):
    widths = [m.free_workspace_measure[2] - m.free_workspace_measure[1]
              for _, m in sorted(maps.items())]
    assert all(b < a for a, b in itertools.pairwise(widths))


# --------------------------------------------------------------------------------- location
@pytest.fixture(scope="module")
def random_points(robot):
    rng = np.random.default_rng(3)
    box = robot.workspace_bounds
    return rng.uniform(box[:, 0], box[:, 1], size=(5000, 2))


def test_locate_agrees_with_the_chart_predicate(robot, amap, random_points):
    X = random_points
    hits = amap.locate(X)
    leaves = amap.w_tree.locate(X)
    exact = chart_membership(robot, amap.charts, X)
    # skip points in BOUNDARY leaves, and in INSIDE leaves of the sub-resolution pieces the map
    # drops (label -1; see test_dropped_pieces_are_tiny)
    away = np.ones(len(X), dtype=bool)
    for c in range(len(amap.charts)):
        cls = amap.w_tree.leaf_class(c)[leaves]
        away &= (cls != BOUNDARY) & ~((cls == INSIDE) & (amap.components(c).labels[leaves] < 0))
    assert away.sum() > 3000
    for c in range(len(amap.charts)):
        columns = aspects_of_chart(amap, c)
        located = hits[:, columns].sum(axis=1)
        assert located.max() <= 1  # components of one chart are disjoint
        assert np.array_equal(located[away] == 1, exact[away, c]), c
        # in boundary leaves locate decides from the predicate itself: never a false hit
        assert not np.any((located == 1) & ~exact[:, c])
    # aspects of other charts are not confused: a hit column belongs to a chart that holds X
    for k, aspect in enumerate(amap.aspects):
        assert np.all(exact[hits[:, k], aspect.chart])


def test_locate_names_the_tree_component(amap, random_points):
    X = random_points
    hits = amap.locate(X)
    leaves = amap.w_tree.locate(X)
    for c in range(len(amap.charts)):
        comps = amap.components(c)
        inside = amap.w_tree.leaf_class(c)[leaves] != BOUNDARY
        for k in aspects_of_chart(amap, c):
            component = amap.aspects[k].component
            assert np.array_equal(hits[inside, k], comps.labels[leaves[inside]] == component)


def test_locate_names_the_grid_component(amap, grid, grid_match, random_points):
    """Independent: the aspect a point is located in is the one matched to the grid component
    of its pixel (points whose 3 x 3 pixel block carries two labels are skipped)."""
    X = random_points
    hits, proven = amap.locate(X, proven=True)
    leaves = amap.w_tree.locate(X)
    ij = grid.pixel(X)
    checked = missed_total = 0
    for c in range(len(amap.charts)):
        label = grid.labels[c][ij[:, 0], ij[:, 1]]
        clean = grid.interior(c, ij)
        columns = aspects_of_chart(amap, c)
        for k in columns:
            expected = np.zeros(len(X), dtype=bool)
            for grid_label, aspect_index in grid_match[c].items():
                if aspect_index == k:
                    expected |= label == grid_label
            # no proven wrong aspect; an unproven one only in an undecided cell (a sliver the
            # grid cannot resolve, attributed to the nearest aspect)
            wrong = hits[:, k] & ~expected & clean
            assert not np.any(wrong & proven[:, k]), (c, k)
            assert np.all(amap.w_tree.leaf_class(c)[leaves[wrong]] == BOUNDARY), (c, k)
            missed = expected[clean] & ~hits[clean, k]  # lost sub-resolution tips only
            assert missed.sum() <= 0.02 * expected[clean].sum() + 2, (c, k, missed.sum())
            missed_total += int(missed.sum())
        checked += int((clean & (label > 0)).sum())
    assert checked > 3000
    assert missed_total <= 0.002 * checked


def test_no_proven_piece_is_dropped(amap):
    """A certified map drops nothing: every leaf proven inside a chart belongs to an aspect."""
    for c in range(2 * len(amap.charts)):
        dropped = (amap.w_tree.leaf_class(c) == INSIDE) & (amap.components(c).labels < 0)
        assert not dropped.any(), c


def test_the_preset_counts_are_proven_exact(amap):
    assert amap.method == "certified" and amap.certified
    doc = amap.to_json()
    assert doc["certified"] is True
    for entry in doc["aspect_counts"]:
        assert entry["count_range"] == [entry["free_aspects"]] * 2
        assert entry["plain_count_range"] == [entry["plain_aspects"]] * 2
        assert entry["exact"] and entry["plain_exact"]
    assert len(amap.plain_aspects) == 10
    bounds = doc["measure_bounds"]
    assert bounds["workspace"]["proven"] and not bounds["joint_space"]["proven"]


def test_locate_outside_the_box_and_bad_input(amap):
    far = np.array([[100.0, 0.0], [-50.0, -50.0]])
    assert not amap.locate(far).any()
    with pytest.raises(InputError):
        amap.locate(np.array([[np.nan, 1.0]]))
    with pytest.raises(InputError):
        amap.locate(np.zeros((3, 3)))


# ------------------------------------------------------------------------------ persistence
def test_save_load_round_trip(tmp_path, amap, random_points):
    path = tmp_path / "map.npz"
    amap.save(path)
    loaded = AspectMap.load(path)
    assert loaded.aspects == amap.aspects
    assert loaded.plain_aspects == amap.plain_aspects
    assert loaded.charts == amap.charts
    assert loaded.robot.to_json() == amap.robot.to_json()
    assert np.array_equal(loaded.locate(random_points), amap.locate(random_points))
    assert np.array_equal(loaded.locate(random_points, collisions=False),
                          amap.locate(random_points, collisions=False))
    assert loaded.free_workspace_measure == amap.free_workspace_measure
    assert loaded.free_joint_space_measure == amap.free_joint_space_measure
    assert loaded.to_json() == amap.to_json()


def test_load_refuses_another_format_version(tmp_path, amap):
    good = tmp_path / "map.npz"
    amap.save(good)
    with np.load(good) as data:
        arrays = {k: data[k] for k in data.files}
    meta = json.loads(str(arrays["metadata"]))
    meta["format_version"] = FORMAT_VERSION + 1
    arrays["metadata"] = np.array(json.dumps(meta))
    bad = tmp_path / "future.npz"
    np.savez_compressed(bad, **arrays)
    with pytest.raises(FileFormatError, match="format version") as info:
        AspectMap.load(bad)
    assert isinstance(info.value, MoveplanError)
    assert issubclass(FileFormatError, MoveplanError)


def test_load_refuses_a_file_that_is_not_npz(tmp_path):
    text = tmp_path / "notes.npz"
    text.write_text("this is not an aspect map\n")
    with pytest.raises(FileFormatError, match=r"notes\.npz"):
        AspectMap.load(text)
    other = tmp_path / "other.npz"
    np.savez(other, x=np.arange(3))
    with pytest.raises(FileFormatError, match="not a moveplan aspect map"):
        AspectMap.load(other)
    with pytest.raises(FileFormatError):
        AspectMap.load(tmp_path / "missing.npz")


# ------------------------------------------------------------------------------------ JSON
def check_design_document(doc: dict) -> None:
    assert DESIGN_KEYS <= set(doc)
    for key in ("workspace_measure", "free_workspace_measure", "joint_space_measure",
                "free_joint_space_measure"):
        assert isinstance(doc[key], float) and doc[key] > 0, key
    for entries in (doc["aspects"], doc["plain_aspects"]):
        assert entries
        for entry in entries:
            assert DESIGN_ASPECT_KEYS <= set(entry)
            assert entry["det_sign"] in (1, -1)
            assert len(entry["working_mode"]) == 2
            assert set(entry["working_mode"]) <= {1, -1}
            inner, outer = entry["w_measure_bounds"]
            assert inner <= entry["w_measure"] <= outer
            assert entry["q_measure"] > 0
    ids = [e["id"] for e in doc["aspects"] + doc["plain_aspects"]]
    assert len(set(ids)) == len(ids)


def test_to_json_has_the_design_keys(amap):
    doc = amap.to_json()
    check_design_document(doc)
    assert len(doc["aspects"]) == 10
    assert doc["free_workspace_measure"] == amap.free_workspace_measure[0]
    json.dumps(doc, allow_nan=False)


# ------------------------------------------------------------------------------------- CLI
def run_cli(*args: str) -> subprocess.CompletedProcess:
    return run_in_process(*args)


def test_cli_aspects_json_to_stdout():
    result = run_cli("aspects", "fivebar", "--depth", "8", "--json", "-")
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)  # exactly one document, nothing else on stdout
    check_design_document(doc)
    assert len(doc["aspects"]) == 10


@pytest.mark.parametrize("depth", ["0", "30", "x"])
def test_cli_aspects_bad_depth(depth):
    result = run_cli("aspects", "fivebar", "--depth", depth, "--json", "-")
    assert result.returncode == 2
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert "depth" in lines[0]
    assert "Traceback" not in result.stderr
