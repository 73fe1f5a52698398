"""Process hygiene: no leaked OMPL objects, no hidden exits, Ctrl-C at once, seeds that take.

Each test that is about the process runs a fresh Python in a subprocess. Tolerance: ``FAST =
10`` s, the most a Ctrl-C may take to end a 30 s solve (it takes well under one second).
"""

from __future__ import annotations

import contextlib
import os
import re
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from moveplan.cli import main
from moveplan.errors import InputError
from moveplan.planning import plan

ROOT = Path(__file__).resolve().parents[1]
FAST = 10.0
CLEAN_EXIT = "atexit handlers ran"
#: a Python prelude that reports a normal interpreter exit (a hard exit skips atexit handlers)
PRELUDE = ("import atexit, sys\n"
           f"atexit.register(lambda: print({CLEAN_EXIT!r}, file=sys.stderr))\n")


def _python(code: str, timeout: float = 120, env: dict | None = None
            ) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", PRELUDE + textwrap.dedent(code)],
                          capture_output=True, text=True, timeout=timeout, cwd=ROOT, env=env)


@pytest.fixture(scope="module")
def map_file(tmp_path_factory):
    from moveplan.aspects import free_aspects
    from moveplan.robots import load_robot

    path = tmp_path_factory.mktemp("map") / "fivebar.npz"
    free_aspects(load_robot("fivebar"), depth=7, joint_space=False).save(path)
    return path


# ---------------------------------------------------------------------------------- leaks
@pytest.mark.slow  # (a leak check of repeated plans: CI's profile)
def test_repeated_plans_leak_no_ompl_object(map_file):
    """nanobind prints "leaked instances" at a normal exit when OMPL objects outlive the
    interpreter (reference cycles through the bindings); none may be left after many plans in
    every state space."""
    done = _python(f"""
        from moveplan.aspects import AspectMap
        from moveplan.planning import plan
        amap = AspectMap.load({str(map_file)!r})
        for space in ("projected", "atlas", "tangent"):
            for seed in (1, 2, 3):
                result = plan(amap.robot, (1, 6), (11, -2), aspect_map=amap, space=space,
                              seed=seed, time=1.0)
                assert result.solved, result.reason
        print("planned 9 times")
    """)
    assert done.returncode == 0, done.stderr
    assert done.stdout == "planned 9 times\n"
    assert "leaked" not in done.stderr and "nanobind" not in done.stderr, done.stderr
    assert done.stderr == CLEAN_EXIT + "\n"


@pytest.mark.slow
@pytest.mark.parametrize("planner, leaks", [("RRT", False), ("BITstar", True)])
def test_only_bitstar_benchmarks_leave_ompl_objects_alive_at_exit(planner, leaks):
    """Why the benchmark's workers drop nanobind's exit report (moveplan.core.processes): a cell
    run in a plain process leaves nothing alive with RRT (nothing of moveplan holds an OMPL
    object at exit), but with BIT* ``ompl.tools.Benchmark`` calls getPlannerData, which keeps
    every sample in a C++ static, and through it the space information and our callbacks.
    Should this canary start failing for BIT*, OMPL has fixed it and the filter can go."""
    done = _python(f"""
        from moveplan.planning.bench import load_problems
        from moveplan.planning.bench.worker import run_cell
        from moveplan.robots import load_robot
        robot = load_robot("fivebar")
        problem = [p for p in load_problems(None, robot) if p["name"] == "lower_reach"][0]
        run_cell({{"cell": "c", "robot": robot.to_json(), "problem": problem,
                  "space": "projected", "planners": [{planner!r}], "runs": 1, "time": 0.2,
                  "max_mem": 4096.0, "seed": 1, "sampler": "aspect"}})
    """, timeout=300)
    assert done.returncode == 0, done.stderr
    report = done.stderr.replace(CLEAN_EXIT + "\n", "")
    if leaks:
        assert report.startswith("nanobind: leaked") and "ConstrainedSpaceInformation" in report
    else:
        assert report == ""


# ----------------------------------------------------------------------- normal exits
def test_the_cli_exits_normally_and_quietly(map_file):
    done = _python(f"""
        sys.argv = ["moveplan", "plan", "fivebar", "--start", "4,6", "--goal", "10,4",
                    "--seed", "1", "--aspects", {str(map_file)!r}]
        from moveplan.cli import entry
        entry()
    """)
    assert done.returncode == 0
    assert done.stderr == CLEAN_EXIT + "\n"  # atexit ran: no hard exit; nothing else on stderr
    assert done.stdout.startswith("solved:")


def test_the_console_script_prints_nothing_on_stderr(map_file):
    script = Path(sys.executable).parent / "moveplan"
    done = subprocess.run([str(script), "plan", "fivebar", "--start", "4,6", "--goal", "10,4",
                           "--aspects", str(map_file)], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0 and done.stderr == ""


def test_bad_input_exits_2_normally():
    done = _python("""
        sys.argv = ["moveplan", "plan", "fivebar", "--start", "4,6", "--goal", "10,4",
                    "--seed", "18446744073709551616"]
        from moveplan.cli import entry
        entry()
    """)
    assert done.returncode == 2
    lines = done.stderr.splitlines()
    assert lines[1:] == [CLEAN_EXIT] and "seed must be a whole number from 1" in lines[0]


HARD_EXIT = re.compile(r"\bos\." + "_" + r"exit\b")  # (spelt in pieces: not a hit itself)


def test_no_hidden_exits_in_the_repository():
    """A hard exit (the os module's underscore exit) skips interpreter shutdown, which hid
    leak reports and lost exit statuses."""
    hits = []
    for folder in ("moveplan", "tests", "benchmarks", "examples"):
        for path in (ROOT / folder).rglob("*.py"):
            if path.name == Path(__file__).name:
                continue
            for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
                if HARD_EXIT.search(line):
                    hits.append(f"{path.relative_to(ROOT)}:{number}")
    assert hits == []


# ------------------------------------------------------------------------------- Ctrl-C
def test_ctrl_c_during_solve_exits_130_at_once(map_file):
    """RRTstar runs to its 30 s limit; SIGINT in solve() must end the program at once with
    status 130, not be kept as a failed callback and reported after the time limit."""
    code = PRELUDE + textwrap.dedent(f"""
        from moveplan.planning.problem import PlanningProblem
        solve = PlanningProblem.solve
        def announced(self, time_limit):
            print("solving", flush=True)
            return solve(self, time_limit)
        PlanningProblem.solve = announced
        from moveplan.cli import main
        sys.exit(main(["plan", "fivebar", "--start", "4,6", "--goal", "10,4", "--planner",
                       "RRTstar", "--time", "30", "--seed", "1", "--aspects",
                       {str(map_file)!r}]))
    """)
    process = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, cwd=ROOT)
    try:
        assert process.stdout.readline() == "solving\n"
        time.sleep(0.5)  # inside solve(), running callbacks
        sent = time.perf_counter()
        process.send_signal(signal.SIGINT)
        _, err = process.communicate(timeout=60)
        elapsed = time.perf_counter() - sent
    finally:
        process.kill()
    assert process.returncode == 130, err
    assert elapsed < FAST
    assert err == f"moveplan: interrupted\n{CLEAN_EXIT}\n"


# ------------------------------------------------------------------------------- seeding
def _crescent(amap, seed):
    """A motion around the base in free aspect A1: the planner's path depends on the seed."""
    robot = amap.robot
    return plan(robot, (1, 6), (11, -2), aspect_map=amap, planner="RRT", simplify=False,
                seed=seed, time=2.0)


@pytest.mark.slow
def test_the_same_seed_twice_in_one_process_gives_the_same_path(amap, capfd):
    first = _crescent(amap, 5)
    other = _crescent(amap, 7)
    again = _crescent(amap, 5)
    assert first.solved and other.solved and again.solved
    assert first.reproducible and again.reproducible
    assert np.array_equal(first.X, again.X)
    assert first.X.shape != other.X.shape or not np.array_equal(first.X, other.X)
    assert capfd.readouterr().err == ""  # OMPL's "changing seed" error is not printed


@pytest.mark.slow
def test_no_seed_is_not_reproducible(amap):
    assert _crescent(amap, None).reproducible is False


@pytest.mark.parametrize("seed", [0, -1, 2**32, 18446744073709551616, 1.5, True, "1"])
def test_seeds_outside_ompls_range_are_refused(amap, seed):
    with pytest.raises(InputError, match="seed must be a whole number from 1 to 4294967295"):
        plan(amap.robot, (4, 6), (10, 4), aspect_map=amap, seed=seed)


@pytest.mark.parametrize("command", [
    ["plan", "fivebar", "--start", "4,6", "--goal", "10,4"],
    ["bench", "fivebar", "--planners", "RRT", "--spaces", "projected"],
])
def test_a_huge_seed_exits_2_before_any_work(command, capsys, monkeypatch, tmp_path):
    monkeypatch.setattr("moveplan.aspects.free_aspects", lambda *a, **k: pytest.fail("work"))
    out = ["--out", str(tmp_path / "bench")] if command[0] == "bench" else []
    assert main([*command, *out, "--seed", "18446744073709551616"]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "seed must be a whole number" in err


# ------------------------------------------------------------- Ctrl-C with worker processes
#: interrupts per command in the default run; MOVEPLAN_INTERRUPT_TRIALS=200 for a long hunt
TRIALS = int(os.environ.get("MOVEPLAN_INTERRUPT_TRIALS", "10"))
#: seconds an interrupted command with two workers may take to exit (it takes well under one;
#: a design or a benchmark cell takes several, so waiting for one fails this)
PROMPT = 4.0


def _session(sid: int) -> list[tuple[int, str]]:
    """Live processes of session ``sid`` (pid, command line), read from /proc."""
    members = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat", encoding="ascii", errors="replace") as handle:
                fields = handle.read().rsplit(")", 1)[1].split()
            with open(f"/proc/{entry}/cmdline", "rb") as handle:
                command = handle.read().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if int(fields[3]) == sid and fields[0] not in "ZX":
            members.append((int(entry), command))
    return members


def _wait_for_workers(process, timeout: float = 120.0) -> None:
    """Until the command's worker processes exist (spawned Pythons in its session)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if process.poll() is not None:
            raise AssertionError(f"the command ended first: {process.stderr.read()}")
        if any("spawn_main" in command for _, command in _session(process.pid)):
            return
        time.sleep(0.02)
    raise AssertionError("no worker process appeared")


def _interrupt_at_random_moments(argv: list[str], tmp_path: Path, trials: int,
                                 window: float, prepare=None) -> None:
    """Start ``moveplan ARGV`` ``trials`` times in a session of its own; once its workers
    exist, wait a random time up to ``window`` s and send SIGINT as a terminal's Ctrl-C does
    (to the whole foreground process group) or as ``kill -INT`` does (to the main process
    only), in turn. Every time: exit status 130 within PROMPT s, "moveplan: interrupted" and
    nothing else on stderr, no process of the session left, no temporary directory left."""
    import random
    import shutil

    seed = int(os.environ.get("MOVEPLAN_INTERRUPT_SEED", time.time_ns() % 2**32))
    chooser = random.Random(seed)
    script = Path(sys.executable).parent / "moveplan"
    failures = []
    for trial in range(trials):
        out = tmp_path / f"run{trial}"
        scratch = tmp_path / f"tmp{trial}"
        scratch.mkdir()
        if prepare is not None:
            prepare(out)
        delay = chooser.uniform(0.0, window)
        whole_group = trial % 2 == 0
        process = subprocess.Popen([str(script), *argv, "--out", str(out), "--quiet"],
                                   stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                   text=True, start_new_session=True, cwd=tmp_path,
                                   env={**os.environ, "TMPDIR": str(scratch)})
        try:
            _wait_for_workers(process)
            time.sleep(delay)
            sent = time.monotonic()
            if whole_group:
                os.killpg(process.pid, signal.SIGINT)
            else:
                process.send_signal(signal.SIGINT)
            try:
                _, err = process.communicate(timeout=60)
            except subprocess.TimeoutExpired:
                err = "(still running after 60 s)"
            elapsed = time.monotonic() - sent
            deadline = time.monotonic() + 1.0
            while _session(process.pid) and time.monotonic() < deadline:
                time.sleep(0.02)
            left = _session(process.pid)
        finally:
            for pid, _ in _session(process.pid):
                with contextlib.suppress(OSError):
                    os.kill(pid, signal.SIGKILL)
            process.kill()
            process.wait()
        problems = []
        if process.returncode != 130:
            problems.append(f"exit status {process.returncode}")
        if elapsed >= PROMPT:
            problems.append(f"exit after {elapsed:.1f} s")
        if err != "moveplan: interrupted\n":
            problems.append(f"stderr {err[-400:]!r}")
        if left:
            problems.append(f"left running: {left}")
        if list(scratch.iterdir()):
            problems.append(f"left in TMPDIR: {[p.name for p in scratch.iterdir()]}")
        if problems:
            failures.append(f"trial {trial} (SIGINT to the "
                            f"{'process group' if whole_group else 'main process'} "
                            f"{delay:.2f} s after the workers started): {'; '.join(problems)}")
        shutil.rmtree(out, ignore_errors=True)
    assert failures == [], f"MOVEPLAN_INTERRUPT_SEED={seed}:\n" + "\n".join(failures)


@pytest.fixture(scope="module")
def sweep_with_its_preset(tmp_path_factory):
    """A sweep directory that holds the preset's row at the tests' settings, so that a sweep
    started there spawns its workers at once."""
    from moveplan.sweep import sweep

    pytest.importorskip("pyarrow")
    out = tmp_path_factory.mktemp("sweep") / "preset"
    sweep("fivebar", ["L1=7"], depth=8, joint_space=False, out_dir=out)
    return out


@pytest.mark.slow
def test_sweep_with_two_jobs_ends_at_once_on_ctrl_c_at_any_moment(sweep_with_its_preset,
                                                                   tmp_path):
    import shutil

    _interrupt_at_random_moments(
        ["sweep", "fivebar", "--param", "L1=5.5:8.5:40", "--depth", "8", "--no-joint-space",
         "--jobs", "2", "--no-atlas"], tmp_path, TRIALS, window=3.0,
        prepare=lambda out: shutil.copytree(sweep_with_its_preset, out))


@pytest.mark.slow
def test_bench_with_two_jobs_ends_at_once_on_ctrl_c_at_any_moment(tmp_path):
    problems = tmp_path / "problems.json"
    problems.write_text('{"problems": [{"name": "p", "start": [1, 6], "goal": [11, -2]}]}',
                        encoding="utf-8")
    _interrupt_at_random_moments(
        ["bench", "fivebar", "--problems", str(problems), "--planners", "RRTstar,BITstar",
         "--spaces", "projected,atlas", "--runs", "3", "--time", "2", "--jobs", "2"],
        tmp_path, max(2, TRIALS // 3), window=8.0)


@pytest.mark.slow
def test_killing_the_sweep_kills_its_workers(sweep_with_its_preset, tmp_path):
    """SIGKILL runs no cleanup in the main process: the workers must not be left waiting for
    work that never comes."""
    import shutil

    out = tmp_path / "run"
    shutil.copytree(sweep_with_its_preset, out)
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    script = Path(sys.executable).parent / "moveplan"
    process = subprocess.Popen([str(script), "sweep", "fivebar", "--param", "L1=5.5:8.5:40",
                                "--depth", "8", "--no-joint-space", "--jobs", "2", "--out",
                                str(out), "--quiet", "--no-atlas"], stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE, text=True, start_new_session=True,
                               env={**os.environ, "TMPDIR": str(scratch)})
    try:
        _wait_for_workers(process)
        time.sleep(1.0)
        process.kill()
        process.wait()
        deadline = time.monotonic() + 5.0
        while _session(process.pid) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert _session(process.pid) == []
    finally:
        for pid, _ in _session(process.pid):
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGKILL)
    # what the killed process could not remove, the next pool does
    assert [p.name for p in scratch.iterdir()] != []
    done = _python("from moveplan.core.processes import WorkerPool\n"
                   "with WorkerPool(1) as pool:\n    pool.submit(abs, -1).result()\n",
                   env={**os.environ, "TMPDIR": str(scratch)})
    assert done.returncode == 0, done.stderr
    assert list(scratch.iterdir()) == []
