"""Figures: every plot function draws something, files are valid, and pyplot is left clean."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest

from moveplan import plot
from moveplan.aspects import free_aspects
from moveplan.certify import certify_path
from moveplan.regions import RegionTree
from moveplan.robots import load_robot
from moveplan.robots.base import Obstacle
from moveplan.robots.fivebar import FiveBar

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def amap():
    return free_aspects(load_robot("fivebar"), depth=7, q_depth=7)


@pytest.fixture(scope="module")
def ball():
    """A 3-D tree: channel 0 is the ball of radius 0.6 about the origin of [-1, 1]^3."""
    box = np.array([[-1.0, 1.0]] * 3)
    return RegionTree.build(box, lambda p: (np.linalg.norm(p, axis=1) < 0.6).astype(np.int64),
                            min_depth=2, max_depth=5)


@pytest.fixture
def ax():
    fig, axes = plt.subplots()
    yield axes
    plt.close(fig)


def motion(robot, mode=(1, -1), count=30):
    X = np.column_stack([np.linspace(3.0, 6.0, count), np.full(count, 6.0)])
    q, valid = robot.inverse(X, mode)
    assert valid.all()
    return X, q


def test_plot_robot_fivebar_with_obstacles_and_radii(ax):
    robot = FiveBar(link_radius=0.2, platform_radius=0.3,
                    obstacles=(Obstacle("circle", center=(4.0, -3.0), radius=1.0),
                               Obstacle("polygon", points=((10, 2), (12, 2), (12, 4)))))
    X = np.array([4.0, 6.0])
    q, _ = robot.inverse(X[None], (1, -1))
    artists = plot.plot_robot(robot, X, q[0], ax=ax, color="C1", label="pose")
    assert len(artists) >= 4
    assert all(a.axes is ax for a in artists)


def test_plot_robot_rpr3_polygon_platform(ax):
    robot = load_robot("rpr3")
    box = robot.workspace_bounds
    X = np.array([0.5 * (box[0, 0] + box[0, 1]), 0.5 * (box[1, 0] + box[1, 1]), 0.3])
    q = np.linalg.norm(robot.platform_joints(X[None])[0] - robot.base_points, axis=1)
    artists = plot.plot_robot(robot, X, q, ax=ax)
    assert artists


def test_plot_region_2d_and_3d_refused(amap, ball, ax):
    channel = 2 * len(amap.charts)
    artists = plot.plot_region(amap.w_tree, channel, ax=ax)
    assert len(artists) == 2 and len(artists[0].get_paths()) > 0
    with pytest.raises(ValueError, match="plot_region_slice"):
        plot.plot_region(ball, 0, ax=ax)


def test_slice_and_projection_of_a_ball(ball, ax):
    (inside, _) = plot.plot_region_slice(ball, 0, axis=2, value=0.0, ax=ax)
    (projected, _) = plot.plot_region_projection(ball, 0, axis=0, ax=ax)

    def area(collection):
        verts = np.array([p.vertices[:4] for p in collection.get_paths()])
        sides = verts[:, 2] - verts[:, 0]
        return float(np.sum(sides[:, 0] * sides[:, 1]))

    # both are inner approximations of the disk of radius 0.6 (area 1.131)
    assert 0.6 < area(inside) <= np.pi * 0.36
    assert area(inside) <= area(projected) <= np.pi * 0.36
    far = plot.plot_region_slice(ball, 0, axis=2, value=0.9, ax=ax)
    assert len(far[0].get_paths()) == 0


def test_plot_components(amap, ax):
    channel = 2  # chart (-,+) det+: two free aspects
    components = amap.components(channel)
    artists = plot.plot_components(amap.w_tree, channel, components, ax=ax)
    assert len(artists) == components.count >= 2


def test_space_and_aspect_plots(amap):
    fig, axes = plt.subplots(2, 3)
    try:
        for function, ax in ((plot.plot_workspace, axes[0, 0]), (plot.plot_joint_space,
                                                                axes[0, 1])):
            assert function(amap, ax=ax)
            assert function(amap, collisions=True, ax=axes[1, 0])
        artists = plot.plot_w_aspects(amap, (-1, 1), 1, ax=axes[0, 2])
        assert any("A3" in t.get_text() for t in axes[0, 2].get_legend().get_texts())
        assert artists
        assert plot.plot_q_aspects(amap, (-1, 1), 1, ax=axes[1, 1])
        assert "theta1" in axes[1, 1].get_xlabel()
        with pytest.raises(ValueError):
            plot.plot_w_aspects(amap, (1, 1, 1), 1, ax=axes[1, 2])
    finally:
        plt.close(fig)


def test_plot_working_modes():
    robot = load_robot("fivebar")
    fig, axes = plt.subplots(2, 3)
    try:
        artists = plot.plot_working_modes(robot, np.array([4.0, 6.0]), axes=axes)
        titles = [ax.get_title() for ax in axes.ravel() if ax.get_visible()]
        assert len(titles) == 4 and titles[1].startswith("(+,-)") and "det A" in titles[1]
        assert artists
    finally:
        plt.close(fig)


def test_plot_path_with_certificate(amap, ax):
    path = np.array([[3.0, 4.0], [5.0, 6.0], [5.0, -4.0]])
    certificate = certify_path(amap.robot, path, aspect_map=amap)
    assert not certificate.feasible
    artists = plot.plot_path(amap, path, certificate, ax=ax, working_mode=(1, -1),
                             labels=["E", "F", "G"])
    texts = [a.get_text() for a in artists if hasattr(a, "get_text")]
    assert {"E", "F", "G"} <= set(texts)
    assert "infeasible" in ax.get_title()
    assert plot.plot_path(amap.robot, path)


def test_plot_motion(ax):
    robot = load_robot("fivebar")
    X, q = motion(robot)
    artists = plot.plot_motion(robot, X, q, ax=ax, poses=4)
    assert len(artists) > 4


def test_save_animation_writes_a_gif(tmp_path):
    robot = load_robot("fivebar")
    X, q = motion(robot)
    before = plt.get_fignums()
    path = plot.save_animation(robot, X, q, tmp_path / "motion.gif", frames=4)
    assert path.read_bytes()[:6] == b"GIF89a"
    from PIL import Image

    with Image.open(path) as image:
        assert image.n_frames >= 2
    assert plt.get_fignums() == before
    assert [p.name for p in tmp_path.iterdir()] == ["motion.gif"]


@pytest.mark.slow
def test_aspect_figures(amap, tmp_path):
    before = plt.get_fignums()
    paths = plot.aspect_figures(amap, tmp_path / "figs", dpi=40)
    names = {p.name for p in paths}
    expected = {"joint_space.png", "workspace.png", "working_modes.png"}
    expected |= {f"{kind}_aspects_{tag}.png" for kind in "wq" for tag in ("pp", "pm", "mp", "mm")}
    assert names == expected
    for path in paths:
        assert path.read_bytes()[:8] == PNG
    assert sorted(p.name for p in (tmp_path / "figs").iterdir()) == sorted(expected)
    assert plt.get_fignums() == before


def test_aspect_figures_3d(tmp_path):
    amap3 = free_aspects(load_robot("rpr3"), depth=4, min_depth=3, joint_space=False)
    paths = plot.aspect_figures(amap3, tmp_path, dpi=40)
    assert {p.name for p in paths} == {"workspace.png", "working_modes.png",
                                       "w_aspects_mmm.png"}
    assert all(p.read_bytes()[:8] == PNG for p in paths)
