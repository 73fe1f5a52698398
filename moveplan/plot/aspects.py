"""Workspaces, joint spaces, free W- and Q-aspects and paths over them."""

from __future__ import annotations

from moveplan.errors import InputError
from moveplan.plot._style import _BACKGROUND, _PALETTE, _axes, aspect_color
from moveplan.plot.regions import _draw_region, _frame, _view_text, plot_components
from moveplan.plot.robot import _base_hint
from moveplan.robots.base import format_mode


def _measure_word(n: int) -> str:
    return "area" if n == 2 else "volume"


def _w_frame(ax, amap, axis: int) -> None:
    robot = amap.robot
    _frame(ax, amap.w_tree, robot.pose_names, robot.pose_periodic, axis)


def plot_workspace(amap, free: bool = False, ax=None, axis: int = 2,
                   value: float | None = None) -> list:
    """Draw the workspace W (or the free workspace W_F) with the robot's base and obstacles.

    3-D workspaces are drawn as the projection along ``axis`` (``value=None``) or the slice
    coordinate[axis] == ``value``. Returns the artists.
    """
    ax = _axes(ax)
    tree, robot = amap.w_tree, amap.robot
    channel = amap.layout.free_workspace if free else amap.layout.workspace
    color = "C2" if free else "C0"
    artists = _draw_region(tree, channel, ax, color, True, 0.8, None, axis, value)
    measure = (amap.free_workspace_measure if free else amap.workspace_measure)[0]
    name = "Free workspace W_F" if free else "Workspace W"
    _w_frame(ax, amap, axis)
    artists += _base_hint(robot, ax, axis, value)
    ax.set_title(f"{name} ({_measure_word(tree.n)} {measure:.4g})"
                 f"{_view_text(tree, robot.pose_names, axis, value)}")
    return artists


def _require_q(amap) -> None:
    if not amap.q_trees:
        raise InputError("this aspect map has no joint-space trees: compute it with "
                         "free_aspects(..., joint_space=True)")


def plot_joint_space(amap, free: bool = False, ax=None, axis: int = 2,
                     value: float | None = None) -> list:
    """Draw the joint space Q (joint vectors with an assembly mode) or Q_F (a collision-free
    one), from the first joint-space tree; axes are the robot's joints. Returns the artists."""
    _require_q(amap)
    ax = _axes(ax)
    tree, robot = amap.q_trees[0], amap.robot
    channel = len(amap.q_channels[0]) + int(bool(free))
    color = "C2" if free else "C0"
    artists = _draw_region(tree, channel, ax, color, True, 0.8, None, axis, value)
    measure = (amap.free_joint_space_measure if free else amap.joint_space_measure)[0]
    name = "Free joint space Q_F" if free else "Joint space Q"
    _frame(ax, tree, robot.joint_names, robot.joint_periodic, axis)
    ax.set_title(f"{name} ({_measure_word(tree.n)} {measure:.4g} of {amap.joint_box_measure:.4g})"
                 f"{_view_text(tree, robot.joint_names, axis, value)}")
    return artists


# ----------------------------------------------------------------------------------- aspects
def _chart_index(amap, working_mode, det_sign: int) -> int:
    mode = tuple(int(m) for m in amap.robot.check_working_mode(working_mode))
    for index, chart in enumerate(amap.charts):
        if chart.working_mode == mode and chart.det_sign == det_sign:
            return index
    raise InputError(f"no chart {format_mode(mode)} with det_sign={det_sign!r}; det_sign must "
                     "be +1 or -1")


def _chart_title(kind: str, working_mode, det_sign: int) -> str:
    return (f"Free {kind}-aspects, working mode {format_mode(working_mode)}, "
            f"det A {'>' if det_sign > 0 else '<'} 0")


def _legend(ax, handles) -> list:
    if not handles:
        return []
    # outside the axes, where it hides no region
    return [ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0),
                      borderaxespad=0.0, fontsize="small")]


def plot_w_aspects(amap, working_mode, det_sign: int = 1, ax=None, axis: int = 2,
                   value: float | None = None) -> list:
    """Draw the free W-aspects of one chart over W (light grey), one colour per aspect, with a
    legend "A<id> (area ...)". 3-D maps: projection along ``axis`` or slice at ``value``.

    Returns
    -------
    list of artists (background, aspects, base hint, legend).
    """
    from matplotlib.patches import Patch

    ax = _axes(ax)
    chart = _chart_index(amap, working_mode, det_sign)
    tree, robot = amap.w_tree, amap.robot
    artists = _draw_region(tree, amap.layout.workspace, ax, _BACKGROUND, False, 1.0, None, axis,
                           value)
    aspects = sorted((a for a in amap.aspects if a.chart == chart), key=lambda a: a.component)
    components = amap.components(amap.layout.chart_channel(chart))
    colors = [_PALETTE[0]] * components.count
    for aspect in aspects:
        colors[aspect.component] = aspect_color(aspect.id)
    tags = [""] * components.count
    for aspect in aspects:
        tags[aspect.component] = f"A{aspect.id}"
    artists += plot_components(tree, amap.layout.chart_channel(chart), components, ax, colors,
                               labels=tags, axis=axis,
                               value=value, tags=tags)
    artists += _base_hint(robot, ax, axis, value)
    word = _measure_word(tree.n)
    handles = [Patch(color=aspect_color(a.id), label=f"A{a.id} ({word} {a.w_measure:.3g})")
               for a in aspects]
    artists += _legend(ax, handles)
    _w_frame(ax, amap, axis)
    ax.set_title(_chart_title("W", amap.charts[chart].working_mode, det_sign)
                 + _view_text(tree, robot.pose_names, axis, value))
    return artists


def plot_q_aspects(amap, working_mode, det_sign: int = 1, ax=None, axis: int = 2,
                   value: float | None = None) -> list:
    """Draw the free Q-aspects of one chart over Q (light grey), each in the colour of its
    W-aspect. Q-aspects may overlap (several assembly modes in one chart), hence translucent.

    Returns
    -------
    list of artists.
    """
    from matplotlib.patches import Patch

    _require_q(amap)
    ax = _axes(ax)
    chart = _chart_index(amap, working_mode, det_sign)
    robot, first = amap.robot, amap.q_trees[0]
    artists = _draw_region(first, len(amap.q_channels[0]), ax, _BACKGROUND, False, 1.0, None,
                           axis, value)
    where = {k: (tree, channel) for tree, channels in zip(amap.q_trees, amap.q_channels)
             for channel, k in enumerate(channels)}
    handles = []
    word = _measure_word(first.n)
    unit = " rad²" if first.n == 2 and all(robot.joint_periodic) else ""
    for index, aspect in enumerate(amap.aspects):
        if aspect.chart != chart or index not in where:
            continue
        tree, channel = where[index]
        artists += _draw_region(tree, channel, ax, aspect_color(aspect.id), True, 0.75,
                                f"A{aspect.id}", axis, value, tag=f"A{aspect.id}")
        handles.append(Patch(color=aspect_color(aspect.id),
                             label=f"A{aspect.id} ({word} {aspect.q_measure:.3g}{unit})"))
    artists += _legend(ax, handles)
    _frame(ax, first, robot.joint_names, robot.joint_periodic, axis)
    ax.set_title(_chart_title("Q", amap.charts[chart].working_mode, det_sign)
                 + _view_text(first, robot.joint_names, axis, value))
    return artists




def _path_chart(certificate, working_mode, det_sign):
    """The chart a path figure is about: the given one, the certified one, or the one the path
    follows furthest before its first violation."""
    if working_mode is not None:
        return tuple(int(m) for m in working_mode), int(det_sign)
    if certificate is None:
        return None
    if certificate.chart_index is not None:
        return certificate.working_mode, certificate.det_sign
    best = max(certificate.candidates, key=lambda c: c.violation.t if c.violation else 2.0)
    return best.working_mode, best.det_sign


def plot_path(amap_or_robot, path, certificate=None, ax=None, working_mode=None,
              det_sign: int = 1, labels=None) -> list:
    """Draw a Cartesian path (polyline, (N, n) poses; x and y shown) with its vertices labelled.

    Given an AspectMap, the path is drawn over the free W-aspects of the chart (working_mode,
    det_sign); without a working mode, the chart the certificate chose (or the one the path
    follows furthest) is used, else W_F. Given a certificate, the first violation of that
    chart is marked with a red cross and its reason.

    Returns
    -------
    list of artists.
    """
    from moveplan.aspects import AspectMap

    ax = _axes(ax)
    amap = amap_or_robot if isinstance(amap_or_robot, AspectMap) else None
    robot = amap.robot if amap is not None else amap_or_robot
    poses, _ = robot.check_poses(path, "path")
    if working_mode is not None:
        working_mode = robot.check_working_mode(working_mode)
    chart = _path_chart(certificate, working_mode, det_sign)
    artists = []
    if amap is not None and chart is not None:
        artists += plot_w_aspects(amap, chart[0], chart[1], ax=ax)
    elif amap is not None:
        artists += plot_workspace(amap, free=True, ax=ax)
    else:
        artists += _base_hint(robot, ax)
    artists += ax.plot(poses[:, 0], poses[:, 1], "-o", color="k", lw=2, ms=4, zorder=7,
                       label="path")
    for k, name in enumerate(labels or []):
        if k < len(poses):
            artists.append(ax.annotate(str(name), poses[k, :2], xytext=(5, 5),
                                       textcoords="offset points", fontweight="bold", zorder=8))
    verdict = None
    if certificate is not None and chart is not None:
        verdict = next((c for c in certificate.candidates
                        if tuple(c.working_mode) == chart[0] and c.det_sign == chart[1]), None)
    if verdict is not None and verdict.violation is not None:
        v = verdict.violation
        artists += ax.plot(v.X[0], v.X[1], "x", color="red", ms=14, mew=3, zorder=9,
                           label="first violation")
        artists.append(ax.annotate(f"{v.reason.replace('_', ' ')} (t = {v.t:.2f})", v.X[:2],
                                   xytext=(8, -14), textcoords="offset points", color="red",
                                   fontsize="small", zorder=9))
    if chart is not None:
        # keep the aspect figure's own title (it names the 3-D view), else name the chart
        head = ax.get_title() if amap is not None else _chart_title("W", chart[0], chart[1])
        if verdict is not None:
            head += ": path feasible" if verdict.feasible else ": path infeasible"
        ax.set_title(head)
    ax.set_aspect("equal")
    ax.update_datalim(poses[:, :2])
    ax.autoscale_view()
    return artists

