"""Worker processes that never outlive the program, and Ctrl-C held back over a critical step.

:class:`WorkerPool` is the ``concurrent.futures.Executor`` of the sweep and the benchmark
(``jobs > 1``; the benchmark uses it for ``jobs=1`` too, to keep OMPL out of the main process).
What it guarantees, and how:

- **Ctrl-C reaches the main process only.** Workers are spawned with SIGINT blocked (a child
  inherits the signal mask of the thread that starts it; multiprocessing's resource tracker,
  which unblocks it when it launches, is started first), then ignore SIGINT and leave the
  terminal's process group (each is the leader of its own group) before they unblock it. A
  terminal's Ctrl-C, sent to the whole foreground group, therefore never raises a
  KeyboardInterrupt (and its traceback) in a worker, however early it comes.
- **An interrupted or failed program ends at once, with no process left.** Leaving the pool
  with an exception (``with WorkerPool(...)`` or :meth:`WorkerPool.terminate`) sends SIGTERM to
  each worker's process group, waits for them (SIGKILL after :data:`GRACE` seconds) and joins
  them; nothing waits for a task to finish. A normal exit sends each worker a stop message and
  joins it.
- **Killing the main process kills its workers.** On Linux each worker asks the kernel for
  SIGKILL when the thread that started it dies (``prctl(PR_SET_PDEATHSIG)``); everywhere, a
  worker whose task pipe reaches end-of-file (its parent is gone) stops.
- **Tasks go to idle workers over one pipe each** (no queue shared by several processes whose
  locks a dying worker could keep); a worker that dies fails its task and every queued one
  with ``BrokenProcessPool``, as ``ProcessPoolExecutor`` does.
- **What a worker leaves behind goes with the pool**: its temporary files (``tempfile``) are
  made in the pool's own temporary directory, which is removed once the workers are joined
  (one left by a main process killed outright is removed by the next pool).
- **A worker's stderr (and stdout, which is this process's answer) is kept until the pool
  closes**, then written to this process's stderr (so it cannot tear a progress bar or a JSON
  document). With ``drop_exit_reports=True`` the report that nanobind prints when a worker's
  interpreter exits with OMPL objects still alive is left out: OMPL's BIT* keeps every sample
  of every ``getPlannerData`` call (which ``ompl.tools.Benchmark`` makes after each run) in a
  C++ function-local static "as long as the program lives", and through them the space
  information, the state space and every Python callback they hold; C++ statics are destroyed
  after Python's finalization, where nanobind counts live objects, so nothing in Python can
  release them first (tests/test_process.py keeps a canary of it).

:func:`deferred_interrupt` holds SIGINT back over a short step that must not be cut in two
(starting workers, swapping a directory into place) and raises the KeyboardInterrupt after it.
"""

from __future__ import annotations

import collections
import contextlib
import os
import shutil
import signal
import sys
import tempfile
import threading
from collections.abc import Iterator
from concurrent.futures import Executor, Future
from concurrent.futures.process import BrokenProcessPool
from multiprocessing.reduction import ForkingPickler
from pathlib import Path

from moveplan.core.checks import check_whole

__all__ = ["GRACE", "WorkerPool", "deferred_interrupt"]

#: seconds a terminated worker is given to die of SIGTERM before it gets SIGKILL
GRACE = 5.0
_STOP = b""  # the message that asks a worker to return


@contextlib.contextmanager
def deferred_interrupt() -> Iterator[None]:
    """Hold Ctrl-C back while the block runs, then act on it (KeyboardInterrupt) after.

    In the main thread SIGINT is blocked for the block's thread (processes started in the block
    inherit it blocked) and a SIGINT delivered to any other thread is only recorded; elsewhere
    (signals reach only the main thread's handlers) the block just runs.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    previous = signal.getsignal(signal.SIGINT)
    signal.signal(signal.SIGINT, lambda signum, frame: caught.append(signum))
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)  # a pending SIGINT is recorded now
        signal.signal(signal.SIGINT, previous if previous is not None else signal.SIG_DFL)
        if caught:
            if callable(previous):
                previous(signal.SIGINT, None)  # Python's default handler raises
            elif previous in (signal.SIG_DFL, None):
                signal.raise_signal(signal.SIGINT)


# ------------------------------------------------------------------------------- worker side
def _die_with_parent(parent: int) -> bool:
    """Ask for SIGKILL when the parent dies (Linux); False when it is already gone."""
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):  # no prctl: the task pipe's end-of-file remains
            pass
    return os.getppid() == parent


def _portable(error: BaseException) -> BaseException:
    """``error`` when it pickles, else a RuntimeError that names it."""
    try:
        ForkingPickler.dumps(error)
        return error
    except Exception:
        return RuntimeError(f"{type(error).__name__}: {error}")


def _worker_main(connection, log: str, parent: int) -> None:
    """A worker: run the tasks that arrive on ``connection`` until told to stop."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # first: a SIGINT held pending is dropped
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    with contextlib.suppress(OSError):
        os.setpgid(0, 0)  # out of the terminal's foreground group
    if not _die_with_parent(parent):
        return
    descriptor = os.open(log, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o600)
    os.dup2(descriptor, 2)
    os.dup2(descriptor, 1)  # this process's stdout is its answer (``--json -``): never a task's
    os.close(descriptor)
    # temporary files of the tasks go where the pool removes them: a terminated worker
    # cleans up nothing itself
    scratch = Path(log).parent / f"{Path(log).stem}.tmp"
    scratch.mkdir(exist_ok=True)
    tempfile.tempdir = str(scratch)
    import pickle

    while True:
        try:
            message = connection.recv_bytes()
        except (EOFError, OSError):  # the parent is gone
            return
        if message == _STOP:
            return
        try:
            function, args, kwargs = pickle.loads(message)
            outcome = (True, function(*args, **kwargs))
        except BaseException as error:  # sent back whole; the worker goes on
            outcome = (False, _portable(error))
        try:
            reply = ForkingPickler.dumps(outcome)
        except Exception as error:
            reply = ForkingPickler.dumps((False, RuntimeError(
                f"the task's result could not be sent back: {type(error).__name__}: {error}")))
        try:
            connection.send_bytes(reply)
        except OSError:
            return


# ------------------------------------------------------------------------------- main side
class _Worker:
    def __init__(self, process, connection, log: Path) -> None:
        self.process = process
        self.connection = connection
        self.log = log
        self.task: Future | None = None
        self.alive = True


def drop_exit_report(text: str) -> str:
    """``text`` without the blocks nanobind prints at interpreter exit about objects that are
    still alive ("nanobind: leaked ...", its " - " lines and its closing advice)."""
    kept, inside = [], False
    for line in text.splitlines(keepends=True):
        if line.startswith("nanobind: "):
            inside = True
        elif inside and line.startswith(" - "):
            pass
        elif inside and line.startswith("See https://nanobind"):
            inside = False  # the report's last line
        else:
            inside = False
            kept.append(line)
    return "".join(kept)


class WorkerPool(Executor):
    """``workers`` spawned worker processes (see the module docstring for what it guarantees).

    ``submit`` pickles the task at once (an unpicklable task raises there). Use it as a context
    manager: a normal exit waits for the tasks and stops the workers; an exception terminates
    them. Use the pool from the thread that made it (on Linux its workers die with that
    thread).
    """

    def __init__(self, workers: int, drop_exit_reports: bool = False) -> None:
        import multiprocessing

        workers = check_whole(workers, "workers", 1)
        context = multiprocessing.get_context("spawn")
        self._lock = threading.Lock()
        self._queue: collections.deque = collections.deque()
        self._workers: list[_Worker] = []
        self._broken: str | None = None
        self._closed = False
        self._finished = False  # the workers are joined and the pool cleaned up
        self._drop = drop_exit_reports
        _remove_stale_pools()
        self._logs = Path(tempfile.mkdtemp(prefix=f"moveplan-workers-{os.getpid()}-"))
        self._wake_read, self._wake_write = context.Pipe(duplex=False)
        self._collector: threading.Thread | None = None
        started = False
        try:
            with deferred_interrupt():
                for number in range(workers):
                    mine, theirs = context.Pipe()
                    log = self._logs / f"worker-{number}.stderr"
                    process = context.Process(target=_worker_main,
                                              args=(theirs, str(log), os.getpid()),
                                              name=f"moveplan-worker-{number}", daemon=True)
                    _start_with_sigint_blocked(process)
                    theirs.close()
                    self._workers.append(_Worker(process, mine, log))
            self._collector = threading.Thread(target=self._collect, name="moveplan-pool",
                                               daemon=True)
            self._collector.start()
            started = True
        finally:
            if not started:  # (an error or Ctrl-C, which goes on up): no worker is left behind
                self.terminate()

    # ----------------------------------------------------------------------- submitting
    def submit(self, fn, /, *args, **kwargs) -> Future:
        payload = ForkingPickler.dumps((fn, args, kwargs))
        future: Future = Future()
        with self._lock:
            if self._broken is not None:
                raise BrokenProcessPool(self._broken)
            if self._closed:
                raise RuntimeError("cannot submit a task to a pool that was shut down")
            self._queue.append((future, payload))
            self._dispatch()
        return future

    def _dispatch(self) -> None:
        """Give queued tasks to idle workers (the lock is held)."""
        for worker in self._workers:
            while worker.alive and worker.task is None and self._queue:
                future, payload = self._queue.popleft()
                if not future.set_running_or_notify_cancel():
                    continue  # cancelled while it waited
                worker.task = future
                try:
                    worker.connection.send_bytes(payload)
                except OSError:  # it died: the collector sees its sentinel and fails the task
                    pass

    # ----------------------------------------------------------------------- collecting
    def _collect(self) -> None:
        from multiprocessing.connection import wait

        while True:
            with self._lock:
                alive = [w for w in self._workers if w.alive]
            if not alive:
                return
            ready = set(wait([self._wake_read] + [w.connection for w in alive]
                             + [w.process.sentinel for w in alive]))
            if self._wake_read in ready:
                return  # terminate() or shutdown() takes over
            for worker in alive:
                if worker.connection in ready:
                    self._receive(worker)
                elif worker.process.sentinel in ready:
                    self._lost(worker)

    def _receive(self, worker: _Worker) -> None:
        try:
            ok, value = ForkingPickler.loads(worker.connection.recv_bytes())
        except (EOFError, OSError):
            self._lost(worker)
            return
        except Exception as error:  # a result that cannot be unpickled here
            ok, value = False, error
        with self._lock:
            future, worker.task = worker.task, None
            self._dispatch()
        if future is not None:
            if ok:
                future.set_result(value)
            else:
                future.set_exception(value)

    def _lost(self, worker: _Worker) -> None:
        """A worker died without answering: its task and every queued task fail."""
        worker.process.join()
        with self._lock:
            worker.alive = False
            if self._closed:
                return
            self._broken = (f"a worker process died (exit code {worker.process.exitcode}) while "
                            "running a task")
            failed = [worker.task] if worker.task is not None else []
            worker.task = None
            failed += [future for future, _ in self._queue
                       if future.set_running_or_notify_cancel()]
            self._queue.clear()
        for future in failed:
            future.set_exception(BrokenProcessPool(self._broken))

    # ----------------------------------------------------------------------- ending
    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        """Stop taking tasks; with ``wait``, let the submitted ones finish and stop the
        workers (``cancel_futures`` drops the queued ones first)."""
        from concurrent.futures import wait as wait_for

        if self._finished:
            return
        with self._lock:
            self._closed = True
            if cancel_futures:
                for future, _ in self._queue:
                    future.cancel()
                self._queue.clear()
            outstanding = [f for f, _ in self._queue] + [w.task for w in self._workers
                                                          if w.task is not None]
        if not wait:
            return
        waited = False
        try:
            wait_for(outstanding)
            waited = True
        finally:
            if not waited:  # (Ctrl-C while waiting, which goes on up): the workers stop at once
                self.terminate()
        with deferred_interrupt():
            for worker in self._workers:
                with contextlib.suppress(OSError):
                    worker.connection.send_bytes(_STOP)
            self._wake()
            for worker in self._workers:
                worker.process.join(GRACE)
            self._finish()

    def terminate(self) -> None:
        """End every worker now (SIGTERM to its process group, SIGKILL after GRACE seconds)
        and join it; tasks not done fail with BrokenProcessPool."""
        if self._finished:
            return
        with deferred_interrupt():
            with self._lock:
                self._closed = True
                abandoned = [f for f, _ in self._queue] + [w.task for w in self._workers
                                                            if w.task is not None]
                self._queue.clear()
                for worker in self._workers:
                    worker.task = None
            for future in abandoned:
                if not future.cancel() and not future.done():
                    future.set_exception(BrokenProcessPool("the pool was terminated"))
            for worker in self._workers:
                _signal(worker.process, signal.SIGTERM)
            self._wake()
            self._finish()

    def _wake(self) -> None:
        with contextlib.suppress(OSError):
            self._wake_write.send_bytes(b"!")
        if self._collector is not None and self._collector is not threading.current_thread():
            self._collector.join()

    def _finish(self) -> None:
        """Join every worker (killing the ones still alive), pass their stderr on, clean up."""
        self._finished = True
        for worker in self._workers:
            worker.process.join(GRACE)
            if worker.process.exitcode is None:
                _signal(worker.process, signal.SIGKILL)
                worker.process.join()
            worker.alive = False
            worker.connection.close()
        text = ""
        for worker in self._workers:
            with contextlib.suppress(OSError):
                text += worker.log.read_text(encoding="utf-8", errors="replace")
        if self._drop:
            text = drop_exit_report(text)
        if text:
            with contextlib.suppress(OSError, ValueError):
                sys.stderr.write(text)
                sys.stderr.flush()
        shutil.rmtree(self._logs, ignore_errors=True)
        self._wake_read.close()
        self._wake_write.close()

    def __exit__(self, kind, value, traceback) -> bool:
        if kind is None:
            self.shutdown(wait=True)
        else:
            self.terminate()
        return False


def _remove_stale_pools() -> None:
    """Remove the pool directories that processes no longer running left in the temporary
    directory (a main process killed by SIGKILL cleans up nothing)."""
    import re

    scratch = Path(tempfile.gettempdir())
    pattern = re.compile(r"^moveplan-workers-(\d+)-")
    try:
        entries = os.listdir(scratch)
    except OSError:
        return
    for entry in entries:
        match = pattern.match(entry)
        if match is None:
            continue
        try:
            os.kill(int(match.group(1)), 0)
        except ProcessLookupError:
            shutil.rmtree(scratch / entry, ignore_errors=True)
        except OSError:  # alive, someone else's
            pass


def _start_with_sigint_blocked(process) -> None:
    """Start ``process`` with SIGINT blocked in it from its first instruction.

    The child inherits this thread's signal mask. multiprocessing's resource tracker, which a
    spawned process needs, unblocks SIGINT in the calling thread after it launches itself: it
    is started (or found running) first, so that the mask is not undone on the way.
    """
    from multiprocessing import resource_tracker

    resource_tracker.ensure_running()
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        process.start()
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)


def _signal(process, number: int) -> None:
    """Send ``number`` to a worker's process group (it leads one) and to the worker itself
    (in case it had not yet left its parent's group)."""
    if process.pid is None:
        return
    with contextlib.suppress(ProcessLookupError, PermissionError):
        if os.getpgid(process.pid) == process.pid:
            os.killpg(process.pid, number)
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.kill(process.pid, number)
