"""One benchmark cell, run in a worker process (local spawn pool or dask.distributed).

Every (problem, space) cell is one ``ompl.tools.Benchmark`` run in its own fresh process
(``solve()`` holds the GIL, and OMPL's RNG takes one seed per process, before any setup).
:func:`run_cell` is submitted by reference to spawned processes and dask workers, so it and
the pool initializer stay module-level here.
"""

from __future__ import annotations

import atexit
import os
import sys
import tempfile
import time as _time
from pathlib import Path

import numpy as np

from moveplan.angles import unwrap_near
from moveplan.errors import MoveplanError, PlanningError
from moveplan.planning.bench.problems import choose_aspect, problem_robot
from moveplan.planning.problem import PlanningProblem, ompl_seed, seed_ompl


def cell_problem(robot, amap, aspect, problem: dict, space: str, name: str = "",
                 sampler: str = "aspect") -> PlanningProblem:
    """The OMPL problem of one benchmark problem inside ``aspect``, without a planner
    (``sampler``: see :class:`~moveplan.planning.problem.PlanningProblem`)."""
    from moveplan.planning.validity import AspectValidity

    chart = amap.charts[aspect.chart]
    start, goal = np.array(problem["start"]), np.array(problem["goal"])
    qa, ok_a = robot.inverse(start[None], chart.working_mode)
    qb, ok_b = robot.inverse(goal[None], chart.working_mode)
    if not (ok_a[0] and ok_b[0]):
        raise PlanningError(f"problem {problem['name']!r}: start or goal unreachable in the "
                            "aspect's working mode")
    qb = unwrap_near(qb[0], qa[0], np.asarray(robot.joint_periodic, dtype=bool))
    return PlanningProblem(robot, chart.working_mode, AspectValidity(amap, aspect),
                           np.concatenate([start, qa[0]]), np.concatenate([goal, qb]),
                           space=space, name=name, sampler=sampler)


def verify(problem: PlanningProblem, chart, planners, runs: int, time_limit: float) -> list:
    """``runs`` extra solves per planner; each exact path is certified independently."""
    from moveplan.certify import certify_path

    robot = problem.robot
    setup = problem.setup
    records = []
    for name in planners:
        for _ in range(runs):
            setup.clear()
            problem.set_planner(name)
            solved, elapsed = problem.solve(time_limit)
            record = {"planner": name, "solved": False, "certified": False, "ompl_check": False,
                      "length": None, "time_s": elapsed}
            if solved:
                setup.simplifySolution(0.2 * float(time_limit))
                path = problem.solution_path()
                path.interpolate()
                record["ompl_check"] = bool(path.check())
                X = problem.path_array(path)[:, : robot.dof]
                cert = certify_path(robot, X, charts=[(chart.working_mode, chart.det_sign)])
                record.update(solved=True, certified=bool(cert.feasible),
                              length=float(np.linalg.norm(np.diff(X, axis=0), axis=1).sum()))
            records.append(record)
    return records


def run_cell(task: dict) -> dict:
    """Worker: one (problem, space) cell in a fresh process. Returns the log text and the
    re-verification records (OMPL objects never leave the process)."""
    from ompl import tools as ot

    # OMPL's RNG is seeded only in a process that has not seeded (or planned) yet: local cells
    # always get such a process; a dask worker running several cells continues its RNG stream
    fresh_seed = ompl_seed() is None
    seed_ompl(task["seed"])
    problem, space = task["problem"], task["space"]
    robot = problem_robot(task["robot"], problem)
    amap, aspect = choose_aspect(robot, problem)
    chart = amap.charts[aspect.chart]
    ompl_problem = cell_problem(robot, amap, aspect, problem, space, name=task["cell"],
                                sampler=task.get("sampler", "aspect"))
    bench = ot.Benchmark(ompl_problem.setup, task["cell"])
    ompl_names = {}  # the log names a planner by getName(), e.g. BITstar is "kBITstar"
    for name in task["planners"]:
        planner = ompl_problem.new_planner(name)
        ompl_names[name] = planner.getName()
        bench.addPlanner(planner)
    request = ot.Request(maxTime=float(task["time"]), maxMem=float(task["max_mem"]),
                         runCount=int(task["runs"]), displayProgress=False,
                         saveConsoleOutput=False)
    bench.benchmark(request)
    ompl_problem.check_callbacks()
    with tempfile.TemporaryDirectory() as scratch:
        log = Path(scratch) / f"{task['cell']}.log"
        bench.saveResultsToFile(str(log))
        text = log.read_text(encoding="utf-8")
    records = verify(ompl_problem, chart, task["planners"], task["runs"], task["time"])
    return {"cell": task["cell"], "problem": problem["name"], "space": space,
            "aspect": aspect.id, "working_mode": list(chart.working_mode),
            "det_sign": chart.det_sign, "sampler": task.get("sampler", "aspect"),
            "fresh_seed": fresh_seed, "ompl_names": ompl_names,
            "log_text": text, "verification": records}


def _quiet_exit() -> None:
    # nanobind reports "leaked instances" while the interpreter shuts down: noise, not a
    # result (see moveplan.cli.entry); a finished local worker skips that shutdown
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)


def _init_worker() -> None:
    atexit.register(_quiet_exit)


def run_local(tasks: list[dict], jobs: int) -> list[dict]:
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    # one fresh process per cell: OMPL's RNG can be seeded only before the first setup
    from concurrent.futures.process import BrokenProcessPool

    with ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn"),
                             max_tasks_per_child=1, initializer=_init_worker) as pool:
        try:
            return list(pool.map(run_cell, tasks))
        except BrokenProcessPool as error:  # a crash inside OMPL kills the worker outright
            raise PlanningError(f"a benchmark worker process died ({error}); rerun one cell "
                                "with jobs=1 to find the planner/space pair") from None


def run_dask(tasks: list[dict], address) -> list[dict]:
    try:
        from dask.distributed import Client
    except ImportError:
        raise MoveplanError("scheduler= needs dask.distributed, which is not installed: "
                            "pip install 'moveplan[distributed]'") from None
    with Client(address) as client:
        futures = [client.submit(run_cell, task, pure=False, key=f"moveplan-bench-{task['cell']}"
                                 f"-{os.getpid()}-{_time.time_ns()}") for task in tasks]
        return client.gather(futures)
