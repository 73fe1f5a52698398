"""Figures of a six-DOF robot: the hexapod at a pose, slices of a verified box, a certified
path's leg lengths and det A against t.

Every function draws on ``ax`` (default: a new 3-D axes or the current axes), returns the
artists it made and never calls ``plt.show()``.
"""

from __future__ import annotations

import numpy as np

from moveplan.core.arith import NEGATIVE, POSITIVE
from moveplan.robots.base import ParallelManipulator

__all__ = ["box_slice_statuses", "plot_box_slice", "plot_hexapod", "plot_path_margins",
           "save_hexapod_figures"]

_PROVEN, _REFUTED, _UNDECIDED = "#4c9a5f", "#c0504d", "#bbbbbb"


def plot_hexapod(robot: ParallelManipulator, X, ax=None, cone_length: float = 0.25) -> list:
    """The robot at pose X (6,) in its first working mode: legs coloured by the share of their
    stroke in use (viridis, 0 at the lower limit), base and platform outlines, and the joint
    cones at the base joints drawn as a few of their generators."""
    import matplotlib.pyplot as plt
    from matplotlib import cm

    if ax is None:
        ax = plt.figure().add_subplot(projection="3d")
    X = np.asarray(X, dtype=float)
    mode = robot.working_modes()[0]
    q, ok = robot.inverse(X[None], mode)
    B = robot.leg_points(np.where(np.isnan(q), 1.0, q))[0]
    C = robot.platform_joints(X[None])[0]
    bounds = robot.joint_bounds
    share = (q[0] - bounds[:, 0]) / (bounds[:, 1] - bounds[:, 0])
    artists = []
    for i in range(len(B)):
        color = cm.viridis(float(np.clip(share[i], 0, 1))) if ok[0] else "#c0504d"
        artists += ax.plot(*np.stack([B[i], C[i]]).T, color=color, lw=4, solid_capstyle="round")
    for points, shade in ((B, "#555555"), (C, "#1f4e79")):
        ring = np.vstack([points, points[:1]])
        artists += ax.plot(*ring.T, color=shade, lw=1.2)
    for leg, base in zip(getattr(robot, "legs", ()), B):
        cone = leg.cones[0]
        if cone is None:
            continue
        for phi in np.linspace(0, 2 * np.pi, 8, endpoint=False):
            tip = base + cone_length * np.array([np.sin(cone) * np.cos(phi),
                                                 np.sin(cone) * np.sin(phi), np.cos(cone)])
            artists += ax.plot(*np.stack([base, tip]).T, color="#999999", lw=0.5)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    span = np.ptp(np.vstack([B, C]), axis=0).max()
    centre = 0.5 * (np.vstack([B, C]).max(axis=0) + np.vstack([B, C]).min(axis=0))
    for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre):
        setter(c - 0.6 * span, c + 0.6 * span)
    return artists


def box_slice_statuses(robot: ParallelManipulator, box, axes: tuple[int, int], fixed,
                       cells: int = 40, chart=None, collisions: bool = True) -> np.ndarray:
    """Per cell of a ``cells`` x ``cells`` grid over two coordinates of ``box`` (the others
    fixed at ``fixed``), whether the chart holds the whole cell (1, proven), misses it (-1,
    some function proven <= 0 on it) or neither (0): one batch of interval enclosures. The
    chart defaults to the one holding the slice's centre in floating point."""
    from moveplan.geometry.charts import ChartFunctions

    box = np.asarray(box, dtype=float)
    fixed = np.asarray(fixed, dtype=float)
    functions = ChartFunctions(robot, collisions=collisions)
    i, j = axes
    edges_i = np.linspace(box[i, 0], box[i, 1], cells + 1)
    edges_j = np.linspace(box[j, 0], box[j, 1], cells + 1)
    a, b = np.meshgrid(np.arange(cells), np.arange(cells), indexing="ij")
    lower = np.repeat(fixed[None], cells * cells, axis=0)
    upper = lower.copy()
    lower[:, i], upper[:, i] = edges_i[a.ravel()], edges_i[a.ravel() + 1]
    lower[:, j], upper[:, j] = edges_j[b.ravel()], edges_j[b.ravel() + 1]
    if chart is None:
        centre = 0.5 * (lower + upper).mean(axis=0)
        values = functions.point_values(centre[None], 0, collisions)[:, 0]
        r = functions.n_reach + functions.n_serial
        chart = (0, 1 if values[r] > 0 else -1)
    mode, sign = chart
    idx = functions.chart_functions(sign, collisions)
    status, _ = functions.box_statuses(lower, upper, mode)
    verdict = status[:, idx].min(axis=1)
    out = np.where(verdict == POSITIVE, 1, np.where(verdict == NEGATIVE, -1, 0))
    return out.reshape(cells, cells)


def plot_box_slice(robot: ParallelManipulator, box, axes: tuple[int, int], fixed, ax=None,
                   cells: int = 40, collisions: bool = True) -> list:
    """A slice of ``box`` over two coordinates: cells proven in the chart green, proven out
    red, undecided grey (:func:`box_slice_statuses`); angles drawn in degrees."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap

    ax = ax or plt.gca()
    box = np.asarray(box, dtype=float)
    status = box_slice_statuses(robot, box, axes, fixed, cells, collisions=collisions)
    scale = [np.degrees(1.0) if robot.pose_angles[k] else 1.0 for k in axes]
    i, j = axes
    extent = [box[i, 0] * scale[0], box[i, 1] * scale[0], box[j, 0] * scale[1],
              box[j, 1] * scale[1]]
    image = ax.imshow(status.T, origin="lower", extent=extent, aspect="auto", vmin=-1, vmax=1,
                      cmap=ListedColormap([_REFUTED, _UNDECIDED, _PROVEN]),
                      interpolation="nearest")
    names = robot.pose_names
    ax.set_xlabel(f"{names[i]} [{'deg' if robot.pose_angles[i] else 'm'}]")
    ax.set_ylabel(f"{names[j]} [{'deg' if robot.pose_angles[j] else 'm'}]")
    return [image]


def plot_path_margins(robot: ParallelManipulator, X_path, mode=None, axes=None) -> list:
    """Leg lengths (with the stroke limits dashed) and |det A| against the normalised arc
    length t of a path (M, 6), in working mode ``mode`` (default the first); two axes."""
    import matplotlib.pyplot as plt

    X_path = np.asarray(X_path, dtype=float)
    mode = robot.working_modes()[0] if mode is None else np.asarray(mode)
    if axes is None:
        _, axes = plt.subplots(2, 1, sharex=True)
    q, _ = robot.inverse(X_path, mode)
    A, _ = robot.jacobians(X_path, np.where(np.isnan(q), 1.0, q))
    step = np.linalg.norm(np.diff(X_path, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(step)])
    t = s / s[-1] if s[-1] > 0 else s
    artists = []
    for k in range(q.shape[1]):
        artists += axes[0].plot(t, q[:, k], lw=1, label=robot.joint_names[k])
    for i, limit in enumerate(np.unique(robot.joint_bounds)):
        artists.append(axes[0].axhline(limit, color="k", ls="--", lw=0.8,
                                       label="stroke limits" if i == 0 else None))
    axes[0].set_ylabel("leg length [m]")
    axes[0].legend(ncol=7, fontsize="x-small", loc="upper center", bbox_to_anchor=(0.5, 1.0),
                   framealpha=0.9)
    low, high = np.min(robot.joint_bounds), np.max(robot.joint_bounds)
    axes[0].set_ylim(low - 0.05 * (high - low), high + 0.2 * (high - low))  # room for the key
    artists += axes[1].plot(t, np.abs(np.linalg.det(A)), color="#1f4e79")
    axes[1].set_ylabel("|det A|")
    axes[1].set_xlabel("t (normalised arc length)")
    axes[1].set_ylim(bottom=0)
    return artists


def _box_outline(box: np.ndarray, axes: tuple[int, int], degrees: bool):
    from matplotlib.patches import Rectangle

    i, j = axes
    scale = 180 / np.pi if degrees else 1.0
    return Rectangle((box[i, 0] * scale, box[j, 0] * scale), (box[i, 1] - box[i, 0]) * scale,
                     (box[j, 1] - box[j, 0]) * scale, fill=False, lw=1.5, color="k")


def save_hexapod_figures(robot: ParallelManipulator, box, verification, path, certificate,
                         out_dir, pose_index: int | None = None) -> list:
    """Write the three figures of a six-DOF robot's verified box and certified path into
    ``out_dir``: ``hexapod.png`` (the robot at a pose of the path), ``verified_slices.png``
    (positions at zero orientation, orientations at the box's centre position, over a box
    twice the size of ``box``, whose outline is drawn) and ``cueing_path.png`` (leg lengths and
    |det A| against t). ``verification`` and ``certificate`` are the results of
    :func:`moveplan.verify` on ``box`` and :func:`moveplan.certify_path` on ``path``; their
    verdicts go in the titles. Returns [(path, caption)] of the files written (atomically)."""
    from pathlib import Path

    from matplotlib.figure import Figure

    from moveplan.plot.files import _save_figure

    out = Path(out_dir)
    box = np.asarray(box, dtype=float)
    path = np.asarray(path, dtype=float)
    written = []

    figure = Figure(figsize=(6, 6), layout="constrained")
    at = len(path) // 8 if pose_index is None else pose_index
    plot_hexapod(robot, path[at], ax=figure.add_subplot(projection="3d"))
    figure.suptitle("at a pose of the path (legs coloured by their share of the stroke, "
                    "viridis; cones at the joints)", fontsize="medium")
    written.append((_save_figure(figure, out / "hexapod.png", robot),
                    f"The hexapod at pose {at} of the path: legs coloured by the share of their "
                    "stroke used, the joint cones drawn."))

    figure = Figure(figsize=(11, 4.5), layout="constrained")
    wide = np.column_stack([1.5 * box[:, 0] - 0.5 * box[:, 1], 1.5 * box[:, 1] - 0.5 * box[:, 0]])
    centre = box.mean(axis=1)
    level = centre.copy()
    level[3:] = 0.0
    left, right = figure.subplots(1, 2)
    plot_box_slice(robot, wide, (0, 2), level, ax=left)
    left.add_patch(_box_outline(box, (0, 2), False))
    left.set_title("positions x, z at the centre's y, zero orientation")
    plot_box_slice(robot, wide, (3, 4), centre, ax=right)
    right.add_patch(_box_outline(box, (3, 4), True))
    right.set_title("roll, pitch at the centre position and yaw")
    figure.suptitle(f"the box (black): {verification.status}; slices of a box twice its size, "
                    "cells proven in its chart (green), proven out (red), undecided (grey)",
                    fontsize="medium")
    written.append((_save_figure(figure, out / "verified_slices.png", robot),
                    f"Two slices through the verified box ({verification.status}) and around "
                    "it: cells proven in the box's chart green, proven out red, undecided "
                    "grey."))

    figure = Figure(figsize=(9, 5), layout="constrained")
    plot_path_margins(robot, path, axes=figure.subplots(2, 1, sharex=True))
    verdict = "feasible" if certificate.feasible else "infeasible"
    proven = "proven" if certificate.proof else "not proven"
    figure.suptitle(f"{len(path):,}-vertex path: {verdict} ({proven})", fontsize="medium")
    written.append((_save_figure(figure, out / "cueing_path.png", robot),
                    f"A {len(path):,}-vertex motion-cueing path, {verdict} ({proven}): leg "
                    "lengths within their strokes and |det A| away from 0 along it."))
    return written
