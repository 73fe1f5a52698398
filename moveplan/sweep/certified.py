"""A certified design atlas: the regions engine over the design parameters themselves.

:func:`certified_atlas` builds a 2^k-tree (:meth:`moveplan.regions.RegionTree.certify`) over
the swept ranges of k robot-file numbers. Each cell is a box of designs, asked about as a
whole with the interval robot of that box (docs/design.md, section 8): for every path, the
cell is labelled *feasible for every design here* (proven, ``certify_path`` on the outer
interval robot), *infeasible for every design here* (proven, a violation in every chart for
every design) or left undecided and split, down to ``depth``: the tree refines only where the
verdict changes, or where no box of designs can be decided (a touch that every design makes,
at a pose that moves with the design, is proven for no box).

The area of each path's feasible region is then given with proven bounds: the inner bound is
the measure of the cells proven feasible (every design in them is), the outer one adds the
undecided cells. No estimate is given between them: a floating-point check of sampled poses
misses the touches that decide many designs (EFG's elbow grazing the base), and a proven
verdict per sample design costs as much as a cell.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from moveplan.core.fmt import count_of
from moveplan.errors import InputError, RobotDefinitionError

__all__ = ["CertifiedAtlas", "certified_atlas"]

#: verdict names of the leaves, per path
VERDICTS = ("feasible", "infeasible", "undecided")


@dataclass
class CertifiedAtlas:
    """The answer of :func:`certified_atlas`.

    ``names``: the swept parameters; ``box`` (k, 2) their ranges; ``paths``: the path names
    (channel c of ``tree`` is path c); ``tree``: the certified :class:`RegionTree` over the
    design box; ``fixed``: the robot file the designs start from (swept numbers are replaced by
    each cell's ranges); ``evaluations``: cells asked about; ``seconds``: wall time.
    """

    names: list[str]
    box: np.ndarray
    paths: list[str]
    tree: object
    fixed: dict
    evaluations: int
    seconds: float
    jobs: int = 1
    unbuildable: int = 0

    def area(self, path: str) -> dict:
        """The measure of the designs where ``path`` is feasible (in the swept parameters'
        units): ``inner`` and ``outer`` proven bounds, the proven measure of the designs where
        it is infeasible (``infeasible_inner``, a lower bound), the box's ``total`` and the
        relative ``gap`` (outer - inner) / outer."""
        c = self.paths.index(path)
        _, inner, outer = self.tree.measure(c)
        total = float(np.prod(self.box[:, 1] - self.box[:, 0]))
        gap = (outer - inner) / outer if outer > 0 else 0.0
        return {"inner": inner, "outer": outer, "infeasible_inner": total - outer,
                "total": total, "gap": gap}

    def leaves(self) -> dict[str, np.ndarray]:
        """One row per leaf: ``NAME_lo``, ``NAME_hi`` per parameter, ``level``, and per path its
        verdict (feasible, infeasible or undecided for every design of the cell)."""
        boxes = self.tree.leaf_boxes()
        out: dict[str, np.ndarray] = {}
        for k, name in enumerate(self.names):
            out[f"{name}_lo"] = boxes[:, k, 0]
            out[f"{name}_hi"] = boxes[:, k, 1]
        out["level"] = self.tree.level.astype(np.int64)
        from moveplan.regions import INSIDE, OUTSIDE

        for c, name in enumerate(self.paths):
            cls = self.tree.leaf_class(c)
            out[name] = np.where(cls == INSIDE, "feasible",
                                 np.where(cls == OUTSIDE, "infeasible", "undecided"))
        return out

    def verdict_at(self, design) -> dict[str, str]:
        """Per path, what is proven for the design (k,): ``feasible`` or ``infeasible`` when
        a leaf whose closed box holds it is proven so (a design on a face or a corner is held
        by every leaf that touches it: :meth:`RegionTree.holding`), else ``undecided``."""
        from moveplan.regions import INSIDE, OUTSIDE

        point = np.asarray(design, dtype=float).reshape(1, -1)
        rows = self.tree.holding(point)[0]
        rows = rows[rows >= 0]
        if not rows.size:
            raise InputError(f"design {point[0].tolist()} lies outside the atlas's box")
        out = {}
        for c, name in enumerate(self.paths):
            cls = self.tree.leaf_class(c)[rows]
            out[name] = ("feasible" if (cls == INSIDE).any() else
                         "infeasible" if (cls == OUTSIDE).any() else "undecided")
        return out

    def summary(self) -> str:
        ranges = ", ".join(f"{n} in [{lo:.6g}, {hi:.6g}]" for n, (lo, hi) in
                           zip(self.names, self.box))
        boxes = count_of(self.tree.n_leaves, "box", "boxes")
        lines = [f"certified design atlas over {ranges}: {boxes} of designs, "
                 f"{self.evaluations} asked about, {self.seconds:.1f} s with "
                 f"{self.jobs} worker(s)"]
        table = self.leaves()
        for name in self.paths:
            a = self.area(name)
            counts = {v: int(np.sum(table[name] == v)) for v in VERDICTS}
            lines.append(
                f"  {name}: feasible for every design on a measure in [{a['inner']:.6g}, "
                f"{a['outer']:.6g}] (proven bounds, {100 * a['gap']:.1f} % apart) of "
                f"{a['total']:.6g}; infeasible for every design "
                f"on at least {a['infeasible_inner']:.6g} (proven); boxes: "
                f"{counts['feasible']} feasible, {counts['infeasible']} infeasible, "
                f"{counts['undecided']} undecided")
        if self.unbuildable:
            lines.append(f"  {self.unbuildable} box(es) hold designs that cannot be built: "
                         "left undecided")
        return "\n".join(lines)

    def to_json(self) -> dict:
        return {"parameters": [{"name": n, "low": float(lo), "high": float(hi)}
                               for n, (lo, hi) in zip(self.names, self.box)],
                "paths": {name: self.area(name) for name in self.paths},
                "boxes": self.tree.n_leaves, "evaluations": self.evaluations,
                "seconds": self.seconds, "jobs": self.jobs, "unbuildable": self.unbuildable,
                "proof": "inner and outer are proven bounds on the measure of the designs "
                         "where each path is feasible; infeasible_inner a proven lower bound "
                         "on the measure where it is infeasible"}

    def save(self, out_dir, preset: dict | None = None) -> dict:
        """Write ``certified.parquet`` and ``certified.csv`` (one row per box of designs:
        :meth:`leaves`), ``certified.json`` (:meth:`to_json`) and, for one or two swept
        parameters, ``certified.png``; each file atomically. Returns {kind: path}."""
        import json
        from pathlib import Path

        from moveplan.core.files import atomic_path, atomic_write
        from moveplan.sweep.storage import require_pyarrow

        pa = require_pyarrow()
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        table = pa.table(self.leaves())
        files = {"table": out / "certified.parquet", "csv": out / "certified.csv",
                 "json": out / "certified.json"}
        with atomic_path(files["table"]) as temporary:
            pa.parquet.write_table(table, temporary)
        with atomic_path(files["csv"]) as temporary:
            pa.csv.write_csv(table, temporary)
        with atomic_write(files["json"]) as handle:
            json.dump(self.to_json(), handle, indent=1, allow_nan=False)
        if len(self.names) <= 2:
            from moveplan.sweep.atlas import _save

            files["figure"] = _save(certified_figure(self, preset), out / "certified.png", 130)
        return files


def certified_figure(atlas: CertifiedAtlas, preset: dict | None = None):
    """One panel per path: the boxes of designs proven feasible (green) or infeasible (pink)
    for every design in them, and those left undecided (grey), over one or two swept
    parameters; ``preset`` ({name: value}) is starred."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Patch, Rectangle

    colours = {"feasible": "#2ca02c", "infeasible": "#f2b8b8", "undecided": "#bdbdbd"}
    count = len(atlas.paths)
    figure, axes = plt.subplots(1, count, figsize=(5.6 * count, 5.6), squeeze=False)
    table = atlas.leaves()
    two = len(atlas.names) == 2
    for ax, name in zip(axes[0], atlas.paths):
        x0, x1 = table[f"{atlas.names[0]}_lo"], table[f"{atlas.names[0]}_hi"]
        if two:
            y0, y1 = table[f"{atlas.names[1]}_lo"], table[f"{atlas.names[1]}_hi"]
        else:
            y0, y1 = np.zeros_like(x0), np.ones_like(x0)
        patches = [Rectangle((a, c), b - a, d - c) for a, b, c, d in zip(x0, x1, y0, y1)]
        ax.add_collection(PatchCollection(
            patches, facecolors=[colours[v] for v in table[name]], edgecolors="white",
            linewidths=0.3))
        ax.set_xlim(*atlas.box[0])
        ax.set_ylim(*(atlas.box[1] if two else (0, 1)))
        ax.set_xlabel(atlas.names[0])
        if two:
            ax.set_ylabel(atlas.names[1])
        else:
            ax.set_yticks([])
        if preset and all(n in preset for n in atlas.names):
            ax.plot(preset[atlas.names[0]], preset[atlas.names[1]] if two else 0.5, "*",
                    ms=16, mfc="white", mec="black", label="preset")
        a = atlas.area(name)
        ax.set_title(f"path {name}: feasible for every design on\n[{a['inner']:.3g}, "
                     f"{a['outer']:.3g}] of {a['total']:.3g} (proven bounds)", fontsize=10)
        ax.set_aspect("auto")
    handles = [Patch(color=colours[v], label=f"{v} for every design in the box" if v !=
                     "undecided" else "undecided (split to the finest level)")
               for v in VERDICTS]
    if preset and all(n in preset for n in atlas.names):
        handles.append(plt.Line2D([], [], marker="*", ls="", ms=12, mfc="white", mec="black",
                                  label="the robot file's design"))
    figure.legend(handles=handles, loc="lower center", ncol=2, fontsize=8, frameon=False)
    boxes = count_of(atlas.tree.n_leaves, "box", "boxes")
    figure.suptitle(f"Certified design atlas: {boxes} of designs, "
                    f"{atlas.evaluations} asked about", fontsize=11)
    figure.tight_layout(rect=(0, 0.1, 1, 1))
    return figure


def _cell_robot(fixed: dict, names: list[str], lower, upper):
    """The robot file with each swept number replaced by its closed range [lower, upper]."""
    from moveplan.robots import load_robot
    from moveplan.sweep.parameters import set_values

    return load_robot(set_values(fixed, {n: (a, b) for n, a, b in zip(names, lower, upper)}))


def _classify_cell(task) -> tuple[int, int, bool]:
    """(inside bits, outside bits, unbuildable) of one box of designs (in a worker)."""
    from moveplan.certify.tolerance import PathQuestion

    fixed, names, lower, upper, paths, options = task
    try:
        robot = _cell_robot(fixed, names, lower, upper)
    except RobotDefinitionError:  # a corner of the box cannot close: nothing is proven here
        return 0, 0, True
    box = robot.design_box
    inside = outside = 0
    for c, path in enumerate(paths):
        # an InputError (a range the proofs do not enclose) is the same in every cell: raised
        try:
            state, _ = PathQuestion(path, dict(options)).every(box)
        except RobotDefinitionError:  # an interval robot of the cell cannot be built
            return inside, outside, True
        if state == "yes":
            inside |= 1 << c
        elif state == "no":
            outside |= 1 << c
    return inside, outside, False


class _DesignClassifier:
    """The :class:`~moveplan.regions.certified.BoxClassifier` of a certified atlas: a cell is
    a box of designs; channel c is path c."""

    def __init__(self, fixed, names, paths, options, pool) -> None:
        self.fixed, self.names, self.paths, self.options = fixed, names, paths, options
        self.pool = pool
        self.channels = len(paths)
        self.unbuildable = 0

    def classify(self, lower, upper, state, directions=None):
        tasks = [(self.fixed, self.names, lo, hi, self.paths, self.options)
                 for lo, hi in zip(lower, upper)]
        futures = [self.pool.executor.submit(_classify_cell, task) for task in tasks]
        answers = [f.result() for f in futures]
        inside = np.array([a[0] for a in answers], dtype=np.int64)
        outside = np.array([a[1] for a in answers], dtype=np.int64)
        self.unbuildable += sum(a[2] for a in answers)
        if directions is not None:  # no slides: the design tree joins no components
            return inside, outside, None, np.zeros((len(tasks), self.channels), np.int64)
        return inside, outside, None

    def sample(self, points):
        """No estimate (see the module): every sample point counts as in no channel, and the
        atlas reports only the proven bounds."""
        return np.zeros(len(points), dtype=np.int64)


def certified_atlas(robot, parameters, paths, *, depth: int = 6, min_depth: int = 2,
                    collisions: bool = True, jobs: int = 1, scheduler=None,
                    progress=None) -> CertifiedAtlas:
    """Label boxes of designs over the swept ``parameters`` feasible or infeasible for every
    design, for each of ``paths`` (see the module).

    Parameters
    ----------
    robot:
        The design the sweep starts from (anything ``load_robot`` takes, without ranges).
    parameters:
        ``NAME=LO:HI`` texts (or :class:`~moveplan.sweep.parameters.ParameterRange`), one or a
        list: the swept numbers and their ranges (``NAME=VALUE`` holds one fixed). Each must
        be a number the interval robot encloses (docs/design.md, section 8).
    paths:
        A paths file or {name: (N, n) points}, as for :func:`moveplan.sweep.sweep`.
    depth, min_depth:
        The finest and coarsest levels of the tree over the design box (a cell at level l is
        2^-l of every range).
    collisions:
        Check internal and external collisions.
    jobs, scheduler:
        ``jobs`` local processes or a dask scheduler: the cells of each level are asked about
        in parallel.
    progress:
        Called with the number of cells asked about after each level.
    """
    from moveplan.certify.tolerance import DEFAULT_TOLERANCE
    from moveplan.core.checks import check_flag, check_whole
    from moveplan.regions import RegionTree
    from moveplan.robots import load_robot
    from moveplan.sweep.execute import executor
    from moveplan.sweep.parameters import ParameterRange, get_value, parse_range, set_values
    from moveplan.sweep.paths import read_paths
    from moveplan.sweep.run import _check_names

    started = time.perf_counter()
    base = load_robot(robot)
    if getattr(base, "design_box", None) is not None:
        raise InputError("the certified atlas sweeps ranges given with --param: give it a "
                         "robot file without ranges")
    if isinstance(parameters, (str, ParameterRange)):
        parameters = [parameters]
    ranges = [p if isinstance(p, ParameterRange) else parse_range(p) for p in parameters]
    if any(r.count is not None and not r.fixed for r in ranges):
        raise InputError("a certified atlas takes NAME=LO:HI ranges (the tree chooses where "
                         "to refine), not a grid's NAME=LO:HI:COUNT")
    fixed = base.to_json()
    for r in ranges:
        get_value(fixed, r.name)  # an unknown address is an InputError naming the parameters
    fixed = set_values(fixed, {r.name: r.low for r in ranges if r.fixed})
    swept = [r for r in ranges if not r.fixed]
    if not swept:
        raise InputError("a certified atlas needs at least one range NAME=LO:HI with LO < HI")
    named = read_paths(paths, base)
    if not named:
        raise InputError("a certified atlas needs paths (--paths): it labels boxes of designs "
                         "by their verdicts")
    names = [r.name for r in swept]
    _check_names(names, list(named))
    depth = check_whole(depth, "depth", 1)
    min_depth = check_whole(min_depth, "min_depth", 0)
    if min_depth > depth:
        raise InputError(f"min_depth ({min_depth}) must not exceed depth ({depth})")
    check_flag(collisions, "collisions")
    options = {"collisions": collisions, "tolerance": DEFAULT_TOLERANCE}
    path_arrays = [np.asarray(points, dtype=float) for points in named.values()]
    box = np.array([[r.low, r.high] for r in swept], dtype=float)
    _check_enclosed(fixed, names, box)
    with executor(jobs, scheduler) as pool:
        classifier = _DesignClassifier(fixed, names, path_arrays, options, pool)
        tree = RegionTree.certify(box, classifier, min_depth=min_depth, max_depth=depth,
                                  progress=progress)
        workers = pool.workers
    return CertifiedAtlas(names, box, list(named), tree, fixed, int(tree.evaluations),
                          time.perf_counter() - started, workers, classifier.unbuildable)


def _check_enclosed(fixed, names, box) -> None:
    """Refuse, once and before any cell, what no cell could answer: a number the robot file
    takes no range on, or a range the proofs do not enclose yet (the interval robot's
    InputError, which says which). A box with designs that cannot be built is left to the
    tree (its cells say where)."""
    from moveplan.robots import load_robot
    from moveplan.sweep.parameters import set_values

    centre = 0.5 * box[:, 0] + 0.5 * box[:, 1]
    try:  # a range of zero width at the centre: refused only when ranges are not taken there
        robot = _cell_robot(fixed, names, centre, centre)
    except RobotDefinitionError as error:
        try:
            load_robot(set_values(fixed, dict(zip(names, centre))))
        except RobotDefinitionError:
            return  # the centre design itself cannot be built: the tree says where
        raise InputError(f"this robot file takes no range on {', '.join(names)} (a "
                         f"certified atlas needs ranges the proofs enclose): "
                         f"{error}") from None
    robot.design_box.interval_robot("outer")
