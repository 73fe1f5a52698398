"""Region trees: inside and boundary leaves, components, slices and projections."""

from __future__ import annotations

import numpy as np

from moveplan.core.angles import wrap_into
from moveplan.errors import InputError
from moveplan.plot._style import (
    _PALETTE,
    _RASTER_LEVEL,
    _axes,
    _darker,
    _lighter,
    axis_label,
)
from moveplan.plot.paths import set_tints
from moveplan.regions import INSIDE, UNDECIDED, RegionTree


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
            value = wrap_into(value, low, high - low)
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


def _tag(ax, polygons: np.ndarray, text: str, color, avoid: np.ndarray | None = None,
         clearance: float = 0.0) -> list:
    """Write ``text`` on the region covered by ``polygons``: on the rectangle nearest to the
    region's centroid (so that it lands inside even a non-convex region) among those at least
    ``clearance`` away from the ``avoid`` segments ((M, 2, 2), e.g. a path drawn later) and
    from the texts already on the axes (the tags of overlapping regions)."""
    if not len(polygons):
        return []
    from matplotlib import patheffects

    centres = polygons.mean(axis=1)
    sides = polygons[:, 2] - polygons[:, 0]
    areas = np.abs(sides[:, 0] * sides[:, 1])
    centroid = (centres * areas[:, None]).sum(axis=0) / max(areas.sum(), 1e-300)
    order = np.argsort(np.linalg.norm(centres - centroid, axis=1))
    spot = centres[order[0]]
    clear = np.ones(len(order), dtype=bool)
    if avoid is not None and len(avoid):
        from moveplan.plot._labels import _segment_distance

        clear &= _segment_distance(centres[order], np.asarray(avoid, dtype=float)) >= clearance
    written = np.array([t.get_position() for t in ax.texts], dtype=float).reshape(-1, 2)
    if len(written) and clearance > 0:
        apart = np.linalg.norm(centres[order][:, None] - written[None], axis=2).min(axis=1)
        clear &= apart >= 2 * clearance  # two tags side by side need their width
    if clear.any():
        spot = centres[order[np.argmax(clear)]]
    outline = [patheffects.withStroke(linewidth=3, foreground="white")]
    return [ax.text(spot[0], spot[1], text, color=color, fontweight="bold", ha="center",
                    va="center", zorder=8, path_effects=outline)]


def _outline(ax, tree: RegionTree, mask: np.ndarray, color, axis: int = 2,
             value: float | None = None, **kwargs):
    """The boundary of the footprint of the leaves in ``mask`` as contour lines."""
    grid = _footprint_grid(tree, mask, axis, value)
    box = tree.box[_view_axes(tree, axis)]
    side = grid.shape[0]
    centres = [box[d, 0] + (np.arange(side) + 0.5) * (box[d, 1] - box[d, 0]) / side
               for d in range(2)]
    padded = np.pad(grid.astype(float), 1)  # closed outlines where the region meets the box
    edges = [np.concatenate([[c[0] - (c[1] - c[0])], c, [c[-1] + (c[1] - c[0])]])
             for c in centres]
    contour = ax.contour(edges[0], edges[1], padded.T, levels=[0.5], colors=[color], **kwargs)
    contour.set_in_layout(False)
    return contour


def _frame(ax, tree: RegionTree, names, units, axis: int = 2, margin: float = 0.0) -> None:
    """Limits on the tree's box (widened by ``margin`` times its larger shown side), axis
    labels with their units, equal scales when the two shown coordinates share a unit."""
    dims = _view_axes(tree, axis)
    box = tree.box[dims]
    pad = margin * float(np.max(box[:, 1] - box[:, 0]))
    ax.set_xlim(box[0, 0] - pad, box[0, 1] + pad)
    ax.set_ylim(box[1, 0] - pad, box[1, 1] + pad)
    if names:
        ax.set_xlabel(axis_label(names[dims[0]], units[dims[0]] if units else None))
        ax.set_ylabel(axis_label(names[dims[1]], units[dims[1]] if units else None))
    if units is None or units[dims[0]] == units[dims[1]]:
        ax.set_aspect("equal")


def _view_text(tree: RegionTree, names, axis: int, value: float | None) -> str:
    if tree.n == 2:
        return ""
    names = names or [f"x{d}" for d in range(tree.n)]
    shown = ", ".join(names[d] for d in _view_axes(tree, axis))
    if value is None:
        return f"\nprojection onto ({shown})"
    return f"\nslice {names[axis]} = {value:.3g}"


# ----------------------------------------------------------------------------------- regions
def plot_region(tree: RegionTree, channel: int, ax=None, color="C0", boundary: bool = True,
                alpha: float = 0.8, label: str | None = None) -> list:
    """Draw the INSIDE leaves of one channel of a 2-D tree (UNDECIDED leaves lighter).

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
    inside, edge = classes == INSIDE, classes == UNDECIDED
    polygons = _region_polygons(tree, inside, axis, value)
    artists = [_add_polygons(ax, polygons, color, alpha=alpha, label=label)]
    if tag is not None:
        artists += _tag(ax, polygons, tag, _darker(color))
    if boundary:
        polygons = _region_polygons(tree, edge, axis, value, minus=inside)
        artists.append(_add_polygons(ax, polygons, _lighter(color), alpha=alpha))
        if len(polygons):
            set_tints(artists[0], color, _lighter(color), tree.certified)
    if not ax.get_xlabel():
        _frame(ax, tree, None, None, axis)
    return artists


def plot_components(tree: RegionTree, channel: int, components, ax=None, colors=None,
                    labels=None, axis: int = 2, value: float | None = None,
                    alpha: float = 0.85, tags=None, avoid=None) -> list:
    """Draw the connected components of one channel, one colour each.

    Component k is its INSIDE leaves (``components.labels == k``) plus, lighter, the BOUNDARY
    leaves it owns (``components.owner == k``). 3-D trees are drawn as the projection
    along ``axis`` (``value=None``) or the slice coordinate[axis] == ``value``.

    Parameters
    ----------
    components : :class:`moveplan.regions.Components` of ``channel``.
    colors : one colour per component (default: a qualitative palette).
    labels : optional legend label per component.
    tags : optional text written on each component (e.g. its aspect id).
    avoid : optional (M, 2, 2) segments (a path drawn later) the tags keep clear of.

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
    dims = _view_axes(tree, axis)
    span = float(np.max(tree.box[dims, 1] - tree.box[dims, 0]))
    for k in range(components.count):  # a handful of components, each drawn in one collection
        inside = components.labels == k
        owned = (classes == UNDECIDED) & (components.owner == k)
        polygons = [_region_polygons(tree, inside, axis, value),
                    _region_polygons(tree, owned, axis, value, minus=inside)]
        if not (len(polygons[0]) or len(polygons[1])):
            continue
        faces = [colors[k]] * len(polygons[0]) + [_lighter(colors[k])] * len(polygons[1])
        artists.append(_add_polygons(ax, np.concatenate(polygons), faces, alpha=alpha,
                                     label=None if labels is None else labels[k]))
        if len(polygons[1]):
            set_tints(artists[-1], colors[k], _lighter(colors[k]), tree.certified)
        if tags is not None:
            written.extend(_tag(ax, polygons[0], tags[k], _darker(colors[k]), avoid,
                                0.06 * span))
    if not ax.get_xlabel():
        _frame(ax, tree, None, None, axis)
    return artists + written


