"""Figure files for the command line and the demo: one function per saved figure.

Every file is written atomically (a temporary file moved into place), headless (Agg, Figure
objects, no pyplot state).
"""

from __future__ import annotations

from pathlib import Path

from moveplan.io import atomic_write

__all__ = ["save_path_figure", "save_plan_figure"]


def _save(figure, filename) -> Path:
    target = Path(filename)
    suffix = target.suffix.lstrip(".") or "png"
    with atomic_write(target, "wb") as out:
        figure.savefig(out, format=suffix, dpi=110, bbox_inches="tight")
    return target


def save_path_figure(amap, path, certificate, filename, labels=None, title=None) -> Path:
    """A Cartesian path over the free W-aspects, with its verdict: left, the chart that holds
    its start (or the one it follows furthest); right, W_F with the aspects of each end."""
    from matplotlib.figure import Figure

    from moveplan import plot

    figure = Figure(figsize=(12, 5))
    left, right = figure.subplots(1, 2, gridspec_kw={"wspace": 0.5})
    plot.plot_path(amap, path, certificate, ax=left, labels=labels)
    plot.plot_path(amap.robot, path, None, ax=right, labels=labels)
    plot.plot_workspace(amap, free=True, ax=right)
    if certificate is not None:
        start = ", ".join(f"A{i}" for i in certificate.aspects_at_start) or "none"
        end = ", ".join(f"A{i}" for i in certificate.aspects_at_end) or "none"
        right.set_title(f"W_F; free aspects at start: {start}; at end: {end}",
                        fontsize="small")
    if title:
        figure.suptitle(title)
    return _save(figure, filename)


def save_plan_figure(robot, result, filename, aspect_map=None) -> Path:
    """A planned motion: the robot at a few poses over the aspect, and the joint trajectory."""
    import numpy as np
    from matplotlib.figure import Figure

    from moveplan import plot

    figure = Figure(figsize=(12, 5))
    left, right = figure.subplots(1, 2, gridspec_kw={"wspace": 0.55})
    if result.solved:
        if aspect_map is not None:
            plot.plot_w_aspects(aspect_map, result.working_mode, result.det_sign, ax=left)
        plot.plot_motion(robot, result.X, result.q, ax=left)
        left.set_title(f"Planned motion in free aspect A{result.aspect}")
        left.set_aspect("equal")
        steps = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(result.X, axis=0),
                                                                axis=1))])
        for j, name in enumerate(robot.joint_names):
            right.plot(steps, result.q[:, j], label=name)
        right.set_xlabel("path length")
        right.set_ylabel("joint value")
        right.legend()
        right.set_title("Joint trajectory q(s) (certified)")
    else:
        left.text(0.5, 0.5, f"{result.status}: {result.reason}", ha="center", va="center",
                  wrap=True, transform=left.transAxes)
        right.axis("off")
    return _save(figure, filename)
