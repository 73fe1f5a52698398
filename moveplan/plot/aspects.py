"""Workspaces, joint spaces, free W- and Q-aspects and paths over them."""

from __future__ import annotations

import numpy as np

from moveplan.core.checks import check_flag
from moveplan.core.fmt import percent
from moveplan.errors import InputError
from moveplan.plot._style import (
    _BACKGROUND,
    _PALETTE,
    _axes,
    _darker,
    _lighter,
    aspect_color,
    coordinate_units,
    measure_unit,
)
from moveplan.plot.paths import draw_path, legend, set_tints
from moveplan.plot.regions import (
    _add_polygons,
    _draw_region,
    _frame,
    _outline,
    _region_polygons,
    _tag,
    _view_axes,
    _view_text,
    plot_components,
)
from moveplan.plot.robot import _base_hint
from moveplan.regions import INSIDE, UNDECIDED
from moveplan.robots.base import chart_label, format_mode


def _measure_text(value: float, units, n: int) -> str:
    """"area ≈ 42.5" (an estimate; unit omitted when it is the generic "length"),
    "area ≈ 2.36 rad²"."""
    word = "area" if n == 2 else "volume"
    unit = measure_unit(units)
    return f"{word} ≈ {value:.3g}" + ("" if "length" in unit else f" {unit}")


#: the share of the workspace box's larger side left free around it, so that W, which
#: touches its bounding box, never touches the frame
W_MARGIN = 0.04


def _w_frame(ax, amap, axis: int) -> None:
    robot = amap.robot
    _frame(ax, amap.w_tree, robot.pose_names, coordinate_units(robot), axis, margin=W_MARGIN)


def _q_frame(ax, amap, axis: int) -> None:
    robot = amap.robot
    _frame(ax, amap.q_trees[0], robot.joint_names, coordinate_units(robot, joints=True), axis)


def plot_workspace(amap, collisions: bool = False, ax=None, axis: int = 2,
                   value: float | None = None) -> list:
    """Draw the workspace W (or, with ``collisions=True``, the free workspace W_F) with the
    robot's base and obstacles.

    3-D workspaces are drawn as the projection along ``axis`` (``value=None``) or the slice
    coordinate[axis] == ``value``. Returns the artists.
    """
    ax = _axes(ax)
    tree, robot = amap.w_tree, amap.robot
    free = check_flag(collisions, "collisions")
    channel = amap.layout.free_workspace if free else amap.layout.workspace
    color = "C2" if free else "C0"
    artists = _draw_region(tree, channel, ax, color, True, 0.8, None, axis, value)
    measure = (amap.free_workspace_measure if free else amap.workspace_measure)[0]
    name = "Free workspace W_F" if free else "Workspace W"
    _w_frame(ax, amap, axis)
    artists += _base_hint(robot, ax, axis, value)
    ax.set_title(f"{name} ({_measure_text(measure, coordinate_units(robot), tree.n)})"
                 f"{_view_text(tree, robot.pose_names, axis, value)}")
    return artists


def _require_q(amap) -> None:
    if not amap.q_trees:
        raise InputError("this aspect map has no joint-space trees: compute it with "
                         "free_aspects(..., joint_space=True)")


def plot_joint_space(amap, collisions: bool = False, ax=None, axis: int = 2,
                     value: float | None = None) -> list:
    """Draw the joint space Q (joint vectors with an assembly mode) or, with
    ``collisions=True``, Q_F (a collision-free one), from the first joint-space tree; axes are
    the robot's joints. Returns the artists."""
    _require_q(amap)
    ax = _axes(ax)
    tree, robot = amap.q_trees[0], amap.robot
    free = check_flag(collisions, "collisions")
    channel = len(amap.q_channels[0]) + int(free)
    color = "C2" if free else "C0"
    artists = _draw_region(tree, channel, ax, color, True, 0.8, None, axis, value)
    measure = (amap.free_joint_space_measure if free else amap.joint_space_measure)[0]
    name = "Free joint space Q_F" if free else "Joint space Q"
    units = coordinate_units(robot, joints=True)
    _q_frame(ax, amap, axis)
    ax.set_title(f"{name} ({_measure_text(measure, units, tree.n)}, "
                 f"{percent(measure, amap.joint_box_measure, 3)} of the joint box)"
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


def _chart_title(kind: str, working_mode, det_sign: int, collisions: bool = True) -> str:
    what = f"free {kind}-aspects" if collisions else f"{kind}-aspects (collisions ignored)"
    return (f"{what[0].upper()}{what[1:]} of {format_mode(working_mode)}, "
            f"det A {'>' if det_sign > 0 else '<'} 0")


def plot_w_aspects(amap, working_mode, det_sign: int = 1, ax=None, axis: int = 2,
                   value: float | None = None, collisions: bool = True,
                   show_legend: bool = True, avoid=None) -> list:
    """Draw the free W-aspects of one chart over W (light grey), one colour per aspect, each
    tagged "A<id>" and listed in a legend "A<id> (area ...)" right of the axes. 3-D maps:
    projection along ``axis`` or slice at ``value``. ``collisions=False`` draws the chart's
    aspects with collisions ignored instead; tags keep clear of the ``avoid`` segments ((M, 2, 2),
    e.g. a path drawn on top).

    Returns
    -------
    list of artists (background, aspects, tags, base hint, legend).
    """
    ax = _axes(ax)
    chart = _chart_index(amap, working_mode, det_sign)
    tree, robot = amap.w_tree, amap.robot
    artists = _draw_region(tree, amap.layout.workspace, ax, _BACKGROUND, False, 1.0, None, axis,
                           value)
    collisions = check_flag(collisions, "collisions")
    channel = amap.layout.chart_channel(chart, collisions)
    pool = amap.aspects if collisions else amap.plain_aspects
    aspects = sorted((a for a in pool if a.chart == chart), key=lambda a: a.component)
    components = amap.components(channel)
    colors = [_PALETTE[0]] * components.count
    tags = [""] * components.count
    names = [None] * components.count
    units = coordinate_units(robot)
    for aspect in aspects:
        colors[aspect.component] = aspect_color(aspect.id)
        tags[aspect.component] = f"A{aspect.id}"
        names[aspect.component] = (f"A{aspect.id} "
                                   f"({_measure_text(aspect.w_measure, units, tree.n)})")
    artists += plot_components(tree, channel, components, ax, colors, labels=names, axis=axis,
                               value=value, tags=tags, avoid=avoid)
    artists += _base_hint(robot, ax, axis, value)
    _w_frame(ax, amap, axis)
    if show_legend:
        artists += legend(ax)
    count = amap.chart_count(chart, collisions)
    low, high = count.count_range
    ax.set_title(_chart_title("W", amap.charts[chart].working_mode, det_sign, collisions)
                 + ("" if count.exact else f" ({low} to {high} aspects)")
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
    _require_q(amap)
    ax = _axes(ax)
    chart = _chart_index(amap, working_mode, det_sign)
    robot, first = amap.robot, amap.q_trees[0]
    artists = _draw_region(first, len(amap.q_channels[0]), ax, _BACKGROUND, False, 1.0, None,
                           axis, value)
    where = {k: (tree, channel) for tree, channels in zip(amap.q_trees, amap.q_channels)
             for channel, k in enumerate(channels)}
    units = coordinate_units(robot, joints=True)
    for index, aspect in enumerate(amap.aspects):
        if aspect.chart != chart or index not in where:
            continue
        tree, channel = where[index]
        name = f"A{aspect.id} ({_measure_text(aspect.q_measure, units, first.n)})"
        artists += _draw_region(tree, channel, ax, aspect_color(aspect.id), True, 0.75,
                                name, axis, value, tag=f"A{aspect.id}")
    _q_frame(ax, amap, axis)
    artists += legend(ax)
    ax.set_title(_chart_title("Q", amap.charts[chart].working_mode, det_sign)
                 + _view_text(first, robot.joint_names, axis, value))
    return artists


def plot_aspect(amap, aspect, ax=None, color=None, alpha: float = 0.6, label: str | None = None,
                axis: int = 2, value: float | None = None, outline: bool = False,
                avoid=None) -> list:
    """Draw one (free or plain) W-aspect: its proven-inside cells and, lighter, the undecided
    cells it owns, tagged "A<id>" (away from the ``avoid`` segments, (M, 2, 2), when given);
    ``outline`` adds its boundary as a line, so that overlapping aspects stay apart.
    Returns the collection, the outline and the tag."""
    ax = _axes(ax)
    tree = amap.w_tree
    color = aspect_color(aspect.id) if color is None else color
    channel = amap.layout.chart_channel(aspect.chart, collisions=aspect.free)
    components = amap.components(channel)
    classes = tree.leaf_class(channel)
    inside = (classes == INSIDE) & (components.labels == aspect.component)
    owned = (classes == UNDECIDED) & (components.owner == aspect.component)
    polygons = [_region_polygons(tree, inside, axis, value),
                _region_polygons(tree, owned, axis, value, minus=inside)]
    faces = [color] * len(polygons[0]) + [_lighter(color)] * len(polygons[1])
    artists = [_add_polygons(ax, np.concatenate(polygons), faces, alpha=alpha, label=label)]
    if len(polygons[1]):
        set_tints(artists[0], color, _lighter(color), tree.certified)
    if outline:
        artists.append(_outline(ax, tree, inside | owned, _darker(color, 0.15), axis, value,
                                linewidths=1.6, zorder=3))
    span = float(np.max(tree.box[_view_axes(tree, axis), 1] - tree.box[_view_axes(tree, axis), 0]))
    return artists + _tag(ax, polygons[0], f"A{aspect.id}", _darker(color), avoid,
                          0.06 * span)


# -------------------------------------------------------------------------------------- paths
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
    """Draw a Cartesian path (polyline, (N, n) poses; x and y shown) with its start, goal and
    named vertices.

    Given an AspectMap, the path is drawn over the free W-aspects of the chart (working_mode,
    det_sign); without a working mode, the chart the certificate chose (or the one the path
    follows furthest) is used, else W_F. Given a certificate, the first violation of that
    chart is marked with a red cross and its reason. The legend (right of the axes) lists the
    aspects, the path, its ends and the violation.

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
        artists += plot_w_aspects(amap, chart[0], chart[1], ax=ax, show_legend=False,
                                  avoid=np.stack([poses[:-1, :2], poses[1:, :2]], axis=1))
    elif amap is not None:
        artists += plot_workspace(amap, collisions=True, ax=ax)
    else:
        artists += _base_hint(robot, ax)
    verdict = None
    if certificate is not None and chart is not None:
        verdict = next((c for c in certificate.candidates
                        if tuple(c.working_mode) == chart[0] and c.det_sign == chart[1]), None)
    violation = verdict.violation if verdict is not None else None
    artists += draw_path(ax, robot, poses, labels, violation)
    if chart is not None:
        # an aspect figure keeps its own title (it names the 3-D view), else name the chart
        head = ax.get_title() if amap is not None else _chart_title("W", chart[0], chart[1])
        if verdict is not None and verdict.feasible:
            chosen = (certificate.aspect is not None and certificate.chart_index is not None
                      and (tuple(certificate.working_mode), certificate.det_sign)
                      == (tuple(chart[0]), chart[1]))
            inside = f"A{certificate.aspect}" if chosen else "one free aspect"
            head += f"\npath feasible: it stays in {inside}"
        elif verdict is not None:
            head += "\npath infeasible" + (f": {violation.reason.replace('_', ' ')} at t = "
                                           f"{violation.t:.2f}" if violation else "")
        ax.set_title(head)
    artists += legend(ax)
    return artists


def plot_end_aspects(amap, path, certificate=None, ax=None, labels=None) -> list:
    """Draw a path over the free aspects that hold its start and its goal (any chart,
    translucent over W): the path is feasible exactly when one aspect holds both ends and the
    path between. Returns the artists."""
    ax = _axes(ax)
    robot = amap.robot
    poses, _ = robot.check_poses(path, "path")
    if certificate is not None:
        start, end = list(certificate.aspects_at_start), list(certificate.aspects_at_end)
    else:
        start, end = amap.aspect_ids(poses[[0, -1]])
    names = list(labels or [])
    first = names[0] if names else "start"
    last = names[len(poses) - 1] if len(names) >= len(poses) else "goal"
    artists = _draw_region(amap.w_tree, amap.layout.workspace, ax, _BACKGROUND, False, 1.0, None,
                           2, None)
    by_id = {a.id: a for a in amap.aspects}
    segments = np.stack([poses[:-1, :2], poses[1:, :2]], axis=1)
    for aspect_id in sorted(set(start) | set(end)):
        aspect = by_id[aspect_id]
        where = (f"{first} and {last}" if aspect_id in start and aspect_id in end
                 else first if aspect_id in start else last)
        label = f"A{aspect_id} {chart_label(aspect.working_mode, aspect.det_sign)}: holds {where}"
        artists += plot_aspect(amap, aspect, ax=ax, alpha=0.4, label=label, outline=True,
                               avoid=segments)
    artists += _base_hint(robot, ax)
    _w_frame(ax, amap, 2)
    artists += draw_path(ax, robot, poses, labels)
    common = sorted(set(start) & set(end))
    ax.set_title(f"Free aspects at {first} (start) and {last} (goal)\n"
                 + (f"{', '.join(f'A{i}' for i in common)} "
                    f"{'holds' if len(common) == 1 else 'hold'} both ends" if common
                    else "no free aspect holds both ends"))
    artists += legend(ax)
    return artists
