"""Benchmark OMPL planners on free-aspect problems: OMPL logs, a Planner Arena database, a table.

Every (problem, space) cell is one ``ompl.tools.Benchmark`` run in a worker process (``solve()``
holds the GIL), seeded for itself before it builds anything. The cell's log is OMPL's benchmark
log format; all logs are then loaded into the sqlite database that Planner Arena reads, with
``ompl.tools.readBenchmarkLog``. The summary table is read back from that database: there is no
second format.

OMPL's benchmark does not keep the paths it finds, so each cell also re-runs every planner
``runs`` more times in the same process and certifies each returned path with
:func:`moveplan.certify.certify_path` in the problem's chart. A path the planner reports as an
exact solution but which fails certification is counted as an "invalid path caught". These
re-verification runs are separate runs with the same settings, not the benchmarked runs
themselves; they estimate how often a planner/space pair returns a path that would be wrong.

The work is split along its seams: :mod:`.problems` (problem sets), :mod:`.worker` (one cell in
a worker process) and :mod:`.report` (database, summary, plots); this module validates the
options, runs the cells and assembles the :class:`BenchResult`.
"""

from __future__ import annotations

import textwrap
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from moveplan.core.checks import check_flag, check_path, shown
from moveplan.core.files import atomic_write, check_output_set, output_set
from moveplan.core.progress import progress_bar
from moveplan.errors import InputError, MoveplanError
from moveplan.planning.bench.problems import choose_aspect, load_problems, problem_robot
from moveplan.planning.bench.report import (
    VERIFY_NOTE,
    build_database,
    markdown_table,
    plot_times,
    runs_from_database,
    summary_rows,
    write_summary,
)
from moveplan.planning.bench.worker import connect, run_dask, run_local
from moveplan.planning.space import SPACES

__all__ = ["PLANNERS", "BenchResult", "benchmark", "load_problems"]

PLANNERS = ("RRT", "RRTConnect", "PRM", "KPIECE1", "BKPIECE1", "BITstar", "RRTstar")


@dataclass
class BenchResult:
    """The answer of :func:`benchmark`.

    ``rows`` holds one dict per (problem, space, planner) with the keys of ``SUMMARY_COLUMNS``;
    ``cells`` one dict per (problem, space) with the aspect planned in, ``seed`` (the seed
    OMPL's RNG was set to just before the cell ran) and the re-verification records;
    ``robot_sha256`` the fingerprint of the robot benchmarked (before each problem's obstacles
    are added), also in ``out_dir``'s manifest, ``summary.md`` and figures.
    """

    out_dir: Path
    logs: list[Path]
    database: Path
    summary_md: Path
    summary_csv: Path
    plots: list[Path]
    rows: list[dict]
    cells: list[dict] = field(default_factory=list)
    consoles: list[Path] = field(default_factory=list)
    robot_sha256: str | None = None

    @property
    def files(self) -> list[Path]:
        """Every file of the set in ``out_dir``, its ``manifest.json`` last."""
        from moveplan.core.files import MANIFEST

        return [*self.logs, *self.consoles, self.database, self.summary_md, self.summary_csv,
                *self.plots, self.out_dir / MANIFEST]

    def table(self) -> str:
        """The summary as a Markdown table."""
        return markdown_table(self.rows)

    def summary(self) -> str:
        """The summary table, what its verify_* columns count, then where the files went."""
        return (f"{self.table()}\n{textwrap.fill(VERIFY_NOTE, 100)}\n\nwrote "
                f"{len(self.files)} files to {self.out_dir} (Planner Arena database: "
                f"{self.database})")

    def __str__(self) -> str:
        return self.summary()

    def to_json(self) -> dict:
        return {"out_dir": str(self.out_dir), "robot_sha256": self.robot_sha256,
                "files": [str(p) for p in self.files], "summary": self.rows,
                "cells": self.cells}


# ----------------------------------------------------------------------------------- benchmark
def _names(values, allowed, what: str) -> list[str]:
    if isinstance(values, str):
        values = [v.strip() for v in values.split(",") if v.strip()]
    if isinstance(values, (bytes, dict)) or not hasattr(values, "__iter__"):
        raise InputError(f"{what}s must be names, a sequence or a comma-separated text; got "
                         f"{shown(values)}; allowed: {', '.join(allowed)}")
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
              seed: int = 1, max_mem: float = 4096.0, sampler: str = "aspect",
              progress: bool = False) -> BenchResult:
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
        Receives ``<problem>_<space>.log`` (and ``.console``: OMPL's own messages during the
        cell), ``benchmark.db``, ``summary.md``, ``summary.csv``, ``times_<space>.png`` and
        ``manifest.json``, as one set that replaces the directory whole
        (:func:`moveplan.core.files.output_set`): it must be new, empty or written by moveplan
        (InputError before any cell runs otherwise).
    jobs:
        Local worker processes (reused across cells).
    scheduler:
        Address of a dask.distributed scheduler, a ``Client`` or a cluster: run the cells
        there. An address that does not answer within ``worker.SCHEDULER_TIMEOUT`` (10 s) is
        an InputError, raised before any cell runs.
    seed:
        OMPL seed (1 to 2^32 - 1), applied at the start of every cell, before its setup. Runs
        end on a time limit, so results are seeded, not bit-reproducible.
    sampler:
        ``"aspect"`` (default: valid states drawn from the aspect's leaves, KPIECE's grid over
        X) or ``"uniform"`` (OMPL's own), see :class:`~moveplan.planning.PlanningProblem`.
    progress:
        Show cells done / total, with an estimate of the time left, on stderr (in a terminal
        only).
    """
    import contextlib

    from moveplan.planning.problem import check_sampler, check_seed, check_time, planner_names
    from moveplan.robots import fingerprint, load_robot

    robot = load_robot(robot)
    out_dir = check_path(out_dir, "out_dir")
    progress = check_flag(progress, "progress")
    planners = _names(planners, planner_names(), "planner")
    spaces = _names(spaces, SPACES, "space")
    runs = _positive(runs, "runs", True)
    time = check_time(time)
    jobs = _positive(jobs, "jobs", True)
    seed = check_seed(seed)
    max_mem = _positive(max_mem, "max_mem", False)
    try:
        sampler = check_sampler(sampler)
    except MoveplanError as error:
        raise InputError(str(error)) from None
    problems = load_problems(problems, robot)
    out = Path(out_dir)
    check_output_set(out)  # before any map or cell; the files are written as one set
    with contextlib.ExitStack() as stack:
        client = None
        if scheduler is not None:  # an unreachable scheduler fails before any work
            client = connect(scheduler)
            if client is not scheduler:
                stack.enter_context(client)
        robot_json = robot.to_json()
        for problem in problems:  # fail early, in the caller, on an unsolvable problem
            choose_aspect(problem_robot(robot_json, problem), problem)
        tasks = [{"cell": f"{problem['name']}_{space}", "robot": robot_json, "problem": problem,
                  "space": space, "planners": planners, "runs": runs, "time": time,
                  "max_mem": max_mem, "seed": seed, "sampler": sampler}
                 for problem in problems for space in spaces]
        bar = progress_bar(progress, desc="bench", unit="cells", total=len(tasks), leave=True)
        done = None if bar is None else bar.update
        try:
            cells = (run_local(tasks, jobs, done) if client is None
                     else run_dask(tasks, client, done))
        finally:
            if bar is not None:
                bar.close()
    sha256 = fingerprint(robot)
    with output_set(out, command="bench", robot=robot_json,
                    robot_sha256=sha256) as building:  # swapped in whole at the end
        logs, consoles = [], []
        for cell in cells:
            path = building / f"{cell['cell']}.log"
            with atomic_write(path) as handle:
                handle.write(cell.pop("log_text"))
            logs.append(path)
            path = building / f"{cell['cell']}.console"  # OMPL's own messages, not stderr
            with atomic_write(path) as handle:
                handle.write(cell.pop("console_text"))
            consoles.append(path)
        database = build_database(building / "benchmark.db", logs)
        runs_db = runs_from_database(database)
        rows = summary_rows(cells, planners, runs_db)
        md, table = write_summary(building, rows, robot, sha256)
        plots = plot_times(building, spaces, cells, planners, runs_db, robot)

    def final(path: Path) -> Path:
        return out / path.name

    return BenchResult(out_dir=out, logs=[final(p) for p in logs], database=final(database),
                       summary_md=final(md), summary_csv=final(table),
                       plots=[final(p) for p in plots], rows=rows, cells=cells,
                       consoles=[final(p) for p in consoles], robot_sha256=sha256)
