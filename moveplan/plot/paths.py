"""Paths on 2-D views: the polyline above everything, its start and goal, labels placed clear
of it, and legends of what is in view."""

from __future__ import annotations

import numpy as np

from moveplan.plot._labels import LabelPlacer

__all__ = ["TINTS_TITLE", "TINTS_TITLE_SAMPLED", "draw_path", "legend", "set_tints"]


def _halo(width: float = 3.0):
    from matplotlib import patheffects

    return [patheffects.withStroke(linewidth=width, foreground="white")]


def _data_bounds(artist):
    """(low, high) corners of an artist's data, or None when it cannot tell."""
    from matplotlib.collections import Collection
    from matplotlib.lines import Line2D

    if isinstance(artist, Line2D):
        xy = np.asarray(artist.get_xydata(), dtype=float).reshape(-1, 2)
    elif isinstance(artist, Collection):
        paths = artist.get_paths()
        xy = (np.concatenate([p.vertices for p in paths]) if paths else
              np.asarray(artist.get_offsets(), dtype=float).reshape(-1, 2))
    else:
        return None
    xy = xy[np.all(np.isfinite(xy), axis=1)]
    if not len(xy):
        return np.full(2, np.inf), np.full(2, -np.inf)
    return xy.min(axis=0), xy.max(axis=0)


_PROXY = "moveplan-legend-proxy"
_TINTS = "_moveplan_tints"  # an artist's (colour, lighter tint, proven): a two-part swatch
TINTS_TITLE = "swatch: proven inside | undecided"
TINTS_TITLE_SAMPLED = "swatch: inside | boundary cells (sampled)"


def set_tints(artist, color, tint, proven: bool = True) -> None:
    """Make ``artist``'s legend swatch two colours side by side: ``color`` (its cells proven
    inside, or inside by corner samples when not ``proven``) and ``tint`` (the lighter
    undecided or boundary cells drawn with it); :func:`legend` draws it and says so in its
    title."""
    setattr(artist, _TINTS, (color, tint, bool(proven)))


def _swatch(handle):
    """The legend handle of an artist: two patches for one with tints, else itself."""
    tints = getattr(handle, _TINTS, None)
    if tints is None:
        return handle
    from matplotlib.patches import Patch

    alpha = handle.get_alpha()
    return tuple(Patch(facecolor=c, edgecolor="none", alpha=alpha) for c in tints[:2])


def legend_proxy(ax, **line_kwargs):
    """An empty line that stands for something in the legend (e.g. a robot pose drawn as
    collections); :func:`legend` always lists it."""
    (line,) = ax.plot([], [], gid=_PROXY, **line_kwargs)
    return line


def legend(ax, outside: bool = True, **kwargs) -> list:
    """A legend of the labelled artists that lie (at least partly) in the current view, one
    entry per label, right of the axes (``outside``) where it hides nothing. Returns
    [legend], or [] when nothing is labelled."""
    handles, labels = ax.get_legend_handles_labels()
    (x0, x1), (y0, y1) = sorted(ax.get_xlim()), sorted(ax.get_ylim())
    keep, seen = [], set()
    for handle, label in zip(handles, labels):
        bounds = None if handle.get_gid() == _PROXY else _data_bounds(handle)
        if bounds is not None:
            low, high = bounds
            if high[0] < x0 or low[0] > x1 or high[1] < y0 or low[1] > y1:
                continue
        if label not in seen:
            seen.add(label)
            keep.append((handle, label))
    if ax.get_legend() is not None:
        ax.get_legend().remove()
    if not keep:
        return []
    from matplotlib.legend_handler import HandlerTuple

    options = {"fontsize": "small", "handler_map": {tuple: HandlerTuple(ndivide=None, pad=0.0)}}
    tinted = [getattr(h, _TINTS) for h, _ in keep if getattr(h, _TINTS, None) is not None]
    if tinted:
        proven = {t[2] for t in tinted}
        title = TINTS_TITLE if proven == {True} else TINTS_TITLE_SAMPLED \
            if proven == {False} else f"{TINTS_TITLE}; Q: inside | boundary (sampled)"
        options.update(title=title, title_fontsize="x-small")
    if outside:
        options.update(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    options.update(kwargs)
    return [ax.legend([_swatch(h) for h, _ in keep], [name for _, name in keep], **options)]


def _expand_limits(ax, points, margin: float = 0.04) -> None:
    """Widen the view so that it holds ``points`` (data coordinates), with a margin."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    points = points[np.all(np.isfinite(points), axis=1)]
    if not len(points):
        return
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    low, high = points.min(axis=0), points.max(axis=0)
    if np.all(low >= [x0, y0]) and np.all(high <= [x1, y1]):
        return
    low, high = np.minimum(low, [x0, y0]), np.maximum(high, [x1, y1])
    pad = margin * float(np.max(high - low))
    ax.set_xlim(low[0] - pad, high[0] + pad)
    ax.set_ylim(low[1] - pad, high[1] + pad)


def _mark_ends(ax, xy: np.ndarray, zorder: float = 8) -> list:
    """The start (open circle) and the goal (black square) of a path, labelled for legends."""
    artists = ax.plot(xy[0, 0], xy[0, 1], "o", ms=10, mfc="white", mec="k", mew=2.2,
                      zorder=zorder, label="start", ls="none")
    artists += ax.plot(xy[-1, 0], xy[-1, 1], "s", ms=8.5, mfc="k", mec="white", mew=1.0,
                       zorder=zorder + 0.1, label="goal", ls="none")
    return artists


def _base_geometry(robot) -> tuple[np.ndarray, np.ndarray]:
    """Segments (M, 2, 2) and joints (K, 2) of a planar robot's base bodies, in (x, y)."""
    if getattr(robot, "spatial", False):
        return np.zeros((0, 2, 2)), np.zeros((0, 2))
    zeros = np.zeros((1, robot.dof))
    segments, joints = [], []
    for body in robot.bodies(zeros, zeros):
        if body.name.startswith("base"):
            v = np.asarray(body.vertices[0], dtype=float)[:, :2]
            joints.append(v)
            if len(v) > 1:
                segments.append(np.stack([v[:-1], v[1:]], axis=1))
    return (np.concatenate(segments) if segments else np.zeros((0, 2, 2)),
            np.concatenate(joints) if joints else np.zeros((0, 2)))


def _place_texts(ax, robot, xy, markers, texts, notes, avoid=None) -> list:
    """Write the point labels ``texts`` [(anchor, text)] next to their anchors and the
    ``notes`` [(anchor, text)] further out on leader lines, all clear of the path ``xy``, the
    base, the ``avoid`` segments ((M, 2, 2), e.g. the robot drawn under the path), the
    ``markers`` [(point, radius in points)] and the texts already on the axes."""
    base_segments, base_joints = _base_geometry(robot)
    extra = np.zeros((0, 2, 2)) if avoid is None else np.asarray(avoid, float).reshape(-1, 2, 2)
    segments = np.concatenate([np.stack([xy[:-1], xy[1:]], axis=1).reshape(-1, 2, 2),
                               base_segments, extra])
    points = [m[0] for m in markers] + list(base_joints)
    radii = [m[1] for m in markers] + [6.0] * len(base_joints)
    placer = LabelPlacer(ax, segments, np.array(points).reshape(-1, 2), radii)
    placer.avoid_texts(ax.texts)
    artists = []
    def marker_radius(anchor) -> float:  # labels start beyond the marker at their anchor
        sizes = [r for p, r in markers if np.allclose(p, anchor)]
        return max(sizes, default=0.0)

    for anchor, text in texts:
        near = 1.5 + marker_radius(anchor)
        artists.append(placer.place(anchor, text, fontsize=11, near=near,
                                    leader_beyond=near + 12.0, fontweight="bold", zorder=10,
                                    path_effects=_halo()))
    for anchor, text in notes:
        near = 10.0 + marker_radius(anchor)
        # on a white box, which also ends the leader line at the text's edge
        artists.append(placer.place(anchor, text, fontsize=9, near=near, leader_beyond=0.0,
                                    color="#c00000", zorder=10,
                                    bbox={"boxstyle": "round,pad=0.2", "fc": "white",
                                          "ec": "#c00000", "lw": 0.6, "alpha": 0.9}))
    return artists


def draw_path(ax, robot, path, labels=None, violation=None, color="k", dims=(0, 1),
              avoid=None) -> list:
    """Draw a path above everything else on a 2-D view: a polyline with a white halo, its
    start (open circle) and goal (black square), its vertices named by ``labels`` (default:
    "start" and "goal") and the first ``violation`` (a :class:`moveplan.certify.Violation`)
    as a red cross with its reason on a leader line. Labels are placed clear of the path, the
    markers, the base and the texts already drawn (aspect tags). Call it once the view's
    limits are set; it widens them to hold the path.

    Parameters
    ----------
    path : (N, n) poses; coordinates ``dims`` are drawn (x and y by default).
    labels : one name per vertex from the first (a path's corners, e.g. ["E", "F", "G"]), or
        a mapping {vertex index: name} (e.g. a motion's start and via point).
    avoid : optional (M, 2, 2) segments, in the drawn coordinates, that the labels keep clear
        of besides the path and the base (e.g. the links of the robot drawn under the path).

    Returns
    -------
    list of artists.
    """
    poses, _ = robot.check_poses(path, "path")
    xy = poses[:, list(dims)]
    artists = ax.plot(xy[:, 0], xy[:, 1], "-", color=color, lw=2, zorder=7, label="path",
                      path_effects=_halo(4.5), solid_capstyle="round")
    if isinstance(labels, dict):
        named = {int(k) % len(xy): str(v) for k, v in labels.items()}
    else:
        named = {k: str(v) for k, v in enumerate(list(labels or [])[:len(xy)])}
    if not named:
        named = {0: "start", len(xy) - 1: "goal"}
    inner = [k for k in named if 0 < k < len(xy) - 1]
    if inner:  # the named vertices between the ends
        artists += ax.plot(xy[inner, 0], xy[inner, 1], "o", color=color, ms=5, zorder=7)
    markers = [(xy[0], 7.0), (xy[-1], 7.0)] + [(xy[k], 4.0) for k in inner]
    artists += _mark_ends(ax, xy)
    cross = None
    if violation is not None:
        cross = np.asarray(violation.X, dtype=float)[list(dims)]
        artists += ax.plot(cross[0], cross[1], "X", color="red", mec="white", mew=1.0, ms=13,
                           zorder=9, label="first violation", ls="none")
        markers.append((cross, 8.0))
    _expand_limits(ax, xy)
    texts = [(xy[k], text) for k, text in named.items()]
    notes = []
    if violation is not None:
        notes.append((cross, f"{violation.reason.replace('_', ' ')} (t = {violation.t:.2f})"))
    return artists + _place_texts(ax, robot, xy, markers, texts, notes, avoid)
