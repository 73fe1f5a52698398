"""One benchmark cell, run in a worker process (local spawn pool or dask.distributed).

Every (problem, space) cell is one ``ompl.tools.Benchmark`` run in a worker process
(``solve()`` holds the GIL, so parallel cells need processes). A worker may run several cells:
each cell reseeds OMPL's RNG before it builds anything, which OMPL honours at any time, so a
cell's runs do not depend on what ran before it in the same process. :func:`run_cell` is
submitted by reference to spawned processes and dask workers, so it stays module-level here.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
import time as _time
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np

from moveplan.core.angles import unwrap_near
from moveplan.errors import InputError, MoveplanError, PlanningError
from moveplan.planning.bench.problems import choose_aspect, problem_robot
from moveplan.planning.problem import PlanningProblem, seed_ompl
from moveplan.planning.space import ompl_modules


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


@contextlib.contextmanager
def ompl_console(path: Path) -> Iterator[None]:
    """Send OMPL's own messages (such as "Constraint Jacobian deviates from numerical
    approximation") to the file ``path`` while the block runs, instead of the process's stderr,
    at the level :func:`ompl_modules` sets; the previous handler comes back afterwards."""
    _, _, ou = ompl_modules()
    handler = ou.OutputHandlerFile(str(path))
    ou.useOutputHandler(handler)
    try:
        yield
    finally:
        ou.restorePreviousOutputHandler()
        del handler  # closes the file


def run_cell(task: dict) -> dict:
    """Worker: one (problem, space) cell, seeded for itself. Returns the log text, OMPL's
    console messages and the re-verification records (OMPL objects never leave the
    process)."""
    with tempfile.TemporaryDirectory() as scratch:
        console = Path(scratch) / f"{task['cell']}.console"
        with ompl_console(console):
            cell = _run_cell(task, Path(scratch))
        cell["console_text"] = console.read_text(encoding="utf-8", errors="replace")
    return cell


def _run_cell(task: dict, scratch: Path) -> dict:
    from ompl import tools as ot

    seed_ompl(task["seed"])  # before anything of the cell draws from OMPL's RNG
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
    log = scratch / f"{task['cell']}.log"
    bench.saveResultsToFile(str(log))
    text = log.read_text(encoding="utf-8")
    records = verify(ompl_problem, chart, task["planners"], task["runs"], task["time"])
    return {"cell": task["cell"], "problem": problem["name"], "space": space,
            "aspect": aspect.id, "working_mode": list(chart.working_mode),
            "det_sign": chart.det_sign, "sampler": task.get("sampler", "aspect"),
            "seed": task["seed"], "ompl_names": ompl_names,
            "log_text": text, "verification": records}


#: seconds to wait for a dask scheduler to answer
SCHEDULER_TIMEOUT = 10.0


def run_local(tasks: list[dict], jobs: int,
              done: Callable[[int], object] | None = None) -> list[dict]:
    """Run the cells in ``jobs`` spawned worker processes (reused: every cell reseeds); the
    cells come back in the order of ``tasks``, ``done(1)`` is called as each one ends.

    The workers are a :class:`moveplan.core.processes.WorkerPool`: Ctrl-C reaches only this
    process, which terminates and joins them at once; the report nanobind prints when a
    worker exits with the objects OMPL's BIT* keeps for the life of the process (see that
    module) is left out of stderr, whatever else a worker writes there is passed on.
    """
    from concurrent.futures import as_completed
    from concurrent.futures.process import BrokenProcessPool

    from moveplan.core.processes import WorkerPool

    with WorkerPool(min(jobs, len(tasks)) or 1, drop_exit_reports=True) as pool:
        try:
            futures = [pool.submit(run_cell, task) for task in tasks]
            for future in as_completed(futures):
                future.result()  # a failed cell fails the benchmark at once
                if done is not None:
                    done(1)
            return [future.result() for future in futures]
        except BrokenProcessPool as error:  # a crash inside OMPL kills the worker outright
            raise PlanningError(f"a benchmark worker process died ({error}); rerun one cell "
                                "with jobs=1 to find the planner/space pair") from None


def connect(address, timeout: float | None = None):
    """A dask.distributed Client for ``address`` (or ``address`` itself when it is a Client).

    Raises MoveplanError when dask.distributed is missing, InputError when the address is
    malformed or no scheduler answers within ``timeout`` seconds (default
    :data:`SCHEDULER_TIMEOUT`).
    """
    timeout = SCHEDULER_TIMEOUT if timeout is None else float(timeout)
    try:
        from dask.distributed import Client
    except ImportError:
        raise MoveplanError("scheduler= needs dask.distributed, which is not installed: "
                            "pip install 'moveplan[distributed]'") from None
    if isinstance(address, Client):
        return address
    address = getattr(address, "scheduler_address", address)  # a cluster object
    if not isinstance(address, str) or not address.strip():
        raise InputError(f"scheduler must be an address such as tcp://host:8786; got "
                         f"{address!r}")
    try:
        return Client(address, timeout=timeout)
    except (OSError, TimeoutError, ValueError) as error:
        raise InputError(f"cannot reach the dask scheduler at {address!r} within {timeout:g} "
                         f"s: {error}") from None


def run_dask(tasks: list[dict], client,
             done: Callable[[int], object] | None = None) -> list[dict]:
    """Run the cells on a dask.distributed cluster through ``client`` (in the order of
    ``tasks``; ``done(1)`` as each one ends)."""
    from dask.distributed import as_completed

    futures = [client.submit(run_cell, task, pure=False, key=f"moveplan-bench-{task['cell']}"
                             f"-{os.getpid()}-{_time.time_ns()}") for task in tasks]
    for future in as_completed(futures):
        future.result()
        if done is not None:
            done(1)
    return client.gather(futures)
