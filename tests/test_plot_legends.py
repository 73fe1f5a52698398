"""Figures a reader of a robotics paper can trust (issue 27, item 13): one colour per aspect,
legend swatches in the colours the cells are drawn in, obstacles in the legends, the poses of
a motion labelled, measures said to be estimates or proven, labels clear of paths, and W clear
of the frame."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure

from moveplan.aspects import free_aspects
from moveplan.plot import (
    aspect_color,
    plot_motion,
    plot_path,
    plot_w_aspects,
    plot_workspace,
)
from moveplan.plot._style import _lighter
from moveplan.plot.paths import TINTS_TITLE, _swatch
from moveplan.plot.spatial import plot_aspects_3d
from moveplan.regions import INSIDE, UNDECIDED
from moveplan.robots import load_robot


@pytest.fixture(scope="module")
def rpr3_map():
    return free_aspects(load_robot("rpr3"), depth=6, joint_space=False)


@pytest.fixture(scope="module")
def obstacle_map():
    data = load_robot("fivebar").to_json()
    data["obstacles"] = [{"type": "circle", "center": [4.5, -3.0], "radius": 1.0}]
    return free_aspects(load_robot(data), depth=7, joint_space=False)


def _ax():
    return Figure(figsize=(7.4, 5.0), layout="constrained").subplots()


def _legend(ax) -> dict:
    legend = ax.get_legend()
    assert legend is not None
    return dict(zip([t.get_text() for t in legend.get_texts()], legend.legend_handles))


def test_aspects_shown_together_never_share_a_colour(rpr3_map):
    colors = [to_rgba(aspect_color(i)) for i in range(20)]
    assert len(set(colors)) == 20  # any 20 consecutive ids: 20 colours
    assert aspect_color(0) != aspect_color(9)  # the 3-RPR's A0 and A9 (det A > 0)
    chart = [a for a in rpr3_map.aspects if a.chart == 0]
    assert len(chart) >= 10
    ax = _ax()
    plot_w_aspects(rpr3_map, (-1, -1, -1), 1, ax=ax)
    drawn = [to_rgba(aspect_color(a.id)) for a in chart]
    assert len(set(drawn)) == len(chart)


def test_the_undecided_swatch_is_each_aspects_own_tint(rpr3_map):
    ax = _ax()
    plot_w_aspects(rpr3_map, (-1, -1, -1), 1, ax=ax)
    entries = _legend(ax)
    assert not any("undecided" in label for label in entries)  # no grey "undecided" key
    assert ax.get_legend().get_title().get_text() == TINTS_TITLE
    channel = rpr3_map.layout.chart_channel(0, True)
    comps = rpr3_map.components(channel)
    classes = rpr3_map.w_tree.leaf_class(channel)
    artists = dict(zip(*reversed(ax.get_legend_handles_labels())))
    checked = 0
    for aspect in (a for a in rpr3_map.aspects if a.chart == 0):
        label = next(k for k in entries if k.startswith(f"A{aspect.id} "))
        owns = np.any((classes == UNDECIDED) & (comps.owner == aspect.component))
        if not owns:
            continue
        swatch = _swatch(artists[label])  # what the legend draws: two patches side by side
        proven, tint = (to_rgba(p.get_facecolor())[:3] for p in swatch)
        assert np.allclose(proven, to_rgba(aspect_color(aspect.id))[:3])
        assert np.allclose(tint, _lighter(aspect_color(aspect.id))[:3])
        assert np.allclose(to_rgba(entries[label].get_facecolor())[:3], proven)
        checked += 1
    assert checked >= 5


def test_obstacles_are_in_the_legends(obstacle_map):
    ax = _ax()
    plot_w_aspects(obstacle_map, (1, 1), 1, ax=ax)
    assert "obstacle" in _legend(ax)
    ax = _ax()
    plot_path(obstacle_map, np.array([[3.0, 5.0], [6.0, 5.0]]), ax=ax)
    assert "obstacle" in _legend(ax)


def test_a_motions_poses_between_the_ends_are_numbered():
    robot = load_robot("fivebar")
    X = np.column_stack([np.linspace(2.0, 8.0, 41), np.full(41, 6.0)])
    q, valid = robot.inverse(X, (1, 1))
    assert valid.all()
    ax = _ax()
    plot_motion(robot, X, q, ax=ax, poses=5)
    texts = {t.get_text(): t for t in ax.texts}
    assert {"start", "2", "3", "4", "goal"} <= set(texts)
    for number, k in zip("234", (10, 20, 30)):  # each number at its pose's platform point
        assert np.allclose(texts[number].xy, X[k])
    from moveplan.plot.paths import legend

    legend(ax)
    labels = list(_legend(ax))
    assert labels[:3] == ["robot at the start", "robot at poses 2 to 4 (numbered on the path)",
                          "robot at the goal"]


def test_the_voxel_legend_says_the_voxels_are_proven_inside(rpr3_map):
    """(At a raster of 8^3 voxels: the depth-6 map's own 64^3 take a quarter of a minute.)"""
    from moveplan.plot.spatial import aspect_voxels

    fig = Figure()
    ax = fig.add_subplot(projection="3d")
    plot_aspects_3d(rpr3_map, aspects=rpr3_map.aspects[:2], ax=ax, level=3)
    coarse, fine = (aspect_voxels(rpr3_map, rpr3_map.aspects[0], level) for level in (3, 4))
    # a coarse voxel is filled where one of its eight finer ones is
    assert np.array_equal(coarse, fine.reshape(8, 2, 8, 2, 8, 2).any(axis=(1, 3, 5)))
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    for aspect, label in zip(rpr3_map.aspects[:2], labels):
        inner, estimate = aspect.w_measure_bounds[0], aspect.w_measure
        assert f"{inner:.3g} proven inside" in label
        assert f"whole aspect ≈ {estimate:.3g}" in label


def _meets(a, b, p, q) -> bool:
    """Whether segments [a, b] and [p, q] meet (an independent orientation test)."""
    def turn(u, v, w):
        return np.sign((v[0] - u[0]) * (w[1] - u[1]) - (v[1] - u[1]) * (w[0] - u[0]))

    return turn(a, b, p) * turn(a, b, q) <= 0 and turn(p, q, a) * turn(p, q, b) <= 0


def _crossings(ax, segments_data: np.ndarray) -> list[str]:
    """The texts (and leader lines) of ``ax`` that a data segment crosses, in display space."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(ax.figure)
    canvas.draw()
    renderer = canvas.get_renderer()
    segments = ax.transData.transform(segments_data.reshape(-1, 2)).reshape(-1, 2, 2)
    hits = []
    for text in ax.texts:
        box = text.get_window_extent(renderer)
        corners = [(box.x0, box.y0), (box.x1, box.y0), (box.x1, box.y1), (box.x0, box.y1)]
        edges = list(zip(corners, corners[1:] + corners[:1]))
        for p, q in segments:
            inside = box.x0 <= p[0] <= box.x1 and box.y0 <= p[1] <= box.y1
            if inside or any(_meets(p, q, np.array(u), np.array(v)) for u, v in edges):
                hits.append(text.get_text())
                break
        arrow = getattr(text, "arrow_patch", None)
        if arrow is not None:
            path = arrow.get_path().vertices  # display coordinates
            start, end = path[0], path[-1]
            away = start + (end - start) * min(1.0, 6.0 / max(np.linalg.norm(end - start), 1e-9))
            if any(_meets(away, end, p, q) for p, q in segments):
                hits.append(f"leader of {text.get_text()}")
    return hits


def test_labels_and_leaders_keep_clear_of_the_path(obstacle_map):
    robot = obstacle_map.robot
    corners = np.array([[3.0, 5.0], [6.0, 5.0], [10.0, 4.0], [10.0, -4.0], [3.0, -5.0]])
    ax = _ax()
    plot_path(obstacle_map, corners, ax=ax, labels=list("EFGHK"))
    assert _crossings(ax, np.stack([corners[:-1], corners[1:]], axis=1)) == []
    X = np.column_stack([np.linspace(2.0, 8.0, 41), 6.0 + np.sin(np.linspace(0, 3, 41))])
    q, valid = robot.inverse(X, (1, 1))
    assert valid.all()
    ax = _ax()
    plot_motion(robot, X, q, ax=ax, poses=7)
    assert _crossings(ax, np.stack([X[:-1], X[1:]], axis=1)) == []


@pytest.mark.parametrize("free", [False, True])
def test_the_workspace_never_touches_the_frame(obstacle_map, free):
    ax = _ax()
    plot_workspace(obstacle_map, collisions=free, ax=ax)
    tree = obstacle_map.w_tree
    channel = obstacle_map.layout.free_workspace if free else obstacle_map.layout.workspace
    cls = tree.leaf_class(channel)
    boxes = tree.leaf_boxes()[(cls == INSIDE) | (cls == UNDECIDED)]
    low, high = boxes[:, :, 0].min(axis=0), boxes[:, :, 1].max(axis=0)
    margin = 0.03 * float(np.max(high - low))
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    assert x0 <= low[0] - margin and x1 >= high[0] + margin
    assert y0 <= low[1] - margin and y1 >= high[1] + margin


def test_a_via_points_label_keeps_clear_of_the_path(obstacle_map, monkeypatch):
    """The via label stood at a fixed offset up and right of its point, where a path that
    leaves the via point up and right ran through it."""
    from moveplan.planning import PlanResult
    from moveplan.plot import files

    robot = obstacle_map.robot
    X = np.concatenate([np.column_stack([np.linspace(2.0, 5.0, 16), np.full(16, 6.0)]),
                        np.column_stack([np.linspace(5.0, 8.0, 16), np.linspace(6.0, 9.0, 16)])
                        [1:]])
    q, valid = robot.inverse(X, (1, 1))
    assert valid.all()
    result = PlanResult(status="solved", reason="test", aspect=obstacle_map.aspects[0].id,
                        working_mode=(1, 1), det_sign=1, X=X, q=q, planner="PRM",
                        point_aspects=[{"point": "start", "X": X[0].tolist()},
                                       {"point": "via 1", "X": [5.0, 6.0]},
                                       {"point": "goal", "X": X[-1].tolist()}],
                        verification={"certified": True})
    drawn = {}
    monkeypatch.setattr(files, "_save_figure",
                        lambda figure, name, robot=None: drawn.setdefault("f", figure))
    files.save_plan_figure(robot, result, "plan.png", aspect_map=obstacle_map)
    ax = drawn["f"].axes[0]
    assert "via 1" in [t.get_text() for t in ax.texts]
    assert _crossings(ax, np.stack([X[:-1], X[1:]], axis=1)) == []


def test_sampled_cells_are_not_called_proven():
    """The joint-space trees are corner-sampled: their swatches say inside | boundary, not
    proven inside | undecided."""
    from moveplan.plot import plot_q_aspects
    from moveplan.plot.paths import TINTS_TITLE_SAMPLED

    amap = free_aspects(load_robot("fivebar"), depth=6, q_depth=6)
    ax = _ax()
    plot_q_aspects(amap, (1, -1), 1, ax=ax)
    assert ax.get_legend().get_title().get_text() == TINTS_TITLE_SAMPLED
    sampled = free_aspects(load_robot("fivebar"), depth=6, joint_space=False, method="sampled")
    ax = _ax()
    plot_w_aspects(sampled, (1, -1), 1, ax=ax)
    assert ax.get_legend().get_title().get_text() == TINTS_TITLE_SAMPLED


def test_tags_of_overlapping_aspects_stand_apart():
    """The free aspects at E and G overlap: their tags used to land on one spot."""
    import re

    from moveplan.plot import plot_end_aspects

    amap = free_aspects(load_robot("fivebar"), depth=8, joint_space=False)
    ax = _ax()
    plot_end_aspects(amap, np.array([[3.0, 5.0], [6.0, 5.0], [10.0, 4.0]]), ax=ax,
                     labels=list("EFG"))
    tags = [np.array(t.get_position()) for t in ax.texts if re.fullmatch(r"A\d+", t.get_text())]
    assert len(tags) == 3
    span = float(np.max(amap.w_tree.box[:, 1] - amap.w_tree.box[:, 0]))
    gaps = [np.linalg.norm(a - b) for i, a in enumerate(tags) for b in tags[i + 1:]]
    assert min(gaps) >= 0.11 * span  # (they stood 0.095 span apart, overlapping)
