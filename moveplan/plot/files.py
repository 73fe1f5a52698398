"""Figure files: the paper's figure set, a certified path and a planned motion, as PNGs
(Figure objects only, never pyplot state; every file written atomically)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from moveplan.core.files import atomic_write, savefig_labels
from moveplan.errors import InputError
from moveplan.plot._style import _DPI, coordinate_units, frame_picks
from moveplan.plot.aspects import (
    plot_end_aspects,
    plot_joint_space,
    plot_path,
    plot_q_aspects,
    plot_w_aspects,
    plot_workspace,
)
from moveplan.plot.paths import legend
from moveplan.plot.robot import _body_segments, plot_motion, plot_working_modes
from moveplan.robots.base import ParallelManipulator, chart_label


def _pose_in_every_mode(robot: ParallelManipulator) -> np.ndarray:
    """A pose reached by as many working modes as possible, as far from the singularities as
    possible: largest smallest margin over the modes, where the parallel margin is the Hadamard
    ratio |det A| / prod_i |A_i| (scale-free, 1 for orthogonal rows) and the serial one |B_jj|
    over its largest value on the search grid. Collisions are ignored: with them hardly any
    pose of the five-bar is free in all four modes; the figure says which ones collide."""
    bounds = robot.workspace_bounds
    count = 41 if robot.dof == 2 else 15
    axes = [np.linspace(lo, hi, count + 2)[1:-1] for lo, hi in bounds]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, robot.dof)
    modes = robot.working_modes()
    parallel = np.zeros((len(modes), len(grid)))
    serial = np.zeros((len(modes), len(grid), robot.dof))
    for m, mode in enumerate(modes):
        q, valid = robot.inverse(grid, mode)
        rows = np.flatnonzero(valid)
        if len(rows):
            A, B = robot.jacobians(grid[rows], q[rows])
            row_norms = np.prod(np.linalg.norm(A, axis=2), axis=1)
            parallel[m, rows] = np.abs(np.linalg.det(A)) / np.maximum(row_norms, 1e-300)
            serial[m, rows] = np.abs(B)
    serial /= np.maximum(serial.max(axis=(0, 1)), 1e-300)
    margin = np.minimum(parallel, serial.min(axis=2))
    reached = (margin > 0).sum(axis=0)
    best = np.lexsort((margin.min(axis=0), reached))[-1]
    return grid[best]


def _mode_tag(mode) -> str:
    return "".join("p" if m > 0 else "m" for m in mode)


def provenance(robot, fmt: str) -> dict:
    """Keyword arguments of ``savefig`` that label a figure file of ``robot`` (format ``fmt``)
    with moveplan's version and the robot's fingerprint
    (:func:`moveplan.core.files.savefig_labels`);
    empty without a robot."""
    if robot is None:
        return {}
    from moveplan.robots import fingerprint

    return savefig_labels(fmt, fingerprint(robot))


def _save(fig, path: Path, dpi: int, robot=None) -> Path:
    with atomic_write(path, "wb") as out:
        fig.savefig(out, format="png", dpi=dpi, **provenance(robot, "png"))
    return path


def aspect_figures(amap, out_dir, dpi: int = _DPI) -> list[Path]:
    """Write the paper's figure set as PNG files in ``out_dir`` and return their paths.

    ``joint_space.png`` (Q, Q_F), ``workspace.png`` (W, W_F), ``working_modes.png`` (the robot
    in every working mode at one pose) and, per working mode, ``w_aspects_<mode>.png`` and
    ``q_aspects_<mode>.png`` for det A > 0 (mode ``pm`` is (+,-)). 3-D maps get a projection
    along the last coordinate and a slice at its middle (phi = 0 for the 3-RPR) for every
    panel. Joint-space figures are skipped when the map has no joint-space trees. Uses
    :class:`matplotlib.figure.Figure` directly: no pyplot state, works headless.
    """
    from matplotlib.figure import Figure

    robot = amap.robot
    if getattr(robot, "spatial", False):  # 3-D figures: voxels and slices
        return spatial_aspect_figures(amap, out_dir, dpi)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    three_d = robot.dof == 3
    views = [(2, None), (2, float(np.mean(amap.w_tree.box[2])))] if three_d else [(2, None)]
    q_views = views
    if three_d and amap.q_trees:
        q_views = [(2, None), (2, float(np.mean(amap.q_trees[0].box[2])))]
    written = []

    def figure(columns: int, rows: int, legend: bool = False):
        width = 7.4 if legend else 5.6 * columns  # a legend sits right of its axes
        fig = Figure(figsize=(width, 5.0 * rows), layout="constrained")
        return fig, np.array(fig.subplots(rows, columns, squeeze=False))

    def panels(name, draw, view_list, columns):
        fig, axes = figure(columns, len(view_list), legend=columns == 1)
        for row, (axis, value) in enumerate(view_list):
            for column in range(columns):
                draw(axes[row, column], column, axis, value)
        written.append(_save(fig, out / name, dpi, robot))

    if amap.q_trees:
        panels("joint_space.png", lambda ax, c, axis, value: plot_joint_space(
            amap, collisions=bool(c), ax=ax, axis=axis, value=value), q_views, 2)
    panels("workspace.png", lambda ax, c, axis, value: plot_workspace(
        amap, collisions=bool(c), ax=ax, axis=axis, value=value), views, 2)
    modes = robot.working_modes()
    columns = int(np.ceil(np.sqrt(len(modes))))
    fig, axes = figure(columns, int(np.ceil(len(modes) / columns)))
    pose = _pose_in_every_mode(robot)
    plot_working_modes(robot, pose, axes=axes)
    # panels as tall as the robot's common view needs, so that rows leave no empty bands
    (x0, x1), (y0, y1) = axes.flat[0].get_xlim(), axes.flat[0].get_ylim()
    panel = 5.0  # inches a column; the tick labels take about 0.7 of them
    rows = axes.shape[0]
    fig.set_size_inches(panel * columns,
                        rows * ((panel - 0.7) * (y1 - y0) / (x1 - x0) + 0.9) + 0.4)
    fig.suptitle(f"The working modes at one pose X = ({', '.join(f'{v:.3g}' for v in pose)})"
                 " (red star: the platform point)")
    written.append(_save(fig, out / "working_modes.png", dpi, robot))
    for mode in modes:
        tag = _mode_tag(mode)
        panels(f"w_aspects_{tag}.png", lambda ax, c, axis, value, mode=mode: plot_w_aspects(
            amap, mode, 1, ax=ax, axis=axis, value=value), views, 1)
        if amap.q_trees:
            panels(f"q_aspects_{tag}.png", lambda ax, c, axis, value, mode=mode: plot_q_aspects(
                amap, mode, 1, ax=ax, axis=axis, value=value), q_views, 1)
    return written


#: the figure formats a file name may ask for by its extension (no extension: png)
FIGURE_FORMATS = ("png", "pdf", "svg", "svgz", "eps", "ps", "jpg", "jpeg", "tif", "tiff", "webp")


def figure_format(filename) -> str:
    """The figure format that ``filename``'s extension asks for (``png`` without one).

    Raises InputError for a directory-like name or an extension outside FIGURE_FORMATS.
    """
    text = os.fspath(filename)
    target = Path(text)
    if not target.name or text.endswith(("/", os.sep)):
        raise InputError(f"{text!r} is a directory name; give a figure file such as motion.png")
    suffix = target.suffix.lstrip(".").lower() or "png"
    if suffix not in FIGURE_FORMATS:
        raise InputError(f"{text!r}: unknown figure format {target.suffix!r}; allowed "
                         f"extensions: {', '.join(FIGURE_FORMATS)}")
    return suffix


def _save_figure(figure, filename, robot=None) -> Path:
    target = Path(filename)
    suffix = figure_format(target)
    with atomic_write(target, "wb") as out:
        figure.savefig(out, format=suffix, dpi=110, bbox_inches="tight",
                       **provenance(robot, suffix))
    return target


def save_path_figure(amap, path, certificate, filename, labels=None, title=None) -> Path:
    """A Cartesian path over the free W-aspects, with its verdict: left, the chart that holds
    its start (or the one it follows furthest) with the first violation; right, the free
    aspects that hold each end (a path is feasible only when one aspect holds both)."""
    from matplotlib.figure import Figure

    figure = Figure(figsize=(13, 5.6), layout="constrained")
    left, right = figure.subplots(1, 2)
    plot_path(amap, path, certificate, ax=left, labels=labels)
    plot_end_aspects(amap, path, certificate, ax=right, labels=labels)
    if title:
        figure.suptitle(title, fontsize="x-large")
    return _save_figure(figure, filename, amap.robot)


def _plan_aspect(amap, result):
    """The aspect of ``amap`` a plan ran in: the one of its id and chart, else the aspect of
    its chart that holds its start (free first, then with collisions ignored)."""
    chart = (tuple(result.working_mode), result.det_sign)
    pool = list(amap.aspects) + list(amap.plain_aspects)
    for aspect in pool:
        if aspect.id == result.aspect and (aspect.working_mode, aspect.det_sign) == chart:
            return aspect
    for collisions in (True, False):
        aspects = amap.aspects if collisions else amap.plain_aspects
        hits = amap.locate(result.X[:1], collisions=collisions)[0]
        for k in np.flatnonzero(hits):
            if (aspects[k].working_mode, aspects[k].det_sign) == chart:
                return aspects[k]
    return None


def _joint_axis_label(robot) -> str:
    units = set(coordinate_units(robot, joints=True))
    if units == {"rad"}:
        return "joint angle (rad)"
    if len(units) == 1:
        return f"leg length ({units.pop()})"
    return "joint value (rad or length)"


def _draw_joint_trajectory(ax, robot, result) -> None:
    """q(s) over the Cartesian path length s, with the start, the goal and the via points."""
    steps = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(result.X, axis=0),
                                                            axis=1))])
    for j, name in enumerate(robot.joint_names):
        (line,) = ax.plot(steps, result.q[:, j], label=name, lw=1.8)
        ax.plot(steps[[0]], result.q[:1, j], "o", ms=8, mfc="white", mec=line.get_color(),
                mew=2, zorder=5)
        ax.plot(steps[[-1]], result.q[-1:, j], "s", ms=7, color=line.get_color(), zorder=5)
    for entry in result.point_aspects:
        if entry["point"].startswith("via"):
            k = int(np.argmin(np.linalg.norm(result.X - np.asarray(entry["X"]), axis=1)))
            ax.axvline(steps[k], color="0.5", ls=":", lw=1)
            ax.annotate(entry["point"], (steps[k], 1.0), xycoords=("data", "axes fraction"),
                        xytext=(3, -3), textcoords="offset points", ha="left", va="top",
                        fontsize="small", color="0.3")
    units = set(coordinate_units(robot))
    ax.set_xlabel("path length s along X" + (f" ({units.pop()})" if len(units) == 1 else ""))
    ax.set_ylabel(_joint_axis_label(robot))
    ax.legend(fontsize="small", title="open circle: start, square: goal",
              title_fontsize="x-small")
    certified = bool(result.verification and result.verification.get("certified"))
    ax.set_title("Joint trajectory q(s)" + (", certified" if certified else ", not certified"))


def save_plan_figure(robot, result, filename, aspect_map=None) -> Path:
    """A planned motion: left, the robot at a few poses (light to dark in time) over the
    aspect it was planned in, with the path, its start, goal and via points; right, the joint
    trajectory. A planar robot's figure draws over the aspect map: ``aspect_map``, else the
    one the plan ran in (``result.aspect_map``), else plan()'s default one, computed."""
    from matplotlib.figure import Figure

    figure = Figure(figsize=(13, 5.4), layout="constrained")
    left, right = figure.subplots(1, 2, gridspec_kw={"width_ratios": [1.3, 1.0]})
    if result.solved and getattr(robot, "spatial", False):  # the motion in 3-D
        from moveplan.plot.spatial import plot_motion_3d

        left.remove()
        left = figure.add_subplot(1, 2, 1, projection="3d")
        plot_motion_3d(robot, result.X, result.q, ax=left)
        left.legend(loc="upper left", fontsize="small")
        left.set_title(f"Planned motion in free aspect A{result.aspect}")
    elif result.solved:
        if aspect_map is None:
            aspect_map = result.aspect_map
        if aspect_map is None:
            from moveplan.aspects import free_aspects

            aspect_map = free_aspects(robot, joint_space=False)
        aspect = _plan_aspect(aspect_map, result)
        collisions = aspect is None or aspect.free
        # the aspect's tag keeps clear of the path and of the robot drawn at its poses
        picks = frame_picks(len(result.X), 5)
        avoid = np.concatenate([np.stack([result.X[:-1, :2], result.X[1:, :2]], axis=1),
                                _body_segments(robot, result.X[picks], result.q[picks])])
        plot_w_aspects(aspect_map, result.working_mode, result.det_sign, ax=left,
                       collisions=collisions,
                       show_legend=False, avoid=avoid)
        plot_motion(robot, result.X, result.q, ax=left, labels=_mark_vias(left, result))
        legend(left)
        kind = "free aspect" if collisions else "aspect (collisions ignored)"
        left.set_title(f"Motion planned in {kind} A{result.aspect}\n"
                       f"{chart_label(result.working_mode, result.det_sign)}, "
                       f"{len(result.X)} states, {result.planner}")
    if result.solved:
        _draw_joint_trajectory(right, robot, result)
    else:
        left.text(0.5, 0.5, f"{result.status}: {result.reason}", ha="center", va="center",
                  wrap=True, transform=left.transAxes)
        left.axis("off")
        right.axis("off")
    return _save_figure(figure, filename, robot)


def _mark_vias(ax, result) -> dict[int, str]:
    """Mark the via points of a plan; returns {state index: name} for their labels, which the
    path's label placement writes clear of the path and the robot."""
    names = {}
    for entry in result.point_aspects:
        if entry["point"].startswith("via"):
            x, y = entry["X"][:2]
            ax.plot(x, y, "D", ms=8, mfc="white", mec="k", mew=1.8, zorder=8, label="via point")
            k = int(np.argmin(np.linalg.norm(result.X - np.asarray(entry["X"]), axis=1)))
            names[k] = entry["point"]
    return names


def spatial_aspect_figures(amap, out_dir, dpi: int = 110) -> list[Path]:
    """The figure set of a spatial robot's map, as PNG files in ``out_dir``.

    ``aspects_3d.png`` (every free aspect as voxels, two views), ``w_aspects_<mode>_det<s>.png``
    per chart with free aspects (z-slices through them), ``workspace.png`` (W and W_F sliced at
    the middle height of each free aspect) and ``working_modes.png`` (the robot in 3-D inside
    each free aspect)."""
    from matplotlib.figure import Figure

    from moveplan.plot.spatial import (
        _inside_pose,
        _slice_heights,
        _workspace_heights,
        aspects_3d_figure,
        plot_robot_3d,
    )

    robot = amap.robot
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    written.append(_save(aspects_3d_figure(amap), out / "aspects_3d.png", dpi, robot))
    for chart_index, chart in enumerate(amap.charts):
        members = [a for a in amap.aspects if a.chart == chart_index]
        if not members:
            continue
        heights = _slice_heights(amap, max(members, key=lambda a: a.w_measure))
        fig = Figure(figsize=(6.2 * len(heights), 5.2), layout="constrained")
        axes = fig.subplots(1, len(heights), squeeze=False)[0]
        for ax, z in zip(axes, heights):
            plot_w_aspects(amap, chart.working_mode, chart.det_sign, ax=ax, axis=2, value=z)
            ax.set_aspect("equal")
        sign = "p" if chart.det_sign > 0 else "m"
        written.append(_save(fig, out / f"w_aspects_{_mode_tag(chart.working_mode)}_det{sign}.png",
                             dpi, robot))
    # W and W_F at the middle height of each free aspect (at most four)
    heights = [_slice_heights(amap, a, 1)[0] for a in sorted(amap.aspects, key=lambda a: a.id)]
    heights = sorted(heights)[:4] or _workspace_heights(amap)
    fig = Figure(figsize=(5.6 * len(heights), 9.6), layout="constrained")
    axes = fig.subplots(2, len(heights), squeeze=False)
    for column, z in enumerate(heights):
        for row in range(2):
            plot_workspace(amap, collisions=bool(row), ax=axes[row, column], axis=2, value=z)
            axes[row, column].set_aspect("equal")
    written.append(_save(fig, out / "workspace.png", dpi, robot))
    # the robot inside each free aspect, at the aspect's deepest proven cell
    shown = sorted(amap.aspects, key=lambda a: a.id)[:4]
    fig = Figure(figsize=(4.8 * max(len(shown), 1), 5.0), layout="constrained")
    if not shown:
        fig.text(0.5, 0.5, "no free aspect proven at this depth: no working mode to show\n"
                 "(compute a deeper map)", ha="center", va="center", color="0.3")
    for k, aspect in enumerate(shown):
        ax = fig.add_subplot(1, len(shown), k + 1, projection="3d")
        pose = _inside_pose(amap, aspect)
        q, valid = robot.inverse(pose[None], aspect.working_mode)
        if valid[0]:
            plot_robot_3d(robot, pose, q[0], ax=ax)
        ax.set_title(f"A{aspect.id} {chart_label(aspect.working_mode, aspect.det_sign)}\nX = "
                     f"({', '.join(f'{v:.2f}' for v in pose)})", fontsize="small")
    written.append(_save(fig, out / "working_modes.png", dpi, robot))
    return written

