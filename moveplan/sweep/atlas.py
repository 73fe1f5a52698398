"""Design atlases: figures of a sweep's table.

- Two varying parameters: heat maps over the design plane (the way performance atlases of
  five-bar designs are drawn) of the number of free aspects, the largest free aspect, W_F / W
  and the feasibility of each path; invalid designs are grey, the preset is a star. A grid is
  drawn cell by cell; a random design as the map of its nearest design (scaled axes), with
  the designs as dots. Designs whose free-aspect count is not proven exact (a proven range)
  are hatched on the count panel, which shows their estimate (the table's ``free_aspects``),
  never the top of their range.
- One varying parameter: the same quantities as curves; a count that is a range is an open
  marker (its estimate) with the proven range as a bar.
- Two or more: the Pareto front of the largest free aspect against another column (maximised,
  or minimised with ``min:NAME``), drawn in ``pareto.png`` and listed in ``pareto.csv``.

Figures are matplotlib Figure objects (never pyplot state), written atomically.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from moveplan.core.files import atomic_write
from moveplan.errors import InputError

__all__ = ["atlas_figures", "check_against", "parse_against", "pareto_front"]

_DPI = 110
_FEASIBLE, _INFEASIBLE, _INVALID = "#2ca02c", "#f2b8b5", "0.78"
_HATCH = "////"
_UNCERTIFIED = "count not proven exact: estimate\n(proven range: free_aspects_lo/_hi)"
_RASTER = 240  # pixels a side for the nearest-design map of a random design


def pareto_front(x: np.ndarray, y: np.ndarray, maximize: tuple[bool, bool] = (True, True)
                 ) -> np.ndarray:
    """Indices of the non-dominated points of (x, y), sorted by x; NaN points are skipped."""
    x = np.asarray(x, dtype=float) * (1 if maximize[0] else -1)
    y = np.asarray(y, dtype=float) * (1 if maximize[1] else -1)
    finite = np.flatnonzero(np.isfinite(x) & np.isfinite(y))
    order = finite[np.lexsort((-y[finite], -x[finite]))]  # x descending, then y descending
    front, best = [], -np.inf
    for i in order:
        if y[i] > best:
            front.append(i)
            best = y[i]
    front = np.array(front, dtype=int)
    return front[np.argsort(x[front] * (1 if maximize[0] else -1), kind="stable")]


def atlas_figures(result, out_dir=None, *, pareto_against: str | None = None,
                  dpi: int = _DPI) -> list[Path]:
    """Draw the atlases of a :class:`~moveplan.sweep.SweepResult` into ``out_dir`` (default:
    the sweep directory); returns the files written (PNG, and pareto.csv).

    ``pareto_against`` is the column the largest free aspect is traded against (``NAME``
    maximised, ``min:NAME`` minimised); default ``Q_F`` (a larger free aspect usually costs
    free joint space), or ``W_F`` when the sweep skipped the joint space.
    """
    if pareto_against is None:
        pareto_against = "Q_F" if result.settings.get("joint_space", True) else "W_F"
    out = Path(out_dir if out_dir is not None else result.out_dir)
    varying = result.design.varying
    files = []
    if len(varying) == 1:
        files.append(_save(_curves(result, varying[0]), out / "atlas.png", dpi))
    elif len(varying) == 2:
        files.append(_save(_heat_maps(result, *varying), out / "atlas.png", dpi))
    if len(varying) >= 2:
        figure, rows = _pareto(result, pareto_against)
        files.append(_save(figure, out / "pareto.png", dpi))
        files.append(_write_front(rows, result, out / "pareto.csv"))
    return files


# ---------------------------------------------------------------------------------- quantities
def _quantities(result) -> list[tuple[str, str, np.ndarray]]:
    """(title, kind, values) per panel: kind 'count', 'measure', 'ratio' or 'verdict'."""
    valid = result.valid
    nan = np.where(valid, 1.0, np.nan)
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = result.column("W_F") / result.column("W")
    panels = [("free aspects", "count", result.column("free_aspects") * nan),
              ("largest free aspect (W measure)", "measure",
               result.column("largest_free_aspect") * nan),
              ("W_F / W", "ratio", ratio * nan)]
    for name in result.path_names:
        verdict = np.array([np.nan if v is None else float(v)
                            for v in result.table.column(name).to_pylist()])
        panels.append((f"path {name}", "verdict", verdict * nan))
    return panels


def _uncertified(result) -> np.ndarray:
    """(N,) bool: valid designs whose free-aspect count is not proven exact (a range: its
    ``free_aspects`` is an estimate); a table without the range columns says so through its
    map-level ``certified`` flag."""
    columns = result.table.column_names
    if "free_aspects_lo" in columns and "free_aspects_hi" in columns:
        lo = result.table.column("free_aspects_lo").to_pylist()
        hi = result.table.column("free_aspects_hi").to_pylist()
        ranged = [a is not None and b is not None and a != b for a, b in zip(lo, hi)]
        return result.valid & np.array(ranged, dtype=bool)
    if "certified" not in columns:
        return np.zeros(len(result.valid), dtype=bool)
    flags = result.table.column("certified").to_pylist()
    return result.valid & np.array([flag is False for flag in flags], dtype=bool)


def _subtitle(result) -> str:
    settings = result.settings
    fixed = [p.spec() for p in result.design.parameters if p.fixed]
    robot = result.robot.get("type", "robot")
    return (f"{robot}, {len(result.design)} designs ({result.design.kind}), depth "
            f"{settings.get('depth')}" + (f"; fixed {', '.join(fixed)}" if fixed else ""))


# ------------------------------------------------------------------------------------ heat maps
def _heat_maps(result, x_name: str, y_name: str):
    from matplotlib.figure import Figure

    panels = _quantities(result)
    columns = 2 if len(panels) <= 4 else 3
    rows = math.ceil(len(panels) / columns)
    figure = Figure(figsize=(5.2 * columns, 4.3 * rows), layout="constrained")
    axes = figure.subplots(rows, columns, squeeze=False).ravel()
    x, y = result.column(x_name), result.column(y_name)
    preset = (result.preset[x_name], result.preset[y_name])
    uncertified = _uncertified(result)
    for ax, (title, kind, values) in zip(axes, panels):
        image = _draw_map(ax, result, x, y, values, kind)
        if kind == "count" and uncertified.any():
            _hatch(ax, result, x, y, uncertified)
            title += "\n(hatched: a range, its estimate shown)"
        _colorbar(figure, ax, image, kind, values)
        ax.autoscale(False)  # the map's extent, widened below only to show the preset
        ax.plot(*preset, marker="*", markersize=15, color="white", markeredgecolor="black",
                clip_on=False, linestyle="none",
                label=f"preset ({x_name}={preset[0]:g}, {y_name}={preset[1]:g})")
        ax.set_title(title)
        ax.set_xlabel(x_name)
        ax.set_ylabel(y_name)
        _include(ax, preset)
    for ax in axes[len(panels):]:
        ax.set_visible(False)
    _legend(axes[0], any(not v for v in result.valid), bool(uncertified.any()))
    figure.suptitle(f"Design atlas: {_subtitle(result)}")
    return figure


def _draw_map(ax, result, x, y, values, kind):
    cmap, norm = _colors(kind, values)
    shape = _plane_shape(result)
    if shape is not None:
        nx, ny = shape
        edges_x, edges_y = _edges(x.reshape(nx, ny)[:, 0]), _edges(y.reshape(nx, ny)[0])
        image = ax.pcolormesh(edges_x, edges_y, values.reshape(nx, ny).T, cmap=cmap,
                              norm=norm, shading="flat")
        ax.set_xlim(edges_x[0], edges_x[-1])
        ax.set_ylim(edges_y[0], edges_y[-1])
        return image
    from scipy.spatial import cKDTree

    ranges = {p.name: (p.low, p.high) for p in result.design.parameters}
    span = [ranges[name] for name in result.design.varying]
    scale = np.array([hi - lo for lo, hi in span])
    tree = cKDTree(np.column_stack([x, y]) / scale)
    edges_x, edges_y = (np.linspace(lo, hi, _RASTER + 1) for lo, hi in span)
    centres = [0.5 * (e[1:] + e[:-1]) for e in (edges_x, edges_y)]
    mesh = np.stack(np.meshgrid(*centres, indexing="xy"), axis=-1).reshape(-1, 2)
    _, nearest = tree.query(mesh / scale)
    image = ax.pcolormesh(edges_x, edges_y, values[nearest].reshape(_RASTER, _RASTER),
                          cmap=cmap, norm=norm, shading="flat", rasterized=True)
    ax.plot(x, y, "o", color="black", markeredgecolor="white", markeredgewidth=0.4,
            markersize=3, linestyle="none")
    ax.set_xlim(*span[0])
    ax.set_ylim(*span[1])
    return image


def _hatch(ax, result, x, y, mask: np.ndarray) -> list:
    """Hatch the designs of ``mask`` on a map: their grid cells, or for a random design the
    part of the plane nearest to them (as the map draws it)."""
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Rectangle

    shape = _plane_shape(result)
    if shape is not None:
        nx, ny = shape
        edges_x, edges_y = _edges(x.reshape(nx, ny)[:, 0]), _edges(y.reshape(nx, ny)[0])
        cells = np.flatnonzero(mask.reshape(nx, ny).ravel())
        i, j = np.divmod(cells, ny)
        boxes = [Rectangle((edges_x[a], edges_y[b]), edges_x[a + 1] - edges_x[a],
                           edges_y[b + 1] - edges_y[b]) for a, b in zip(i, j)]
        hatched = PatchCollection(boxes, facecolors="none", edgecolors="white",
                                  linewidths=0.0, hatch=_HATCH, zorder=2)
        ax.add_collection(hatched)
        return [hatched]
    from scipy.spatial import cKDTree

    ranges = {p.name: (p.low, p.high) for p in result.design.parameters}
    span = [ranges[name] for name in result.design.varying]
    scale = np.array([hi - lo for lo, hi in span])
    tree = cKDTree(np.column_stack([x, y]) / scale)
    centres = [np.linspace(lo, hi, 2 * _RASTER + 1)[1::2] for lo, hi in span]
    mesh = np.stack(np.meshgrid(*centres, indexing="xy"), axis=-1).reshape(-1, 2)
    _, nearest = tree.query(mesh / scale)
    field = mask[nearest].reshape(_RASTER, _RASTER).astype(float)
    hatched = ax.contourf(*centres, field, levels=[0.5, 1.5], colors="none", hatches=[_HATCH],
                          zorder=2)
    hatched.set_edgecolor("white")
    return [hatched]


def _plane_shape(result) -> tuple[int, int] | None:
    """(nx, ny) of a grid over the two varying parameters, None for random designs."""
    if result.design.shape is None:
        return None
    counts = [n for n, p in zip(result.design.shape, result.design.parameters) if not p.fixed]
    return counts[0], counts[1]


def _edges(centres: np.ndarray) -> np.ndarray:
    if len(centres) == 1:
        return np.array([centres[0] - 0.5, centres[0] + 0.5])
    middle = 0.5 * (centres[1:] + centres[:-1])
    return np.concatenate([[2 * centres[0] - middle[0]], middle, [2 * centres[-1] - middle[-1]]])


def _colors(kind: str, values: np.ndarray):
    import matplotlib
    from matplotlib.colors import BoundaryNorm, ListedColormap, Normalize

    if kind == "verdict":
        cmap = ListedColormap([_INFEASIBLE, _FEASIBLE])
        norm = BoundaryNorm([-0.5, 0.5, 1.5], 2)
    elif kind == "count":
        finite = values[np.isfinite(values)]
        low, high = (int(finite.min()), int(finite.max())) if finite.size else (0, 1)
        levels = high - low + 1
        base = matplotlib.colormaps["viridis"].resampled(max(levels, 2))
        cmap = ListedColormap(base(np.linspace(0, 1, max(levels, 2)))[:levels])
        norm = BoundaryNorm(np.arange(low - 0.5, high + 1.5), cmap.N)
    else:
        cmap = matplotlib.colormaps["viridis" if kind == "measure" else "cividis"]
        finite = values[np.isfinite(values)]
        norm = Normalize(*(finite.min(), finite.max()) if finite.size else (0, 1))
    return cmap.with_extremes(bad=_INVALID), norm


def _colorbar(figure, ax, image, kind: str, values: np.ndarray) -> None:
    bar = figure.colorbar(image, ax=ax, shrink=0.9)
    if kind == "verdict":
        bar.set_ticks([0, 1], labels=["infeasible", "feasible"])
    elif kind == "count":
        finite = values[np.isfinite(values)]
        if finite.size:
            low, high = int(finite.min()), int(finite.max())
            step = max(1, math.ceil((high - low + 1) / 12))
            bar.set_ticks(np.arange(low, high + 1, step))


def _include(ax, point: tuple[float, float]) -> None:
    """Widen the axes to show the preset when it lies outside the swept region."""
    for value, get, set_ in ((point[0], ax.get_xlim, ax.set_xlim),
                             (point[1], ax.get_ylim, ax.set_ylim)):
        low, high = get()
        margin = 0.04 * (high - low)
        if not low <= value <= high:
            set_(min(low, value - margin), max(high, value + margin))


def _legend(ax, with_invalid: bool, with_uncertified: bool = False) -> None:
    from matplotlib.patches import Patch

    handles, _ = ax.get_legend_handles_labels()
    if with_invalid:
        handles.append(Patch(facecolor=_INVALID, label="invalid design"))
    if with_uncertified:
        handles.append(Patch(facecolor="0.55", edgecolor="white", hatch=_HATCH, linewidth=0,
                             label=_UNCERTIFIED))
    ax.legend(handles=handles, loc="upper right", fontsize=8, framealpha=0.85)


# ---------------------------------------------------------------------------------- curves
def _curves(result, name: str):
    from matplotlib.figure import Figure

    panels = _quantities(result)
    columns = 2 if len(panels) <= 4 else 3
    rows = math.ceil(len(panels) / columns)
    figure = Figure(figsize=(5.0 * columns, 3.6 * rows), layout="constrained")
    axes = figure.subplots(rows, columns, squeeze=False).ravel()
    x = result.column(name)
    order = np.argsort(x, kind="stable")
    uncertified = _uncertified(result)
    for ax, (title, kind, values) in zip(axes, panels):
        step = kind in ("count", "verdict")
        ax.plot(x[order], values[order], drawstyle="steps-mid" if step else "default",
                marker="." if not step else None)
        if kind == "count" and uncertified.any():
            low, high = result.column("free_aspects_lo"), result.column("free_aspects_hi")
            ax.errorbar(x[uncertified], values[uncertified],
                        yerr=np.abs(np.stack([values - low, high - values])[:, uncertified]),
                        fmt="o", mfc="white", color="C3", capsize=3, zorder=4,
                        label="count not proven exact: estimate and proven range")
            values = np.where(uncertified, high, values)  # the y-limits hold the bars
            title += "\n(open markers: a range, its estimate shown)"
        ax.axvline(result.preset[name], color="black", linestyle="--", linewidth=1,
                   label=f"preset ({name}={result.preset[name]:g})")
        if kind == "verdict":
            ax.set_yticks([0, 1], labels=["infeasible", "feasible"])
        elif kind == "count":
            from matplotlib.ticker import MaxNLocator

            ax.yaxis.set_major_locator(MaxNLocator(integer=True))
            finite = values[np.isfinite(values)]
            if finite.size:
                ax.set_ylim(finite.min() - 1, finite.max() + 1)
        invalid = ~result.valid
        if invalid.any():
            ax.plot(x[invalid], np.zeros(invalid.sum()), "x", color="0.5",
                    label="invalid design")
        ax.set_title(title)
        ax.set_xlabel(name)
    for ax in axes[len(panels):]:
        ax.set_visible(False)
    axes[0].legend(fontsize=8)
    figure.suptitle(f"Design sweep: {_subtitle(result)}")
    return figure


# ---------------------------------------------------------------------------------- pareto
def parse_against(spec: str, parameters: list[str], paths: list[str]) -> tuple[str, bool]:
    """(column, maximise) from ``NAME``, ``max:NAME`` or ``min:NAME``; the column must be a
    numeric column of a sweep over ``parameters`` with ``paths``."""
    from moveplan.sweep.evaluate import column_kinds

    direction, _, name = str(spec).rpartition(":")
    numeric = [n for n, kind in column_kinds(parameters, paths)
               if kind in ("float", "int") and n not in ("largest_free_aspect", "design")]
    if direction not in ("", "max", "min") or name not in numeric:
        raise InputError(f"--pareto-against {spec!r}: write NAME, max:NAME or min:NAME with "
                         f"NAME one of {', '.join(numeric)}")
    return name, direction != "min"


def check_against(spec: str, robot, parameters, paths=None) -> tuple[str, bool]:
    """:func:`parse_against` for a sweep not yet run: ``robot`` (as :func:`sweep` takes it),
    its ``parameters`` (``NAME=...`` texts or ParameterRange) and ``paths`` (a paths file or
    mapping, or None), so that a wrong ``--pareto-against`` is said before hours of work."""
    from moveplan.robots import load_robot
    from moveplan.sweep.parameters import ParameterRange, parse_range
    from moveplan.sweep.paths import read_paths

    names = [p.name if isinstance(p, ParameterRange) else parse_range(p).name
             for p in parameters]
    return parse_against(spec, names, list(read_paths(paths, load_robot(robot))))


def _pareto(result, spec: str):
    from matplotlib.figure import Figure

    name, maximize = parse_against(spec, result.design.names, result.path_names)
    valid = result.valid
    x = np.where(valid, result.column(name), np.nan)
    y = np.where(valid, result.column("largest_free_aspect"), np.nan)
    front = pareto_front(x, y, (maximize, True))
    figure = Figure(figsize=(6.6, 4.8), layout="constrained")
    ax = figure.subplots()
    ax.plot(x, y, ".", color="0.6", markersize=4, label=f"{int(valid.sum())} valid designs")
    # the edge of the dominated region: between two front designs, the larger y is the one
    # of the design further along the preferred direction of x
    ax.plot(x[front], y[front], "-", color="#d62728", linewidth=1,
            drawstyle="steps-pre" if maximize else "steps-post")
    ax.plot(x[front], y[front], "o", color="#d62728", markersize=5,
            label=f"Pareto front ({len(front)} designs, pareto.csv)")
    preset_x = result.preset.get(name)
    if preset_x is not None:
        ax.plot(preset_x, result.preset["largest_free_aspect"], marker="*", markersize=15,
                color="white", markeredgecolor="black", linestyle="none", label="preset")
    ax.set_xlabel(f"{name} ({'maximised' if maximize else 'minimised'})")
    ax.set_ylabel("largest free aspect (maximised)")
    ax.legend(fontsize=8)
    ax.set_title(f"Pareto front: {_subtitle(result)}", fontsize=9)
    rows = result.table.take(front).drop_columns(["robot"])
    return figure, rows


def _write_front(rows, result, path: Path) -> Path:
    import pyarrow.csv as pcsv

    from moveplan.core.files import atomic_path

    with atomic_path(path) as temporary:
        pcsv.write_csv(rows, temporary)
    return path


def _save(figure, path: Path, dpi: int) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(path, "wb") as out:
        figure.savefig(out, format="png", dpi=dpi)
    return path
