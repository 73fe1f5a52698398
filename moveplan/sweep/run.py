"""The sweep itself: designs -> tasks -> workers -> part files -> one table."""

from __future__ import annotations

import contextlib
import json
import os
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from moveplan.core.checks import is_whole
from moveplan.core.files import to_jsonable, write_json
from moveplan.core.fmt import number
from moveplan.core.progress import progress_bar
from moveplan.errors import InputError, MoveplanError
from moveplan.sweep.designs import DESIGN_KINDS, Design, make_design
from moveplan.sweep.evaluate import evaluate_design, reserved_names
from moveplan.sweep.execute import check_workers, executor, stream
from moveplan.sweep.parameters import ParameterRange, get_value, set_values
from moveplan.sweep.paths import read_paths
from moveplan.sweep.storage import SweepStore, design_key, require_pyarrow

__all__ = ["SweepResult", "sweep"]


@dataclass
class SweepResult:
    """A finished sweep: its table and what produced it.

    Attributes
    ----------
    table:
        The results (a ``pyarrow.Table``, one row per design, in design order); also in
        ``files["table"]`` (Parquet) and ``files["csv"]``.
    design:
        The designs (parameters, values, kind).
    paths:
        The certified paths, name -> (N, n) array.
    preset:
        The row of the unmodified robot (its parameter values and results), the reference
        the atlases mark.
    settings:
        The aspect-map settings of every design (depth, min_depth, q_depth, joint_space).
    computed, reused:
        Distinct designs computed by this run, and those found already done in ``out_dir``
        (the preset's row, computed first, counts only when it is one of the designs).
    notes:
        What was mended on the way, for a person (a damaged part file set aside and its
        designs computed again).
    """

    out_dir: Path
    table: object
    design: Design
    paths: dict[str, np.ndarray]
    preset: dict
    settings: dict
    robot: dict
    computed: int = 0
    reused: int = 0
    seconds: float = 0.0
    workers: int = 1
    files: dict[str, Path] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)

    def column(self, name: str) -> np.ndarray:
        """One column as a numpy array (floats: null -> NaN; others: objects, null -> None)."""
        values = self.table.column(name).to_pylist()
        try:
            return np.array([np.nan if v is None else v for v in values], dtype=float)
        except (TypeError, ValueError):
            return np.array(values, dtype=object)

    @property
    def valid(self) -> np.ndarray:
        """(N,) bool: the designs without an error."""
        return np.array([e is None for e in self.table.column("error").to_pylist()])

    @property
    def path_names(self) -> list[str]:
        return list(self.paths)

    def best(self, measure: str = "largest_free_aspect") -> dict | None:
        """The row (as a dict) of the valid design with the largest ``measure``."""
        values = np.where(self.valid, self.column(measure), np.nan)
        if not np.any(np.isfinite(values)):
            return None
        return self.table.slice(int(np.nanargmax(values)), 1).to_pylist()[0]

    def summary(self) -> str:
        """A few lines for a person: counts, timing, the best design, path feasibility."""
        names = self.design.names
        valid = self.valid
        kinds = self.table.column("error_kind").to_pylist()
        lines = [f"{len(self.design)} designs ({self.design.kind} over "
                 f"{', '.join(p.spec() for p in self.design.parameters)}); "
                 f"{self.computed} computed, {self.reused} already done; "
                 f"{int((~valid).sum())} invalid"
                 + (f" ({kinds.count('internal')} internal errors)" if 'internal' in kinds
                    else ""),
                 f"depth {self.settings.get('depth')} (q_depth {self.settings.get('q_depth')}"
                 f"{', joint space' if self.settings.get('joint_space') else ', no joint space'})"
                 f", {self.workers} worker(s), {number(self.seconds, 3)} s"
                 + (f" ({number(self.computed / self.seconds, 3)} designs/s)"
                    if self.computed and self.seconds > 0 else "")]

        def where(row) -> str:
            return ", ".join(f"{n}={number(row[n])}" for n in names)

        best = self.best()
        if best is not None:
            lines.append(f"largest free aspect {number(best['largest_free_aspect'])} at "
                         f"{where(best)} ({count_text(best)}); preset "
                         f"{where(self.preset)}: {number(self.preset['largest_free_aspect'])} "
                         f"({count_text(self.preset)})")
        lines.append(self._certified_line())
        for name in self.paths:
            verdicts = self.table.column(name).to_pylist()
            feasible = sum(1 for v in verdicts if v)
            preset = "feasible" if self.preset.get(name) else "infeasible"
            lines.append(f"path {name}: feasible in {feasible} of {int(valid.sum())} valid "
                         f"designs (preset: {preset})")
        return "\n".join(lines)

    def _certified_line(self) -> str:
        """In how many designs the free-aspect count is proven exact (and the map certified:
        its plain counts too), and what the others' counts are."""
        valid = self.valid
        columns = self.table.column_names
        rows = self.table.select([c for c in ("certified", "free_aspects_lo", "free_aspects_hi")
                                  if c in columns]).to_pylist()
        exact = sum(1 for ok, r in zip(valid, rows)
                    if ok and r.get("free_aspects_lo") is not None
                    and r.get("free_aspects_lo") == r.get("free_aspects_hi"))
        certified = sum(1 for ok, r in zip(valid, rows) if ok and r.get("certified"))
        line = (f"free aspects: count proven exact in {exact} of {int(valid.sum())} valid "
                f"designs (maps certified, plain counts too: {certified})")
        if exact < int(valid.sum()):
            line += ("; in the others free_aspects is an estimate within the proven range "
                     "free_aspects_lo to free_aspects_hi (hatched in the atlas)")
        return line

    def to_json(self) -> dict:
        best = self.best()
        return to_jsonable({
            "robot": self.robot, "design": self.design.to_json(), "settings": self.settings,
            "paths": {k: v.tolist() for k, v in self.paths.items()},
            "designs": len(self.design), "computed": self.computed, "reused": self.reused,
            "invalid": int((~self.valid).sum()), "seconds": self.seconds,
            "workers": self.workers, "preset": _without_robot(self.preset),
            "best": None if best is None else _without_robot(best),
            "path_feasible": {name: sum(1 for v in self.table.column(name).to_pylist() if v)
                              for name in self.paths},
            "files": {k: str(v) for k, v in self.files.items()}, "notes": self.notes})

    @classmethod
    def load(cls, out_dir) -> SweepResult:
        """Read a finished sweep back from its directory (sweep.json and results.parquet)."""
        from moveplan.core.files import read_json

        store = SweepStore(out_dir)
        if not store.manifest_path.exists():
            raise InputError(f"{str(out_dir)!r} holds no sweep (no sweep.json)")
        manifest = read_json(store.manifest_path, "sweep manifest")
        table = store.read_results()
        parameters = tuple(ParameterRange(p["name"], p["low"], p["high"], p["count"])
                           for p in manifest["design"]["parameters"])
        names = [p.name for p in parameters]
        values = np.column_stack([np.asarray(table.column(n).to_pylist(), dtype=float)
                                  for n in names])
        shape = manifest["design"]["shape"]
        design = Design(parameters, values, manifest["design"]["kind"],
                        shape=None if shape is None else tuple(shape),
                        seed=manifest["design"]["seed"])
        return cls(out_dir=Path(out_dir), table=table, design=design,
                   paths={k: np.asarray(v, dtype=float) for k, v in manifest["paths"].items()},
                   preset=manifest["preset"], settings=manifest["settings"],
                   robot=manifest["robot"], computed=manifest.get("computed", 0),
                   reused=manifest.get("reused", 0), seconds=manifest.get("seconds", 0.0),
                   workers=manifest.get("workers", 1),
                   files={"table": store.table_path, "csv": store.csv_path,
                          "manifest": store.manifest_path})


def count_text(row: dict, noun: str = "free aspects") -> str:
    """A row's free-aspect count in words: ``10 free aspects`` when proven exact, ``4 to 19
    free aspects: not certified, estimate 13`` for a range, ``10 free aspects (estimated)``
    when the row has no proven range."""
    estimate, lo, hi = (row.get(k) for k in ("free_aspects", "free_aspects_lo",
                                             "free_aspects_hi"))
    if estimate is None:
        return f"no {noun}"
    if lo is None or hi is None:
        return f"{estimate} {noun} (estimated)"
    if lo == hi:
        return f"{lo} {noun}"
    return f"{lo} to {hi} {noun}: not certified, estimate {estimate}"


def _without_robot(row: dict) -> dict:
    """A row without its robot description (for summaries)."""
    return {k: v for k, v in row.items() if k != "robot"}


def _settings(robot, depth, min_depth, q_depth, joint_space: bool) -> dict:
    """The aspect-map settings with the library defaults made explicit (they enter the key)."""
    from moveplan import aspects

    default_depth = getattr(aspects, "default_depth", None)
    default_min = getattr(aspects, "default_min_depth", None)
    if depth is None and default_depth is not None:
        depth = default_depth(robot.dof)
    if min_depth is None and default_min is not None and is_whole(depth):
        min_depth = min(default_min(robot.dof), depth)
    if q_depth is None:
        q_depth = depth
    return {"depth": depth, "min_depth": min_depth, "q_depth": q_depth,
            "joint_space": bool(joint_space)}


def sweep(robot, parameters, *, design: str = "grid", samples: int | None = None,
          seed: int | None = 0, paths=None, depth: int | None = None,
          min_depth: int | None = None, q_depth: int | None = None, joint_space: bool = True,
          out_dir="sweep", jobs: int = 1, scheduler=None, progress: bool = False,
          flush_rows: int = 64, flush_seconds: float = 10.0,
          on_record: Callable[[dict], None] | None = None,
          notify: Callable[[str], object] | None = None) -> SweepResult:
    """Evaluate every design of a parameter sweep and write its table.

    Parameters
    ----------
    robot:
        The design every sweep starts from: a preset name, a robot file, a robot
        description or a robot. Its values are the *preset* the atlases mark.
    parameters:
        ``NAME=LO:HI:COUNT`` strings (or :class:`ParameterRange`), one or a list: addresses
        of numbers in the robot file (``L1``, ``base[1][0]``, ``obstacles[0].center[1]``; see
        :mod:`moveplan.sweep.parameters`).
    design, samples, seed:
        ``"grid"`` (every combination of the COUNT values), or ``"sobol"`` / ``"lhs"``
        (``samples`` points drawn with ``seed``).
    paths:
        Paths to certify in every design: a paths file or {name: (N, n) points}.
    depth, min_depth, q_depth, joint_space:
        Aspect-map settings (:func:`moveplan.aspects.free_aspects`; default: its defaults).
        ``joint_space=False`` skips Q and Q_F (about half the time).
    out_dir:
        The sweep directory (see :mod:`moveplan.sweep.storage`); designs already stored
        there with the same settings and paths are not recomputed.
    jobs, scheduler:
        ``jobs`` local processes (1: this process), or a dask.distributed scheduler address
        (or ``Client``); the same code runs either way.
    progress:
        A progress bar with ETA on stderr (only when stderr is a terminal).
    flush_rows, flush_seconds:
        Rows are written as a new part file every ``flush_rows`` rows or ``flush_seconds``
        seconds, whichever comes first, and when the sweep stops for any reason.
    on_record:
        Called with each computed row (a dict) as it arrives.
    notify:
        Called with a sentence for a person when something was mended on the way (a damaged
        part file set aside, its designs computed again), at once; the sentences are also in
        ``SweepResult.notes``.

    Returns
    -------
    SweepResult

    Raises
    ------
    MoveplanError
        Bad parameters, paths or settings (checked on the unmodified robot before any worker
        starts), pyarrow or dask missing. A design the robot model refuses is not an error:
        it is a row whose ``error`` says why.
    """
    from moveplan.robots import load_robot

    parameters, out_dir = _check_arguments(locals())
    require_pyarrow()
    began = time.perf_counter()
    base = load_robot(robot)
    base_dict = base.to_json()
    plan = make_design(parameters, design, samples, seed)
    preset_values = {name: get_value(base_dict, name) for name in plan.names}
    named_paths = read_paths(paths, base)
    _check_names(plan.names, list(named_paths))
    settings = _settings(base, depth, min_depth, q_depth, joint_space)
    paths_list = {name: points.tolist() for name, points in named_paths.items()}
    paths_json = json.dumps(paths_list, sort_keys=True, separators=(",", ":"))
    store = SweepStore(out_dir)
    notes = store.prepare()  # before any design: a directory that cannot be one, damaged parts
    for note in notes:
        if notify is not None:
            notify(note)

    def task(row: dict) -> dict:
        description = set_values(base_dict, row)
        return {"key": design_key(description, settings, paths_json), "robot": description,
                "settings": settings, "paths": paths_list}

    keys = [task(row)["key"] for row in plan.rows()]
    done = store.done_keys()
    reused = len(set(keys) & done)
    path_names = list(named_paths)
    preset = _preset_row(task(preset_values), store, done, path_names)
    done.add(preset["key"])
    todo_rows = []
    seen = set(done)
    for row, key in zip(plan.rows(), keys):
        if key not in seen:
            seen.add(key)
            todo_rows.append(row)
    _write_manifest(store, base_dict, plan, settings, paths_list, preset_values, preset,
                    status="running")
    workers = max(1, jobs)
    buffer: list[dict] = []
    last_flush = time.monotonic()
    bar = progress_bar(progress, desc="sweep", unit="design", total=len(todo_rows),
                       leave=True, smoothing=0.05)
    try:
        with executor(jobs, scheduler) as pool:
            workers = pool.workers
            results = stream(pool.executor, evaluate_design, map(task, todo_rows), pool.window)
            with contextlib.closing(results):
                for record in results:
                    buffer.append(record)
                    if bar is not None:
                        bar.update()
                    if on_record is not None:
                        on_record(record)
                    if len(buffer) >= flush_rows or time.monotonic() - last_flush >= \
                            flush_seconds:
                        store.append(buffer, path_names)
                        buffer, last_flush = [], time.monotonic()
    finally:  # interrupted or not, every computed row is kept, whole
        store.append(buffer, path_names)
        if bar is not None:
            bar.close()
    store.compact()
    table = store.write_results(plan.names, plan.values, keys, path_names)
    seconds = time.perf_counter() - began
    result = SweepResult(out_dir=store.root, table=table, design=plan, paths=named_paths,
                         preset={**preset_values, **preset}, settings=settings,
                         robot=base_dict, computed=len(set(keys)) - reused, reused=reused,
                         seconds=seconds,
                         workers=workers,
                         files={"table": store.table_path, "csv": store.csv_path,
                                "manifest": store.manifest_path}, notes=notes)
    _write_manifest(store, base_dict, plan, settings, paths_list, preset_values, preset,
                    status="done", result=result)
    return result


def _check_arguments(given: dict) -> tuple[list, str]:
    """Check the types of :func:`sweep`'s arguments (``locals()`` at its start) before any
    work; returns the parameters as a list (one ``NAME=...`` text is one parameter) and
    ``out_dir`` as a text. InputError saying what an argument takes."""
    from moveplan.core.checks import check_choice, check_flag, check_path, check_whole, shown

    parameters = given["parameters"]
    if isinstance(parameters, (str, ParameterRange)):
        parameters = [parameters]
    if isinstance(parameters, (bytes, dict)) or not hasattr(parameters, "__iter__"):
        raise InputError(f"parameters must be NAME=LO:HI:COUNT texts (or ParameterRange), one "
                         f"or a list; got {shown(parameters)}")
    parameters = list(parameters)
    bad = [p for p in parameters if not isinstance(p, (str, ParameterRange))]
    if bad:
        raise InputError(f"parameters must be NAME=LO:HI:COUNT texts (or ParameterRange); got "
                         f"{shown(bad[0])}")
    check_choice(given["design"], DESIGN_KINDS, "design")
    for name, low in (("samples", 1), ("seed", None), ("depth", 1), ("min_depth", 1),
                      ("q_depth", 1)):
        if given[name] is not None:
            check_whole(given[name], name, low)
    check_whole(given["flush_rows"], "flush_rows", 1)
    seconds = given["flush_seconds"]
    if isinstance(seconds, (bool, np.bool_)) or not isinstance(
            seconds, (int, float, np.integer, np.floating)) or not 0 < seconds < np.inf:
        raise InputError(f"flush_seconds must be a positive number of seconds; got "
                         f"{shown(seconds)}")
    paths = given["paths"]
    if paths is not None and not isinstance(paths, (str, os.PathLike, Mapping)):
        raise InputError(f"paths must be None, a paths file or {{name: (N, n) points}}; got "
                         f"{shown(paths)}")
    scheduler = given["scheduler"]
    if scheduler is not None and not isinstance(scheduler, str) and not any(
            hasattr(scheduler, name) for name in ("submit", "scheduler_address")):
        raise InputError(f"scheduler must be a dask scheduler address such as "
                         f"tcp://host:8786, a distributed.Client or a cluster; got "
                         f"{shown(scheduler)}")
    check_workers(given["jobs"], scheduler)
    check_flag(given["joint_space"], "joint_space")
    check_flag(given["progress"], "progress")
    if given["on_record"] is not None and not callable(given["on_record"]):
        raise InputError(f"on_record must be None or a function of one row; got "
                         f"{shown(given['on_record'])}")
    return parameters, check_path(given["out_dir"], "out_dir")


def _check_names(parameters: list[str], paths: list[str]) -> None:
    reserved = reserved_names(paths)
    clash = sorted(set(parameters) & reserved)
    if clash:
        raise InputError(f"parameter name(s) {', '.join(clash)} clash with result columns")
    clash = sorted((set(paths) & reserved) | (set(paths) & set(parameters)))
    if clash:
        raise InputError(f"path name(s) {', '.join(clash)} clash with other table columns; "
                         f"rename the path(s)")


def _preset_row(task: dict, store: SweepStore, done: set[str], paths: list[str]) -> dict:
    """The unmodified robot's row: stored, or computed here first, which also checks the
    settings and paths before any worker starts."""
    if task["key"] not in done:
        record = evaluate_design(task)
        store.append([record], paths)
    else:
        stored = store.read_parts()
        keys = stored.column("key").to_pylist()
        record = stored.slice(keys.index(task["key"]), 1).to_pylist()[0]
    if record["error_kind"] == "invalid_design":
        raise InputError(f"the unmodified robot fails with these settings: {record['error']}")
    if record["error"] is not None:
        raise MoveplanError(f"the unmodified robot could not be evaluated: {record['error']}")
    return record


def _write_manifest(store: SweepStore, robot: dict, plan: Design, settings: dict, paths: dict,
                    preset_values: dict, preset: dict, status: str,
                    result: SweepResult | None = None) -> None:
    document = {"status": status, "robot": robot, "design": plan.to_json(),
                "settings": settings, "paths": paths, "preset": {**preset_values, **preset}}
    if result is not None:
        document.update(computed=result.computed, reused=result.reused,
                        seconds=result.seconds, workers=result.workers)
    write_json(store.manifest_path, document)
