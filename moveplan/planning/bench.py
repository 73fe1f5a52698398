"""Benchmark OMPL planners on free-aspect problems: OMPL logs, a Planner Arena database, a table.

Every (problem, space) cell is one ``ompl.tools.Benchmark`` run in its own fresh process
(``solve()`` holds the GIL, and OMPL's RNG takes one seed per process, before any setup). The
cell's log is OMPL's benchmark log format; all logs are then loaded into the sqlite database
that Planner Arena reads, with ``ompl.tools.readBenchmarkLog``. The summary table is read back
from that database: there is no second format.

OMPL's benchmark does not keep the paths it finds, so each cell also re-runs every planner
``runs`` more times in the same process and certifies each returned path with
:func:`moveplan.certify.certify_path` in the problem's chart. A path the planner reports as an
exact solution but which fails certification is counted as an "invalid path caught". These
re-verification runs are separate runs with the same settings, not the benchmarked runs
themselves; they estimate how often a planner/space pair returns a path that would be wrong.
"""

from __future__ import annotations

import atexit
import contextlib
import csv
import importlib
import io
import json
import os
import re
import sys
import tempfile
import time as _time
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from moveplan.errors import FileFormatError, InputError, MoveplanError, PlanningError
from moveplan.io import atomic_path, atomic_write, read_json
from moveplan.planning.space import SPACES, ConstrainedProblem, ompl_modules, unwrap_near

__all__ = ["PLANNERS", "BenchResult", "benchmark", "load_problems"]

PLANNERS = ("RRT", "RRTConnect", "PRM", "KPIECE1", "BKPIECE1", "BITstar", "RRTstar")
SUMMARY_COLUMNS = ("problem", "space", "planner", "runs", "success_rate", "median_time_s",
                   "p90_time_s", "median_length", "verify_runs", "verify_solved",
                   "invalid_caught", "verify_median_length_X")
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
_PROBLEM_KEYS = {"name", "start", "goal", "obstacles", "aspect"}


@dataclass
class BenchResult:
    """The answer of :func:`benchmark`.

    ``rows`` holds one dict per (problem, space, planner) with the keys of ``SUMMARY_COLUMNS``;
    ``cells`` one dict per (problem, space) with the aspect planned in, ``fresh_seed`` (the cell
    ran in a process seeded just for it) and the re-verification records.
    """

    out_dir: Path
    logs: list[Path]
    database: Path
    summary_md: Path
    summary_csv: Path
    plots: list[Path]
    rows: list[dict]
    cells: list[dict] = field(default_factory=list)

    @property
    def files(self) -> list[Path]:
        return [*self.logs, self.database, self.summary_md, self.summary_csv, *self.plots]

    def table(self) -> str:
        """The summary as a Markdown table."""
        return markdown_table(self.rows)

    def to_json(self) -> dict:
        return {"out_dir": str(self.out_dir), "files": [str(p) for p in self.files],
                "summary": self.rows, "cells": self.cells}


# ------------------------------------------------------------------------------------ problems
def load_problems(source=None, robot=None) -> list[dict]:
    """Benchmark problems from ``source``: None (the shipped set), a JSON file path, or a list.

    A file holds ``{"problems": [...]}`` or a bare list; each problem is
    ``{"name", "start", "goal", "obstacles"?, "aspect"?}`` (``aspect``: the id of the free
    aspect to plan in; default the largest one holding start and goal).
    """
    where = "problem set"
    if source is None:
        kind = "fivebar" if robot is None else robot.type_name
        name = "problems.json" if kind == "fivebar" else f"problems_{kind}.json"
        shipped = resources.files("moveplan.planning").joinpath(name)
        if not shipped.is_file():
            raise InputError(f"no default problem set for robot type {kind!r}: give one with "
                             "--problems FILE (a JSON list of {name, start, goal})")
        data, where = json.loads(shipped.read_text("utf-8")), "default problem set"
    elif isinstance(source, (str, os.PathLike)):
        where = f"problem file {os.fspath(source)!r}"
        data = read_json(source, "problem file", FileFormatError)
    else:
        data = source
    if isinstance(data, dict):
        data = data.get("problems")
    if not isinstance(data, (list, tuple)) or not data:
        raise FileFormatError(f"{where}: expected a non-empty list of problems (or an object "
                              "with a 'problems' list)")
    dof = None if robot is None else robot.dof
    problems, names = [], set()
    for index, item in enumerate(data):
        problem = _check_problem(item, f"{where}: problems[{index}]", dof)
        if problem["name"] in names:
            raise FileFormatError(f"{where}: duplicate problem name {problem['name']!r}")
        names.add(problem["name"])
        problems.append(problem)
    return problems


def _check_problem(item, where: str, dof: int | None) -> dict:
    from moveplan.robots import parse_obstacle

    if not isinstance(item, dict):
        raise FileFormatError(f"{where} must be an object with name, start and goal")
    unknown = sorted(set(item) - _PROBLEM_KEYS)
    if unknown:
        raise FileFormatError(f"{where}: unknown key(s) {', '.join(map(repr, unknown))}; "
                              f"allowed: {', '.join(sorted(_PROBLEM_KEYS))}")
    name = item.get("name")
    if not isinstance(name, str) or not _NAME.match(name):
        raise FileFormatError(f"{where}.name must be letters, digits, '_', '-' or '.' (it names "
                              f"files); got {name!r}")
    problem = {"name": name}
    for key in ("start", "goal"):
        value = item.get(key)
        ok = isinstance(value, (list, tuple)) and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and np.isfinite(v)
            for v in value)
        if not ok or (dof is not None and len(value) != dof) or not value:
            size = f"{dof} " if dof is not None else ""
            raise FileFormatError(f"{where}.{key} must be a list of {size}finite numbers; "
                                  f"got {value!r}")
        problem[key] = [float(v) for v in value]
    obstacles = item.get("obstacles", [])
    if not isinstance(obstacles, list):
        raise FileFormatError(f"{where}.obstacles must be a list; got {obstacles!r}")
    for k, obstacle in enumerate(obstacles):
        parse_obstacle(obstacle, k)  # raises RobotDefinitionError (a MoveplanError)
    problem["obstacles"] = obstacles
    aspect = item.get("aspect")
    if aspect is not None and (isinstance(aspect, bool) or not isinstance(aspect, int)):
        raise FileFormatError(f"{where}.aspect must be a free aspect id; got {aspect!r}")
    problem["aspect"] = aspect
    return problem


def _problem_robot(robot_json: dict, problem: dict):
    from moveplan.robots import robot_from_dict

    data = dict(robot_json)
    data["obstacles"] = list(robot_json.get("obstacles", [])) + list(problem["obstacles"])
    return robot_from_dict(data)


def _choose_aspect(robot, problem: dict):
    """The aspect map of the problem's robot and the aspect to plan in (checked here, once)."""
    from moveplan.aspects import free_aspects

    amap = free_aspects(robot, joint_space=False)  # the default depth for its dimension
    hits = amap.locate(np.array([problem["start"], problem["goal"]]))
    common = [amap.aspects[k] for k in np.flatnonzero(hits.all(axis=0))]
    if problem["aspect"] is not None:
        chosen = [a for a in common if a.id == problem["aspect"]]
        if not chosen:
            raise InputError(f"problem {problem['name']!r}: start and goal are not both in free "
                             f"aspect A{problem['aspect']}; common aspects: "
                             f"{[a.id for a in common] or 'none'}")
        return amap, chosen[0]
    if not common:
        raise InputError(f"problem {problem['name']!r}: no free aspect holds both start and "
                         "goal, so no motion exists; a benchmark problem must be solvable")
    return amap, max(common, key=lambda a: a.w_measure)


# ---------------------------------------------------------------------------------- one cell
def _setup(robot, amap, aspect, problem: dict, space: str):
    """A SimpleSetup for the problem inside ``aspect``, built as in ``plan._solve_leg``."""
    from moveplan.planning.plan import _EdgeValidator
    from moveplan.planning.validity import AspectValidity

    _, og, _ = ompl_modules()
    chart = amap.charts[aspect.chart]
    validity = AspectValidity(amap, aspect)
    constrained = ConstrainedProblem(robot, chart.working_mode, space)
    start, goal = np.array(problem["start"]), np.array(problem["goal"])
    qa, ok_a = robot.inverse(start[None], chart.working_mode)
    qb, ok_b = robot.inverse(goal[None], chart.working_mode)
    if not (ok_a[0] and ok_b[0]):
        raise PlanningError(f"problem {problem['name']!r}: start or goal unreachable in the "
                            "aspect's working mode")
    qb = unwrap_near(qb[0], qa[0], np.asarray(robot.joint_periodic, dtype=bool))
    n = robot.dof
    errors: list[BaseException] = []

    def is_valid(state) -> bool:
        try:
            return bool(validity.valid(np.array([[state[i] for i in range(n)]]))[0])
        except BaseException as error:  # an exception must not cross into C++
            errors.append(error)
            return False

    motion = _EdgeValidator(constrained, validity, errors)
    constrained.si.setStateValidityChecker(is_valid)
    constrained.si.setMotionValidator(motion)
    setup = og.SimpleSetup(constrained.si)
    s = constrained.state(np.concatenate([start, qa[0]]))
    g = constrained.state(np.concatenate([goal, qb]))
    constrained.anchor(s)
    constrained.anchor(g)
    setup.setStartAndGoalStates(s, g)
    # the callbacks must outlive every solve: keep them with the setup
    return setup, constrained, chart, errors, (is_valid, motion, validity, s, g)


def _verify(setup, constrained, chart, robot, planners, runs: int, time_limit: float) -> list:
    """``runs`` extra solves per planner; each exact path is certified independently."""
    from moveplan.certify import certify_path
    from moveplan.planning.plan import _planner

    ob, og, _ = ompl_modules()
    records = []
    for name in planners:
        for _ in range(runs):
            setup.clear()
            setup.setPlanner(_planner(og, name, constrained.si))
            setup.setup()
            t0 = _time.perf_counter()
            status = setup.solve(ob.timedPlannerTerminationCondition(float(time_limit)))
            elapsed = _time.perf_counter() - t0
            record = {"planner": name, "solved": False, "certified": False, "ompl_check": False,
                      "length": None, "time_s": elapsed}
            if bool(status) and setup.haveExactSolutionPath():
                setup.simplifySolution(0.2 * float(time_limit))
                path = og.PathGeometric(setup.getSolutionPath())
                path.interpolate()
                record["ompl_check"] = bool(path.check())
                X = constrained.to_numpy(path.getStates())[:, : robot.dof]
                cert = certify_path(robot, X, charts=[(chart.working_mode, chart.det_sign)])
                record.update(solved=True, certified=bool(cert.feasible),
                              length=float(np.linalg.norm(np.diff(X, axis=0), axis=1).sum()))
            records.append(record)
    return records


def _run_cell(task: dict) -> dict:
    """Worker: one (problem, space) cell in a fresh process. Returns the log text and the
    re-verification records (OMPL objects never leave the process)."""
    from ompl import tools as ot

    # the module, not the ``plan`` function that moveplan.planning exports under that name
    plan_module = importlib.import_module("moveplan.planning.plan")

    # OMPL's RNG is seeded only in a process that has not seeded (or planned) yet: local cells
    # always get such a process; a dask worker running several cells continues its RNG stream
    fresh_seed = plan_module._SEED[0] is None
    plan_module.seed_ompl(task["seed"])
    _planner = plan_module._planner
    _, og, _ = ompl_modules()
    problem, space = task["problem"], task["space"]
    robot = _problem_robot(task["robot"], problem)
    amap, aspect = _choose_aspect(robot, problem)
    setup, constrained, chart, errors, keep = _setup(robot, amap, aspect, problem, space)
    bench = ot.Benchmark(setup, task["cell"])
    ompl_names = {}  # the log names a planner by getName(), e.g. BITstar is "kBITstar"
    for name in task["planners"]:
        planner = _planner(og, name, constrained.si)
        ompl_names[name] = planner.getName()
        bench.addPlanner(planner)
    request = ot.Request(maxTime=float(task["time"]), maxMem=float(task["max_mem"]),
                         runCount=int(task["runs"]), displayProgress=False,
                         saveConsoleOutput=False)
    bench.benchmark(request)
    with tempfile.TemporaryDirectory() as scratch:
        log = Path(scratch) / f"{task['cell']}.log"
        bench.saveResultsToFile(str(log))
        text = log.read_text(encoding="utf-8")
    records = _verify(setup, constrained, chart, robot, task["planners"], task["runs"],
                      task["time"])
    if errors:
        raise PlanningError(f"a validity callback failed in {task['cell']}: {errors[0]!r}")
    del keep
    return {"cell": task["cell"], "problem": problem["name"], "space": space,
            "aspect": aspect.id, "working_mode": list(chart.working_mode),
            "det_sign": chart.det_sign, "fresh_seed": fresh_seed, "ompl_names": ompl_names,
            "log_text": text, "verification": records}


def _quiet_exit() -> None:
    # nanobind reports "leaked instances" while the interpreter shuts down: noise, not a
    # result (see moveplan.cli.entry); a finished local worker skips that shutdown
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)


def _init_worker() -> None:
    atexit.register(_quiet_exit)


def _run_local(tasks: list[dict], jobs: int) -> list[dict]:
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    # one fresh process per cell: OMPL's RNG can be seeded only before the first setup
    from concurrent.futures.process import BrokenProcessPool

    with ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn"),
                             max_tasks_per_child=1, initializer=_init_worker) as pool:
        try:
            return list(pool.map(_run_cell, tasks))
        except BrokenProcessPool as error:  # a crash inside OMPL kills the worker outright
            raise PlanningError(f"a benchmark worker process died ({error}); rerun one cell "
                                "with jobs=1 to find the planner/space pair") from None


def _run_dask(tasks: list[dict], address) -> list[dict]:
    try:
        from dask.distributed import Client
    except ImportError:
        raise MoveplanError("scheduler= needs dask.distributed, which is not installed: "
                            "pip install 'moveplan[distributed]'") from None
    with Client(address) as client:
        futures = [client.submit(_run_cell, task, pure=False, key=f"moveplan-bench-{task['cell']}"
                                 f"-{os.getpid()}-{_time.time_ns()}") for task in tasks]
        return client.gather(futures)


# ------------------------------------------------------------------------------------ results
def _build_database(path: Path, logs: list[Path]) -> Path:
    from ompl import tools as ot

    ompl_modules()
    # readBenchmarkLog creates the database itself (and would append to an existing one)
    with atomic_path(path, suffix=".db", exists=False) as temporary:
        with contextlib.redirect_stdout(io.StringIO()):  # it prints one line per log
            ot.readBenchmarkLog(temporary, [str(p) for p in logs], False)
    return path


def _runs_from_database(path: Path) -> dict:
    """{(experiment name, planner name): [(solved, time, length)]} from the Planner Arena db."""
    import sqlite3

    with sqlite3.connect(path) as db:
        columns = {row[1] for row in db.execute("PRAGMA table_info(runs)")}
        # the log's "simplified solution length" (Request simplifies), else the raw length
        length = next((c for c in ("simplified_solution_length", "solution_length")
                       if c in columns), "NULL")
        query = (f"SELECT e.name, p.name, r.solved, r.time, {length} FROM runs r "
                 "JOIN experiments e ON r.experimentid = e.id "
                 "JOIN plannerConfigs p ON r.plannerid = p.id")
        out: dict = {}
        for experiment, planner, solved, seconds, path_length in db.execute(query):
            planner = planner.split("_", 1)[1] if planner.startswith("geometric_") else planner
            out.setdefault((experiment, planner), []).append((solved, seconds, path_length))
    return out


def _summary(cells: list[dict], planners, runs_db: dict) -> list[dict]:
    rows = []
    for cell in cells:
        for planner in planners:
            runs = runs_db.get((cell["cell"], cell["ompl_names"][planner]), [])
            solved = np.array([bool(r[0]) for r in runs], dtype=bool)
            times = np.array([r[1] for r in runs if r[1] is not None], dtype=float)
            lengths = np.array([r[2] for r, ok in zip(runs, solved) if ok and r[2] is not None],
                               dtype=float)
            checks = [v for v in cell["verification"] if v["planner"] == planner]
            solved_lengths = [v["length"] for v in checks if v["solved"]]
            rows.append({
                "problem": cell["problem"], "space": cell["space"], "planner": planner,
                "runs": len(runs),
                "success_rate": float(solved.mean()) if len(runs) else None,
                "median_time_s": float(np.median(times)) if len(times) else None,
                "p90_time_s": float(np.percentile(times, 90)) if len(times) else None,
                "median_length": float(np.median(lengths)) if len(lengths) else None,
                "verify_runs": len(checks),
                "verify_solved": sum(v["solved"] for v in checks),
                "invalid_caught": sum(v["solved"] and not v["certified"] for v in checks),
                "verify_median_length_X": float(np.median(solved_lengths))
                if len(solved_lengths) else None,
            })
    return rows


def _cell_text(value) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.3g}" if abs(value) < 1000 else f"{value:.0f}"
    return str(value)


def markdown_table(rows: list[dict]) -> str:
    """The summary rows as a Markdown table (times in seconds)."""
    lines = ["| " + " | ".join(SUMMARY_COLUMNS) + " |",
             "|" + "|".join("---" for _ in SUMMARY_COLUMNS) + "|"]
    lines += ["| " + " | ".join(_cell_text(row[c]) for c in SUMMARY_COLUMNS) + " |"
              for row in rows]
    return "\n".join(lines) + "\n"


def _write_summary(out: Path, rows: list[dict]) -> tuple[Path, Path]:
    md, table = out / "summary.md", out / "summary.csv"
    with atomic_write(md) as handle:
        handle.write("# Planner benchmark\n\nTimes in seconds over all runs (median, 90th "
                     "percentile), read from benchmark.db; median_length is OMPL's simplified "
                     "solution length in the (X, q) state space over solved runs. The verify_* "
                     "columns come from separate re-verification runs (same settings): "
                     "invalid_caught counts exact solutions that failed certify_path, and "
                     "verify_median_length_X is the median Cartesian length of the solved paths "
                     "(certified or not).\n\n")
        handle.write(markdown_table(rows))
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=SUMMARY_COLUMNS, lineterminator="\n")
    writer.writeheader()
    writer.writerows({k: ("" if v is None else v) for k, v in row.items()} for row in rows)
    with atomic_write(table) as handle:
        handle.write(buffer.getvalue())
    return md, table


def _plot_times(out: Path, spaces, cells: list[dict], planners, runs_db: dict) -> list[Path]:
    from matplotlib.figure import Figure

    paths = []
    for space in spaces:
        row = [cell for cell in cells if cell["space"] == space]
        fig = Figure(figsize=(3.2 * len(row) + 1, 3.6), layout="constrained")
        axes = fig.subplots(1, len(row), squeeze=False)[0]
        for ax, cell in zip(axes, row):
            data = [[r[1] for r in runs_db.get((cell["cell"], cell["ompl_names"][p]), [])]
                    for p in planners]
            ax.boxplot([d if d else [np.nan] for d in data])
            ax.set_xticks(range(1, len(planners) + 1), list(planners))
            ax.set_title(cell["problem"], fontsize=9)
            ax.tick_params(axis="x", labelrotation=60, labelsize=7)
            ax.set_yscale("log")
        axes[0].set_ylabel("solve time (s)")
        fig.suptitle(f"solve time per planner, {space} space", fontsize=10)
        path = out / f"times_{space}.png"
        with atomic_write(path, "wb") as handle:
            fig.savefig(handle, format="png", dpi=110)
        paths.append(path)
    return paths


# ----------------------------------------------------------------------------------- benchmark
def _names(values, allowed, what: str) -> list[str]:
    if isinstance(values, str):
        values = [v.strip() for v in values.split(",") if v.strip()]
    values = list(values)
    bad = [v for v in values if v not in allowed]
    if bad or not values:
        raise InputError(f"unknown {what}(s) {', '.join(map(repr, bad)) or '(none given)'}; "
                         f"allowed: {', '.join(allowed)}")
    return list(dict.fromkeys(values))


def _positive(value, what: str, whole: bool):
    kinds = (int, np.integer) if whole else (int, float, np.integer, np.floating)
    if isinstance(value, bool) or not isinstance(value, kinds) or not np.isfinite(value) \
            or value <= 0:
        kind = "whole number" if whole else "number"
        raise InputError(f"{what} must be a positive {kind}; got {value!r}")
    return int(value) if whole else float(value)


def benchmark(robot, problems=None, planners=PLANNERS, spaces=SPACES, runs: int = 5,
              time: float = 1.0, out_dir="bench", jobs: int = 1, scheduler=None,
              seed: int = 1, max_mem: float = 4096.0) -> BenchResult:
    """Benchmark ``planners`` in every state space on every problem; returns a BenchResult.

    Parameters
    ----------
    robot:
        A robot, preset name or robot file; a problem's obstacles are added to it.
    problems:
        None (the shipped five-bar set), a JSON file path, or a list of problem dicts.
    planners, spaces:
        Names (a sequence or a comma-separated string).
    runs, time:
        OMPL benchmark runs per planner and cell, and the time limit of one run (seconds);
        as many re-verification runs again.
    out_dir:
        Receives ``<problem>_<space>.log``, ``benchmark.db``, ``summary.md``, ``summary.csv``
        and ``times_<space>.png``.
    jobs:
        Local worker processes (one fresh process per cell).
    scheduler:
        Address of a dask.distributed scheduler (or a Client's cluster): run the cells there.
    seed:
        OMPL seed, applied once in each cell's process before any setup (a local run gives every
        cell a fresh process; see ``cells[i]['fresh_seed']``). Runs end on a time limit, so
        results are seeded, not bit-reproducible.
    """
    from moveplan.planning.plan import planner_names
    from moveplan.robots import load_robot

    robot = load_robot(robot)
    planners = _names(planners, planner_names(), "planner")
    spaces = _names(spaces, SPACES, "space")
    runs = _positive(runs, "runs", True)
    time = _positive(time, "time", False)
    jobs = _positive(jobs, "jobs", True)
    seed = _positive(seed, "seed", True)
    max_mem = _positive(max_mem, "max_mem", False)
    problems = load_problems(problems, robot)
    robot_json = robot.to_json()
    for problem in problems:  # fail early, in the caller, on an unsolvable problem
        _choose_aspect(_problem_robot(robot_json, problem), problem)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    tasks = [{"cell": f"{problem['name']}_{space}", "robot": robot_json, "problem": problem,
              "space": space, "planners": planners, "runs": runs, "time": time,
              "max_mem": max_mem, "seed": seed}
             for problem in problems for space in spaces]
    cells = _run_local(tasks, jobs) if scheduler is None else _run_dask(tasks, scheduler)
    logs = []
    for cell in cells:
        path = out / f"{cell['cell']}.log"
        with atomic_write(path) as handle:
            handle.write(cell.pop("log_text"))
        logs.append(path)
    database = _build_database(out / "benchmark.db", logs)
    runs_db = _runs_from_database(database)
    rows = _summary(cells, planners, runs_db)
    md, table = _write_summary(out, rows)
    plots = _plot_times(out, spaces, cells, planners, runs_db)
    return BenchResult(out_dir=out, logs=logs, database=database, summary_md=md,
                       summary_csv=table, plots=plots, rows=rows, cells=cells)
