"""Spatial robots in 3-D: the robot and its obstacles, free aspects as voxels and z-slices, and
animated motions (matplotlib's mplot3d).

Like the planar helpers, every ``plot_*`` function draws on ``ax`` (a 3-D axes; default: a new
one on the current pyplot figure), returns its artists and never calls ``plt.show()``; the
``save_*`` functions build their own :class:`matplotlib.figure.Figure` and write atomically.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from moveplan.plot._style import (
    _OBSTACLE,
    _PALETTE,
    _lighter,
    aspect_color,
    axis_label,
    coordinate_units,
    frame_picks,
    measure_unit,
    write_gif,
)
from moveplan.regions import INSIDE
from moveplan.robots.base import ParallelManipulator, chart_label

__all__ = ["aspect_voxels", "aspects_3d_figure", "footprint", "plot_aspects_3d", "plot_motion_3d",
           "plot_obstacles_3d", "plot_robot_3d", "plot_sections", "save_animation_3d"]

_BASE = "0.35"


def _axes3d(ax):
    if ax is None:
        import matplotlib.pyplot as plt

        ax = plt.gcf().add_subplot(projection="3d")
    return ax


# ------------------------------------------------------------------------------------ shapes
def _box_faces(centre, axes) -> list[np.ndarray]:
    signs = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float)
    corners = centre + signs @ axes
    quads = [(0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5)]
    return [corners[list(q)] for q in quads]


def _prism_faces(polygon: np.ndarray, half: float) -> list[np.ndarray]:
    """Faces of a flat polygon (k, 3) thickened by ``half`` along its normal."""
    n = np.cross(polygon[1] - polygon[0], polygon[2] - polygon[0])
    n = half * n / np.linalg.norm(n)
    low, high = polygon - n, polygon + n
    k = len(polygon)
    sides = [np.array([low[i], low[(i + 1) % k], high[(i + 1) % k], high[i]]) for i in range(k)]
    return [low, high, *sides]


def _plate_outline(polygon: np.ndarray, radius: float, count: int = 8) -> np.ndarray:
    """The rim of a horizontal plate (the core polygon swept by a sphere): its outline seen
    from above, the polygon offset by ``radius`` with rounded corners, at the core's height."""
    import shapely

    outline = shapely.Polygon(polygon[:, :2]).buffer(radius, quad_segs=count)
    xy = np.asarray(outline.exterior.coords)[:-1]
    return np.column_stack([xy, np.full(len(xy), polygon[:, 2].mean())])


def _sphere(centre, radius: float, count: int = 14):
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, count), np.linspace(0, np.pi, count // 2 + 1))
    return (centre[0] + radius * np.cos(u) * np.sin(v), centre[1] + radius * np.sin(u) * np.sin(v),
            centre[2] + radius * np.cos(v))


def _obstacle_faces(obstacle, name) -> list[np.ndarray]:
    from moveplan.robots.obstacles3d import obstacle_pieces

    if obstacle.kind == "mesh":
        vertices = np.asarray(obstacle.vertices)
        return [vertices[list(t)] for t in obstacle.triangles]
    if obstacle.kind == "cylinder":  # the circumscribed prism that models it
        from moveplan.robots.obstacles3d import rotation_z_to

        frame = rotation_z_to(obstacle.axis)
        k = obstacle.sides
        radius = obstacle.radius / np.cos(np.pi / k)
        angle = np.pi / k + 2 * np.pi * np.arange(k) / k
        local = np.column_stack([radius * np.cos(angle), radius * np.sin(angle), np.zeros(k)])
        polygon = np.asarray(obstacle.center) + local @ frame.T
        return _prism_faces(polygon, 0.5 * obstacle.height)
    faces = []
    for piece in obstacle_pieces(obstacle, name):
        v = piece.array(1)[0]
        for i in range(0, len(v), 4):
            faces += _box_faces(v[i], v[i + 1:i + 4])
    return faces


def footprint(obstacle) -> np.ndarray:
    """The (x, y) outline of a 3-D obstacle's hull seen from above, (k, 2)."""
    import shapely

    if obstacle.kind == "sphere":
        points = np.asarray(obstacle.center)[:2] + obstacle.radius * np.column_stack(
            [np.cos(np.linspace(0, 2 * np.pi, 48)), np.sin(np.linspace(0, 2 * np.pi, 48))])
    else:
        points = np.concatenate(_obstacle_faces(obstacle, obstacle.name))[:, :2]
    hull = shapely.MultiPoint(points).convex_hull
    return np.asarray(hull.exterior.coords)[:-1]


def _section(faces: list[np.ndarray], axis: int, value: float) -> np.ndarray | None:
    """The section of a convex solid (given by its faces) by the plane coordinate[axis] ==
    value, as a polygon in the two other coordinates, or None when the plane misses it."""
    import shapely

    others = [d for d in range(3) if d != axis]
    points = []
    for face in faces:
        for a, b in zip(face, np.roll(face, -1, axis=0)):
            da, db = a[axis] - value, b[axis] - value
            if da == 0:
                points.append(a[others])
            if da * db < 0:
                points.append((a + (b - a) * da / (da - db))[others])
    if len(points) < 3:
        return None
    hull = shapely.MultiPoint(np.array(points)).convex_hull
    return np.asarray(hull.exterior.coords)[:-1] if hull.geom_type == "Polygon" else None


def _solids(robot: ParallelManipulator) -> list[list[np.ndarray]]:
    """Each obstacle as convex solids given by their faces (a mesh: none), and the base."""
    from moveplan.robots.obstacles3d import obstacle_pieces

    solids = []
    for obstacle in robot.obstacles:
        if obstacle.kind == "sphere":
            continue
        if obstacle.kind == "cylinder":
            solids.append(_obstacle_faces(obstacle, obstacle.name))
            continue
        if obstacle.kind == "box":
            for piece in obstacle_pieces(obstacle, obstacle.name):
                v = piece.array(1)[0]
                solids.append(_box_faces(v[0], v[1:4]))
    return solids


def plot_sections(robot: ParallelManipulator, ax, axis: int = 2,
                  value: float | None = None) -> list:
    """On a 2-D view of the workspace (the coordinates other than ``axis``), the obstacles
    and the fixed bodies cut by the plane coordinate[axis] == ``value`` (grey), or, for a
    projection (``value=None``), their outlines seen along ``axis``."""
    from matplotlib.collections import PolyCollection

    others = [d for d in range(3) if d != axis]
    polygons, bases = [], []
    solids = _solids(robot)
    spheres = [o for o in robot.obstacles if o.kind == "sphere"]
    zeros = np.zeros((1, robot.dof))
    fixed = []
    for body in robot.bodies(zeros, zeros):
        if body.fixed and body.kind in ("plate", "triangle"):
            v = np.asarray(body.vertices, dtype=float)[0]
            fixed.append(_prism_faces(_plate_outline(v, body.radius), body.radius))
    for group, target in ((solids, polygons), (fixed, bases)):
        for faces in group:
            if value is None:
                import shapely

                points = np.concatenate(faces)[:, others]
                hull = shapely.MultiPoint(points).convex_hull
                target.append(np.asarray(hull.exterior.coords)[:-1])
            else:
                section = _section(faces, axis, value)
                if section is not None:
                    target.append(section)
    angle = np.linspace(0, 2 * np.pi, 48, endpoint=False)
    for sphere in spheres:
        centre = np.asarray(sphere.center)
        offset = 0.0 if value is None else value - centre[axis]
        if abs(offset) < sphere.radius:
            r = np.sqrt(sphere.radius ** 2 - offset ** 2)
            polygons.append(centre[others] + r * np.column_stack([np.cos(angle), np.sin(angle)]))
    artists = []
    for shapes, face, label in ((polygons, _OBSTACLE, "obstacles"), (bases, _BASE, "base")):
        if shapes:
            collection = PolyCollection(shapes, facecolors=face, edgecolors="0.3",
                                        linewidths=0.8, zorder=4, label=label)
            ax.add_collection(collection)
            artists.append(collection)
    return artists


def plot_obstacles_3d(robot: ParallelManipulator, ax=None, color=_OBSTACLE,
                      alpha: float = 0.35) -> list:
    """Draw the 3-D obstacles (boxes, spheres, the prisms of cylinders, meshes), translucent;
    the first is labelled "obstacle(s)" for legends."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    ax = _axes3d(ax)
    artists = []
    label = "obstacle" if len(robot.obstacles) == 1 else "obstacles"
    for obstacle in robot.obstacles:
        if obstacle.kind == "sphere":
            artists.append(ax.plot_surface(*_sphere(obstacle.center, obstacle.radius),
                                           color=color, alpha=alpha, linewidth=0))
        else:
            faces = _obstacle_faces(obstacle, obstacle.name)
            artists.append(Poly3DCollection(faces, facecolors=color, edgecolors="0.3",
                                            linewidths=0.4, alpha=alpha))
            ax.add_collection3d(artists[-1])
        if len(artists) == 1:  # one legend entry for them all
            artists[0].set_label(label)
    return artists


def plot_robot_3d(robot: ParallelManipulator, X, q, ax=None, color=None, alpha: float = 1.0,
                  show_obstacles: bool = True) -> list:
    """Draw one configuration (X, q) of a spatial robot from its bodies: capsules as thick
    lines, plates (the Delta's base and platform) as their rimmed outline, joints as dots,
    the fixed bodies dark grey.

    Parameters
    ----------
    X, q : (n,) pose and joint vector.
    """
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    ax = _axes3d(ax)
    X = np.asarray(X, dtype=float)[None]
    q = np.asarray(q, dtype=float)[None]
    artists = plot_obstacles_3d(robot, ax) if show_obstacles else []
    joints = []
    for body in robot.bodies(X, q):
        v = np.asarray(body.vertices, dtype=float)[0]
        shade = _BASE if body.fixed else (color or _PALETTE[0])
        if body.kind == "segment":
            width = max(1.5, 300.0 * body.radius / max(robot.length_scale, 1e-300))
            artists += ax.plot(*v.T, color=shade, lw=width, alpha=alpha, solid_capstyle="round")
            joints.append(v)
        elif body.kind in ("plate", "triangle"):
            outline = _plate_outline(v, body.radius) if body.radius > 0 else v
            faces = _prism_faces(outline, body.radius) if body.radius > 0 else [outline]
            face = _lighter(shade, 0.3) if body.fixed else _lighter(shade, 0.45)
            collection = Poly3DCollection(faces, facecolors=face, edgecolors=shade,
                                          linewidths=0.3, alpha=0.9 * alpha)
            ax.add_collection3d(collection)
            artists.append(collection)
        elif body.kind == "boxes":
            faces = [f for i in range(0, len(v), 4) for f in _box_faces(v[i], v[i + 1:i + 4])]
            collection = Poly3DCollection(faces, facecolors=_lighter(shade, 0.4),
                                          edgecolors=shade, linewidths=0.3, alpha=0.9 * alpha)
            ax.add_collection3d(collection)
            artists.append(collection)
        else:  # a sphere
            artists += ax.plot(*v.T, "o", color=shade, alpha=alpha)
    if joints:
        points = np.concatenate(joints)
        artists.append(ax.scatter(*points.T, s=9, color="k", alpha=alpha, depthshade=False))
    _frame(ax, robot)
    return artists


def _frame(ax, robot: ParallelManipulator, box: np.ndarray | None = None) -> None:
    """Equal scales on the three axes, over ``box`` (default: the robot's workspace box and its
    base), five ticks an axis, labels with units."""
    from matplotlib.ticker import MaxNLocator

    if box is None:
        bounds = robot.workspace_bounds.copy()
        bounds[2, 1] = max(bounds[2, 1], 0.05)
        box = bounds
    centre = box.mean(axis=1)
    half = 0.5 * float(np.max(box[:, 1] - box[:, 0]))
    for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre):
        setter(c - half, c + half)
    ax.set_box_aspect((1, 1, 1))
    units = coordinate_units(robot)
    for axis, setter, name, unit in zip((ax.xaxis, ax.yaxis, ax.zaxis),
                                        (ax.set_xlabel, ax.set_ylabel, ax.set_zlabel),
                                        robot.pose_names, units):
        axis.set_major_locator(MaxNLocator(5))
        setter(axis_label(name, unit))
    ax.tick_params(labelsize="small")


def _motion_box(robot, X_path, q_path) -> np.ndarray:
    """The box swept by the bodies along a motion, with the obstacles, padded."""
    bodies = robot.bodies(X_path, q_path)
    points = [np.asarray(b.vertices, dtype=float).reshape(-1, 3) for b in bodies
              if b.kind != "boxes"]
    for obstacle in robot.obstacles:
        faces = _obstacle_faces(obstacle, obstacle.name) if obstacle.kind != "sphere" else [
            np.asarray(obstacle.center)[None] + obstacle.radius * np.eye(3),
            np.asarray(obstacle.center)[None] - obstacle.radius * np.eye(3)]
        points += [np.asarray(f) for f in faces]
    points = np.concatenate(points)
    low, high = points.min(axis=0), points.max(axis=0)
    pad = 0.05 * float(np.max(high - low))
    return np.stack([low - pad, high + pad], axis=1)


def plot_motion_3d(robot: ParallelManipulator, X_path, q_path, ax=None, poses: int = 5,
                   color=None) -> list:
    """The robot at ``poses`` evenly spaced configurations of a motion (fading in) and the
    platform's path with its start (open circle) and goal (black square)."""
    ax = _axes3d(ax)
    X_path = np.asarray(X_path, dtype=float)
    q_path = np.asarray(q_path, dtype=float)
    picks = frame_picks(len(X_path), poses)
    artists = plot_obstacles_3d(robot, ax)
    for rank, k in enumerate(picks):
        alpha = min(1.0, 0.25 + 0.75 * (rank + 1) / len(picks))
        artists += plot_robot_3d(robot, X_path[k], q_path[k], ax=ax, color=color, alpha=alpha,
                                 show_obstacles=False)
    artists += ax.plot(*X_path.T, "-", color="k", lw=2.0, label="platform path")
    artists.append(ax.scatter(*X_path[0], s=70, facecolors="white", edgecolors="k",
                              linewidths=2, depthshade=False, label="start", zorder=10))
    artists.append(ax.scatter(*X_path[-1], s=50, marker="s", color="k", depthshade=False,
                              label="goal", zorder=10))
    _frame(ax, robot, _motion_box(robot, X_path, q_path))
    return artists


def save_animation_3d(robot: ParallelManipulator, X_path, q_path, filename, frames: int = 40,
                      fps: int = 10, elevation: float = 18.0, azimuth: float = -60.0) -> Path:
    """Write an animated GIF of the robot following a motion (fixed 3-D view), atomically."""
    from matplotlib.figure import Figure

    X_path = np.asarray(X_path, dtype=float)
    q_path = np.asarray(q_path, dtype=float)
    picks = frame_picks(len(X_path), frames)
    box = _motion_box(robot, X_path, q_path)
    fig = Figure(figsize=(6.0, 6.0), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    ax.view_init(elev=elevation, azim=azimuth)
    plot_obstacles_3d(robot, ax)
    ax.plot(*X_path.T, "--", color="C3", lw=1)

    def draw(k):
        artists = plot_robot_3d(robot, X_path[k], q_path[k], ax=ax, show_obstacles=False)
        _frame(ax, robot, box)
        return artists

    return write_gif(fig, filename, picks, len(X_path), draw, fps)


# ----------------------------------------------------------------------------- free aspects
def aspect_voxels(amap, aspect, level: int | None = None) -> np.ndarray:
    """Boolean (2^level)^3 raster of an aspect's proven-inside leaves (coarser leaves fill
    their block; finer ones mark the cell that holds them). Default level: the tree's depth,
    at most 6."""
    tree = amap.w_tree
    level = min(tree.max_depth, 6) if level is None else int(level)
    channel = amap.chart_channel(aspect)
    components = amap.components(channel)
    keep = np.flatnonzero((tree.leaf_class(channel) == INSIDE)
                          & (components.labels == aspect.component))
    side = 1 << level
    shift = level - tree.level[keep].astype(np.int64)[:, None]
    coords = tree.coords[keep].astype(np.int64)
    lower = np.where(shift >= 0, coords << np.maximum(shift, 0), coords >> np.maximum(-shift, 0))
    upper = np.where(shift >= 0, (coords + 1) << np.maximum(shift, 0), lower + 1)
    count = np.zeros((side + 1,) * 3, dtype=np.int32)
    for corner in range(8):
        pick = [(corner >> d) & 1 for d in range(3)]
        index = tuple(np.where(pick[d], upper[:, d], lower[:, d]) for d in range(3))
        np.add.at(count, index, (-1) ** sum(pick))
    return count.cumsum(0).cumsum(1).cumsum(2)[:side, :side, :side] > 0


def plot_aspects_3d(amap, aspects=None, ax=None, level: int | None = None,
                    alpha: float = 0.55) -> list:
    """The free W-aspects as voxels (proven-inside cells), one colour per aspect.

    Parameters
    ----------
    aspects : the aspects to draw (default: every free aspect of the map).
    level : raster level (default: the tree's depth, at most 6).
    """
    from matplotlib.patches import Patch

    ax = _axes3d(ax)
    tree = amap.w_tree
    aspects = list(amap.aspects if aspects is None else aspects)
    unit = measure_unit(coordinate_units(amap.robot))
    artists = []
    handles = []
    low, high = np.full(3, np.inf), np.full(3, -np.inf)
    for aspect in aspects:
        filled = aspect_voxels(amap, aspect, level)
        side = filled.shape[0]
        edges = [np.linspace(lo, hi, side + 1) for lo, hi in tree.box]
        x, y, z = np.meshgrid(*edges, indexing="ij")
        color = aspect_color(aspect.id)
        ax.voxels(x, y, z, filled, facecolors=_lighter(color, 0.15), edgecolors=color,
                  linewidth=0.15, alpha=alpha)
        cells = np.argwhere(filled)
        if len(cells):  # frame the drawn cells, not the whole box
            low = np.minimum(low, [edges[d][cells[:, d].min()] for d in range(3)])
            high = np.maximum(high, [edges[d][cells[:, d].max() + 1] for d in range(3)])
        handles.append(Patch(color=color, label=f"A{aspect.id} "
                             f"{chart_label(aspect.working_mode, aspect.det_sign)}: "
                             f"{_volume_text(aspect, unit)}"))
    if handles:
        artists.append(ax.legend(handles=handles, loc="upper left", fontsize="small"))
    else:
        artists.append(ax.text2D(0.5, 0.5, "no free aspect proven at this depth\n(compute a "
                                 "deeper map)", transform=ax.transAxes, ha="center",
                                 va="center", color="0.3"))
    box = tree.box.copy()
    if np.all(np.isfinite(low)):
        pad = 0.05 * float(np.max(high - low))
        box = np.stack([low - pad, high + pad], axis=1)
    _frame(ax, amap.robot, box)
    return artists


def _volume_text(aspect, unit: str) -> str:
    """What the voxels of an aspect show, in words: the volume of its cells proven inside (a
    proven lower bound), then the estimate of the whole aspect."""
    def volume(value: float) -> str:
        return f"{value:.3g}" + ("" if "length" in unit else f" {unit}")

    return (f"{volume(aspect.w_measure_bounds[0])} proven inside "
            f"(whole aspect ≈ {volume(aspect.w_measure)})")


def aspects_3d_figure(amap, title: str = "Free W-aspects (proven-inside cells)"):
    """A figure of every free aspect of ``amap`` as voxels, from two sides (azimuths -60 and
    30 degrees)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12.0, 6.0), layout="constrained")
    for column, azimuth in enumerate((-60.0, 30.0)):
        ax = fig.add_subplot(1, 2, column + 1, projection="3d")
        ax.view_init(elev=18.0, azim=azimuth)
        plot_aspects_3d(amap, ax=ax)
    fig.suptitle(title)
    return fig


def _slice_heights(amap, aspect, count: int = 3) -> list[float]:
    """``count`` heights across the proven-inside cells of an aspect (quartiles for 3)."""
    filled = aspect_voxels(amap, aspect, min(amap.w_tree.max_depth, 6))
    rows = np.flatnonzero(filled.any(axis=(0, 1)))
    low, high = amap.w_tree.box[2]
    if not rows.size:
        return [float(0.5 * (low + high))]
    cell = (high - low) / filled.shape[2]
    bottom, top = low + rows[0] * cell, low + (rows[-1] + 1) * cell
    return [float(bottom + (top - bottom) * (k + 1) / (count + 1)) for k in range(count)]


def _workspace_heights(amap, count: int = 2) -> list[float]:
    """``count`` heights across the cells proven inside W (the box's middle if none)."""
    tree = amap.w_tree
    inside = tree.leaf_class(amap.layout.workspace) == INSIDE
    if not inside.any():
        return [float(np.mean(tree.box[2]))]
    boxes = tree.leaf_boxes()[inside, 2]
    bottom, top = float(boxes[:, 0].min()), float(boxes[:, 1].max())
    return [bottom + (top - bottom) * (k + 1) / (count + 1) for k in range(count)]


def _inside_pose(amap, aspect) -> np.ndarray:
    """The centre of the aspect's proven-inside cell farthest inside it (the most cells away
    from its boundary, by repeated erosion of its voxels)."""
    from scipy import ndimage

    filled = aspect_voxels(amap, aspect)
    depth = ndimage.distance_transform_edt(filled)
    index = np.unravel_index(int(np.argmax(depth)), filled.shape)
    box = amap.w_tree.box
    cell = (box[:, 1] - box[:, 0]) / np.array(filled.shape)
    return box[:, 0] + cell * (np.array(index) + 0.5)
