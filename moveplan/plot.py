"""Figures: robots, region trees, workspaces, free aspects, paths and motions (matplotlib).

Every ``plot_*`` function draws on ``ax`` (default: the current pyplot axes), returns the artists
it made and never calls ``plt.show()``. matplotlib is imported inside the functions, so importing
moveplan stays light. Leaves and bodies are drawn as a few collections, never one patch per leaf.

Region trees are drawn from their leaves rasterised on the tree's lattice (at most 2^11 cells a
side) and merged into disjoint row rectangles, one PolyCollection per region: few polygons, no
seams, and translucent colours do not darken where leaves overlap. Trees of 3-D regions (the
3-RPR, X = (x, y, phi)) are drawn through a 2-D view: the *projection* onto the coordinates other
than ``axis`` (``value=None``) or the *slice* coordinate[axis] == ``value``.

:func:`aspect_figures` writes the paper's figure set as PNG files without touching pyplot.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from moveplan.errors import InputError
from moveplan.regions import BOUNDARY, INSIDE, RegionTree
from moveplan.robots.base import ParallelManipulator, format_mode

__all__ = ["aspect_color", "aspect_figures", "plot_components", "plot_joint_space",
           "plot_motion", "plot_obstacles", "plot_path", "plot_q_aspects", "plot_region",
           "plot_region_projection", "plot_region_slice", "plot_robot", "plot_w_aspects",
           "plot_working_modes", "plot_workspace", "save_animation"]

# tab10 without its grey, which is kept for backgrounds and obstacles
_PALETTE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
            "#bcbd22", "#17becf")
_BACKGROUND = "0.88"
_OBSTACLE = "0.6"
_RASTER_LEVEL = 11  # finest lattice on which leaves are rasterised for drawing
_DPI = 110


def aspect_color(aspect_id: int) -> str:
    """The colour of a free aspect, the same in every figure."""
    return _PALETTE[int(aspect_id) % len(_PALETTE)]


def _axes(ax):
    if ax is None:
        import matplotlib.pyplot as plt

        ax = plt.gca()
    return ax


def _lighter(color, amount: float = 0.55):
    from matplotlib.colors import to_rgba

    rgba = np.array(to_rgba(color))
    rgba[:3] = rgba[:3] + (1 - rgba[:3]) * amount
    return tuple(rgba)


def _darker(color, amount: float = 0.35):
    from matplotlib.colors import to_rgba

    rgba = np.array(to_rgba(color))
    rgba[:3] = rgba[:3] * (1 - amount)
    return tuple(rgba)


# ------------------------------------------------------------------------------- leaf geometry
def _rectangles(lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """(M, 4, 2) corner lists of axis-aligned rectangles from (M, 2) lower and upper corners."""
    return np.stack([lower, np.column_stack([upper[:, 0], lower[:, 1]]), upper,
                     np.column_stack([lower[:, 0], upper[:, 1]])], axis=1)


def _view_axes(tree: RegionTree, axis: int) -> list[int]:
    if tree.n == 2:
        return [0, 1]
    if tree.n != 3 or axis not in range(3):
        raise InputError(f"axis must be 0, 1 or 2 for a 3-D tree; got {axis!r} (n={tree.n})")
    return [d for d in range(3) if d != axis]


def _footprint_grid(tree: RegionTree, mask: np.ndarray, axis: int,
                    value: float | None) -> np.ndarray:
    """Boolean raster of the selected leaves on the tree's lattice (at most 2^level cells a
    side): the leaves themselves for 2-D trees; for 3-D ones their projection along ``axis``,
    or their section by coordinate[axis] == ``value``."""
    dims = _view_axes(tree, axis)
    keep = np.flatnonzero(mask)
    if tree.n == 3 and value is not None:
        low, high = tree.box[axis]
        if tree.periodic[axis]:
            value = low + np.mod(value - low, high - low)
        boxes = tree.leaf_boxes()[keep, axis]
        cut = (boxes[:, 0] <= value) & ((value < boxes[:, 1]) | (boxes[:, 1] >= high))
        keep = keep[cut]
    level = min(tree.max_depth, _RASTER_LEVEL)
    side = 1 << level
    shift = level - tree.level[keep].astype(np.int64)[:, None]
    coords = tree.coords[keep][:, dims]
    # leaves finer than the raster cover the raster cell that holds them
    lower = np.where(shift >= 0, coords << np.maximum(shift, 0), coords >> np.maximum(-shift, 0))
    upper = np.where(shift >= 0, (coords + 1) << np.maximum(shift, 0), lower + 1)
    # 2-D difference array: each leaf adds +1 on its footprint
    count = np.zeros((side + 1, side + 1), dtype=np.int32)
    for sign, i, j in ((1, lower[:, 0], lower[:, 1]), (-1, upper[:, 0], lower[:, 1]),
                       (-1, lower[:, 0], upper[:, 1]), (1, upper[:, 0], upper[:, 1])):
        np.add.at(count, (i, j), sign)
    return count.cumsum(axis=0).cumsum(axis=1)[:side, :side] > 0


def _grid_polygons(grid: np.ndarray, box: np.ndarray) -> np.ndarray:
    """(M, 4, 2) rectangles covering the True cells of ``grid`` (row i along box[0]), one per run
    of consecutive cells along the second axis."""
    padded = np.pad(grid.astype(np.int8), ((0, 0), (1, 1)))
    step = np.diff(padded, axis=1)
    rows, starts = np.nonzero(step == 1)
    _, ends = np.nonzero(step == -1)  # row-major order: starts and ends pair up
    cell = (box[:, 1] - box[:, 0]) / np.array(grid.shape)
    lower = box[:, 0] + cell * np.column_stack([rows, starts])
    upper = box[:, 0] + cell * np.column_stack([rows + 1, ends])
    return _rectangles(lower, upper)


def _region_polygons(tree: RegionTree, mask: np.ndarray, axis: int = 2, value: float | None = None,
                     minus: np.ndarray | None = None) -> np.ndarray:
    """Disjoint rectangles covering the leaves in ``mask`` (or their 3-D view), merged along
    rows of the lattice; ``minus`` removes the cover of another leaf set."""
    grid = _footprint_grid(tree, mask, axis, value)
    if minus is not None:
        grid &= ~_footprint_grid(tree, minus, axis, value)
    return _grid_polygons(grid, tree.box[_view_axes(tree, axis)])


def _add_polygons(ax, polygons: np.ndarray, facecolors, **kwargs):
    from matplotlib.collections import PolyCollection

    # no edges and no antialiasing: adjacent translucent leaves then show no seams
    collection = PolyCollection(polygons, facecolors=facecolors, edgecolors="none",
                                linewidths=0, antialiased=False, **kwargs)
    collection.set_in_layout(False)  # the axes limits frame it; spares the layout engine
    ax.add_collection(collection, autolim=False)
    return collection


def _tag(ax, polygons: np.ndarray, text: str, color) -> list:
    """Write ``text`` on the region covered by ``polygons``: on the rectangle nearest to the
    region's centroid, so that it lands inside even a non-convex region."""
    if not len(polygons):
        return []
    from matplotlib import patheffects

    centres = polygons.mean(axis=1)
    sides = polygons[:, 2] - polygons[:, 0]
    areas = np.abs(sides[:, 0] * sides[:, 1])
    centroid = (centres * areas[:, None]).sum(axis=0) / max(areas.sum(), 1e-300)
    spot = centres[np.argmin(np.linalg.norm(centres - centroid, axis=1))]
    outline = [patheffects.withStroke(linewidth=3, foreground="white")]
    return [ax.text(spot[0], spot[1], text, color=color, fontweight="bold", ha="center",
                    va="center", zorder=8, path_effects=outline)]


def _frame(ax, tree: RegionTree, names, periodic, axis: int = 2) -> None:
    dims = _view_axes(tree, axis)
    ax.set_xlim(*tree.box[dims[0]])
    ax.set_ylim(*tree.box[dims[1]])
    if names:
        ax.set_xlabel(_axis_label(names, periodic, dims[0]))
        ax.set_ylabel(_axis_label(names, periodic, dims[1]))
    if periodic is None or periodic[dims[0]] == periodic[dims[1]]:
        ax.set_aspect("equal")


def _axis_label(names, periodic, d: int) -> str:
    return f"{names[d]} (rad)" if periodic is not None and periodic[d] else names[d]


def _view_text(tree: RegionTree, names, axis: int, value: float | None) -> str:
    if tree.n == 2:
        return ""
    names = names or [f"x{d}" for d in range(tree.n)]
    shown = ", ".join(names[d] for d in _view_axes(tree, axis))
    if value is None:
        return f"\nprojection onto ({shown})"
    return f"\nslice {names[axis]} = {value:g}"


# ----------------------------------------------------------------------------------- regions
def plot_region(tree: RegionTree, channel: int, ax=None, color="C0", boundary: bool = True,
                alpha: float = 0.8, label: str | None = None) -> list:
    """Draw the INSIDE leaves of one channel of a 2-D tree (BOUNDARY leaves lighter).

    Returns
    -------
    list of PolyCollection (inside leaves, then boundary leaves when ``boundary``).
    """
    if tree.n != 2:
        raise InputError(
            f"plot_region draws 2-D trees; this tree has n={tree.n}: use plot_region_slice or "
            "plot_region_projection"
        )
    return _draw_region(tree, channel, _axes(ax), color, boundary, alpha, label, 2, None)


def plot_region_slice(tree: RegionTree, channel: int, axis: int = 2, value: float = 0.0, ax=None,
                      color="C0", boundary: bool = True, alpha: float = 0.8,
                      label: str | None = None) -> list:
    """Draw the section of a 3-D channel by the plane coordinate[axis] == ``value``, in the
    other two coordinates. Returns the collections (inside, then boundary)."""
    _view_axes(tree, axis)
    return _draw_region(tree, channel, _axes(ax), color, boundary, alpha, label, axis,
                        float(value))


def plot_region_projection(tree: RegionTree, channel: int, axis: int = 2, ax=None, color="C0",
                           boundary: bool = True, alpha: float = 0.8,
                           label: str | None = None) -> list:
    """Draw the projection of a 3-D channel along ``axis`` onto the other two coordinates (the
    union of the leaf footprints). Returns the collections (inside, then boundary)."""
    _view_axes(tree, axis)
    return _draw_region(tree, channel, _axes(ax), color, boundary, alpha, label, axis, None)


def _draw_region(tree, channel, ax, color, boundary, alpha, label, axis, value,
                 tag: str | None = None) -> list:
    classes = tree.leaf_class(channel)
    inside, edge = classes == INSIDE, classes == BOUNDARY
    polygons = _region_polygons(tree, inside, axis, value)
    artists = [_add_polygons(ax, polygons, color, alpha=alpha, label=label)]
    if tag is not None:
        artists += _tag(ax, polygons, tag, _darker(color))
    if boundary:
        polygons = _region_polygons(tree, edge, axis, value, minus=inside)
        artists.append(_add_polygons(ax, polygons, _lighter(color), alpha=alpha))
    if not ax.get_xlabel():
        _frame(ax, tree, None, None, axis)
    return artists


def plot_components(tree: RegionTree, channel: int, components, ax=None, colors=None,
                    labels=None, axis: int = 2, value: float | None = None,
                    alpha: float = 0.85, tags=None) -> list:
    """Draw the connected components of one channel, one colour each.

    Component k is its INSIDE leaves (``components.labels == k``) plus, lighter, the BOUNDARY
    leaves it owns (``components.boundary_owner == k``). 3-D trees are drawn as the projection
    along ``axis`` (``value=None``) or the slice coordinate[axis] == ``value``.

    Parameters
    ----------
    components : :class:`moveplan.regions.Components` of ``channel``.
    colors : one colour per component (default: a qualitative palette).
    labels : optional legend label per component.
    tags : optional text written on each component (e.g. its aspect id).

    Returns
    -------
    list of artists: one PolyCollection per non-empty component (inside and boundary leaves
    together), then the tags.
    """
    ax = _axes(ax)
    _view_axes(tree, axis)
    classes = tree.leaf_class(channel)
    if colors is None:
        colors = [_PALETTE[k % len(_PALETTE)] for k in range(components.count)]
    if len(colors) < components.count:
        raise InputError(f"need {components.count} colours, one per component; got {len(colors)}")
    artists, written = [], []
    for k in range(components.count):  # a handful of components, each drawn in one collection
        inside = components.labels == k
        owned = (classes == BOUNDARY) & (components.boundary_owner == k)
        polygons = [_region_polygons(tree, inside, axis, value),
                    _region_polygons(tree, owned, axis, value, minus=inside)]
        if not (len(polygons[0]) or len(polygons[1])):
            continue
        faces = [colors[k]] * len(polygons[0]) + [_lighter(colors[k])] * len(polygons[1])
        artists.append(_add_polygons(ax, np.concatenate(polygons), faces, alpha=alpha,
                                     label=None if labels is None else labels[k]))
        if tags is not None:
            written.extend(_tag(ax, polygons[0], tags[k], _darker(colors[k])))
    if not ax.get_xlabel():
        _frame(ax, tree, None, None, axis)
    return artists + written


# ------------------------------------------------------------------------------------ robots
def _circle(center, radius: float, count: int = 48) -> np.ndarray:
    angle = np.linspace(0, 2 * np.pi, count, endpoint=False)
    return np.asarray(center)[:2] + radius * np.column_stack([np.cos(angle), np.sin(angle)])


def _inflated(vertices: np.ndarray, radius: float) -> np.ndarray:
    import shapely

    shape = shapely.LineString(vertices) if len(vertices) == 2 else shapely.Polygon(vertices)
    return np.asarray(shape.buffer(radius, quad_segs=12).exterior.coords)


def _obstacle_shapes(robot: ParallelManipulator) -> list[np.ndarray]:
    return [_circle(o.center, o.radius) if o.kind == "circle" else np.asarray(o.points)[:, :2]
            for o in robot.obstacles]


def plot_obstacles(robot: ParallelManipulator, ax=None, color=_OBSTACLE) -> list:
    """Draw the robot's obstacles (circles and polygons) in grey. Returns the collection(s)."""
    ax = _axes(ax)
    shapes = _obstacle_shapes(robot)
    if not shapes:
        return []
    from matplotlib.collections import PolyCollection

    collection = PolyCollection(shapes, facecolors=color, edgecolors="0.35", linewidths=0.8,
                                zorder=1)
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


def _base_hint(robot: ParallelManipulator, ax) -> list:
    """The base bodies (fixed joints) and the obstacles: where the robot stands in W."""
    zeros = np.zeros((1, robot.dof))
    bases = [b for b in robot.bodies(zeros, zeros) if b.name.startswith("base")]
    artists = plot_obstacles(robot, ax)
    for body in bases:
        vertices = np.asarray(body.vertices[0])[:, :2]
        artists.extend(ax.plot(vertices[:, 0], vertices[:, 1], color="0.15", lw=2.5, marker="^",
                               ms=8, zorder=5, label="base joints" if body is bases[0] else None))
    return artists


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
    channel = 2 * len(amap.charts) + int(bool(free))
    color = "C2" if free else "C0"
    artists = _draw_region(tree, channel, ax, color, True, 0.8, None, axis, value)
    measure = (amap.free_workspace_measure if free else amap.workspace_measure)[0]
    name = "Free workspace W_F" if free else "Workspace W"
    _w_frame(ax, amap, axis)
    artists += _base_hint(robot, ax)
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
    artists = _draw_region(tree, 2 * len(amap.charts), ax, _BACKGROUND, False, 1.0, None, axis,
                           value)
    aspects = sorted((a for a in amap.aspects if a.chart == chart), key=lambda a: a.component)
    components = amap.components(chart)
    colors = [_PALETTE[0]] * components.count
    for aspect in aspects:
        colors[aspect.component] = aspect_color(aspect.id)
    tags = [""] * components.count
    for aspect in aspects:
        tags[aspect.component] = f"A{aspect.id}"
    artists += plot_components(tree, chart, components, ax, colors, labels=tags, axis=axis,
                               value=value, tags=tags)
    artists += _base_hint(robot, ax)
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


# ---------------------------------------------------------------------- configurations, paths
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
    from moveplan.collision import CollisionChecker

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
        ax.set_xlabel(robot.pose_names[0])
        ax.set_ylabel(robot.pose_names[1])
    # one common view, so that the modes compare at a glance
    used = axes[:len(reaching)]
    limits = np.array([[*ax.get_xlim(), *ax.get_ylim()] for ax in used])
    for ax in used:
        ax.set_xlim(limits[:, 0].min(), limits[:, 1].max())
        ax.set_ylim(limits[:, 2].min(), limits[:, 3].max())
    for ax in axes[len(reaching):]:
        ax.set_visible(False)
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


def _motion(robot: ParallelManipulator, X_path, q_path) -> tuple[np.ndarray, np.ndarray]:
    X_path, _ = robot.check_poses(X_path, "X_path")
    q_path, _ = robot.check_joints(q_path, "q_path")
    if len(X_path) != len(q_path):
        raise InputError(f"X_path and q_path must have the same length; got {len(X_path)} and "
                         f"{len(q_path)}")
    return X_path, q_path


def plot_motion(robot: ParallelManipulator, X_path, q_path, ax=None, poses: int = 6,
                color=None) -> list:
    """Draw the robot at ``poses`` evenly spaced configurations of a motion (fading from faint
    to solid) and the trace of the platform.

    Parameters
    ----------
    X_path, q_path : (M, n) poses and joint vectors of the motion.

    Returns
    -------
    list of artists.
    """
    ax = _axes(ax)
    X_path, q_path = _motion(robot, X_path, q_path)
    picks = np.unique(np.linspace(0, len(X_path) - 1, max(int(poses), 1)).round().astype(int))
    artists = plot_obstacles(robot, ax)
    for rank, k in enumerate(picks):
        alpha = min(1.0, 0.2 + 0.8 * (rank + 1) / len(picks))
        artists += plot_robot(robot, X_path[k], q_path[k], ax=ax, color=color, alpha=alpha,
                              show_obstacles=False)
    artists += ax.plot(X_path[:, 0], X_path[:, 1], "--", color="C3", lw=1.5, zorder=6,
                       label="platform trace")
    ax.set_xlabel(robot.pose_names[0])
    ax.set_ylabel(robot.pose_names[1])
    return artists


def save_animation(robot: ParallelManipulator, X_path, q_path, filename, frames: int = 40,
                   fps: int = 10) -> Path:
    """Write an animated GIF of the robot following a motion, atomically.

    Returns
    -------
    Path of the GIF.
    """
    from matplotlib.animation import PillowWriter
    from matplotlib.figure import Figure

    X_path, q_path = _motion(robot, X_path, q_path)
    picks = np.unique(np.linspace(0, len(X_path) - 1, max(int(frames), 1)).round().astype(int))
    # fix the view on everything the motion sweeps and the obstacles, so frames do not jump
    bodies = robot.bodies(X_path[picks], q_path[picks])
    extent = np.concatenate([np.asarray(b.vertices[:, :, :2]).reshape(-1, 2) for b in bodies]
                            + _obstacle_shapes(robot))
    radius = max(b.radius for b in bodies)
    low, high = extent.min(axis=0) - radius, extent.max(axis=0) + radius
    pad = 0.06 * float(np.max(high - low)) + 1e-9
    ratio = float((high[1] - low[1] + 2 * pad) / (high[0] - low[0] + 2 * pad))
    fig = Figure(figsize=(6.0, float(np.clip(6.0 * ratio, 2.5, 8.0)) + 0.4), layout="constrained")
    ax = fig.add_subplot()
    plot_obstacles(robot, ax)
    ax.plot(X_path[:, 0], X_path[:, 1], "--", color="C3", lw=1, zorder=6)
    from moveplan.io import atomic_path

    target = Path(filename)
    with atomic_path(target, suffix=".gif") as temporary:
        writer = PillowWriter(fps=fps)
        with writer.saving(fig, temporary, dpi=80):
            for k in picks:
                artists = plot_robot(robot, X_path[k], q_path[k], ax=ax, show_obstacles=False)
                ax.set_xlim(low[0] - pad, high[0] + pad)
                ax.set_ylim(low[1] - pad, high[1] + pad)
                ax.set_title(f"step {k + 1} of {len(X_path)}")
                writer.grab_frame()
                for artist in artists:
                    artist.remove()
    return target


# ----------------------------------------------------------------------------- figure set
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


def _save(fig, path: Path, dpi: int) -> Path:
    from moveplan.io import atomic_write

    with atomic_write(path, "wb") as out:
        fig.savefig(out, format="png", dpi=dpi)
    os.chmod(path, 0o644)  # the temporary file was private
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
        written.append(_save(fig, out / name, dpi))

    if amap.q_trees:
        panels("joint_space.png", lambda ax, c, axis, value: plot_joint_space(
            amap, free=bool(c), ax=ax, axis=axis, value=value), q_views, 2)
    panels("workspace.png", lambda ax, c, axis, value: plot_workspace(
        amap, free=bool(c), ax=ax, axis=axis, value=value), views, 2)
    modes = robot.working_modes()
    columns = int(np.ceil(np.sqrt(len(modes))))
    fig, axes = figure(columns, int(np.ceil(len(modes) / columns)))
    pose = _pose_in_every_mode(robot)
    plot_working_modes(robot, pose, axes=axes)
    fig.suptitle(f"Working modes at X = ({', '.join(f'{v:.3g}' for v in pose)})")
    written.append(_save(fig, out / "working_modes.png", dpi))
    for mode in modes:
        tag = _mode_tag(mode)
        panels(f"w_aspects_{tag}.png", lambda ax, c, axis, value, mode=mode: plot_w_aspects(
            amap, mode, 1, ax=ax, axis=axis, value=value), views, 1)
        if amap.q_trees:
            panels(f"q_aspects_{tag}.png", lambda ax, c, axis, value, mode=mode: plot_q_aspects(
                amap, mode, 1, ax=ax, axis=axis, value=value), q_views, 1)
    return written
