"""The worker pool of the sweep and the benchmark (moveplan.core.processes): results, failures,
signals, process groups, stderr, and holding Ctrl-C back over a critical step.

Tasks are functions of the standard library (a spawned worker imports them by name)."""

from __future__ import annotations

import operator
import os
import pickle
import signal
import sys
import threading
import time
from concurrent.futures import as_completed
from concurrent.futures.process import BrokenProcessPool

import pytest

from moveplan.core.processes import WorkerPool, deferred_interrupt, drop_exit_report
from moveplan.errors import RobotDefinitionError
from moveplan.robots import load_robot

NANOBIND_REPORT = ('nanobind: leaked 2 instances!\n'
                   ' - leaked instance 0x7f of type "ompl._ompl.base.SpaceInformation"\n'
                   ' - ... skipped remainder\n'
                   'nanobind: leaked 1 types!\n'
                   ' - leaked type "ompl._ompl.base.StateSpace"\n'
                   'nanobind: this is likely caused by a reference counting issue in the '
                   'binding code.\n'
                   'See https://nanobind.readthedocs.io/en/latest/refleaks.html\n')


def _status(pid: int) -> dict[str, str]:
    with open(f"/proc/{pid}/status", encoding="ascii") as handle:
        return dict(line.rstrip("\n").split(":\t", 1) for line in handle if ":\t" in line)


def _alive(pid: int) -> bool:
    try:
        return _status(pid)["State"][0] not in "ZX"
    except (OSError, KeyError):
        return False


@pytest.fixture(autouse=True)
def private_tmp(tmp_path, monkeypatch):
    """Each test's pool keeps its workers' stderr under its own temporary directory."""
    import tempfile

    scratch = tmp_path / "tmp"
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))
    yield scratch
    assert list(scratch.iterdir()) == []  # no temporary directory is left behind


def test_results_and_exceptions_come_back_in_their_futures():
    with WorkerPool(2) as pool:
        futures = [pool.submit(pow, 2, k) for k in range(8)]
        assert [f.result(timeout=60) for f in futures] == [2**k for k in range(8)]
        with pytest.raises(ZeroDivisionError):
            pool.submit(operator.truediv, 1, 0).result(timeout=60)
        with pytest.raises(RobotDefinitionError, match="no-such-robot"):  # its own type
            pool.submit(load_robot, "no-such-robot").result(timeout=60)
    with pytest.raises(RuntimeError, match="shut down"):
        pool.submit(pow, 2, 2)


def test_a_task_that_cannot_be_pickled_fails_at_submission_and_a_result_in_its_future():
    with WorkerPool(1) as pool:
        with pytest.raises((pickle.PicklingError, AttributeError, TypeError)):
            pool.submit(lambda: 1)
        with pytest.raises(RuntimeError, match="could not be sent back"):
            pool.submit(threading.Lock).result(timeout=60)
        assert pool.submit(pow, 3, 2).result(timeout=60) == 9  # the worker goes on


def test_a_worker_that_dies_breaks_its_task_and_the_pool():
    with WorkerPool(1) as pool:
        with pytest.raises(BrokenProcessPool, match="died"):
            pool.submit(signal.raise_signal, signal.SIGKILL).result(timeout=60)
        with pytest.raises(BrokenProcessPool):
            pool.submit(pow, 2, 2)


def test_workers_ignore_ctrl_c_and_lead_their_own_process_group():
    """A terminal's Ctrl-C goes to its foreground process group: the workers are not in it,
    and ignore SIGINT anyway."""
    with WorkerPool(2) as pool:
        pids = {pool.submit(os.getpid).result(timeout=60) for _ in range(4)}
        groups = {pool.submit(os.getpgid, 0).result(timeout=60) for _ in range(4)}
        assert os.getpgid(0) not in groups
        for pid in pids:
            assert pid in groups  # each worker leads its group
            status = _status(pid)
            sigint = 1 << (signal.SIGINT - 1)
            assert int(status["SigIgn"], 16) & sigint and not int(status["SigBlk"], 16) & sigint
            os.killpg(pid, signal.SIGINT)
        time.sleep(0.3)
        assert all(_alive(pid) for pid in pids)
        assert pool.submit(pow, 2, 3).result(timeout=60) == 8


def test_an_exception_terminates_busy_workers_at_once_and_joins_them():
    with pytest.raises(KeyboardInterrupt):
        with WorkerPool(2) as pool:
            pids = [pool.submit(os.getpid).result(timeout=60)]
            pids.append(pool.submit(os.getpid).result(timeout=60))
            sleeping = [pool.submit(time.sleep, 600) for _ in range(3)]
            time.sleep(0.5)
            began = time.monotonic()
            raise KeyboardInterrupt
    assert time.monotonic() - began < 5
    assert not any(_alive(pid) for pid in pids)
    for future in sleeping:
        assert future.cancelled() or isinstance(future.exception(timeout=1), BrokenProcessPool)


def test_a_normal_exit_waits_for_the_tasks():
    with WorkerPool(2) as pool:
        futures = [pool.submit(time.sleep, 0.2) for _ in range(4)]
    assert all(f.done() and f.exception() is None for f in futures)


def test_workers_stderr_is_passed_on_when_the_pool_closes(capfd):
    with WorkerPool(1) as pool:
        pool.submit(os.write, 2, b"a worker's warning\n").result(timeout=60)
        assert capfd.readouterr().err == ""  # kept until the pool closes
    assert capfd.readouterr().err == "a worker's warning\n"


def test_nanobinds_exit_report_is_dropped_when_asked(capfd):
    for drop in (False, True):
        with WorkerPool(1, drop_exit_reports=drop) as pool:
            pool.submit(os.write, 2, ("before\n" + NANOBIND_REPORT + "after\n").encode()
                        ).result(timeout=60)
        expected = "before\nafter\n" if drop else "before\n" + NANOBIND_REPORT + "after\n"
        assert capfd.readouterr().err == expected


def test_drop_exit_report_keeps_everything_else():
    text = "x\n" + NANOBIND_REPORT + " - a line of someone else's list\nnanobind-free\n"
    assert drop_exit_report(text) == "x\n - a line of someone else's list\nnanobind-free\n"
    assert drop_exit_report("plain\n") == "plain\n"


def test_a_worker_whose_parent_is_killed_dies_too(tmp_path):
    """SIGKILL leaves no Python code to clean up: the kernel ends the workers (Linux)."""
    import subprocess
    import textwrap

    if not sys.platform.startswith("linux"):
        pytest.skip("PR_SET_PDEATHSIG is Linux's")
    code = textwrap.dedent("""
        import os, time
        from moveplan.core.processes import WorkerPool
        pool = WorkerPool(2)
        pids = [pool.submit(os.getpid).result() for _ in range(2)]
        pool.submit(time.sleep, 600)
        print(*pids, flush=True)
        time.sleep(600)
    """)
    parent = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True,
                              env={**os.environ, "TMPDIR": str(tmp_path)})
    try:
        pids = [int(p) for p in parent.stdout.readline().split()]
        assert len(pids) == 2 and all(_alive(pid) for pid in pids)
    finally:
        parent.kill()
        parent.wait()
    deadline = time.monotonic() + 5
    while any(_alive(pid) for pid in pids) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not any(_alive(pid) for pid in pids)


# ----------------------------------------------------------------------- deferred_interrupt
def test_ctrl_c_is_held_back_over_the_block_and_raised_after_it():
    steps = []
    with pytest.raises(KeyboardInterrupt):
        with deferred_interrupt():
            signal.raise_signal(signal.SIGINT)
            steps.append("after the signal")
            time.sleep(0.05)
            steps.append("end of the block")
    assert steps == ["after the signal", "end of the block"]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_a_ctrl_c_received_by_another_thread_is_held_back_too():
    """The kernel gives a process's SIGINT to a thread that does not block it."""
    steps = []
    with pytest.raises(KeyboardInterrupt):
        with deferred_interrupt():
            other = threading.Thread(target=os.kill, args=(os.getpid(), signal.SIGINT))
            other.start()
            other.join()
            time.sleep(0.05)
            steps.append("done")
    assert steps == ["done"]


def test_without_ctrl_c_nothing_is_raised_and_the_handler_comes_back():
    handler = signal.getsignal(signal.SIGINT)
    with deferred_interrupt():
        pass
    assert signal.getsignal(signal.SIGINT) is handler
    assert signal.SIGINT not in signal.pthread_sigmask(signal.SIG_BLOCK, set())


def test_results_can_be_waited_for_as_they_complete():
    with WorkerPool(2) as pool:
        futures = {pool.submit(time.sleep, d): d for d in (0.3, 0.0, 0.1)}
        assert sorted(futures[f] for f in as_completed(futures, timeout=60)) == [0.0, 0.1, 0.3]



def test_a_workers_stdout_never_reaches_this_processs_stdout(capfd):
    """stdout carries the answer (``--json -``): what a task prints there goes to stderr."""
    with WorkerPool(1) as pool:
        pool.submit(os.write, 1, b"stray\n").result(timeout=60)
    captured = capfd.readouterr()
    assert captured.out == "" and captured.err == "stray\n"
