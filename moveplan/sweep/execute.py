"""Run many independent tasks on local processes or a dask.distributed cluster, one code path.

:func:`executor` gives a ``concurrent.futures.Executor``: in this process (``jobs=1``), a
:class:`moveplan.core.processes.WorkerPool` of spawned processes (``jobs > 1``; each worker imports
moveplan afresh, nothing is forked; Ctrl-C reaches only this process, which then terminates and
joins the workers at once), or a dask.distributed ``Client``'s executor
(``scheduler=ADDRESS``). :func:`stream` submits the
tasks through it a window at a time and yields each result as it completes, so neither the
tasks nor the results are ever all in memory, and an interrupted consumer cancels what is not
yet running.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from contextlib import contextmanager
from typing import NamedTuple

from moveplan.core.checks import check_whole
from moveplan.errors import InputError, MoveplanError

__all__ = ["Pool", "executor", "stream"]


class Pool(NamedTuple):
    """An executor, its number of workers, and how many tasks to keep submitted."""

    executor: Executor
    workers: int
    window: int


class _InlineExecutor(Executor):
    """Runs each task at submission, in this process (one worker, no start-up cost)."""

    def submit(self, fn, /, *args, **kwargs) -> Future:
        future: Future = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except Exception as error:
            future.set_exception(error)
        return future


def check_workers(jobs, scheduler) -> int:
    """``jobs`` as an int; InputError unless it is a whole number >= 1, and 1 when a
    ``scheduler`` is given (the workers are then the cluster's)."""
    jobs = check_whole(jobs, "jobs", 1)
    if scheduler is not None and jobs != 1:
        raise InputError("give jobs (local processes) or a scheduler (dask), not both")
    return jobs


@contextmanager
def executor(jobs: int = 1, scheduler=None) -> Iterator[Pool]:
    """A :class:`Pool` of ``jobs`` local processes or of a dask ``scheduler`` (an address such
    as ``tcp://host:8786``, or a ``distributed.Client``, which is left open).

    Two tasks per worker stay submitted, so a worker never waits for the next one; in this
    process (``jobs=1``) one, so nothing is computed before it is asked for.
    """
    jobs = check_workers(jobs, scheduler)
    if scheduler is not None:
        with _dask(scheduler) as pool:
            yield pool
        return
    if jobs == 1:
        yield Pool(_InlineExecutor(), 1, 1)
        return
    from moveplan.core.processes import WorkerPool

    with WorkerPool(jobs) as pool:  # an exception (Ctrl-C) terminates the workers at once
        yield Pool(pool, jobs, 2 * jobs)


@contextmanager
def _dask(scheduler):
    try:
        from dask.distributed import Client
    except ImportError:
        raise MoveplanError("a dask scheduler needs dask.distributed, which is not installed: "
                            "pip install 'moveplan[distributed]'") from None
    own = not isinstance(scheduler, Client)
    if own:
        try:
            client = Client(scheduler, timeout="20s")
        except (OSError, TimeoutError, ValueError) as error:
            raise InputError(f"cannot reach the dask scheduler at {scheduler!r}: "
                             f"{error}") from None
    else:
        client = scheduler
    try:
        workers = max(1, sum(client.nthreads().values()))
        yield Pool(client.get_executor(pure=False), workers, 2 * workers)
    finally:
        if own:
            client.close()


def stream(pool: Executor, function: Callable, tasks: Iterable, window: int) -> Iterator:
    """Yield ``function(task)`` for every task, in the order they complete, keeping at most
    ``window`` tasks submitted at once; a task's exception is raised here."""
    pending: set[Future] = set()
    source = iter(tasks)

    def fill() -> None:
        for task in itertools.islice(source, max(0, window - len(pending))):
            pending.add(pool.submit(function, task))

    try:
        fill()
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for future in done:
                pending.discard(future)
                yield future.result()
            fill()
    finally:
        for future in pending:  # an interrupted consumer: drop what has not started
            future.cancel()
