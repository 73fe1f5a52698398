"""Robots: one configuration, every working mode at a pose, motions and animations."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from moveplan.errors import InputError
from moveplan.plot._style import (
    _OBSTACLE,
    _axes,
    _lighter,
    axis_label,
    coordinate_units,
    frame_picks,
    write_gif,
)
from moveplan.plot.paths import _expand_limits, _mark_ends, draw_path, legend_proxy
from moveplan.robots.base import ParallelManipulator, format_mode


def _circle(center, radius: float, count: int = 48) -> np.ndarray:
    angle = np.linspace(0, 2 * np.pi, count, endpoint=False)
    return np.asarray(center)[:2] + radius * np.column_stack([np.cos(angle), np.sin(angle)])


def _inflated(vertices: np.ndarray, radius: float) -> np.ndarray:
    import shapely

    shape = shapely.LineString(vertices) if len(vertices) == 2 else shapely.Polygon(vertices)
    return np.asarray(shape.buffer(radius, quad_segs=12).exterior.coords)


def _obstacle_shapes(robot: ParallelManipulator) -> list[np.ndarray]:
    """Planar outlines of the obstacles (3-D ones: the hull of their (x, y) footprint)."""
    shapes = []
    for o in robot.obstacles:
        if o.kind == "circle":
            shapes.append(_circle(o.center, o.radius))
        elif o.kind == "polygon":
            shapes.append(np.asarray(o.points)[:, :2])
        else:
            from moveplan.plot.spatial import footprint

            shapes.append(footprint(o))
    return shapes


def plot_obstacles(robot: ParallelManipulator, ax=None, color=_OBSTACLE) -> list:
    """Draw the robot's obstacles (circles and polygons) in grey, labelled "obstacle(s)" for
    legends. Returns the collection(s)."""
    ax = _axes(ax)
    shapes = _obstacle_shapes(robot)
    if not shapes:
        return []
    from matplotlib.collections import PolyCollection

    collection = PolyCollection(shapes, facecolors=color, edgecolors="0.35", linewidths=0.8,
                                zorder=1, label="obstacle" if len(shapes) == 1 else "obstacles")
    ax.add_collection(collection)
    ax.update_datalim(np.concatenate(shapes))
    return [collection]


def plot_robot(robot: ParallelManipulator, X, q, ax=None, color=None, alpha: float = 1.0,
               label: str | None = None, show_obstacles: bool = True) -> list:
    """Draw one configuration (X, q) of any planar robot from its bodies.

    Segments are lines (capsules of their true radius when it is > 0), points markers (disks
    when their radius is > 0), polygons filled; joints are small circles; bodies named
    ``base...`` are dark grey; obstacles are grey. Spatial bodies are drawn projected onto
    the (x, y) plane.

    Parameters
    ----------
    X, q : (n,) pose and joint vector.

    Returns
    -------
    list of artists.
    """
    from matplotlib.collections import LineCollection, PolyCollection

    ax = _axes(ax)
    color = "C0" if color is None else color
    X = np.asarray(X, dtype=float).reshape(1, -1)
    q = np.asarray(q, dtype=float).reshape(1, -1)
    artists = plot_obstacles(robot, ax) if show_obstacles else []
    lines, line_colors, line_widths, joints = [], [], [], []
    fills, fill_colors, points = [], [], []
    for body in robot.bodies(X, q):
        vertices = np.asarray(body.vertices[0], dtype=float)[:, :2]
        tint = "0.25" if body.name.startswith("base") else color
        if body.kind == "segment":
            lines.append(vertices)
            line_colors.append(tint)
            line_widths.append(4.0 if body.name.startswith("base") else 2.5)
            if body.radius > 0:
                fills.append(_inflated(vertices, body.radius))
                fill_colors.append(_lighter(tint, 0.4))
            joints.append(vertices)
        elif body.kind == "polygon":
            shape = _inflated(vertices, body.radius) if body.radius > 0 else vertices
            fills.append(shape)
            fill_colors.append(_lighter(tint, 0.35))
            joints.append(vertices)
        elif body.radius > 0:
            fills.append(_circle(vertices[0], body.radius))
            fill_colors.append(_lighter(tint, 0.35))
        else:
            points.append((vertices[0], tint, "^" if body.name.startswith("base") else "o"))
    if fills:
        collection = PolyCollection(fills, facecolors=fill_colors, edgecolors=color,
                                    linewidths=0.8, alpha=alpha, zorder=2)
        ax.add_collection(collection)
        ax.update_datalim(np.concatenate(fills))
        artists.append(collection)
    if lines:
        collection = LineCollection(lines, colors=line_colors, linewidths=line_widths,
                                    alpha=alpha, capstyle="round", zorder=3, label=label)
        label = None
        ax.add_collection(collection)
        ax.update_datalim(np.concatenate(lines))
        artists.append(collection)
    if joints:
        centers = np.unique(np.round(np.concatenate(joints), 12), axis=0)
        artists.append(ax.scatter(centers[:, 0], centers[:, 1], s=22, facecolors="white",
                                  edgecolors=color, linewidths=1.2, alpha=alpha, zorder=4))
    for point, tint, marker in points:
        (marker_line,) = ax.plot(point[0], point[1], marker=marker, ms=8 if marker == "^" else 6,
                                 color=tint, alpha=alpha, zorder=5, label=label, ls="none")
        label = None
        artists.append(marker_line)
    ax.set_aspect("equal")
    ax.autoscale_view()
    return artists


def _base_hint(robot: ParallelManipulator, ax, axis: int = 2, value: float | None = None
               ) -> list:
    """The base bodies (fixed joints) and the obstacles: where the robot stands in W (a spatial
    robot: their sections by the view's plane, :func:`moveplan.plot.spatial.plot_sections`)."""
    if getattr(robot, "spatial", False):
        from moveplan.plot.spatial import plot_sections

        return plot_sections(robot, ax, axis, value)
    zeros = np.zeros((1, robot.dof))
    bases = [b for b in robot.bodies(zeros, zeros) if b.name.startswith("base")]
    artists = plot_obstacles(robot, ax)
    for body in bases:
        vertices = np.asarray(body.vertices[0])[:, :2]
        artists.extend(ax.plot(vertices[:, 0], vertices[:, 1], color="0.15", lw=2.5, marker="^",
                               ms=8, zorder=5, label="base joints" if body is bases[0] else None))
    return artists



def plot_working_modes(robot: ParallelManipulator, X, axes=None) -> list:
    """Draw the robot at pose X in every working mode that reaches it, one subplot each, titled
    with the mode, the sign of det A and whether the configuration collides.

    Parameters
    ----------
    X : (n,) pose.
    axes : sequence of Axes, at least one per reaching mode (extra ones are hidden); default a
        new pyplot figure with one row of subplots.

    Returns
    -------
    list of artists.
    """
    from moveplan.geometry.collision import CollisionChecker

    pose, _ = robot.check_poses(X)
    reaching = []
    for mode in robot.working_modes():
        q, valid = robot.inverse(pose, mode)
        if valid[0]:
            reaching.append((mode, q))
    if not reaching:
        raise InputError(f"no working mode reaches X={pose[0].tolist()}")
    if axes is None:
        import matplotlib.pyplot as plt

        _, axes = plt.subplots(1, len(reaching), figsize=(4 * len(reaching), 4), squeeze=False)
    axes = list(np.ravel(axes))
    if len(axes) < len(reaching):
        raise InputError(f"{len(reaching)} working modes reach X; got only {len(axes)} axes")
    checker = CollisionChecker(robot)
    artists = []
    for ax, (mode, q) in zip(axes, reaching):
        sign = np.sign(robot.det_A(pose, q)[0])
        free = bool(checker.collision_free(pose, q)[0])
        artists += plot_robot(robot, pose[0], q[0], ax=ax)
        artists += ax.plot(*pose[0, :2], "*", color="C3", ms=10, zorder=6)
        det = "det A > 0" if sign > 0 else "det A < 0" if sign < 0 else "det A = 0"
        ax.set_title(f"{format_mode(mode)}, {det}" + ("" if free else " (collision)"))
        units = coordinate_units(robot)
        ax.set_xlabel(axis_label(robot.pose_names[0], units[0]))
        ax.set_ylabel(axis_label(robot.pose_names[1], units[1]))
    # one common view, so that the modes compare at a glance
    used = axes[:len(reaching)]
    limits = np.array([[*ax.get_xlim(), *ax.get_ylim()] for ax in used])
    for ax in used:
        ax.set_xlim(limits[:, 0].min(), limits[:, 1].max())
        ax.set_ylim(limits[:, 2].min(), limits[:, 3].max())
    for ax in axes[len(reaching):]:
        ax.set_visible(False)
    return artists



def _motion(robot: ParallelManipulator, X_path, q_path) -> tuple[np.ndarray, np.ndarray]:
    X_path, _ = robot.check_poses(X_path, "X_path")
    q_path, _ = robot.check_joints(q_path, "q_path")
    if len(X_path) != len(q_path):
        raise InputError(f"X_path and q_path must have the same length; got {len(X_path)} and "
                         f"{len(q_path)}")
    return X_path, q_path


def _body_segments(robot: ParallelManipulator, X, q) -> np.ndarray:
    """(M, 2, 2) the (x, y) segments of a planar robot's links and polygon edges at
    configurations (X, q) (labels keep clear of them)."""
    segments = []
    for body in robot.bodies(X, q):
        v = np.asarray(body.vertices, dtype=float)[:, :, :2]
        if body.kind == "segment" or (body.kind == "polygon" and v.shape[1] >= 2):
            closed = np.concatenate([v, v[:, :1]], axis=1) if body.kind == "polygon" else v
            segments.append(np.stack([closed[:, :-1], closed[:, 1:]], axis=2).reshape(-1, 2, 2))
    return np.concatenate(segments) if segments else np.zeros((0, 2, 2))


def plot_motion(robot: ParallelManipulator, X_path, q_path, ax=None, poses: int = 5,
                color=None, labels=None) -> list:
    """Draw the robot at ``poses`` evenly spaced configurations of a motion, from light (the
    start) to dark (the goal), and the platform's path above them with its start and goal
    marked and the poses between numbered along it (2, 3, ...); the view is widened to hold
    every drawn body; the legend names the start, the numbered poses and the goal.

    Parameters
    ----------
    X_path, q_path : (M, n) poses and joint vectors of the motion.
    labels : optional {state index: name} written on the path too (e.g. its via points).

    Returns
    -------
    list of artists.
    """
    ax = _axes(ax)
    X_path, q_path = _motion(robot, X_path, q_path)
    picks = frame_picks(len(X_path), poses)
    base = "C0" if color is None else color
    artists = plot_obstacles(robot, ax)
    tints = [_lighter(base, 0.72 * (1.0 - rank / max(len(picks) - 1, 1)))
             for rank in range(len(picks))]
    for k, tint in zip(picks, tints):
        artists += plot_robot(robot, X_path[k], q_path[k], ax=ax, color=tint,
                              show_obstacles=False)
    names = {0: "start", len(X_path) - 1: "goal"}
    if len(picks) > 1:
        artists.append(legend_proxy(ax, color=tints[0], lw=2.5, label="robot at the start"))
        if len(picks) > 2:  # the poses between, numbered on the path
            names.update({int(k): str(rank) for rank, k in enumerate(picks[1:-1], start=2)})
            last = len(picks) - 1
            artists.append(legend_proxy(ax, color=tints[len(picks) // 2], lw=2.5,
                                        label="robot at pose 2" if last == 2 else
                                        f"robot at poses 2 to {last} (numbered on the path)"))
        artists.append(legend_proxy(ax, color=tints[-1], lw=2.5, label="robot at the goal"))
    names.update({int(k) % len(X_path): str(v) for k, v in (labels or {}).items()})
    units = coordinate_units(robot)
    ax.set_xlabel(axis_label(robot.pose_names[0], units[0]))
    ax.set_ylabel(axis_label(robot.pose_names[1], units[1]))
    _expand_limits(ax, _swept_extent(robot, X_path[picks], q_path[picks]))
    artists += draw_path(ax, robot, X_path, labels=names)
    return artists


def _swept_extent(robot: ParallelManipulator, X, q) -> np.ndarray:
    """(2, 2) lower and upper (x, y) corners of the bodies at configurations (X, q), with
    their radii, and of the obstacles."""
    bodies = robot.bodies(X, q)
    extent = np.concatenate([np.asarray(b.vertices[:, :, :2]).reshape(-1, 2) for b in bodies]
                            + _obstacle_shapes(robot))
    radius = max((b.radius for b in bodies), default=0.0)
    return np.stack([extent.min(axis=0) - radius, extent.max(axis=0) + radius])


def save_animation(robot: ParallelManipulator, X_path, q_path, filename, frames: int = 40,
                   fps: int = 10) -> Path:
    """Write an animated GIF of the robot following a motion, atomically.

    Returns
    -------
    Path of the GIF.
    """
    from matplotlib.figure import Figure

    X_path, q_path = _motion(robot, X_path, q_path)
    picks = frame_picks(len(X_path), frames)
    # fix the view on everything the motion sweeps and the obstacles, so frames do not jump
    low, high = _swept_extent(robot, X_path[picks], q_path[picks])
    pad = 0.06 * float(np.max(high - low)) + 1e-9
    ratio = float((high[1] - low[1] + 2 * pad) / (high[0] - low[0] + 2 * pad))
    fig = Figure(figsize=(6.0, float(np.clip(6.0 * ratio, 2.5, 8.0)) + 0.4), layout="constrained")
    ax = fig.add_subplot()
    plot_obstacles(robot, ax)
    ax.plot(X_path[:, 0], X_path[:, 1], "-", color="k", lw=1.5, zorder=7)
    _mark_ends(ax, X_path[:, :2])
    units = coordinate_units(robot)
    ax.set_xlabel(axis_label(robot.pose_names[0], units[0]))
    ax.set_ylabel(axis_label(robot.pose_names[1], units[1]))

    def draw(k):
        artists = plot_robot(robot, X_path[k], q_path[k], ax=ax, show_obstacles=False)
        ax.set_xlim(low[0] - pad, high[0] + pad)
        ax.set_ylim(low[1] - pad, high[1] + pad)
        return artists

    return write_gif(fig, filename, picks, len(X_path), draw, fps)


