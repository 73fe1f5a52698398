"""``python -m benchmarks``: every benchmark, then the README's performance table.

Each benchmark script runs in its own process and its table is
saved in benchmarks/RESULTS.md. The headline numbers are then measured side by side in this
one process and written into README.md between the performance-table markers, so the table there
can always be regenerated; the README's commands are timed in fresh processes (wall and CPU
time, and the load average each ran under) into the commands table, and the Quick start's
sentence gets the demo's and the test command's times with their loads. ``--headline-only``
skips the full scripts and the test-suite timing; ``--commands-only`` times only the commands;
``--suite-only`` times only the README's test command.

A script that fails (non-zero exit) stops the run with exit status 1, naming the script and
showing the end of its stderr; neither RESULTS.md nor README.md is written then.
"""

from __future__ import annotations

import argparse
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from benchmarks._readme import replace_between as _replace_between  # noqa: E402

SCRIPTS = ("collision", "regions", "aspects", "joint_space", "intervals", "certified", "certify",
           "planning", "scaling", "legs")
STDERR_LINES = 20  # of a failed script, shown
START, END = "<!-- performance-table:start -->", "<!-- performance-table:end -->"
# the Quick start's sentence on how long the README's two commands take
TIMES_START, TIMES_END = "<!-- quick-start-times:start -->", "<!-- quick-start-times:end -->"
# the table of the README's commands as a user runs them (fresh processes, wall and CPU time)
COMMANDS_START, COMMANDS_END = "<!-- commands-table:start -->", "<!-- commands-table:end -->"
DELTA_START, DELTA_GOAL = "-0.2,0.05,-0.8", "0.2,-0.1,-0.9"  # the README's plan delta command


def _times(call, repeat: int) -> list[float]:
    times = []
    for _ in range(repeat):
        began = time.perf_counter()
        call()
        times.append(time.perf_counter() - began)
    return times


def _best(call, repeat: int = 3) -> float:
    return min(_times(call, repeat))


def _median(call, repeat: int = 5) -> float:
    return statistics.median(_times(call, repeat))


def _side_by_side(robot, name: str, kwargs: dict, rounds: int, old_root: Path):
    """Least CPU time of one map, certified and corner-sampled in this process and built by
    the baseline code in a fresh process, over ``rounds`` interleaved rounds; and the last
    certified map."""
    import json

    from benchmarks.certified import WORKER
    from benchmarks.joint_space import child
    from moveplan.aspects import free_aspects

    config = json.dumps([[name, kwargs]])
    times = {"certified": [], "sampled": [], "baseline": []}
    for _ in range(rounds):
        for method in ("certified", "sampled"):
            began = time.process_time()
            amap = free_aspects(robot, method=method, **kwargs)
            times[method].append(time.process_time() - began)
            if method == "certified":
                last = amap
        # the baseline's own CPU time of the build
        times["baseline"].append(child(WORKER, old_root, config)["results"][0]["cpu"])
    return {method: min(values) for method, values in times.items()}, last


def _certified_rows(robot) -> list[tuple[str, str, str]]:
    """The certified maps beside the corner-sampled ones and the baseline code
    (benchmarks/certified.py measures them in full)."""
    import tempfile

    from benchmarks.certified import BASELINE, TARGET_RATIO, TARGET_WIDTH
    from benchmarks.joint_space import baseline_tree
    from moveplan.robots import load_robot

    with tempfile.TemporaryDirectory() as scratch:
        old_root = baseline_tree(BASELINE, Path(scratch))
        best, amap = _side_by_side(robot, "fivebar", {"depth": 10, "q_depth": 9}, 3, old_root)
        rpr3, _ = _side_by_side(load_robot("rpr3"), "rpr3", {}, 2, old_root)
    w = amap.workspace_measure[0]
    widths = [100 * (outer - inner) / w for _, inner, outer in
              (amap.workspace_measure, amap.free_workspace_measure)]
    return [("five-bar aspect map at the demo resolution (W depth 10, Q depth 9): certified / "
             "corner-sampled at the same finest cell / the corner-sampled map of commit "
             f"{BASELINE}, which the target was set against (best of 3 interleaved, CPU; "
             "benchmarks/certified.py)",
             f"{best['certified']:.2f} s / {best['sampled']:.2f} s / {best['baseline']:.2f} s "
             f"({best['certified'] / best['sampled']:.1f}x; "
             f"{best['certified'] / best['baseline']:.1f}x)",
             f"<= {TARGET_RATIO:g}x {BASELINE}'s"),
            ("proven measure bounds at the demo resolution: outer - inner of W and W_F, % of W",
             f"W {widths[0]:.2f} %, W_F {widths[1]:.2f} %", f"<= {TARGET_WIDTH:g} %"),
            (f"3-RPR aspect map: W and Q, free and plain, default depth 6: certified / "
             f"corner-sampled / commit {BASELINE} (best of 2 interleaved, CPU; "
             "benchmarks/certified.py)",
             f"{rpr3['certified']:.2f} s / {rpr3['sampled']:.2f} s / "
             f"{rpr3['baseline']:.2f} s", f"< 5 s, and no slower than {BASELINE}")]


def headline() -> list[tuple[str, str, str]]:
    """(what, measured, target) rows, all measured in this process."""
    from benchmarks.planning import (
        CONFIGS,
        RPR3_GOAL,
        RPR3_START,
        choose_queries,
        plain_solve,
        reseed,
    )
    from moveplan.aspects import free_aspects
    from moveplan.certify import certify_path
    from moveplan.geometry.collision import CollisionChecker
    from moveplan.planning import plan, seed_ompl
    from moveplan.robots import load_robot

    seed_ompl(1)
    robot = load_robot("fivebar")
    rows = []
    amap = None

    def build():
        nonlocal amap
        amap = free_aspects(robot, depth=9, q_depth=9)

    seconds = _best(build)
    uniform = (2**9 + 1) ** 2
    evaluations = amap.w_tree.evaluations
    rows.append(("five-bar aspect map: 8 charts free + plain, W and Q at depth 9 (0.5 % measure "
                 "accuracy, benchmarks/aspects.py)", f"{seconds:.2f} s", "< 2 s"))
    rows += _certified_rows(robot)
    rows.append(("workspace-tree predicate evaluations vs a uniform grid, depth 9",
                 f"{evaluations:,} vs {uniform:,} ({uniform / evaluations:.1f}x fewer)",
                 ">= 5x fewer"))
    rng = np.random.default_rng(0)
    X = rng.uniform(robot.workspace_bounds[:, 0], robot.workspace_bounds[:, 1], (1_500_000, 2))
    q, valid = robot.inverse(X, (1, -1))
    X, q = X[valid][:1_000_000], q[valid][:1_000_000]
    checker = CollisionChecker(robot)
    batches = range(0, len(X), 100_000)
    seconds = _best(lambda: [checker.collision_free(X[i:i + 100_000], q[i:i + 100_000])
                             for i in batches], 2)
    rows.append(("collision checks, preset, 10^6 configurations (batches of 10^5)",
                 f"{seconds:.2f} s ({len(X) / seconds:.2g} / s)", "10^6 in a few s"))
    points = rng.uniform(robot.workspace_bounds[:, 0], robot.workspace_bounds[:, 1], (100_000, 2))
    seconds = _best(lambda: amap.locate(points))
    rows.append(("AspectMap.locate, 10^5 poses (all 10 free aspects)",
                 f"{len(points) / seconds:.2g} poses / s", ">= 10^5 / s"))
    angle = np.linspace(0, 2 * np.pi, 10_000)
    smooth = np.column_stack([4 + 1.5 * np.cos(angle), 6 + np.sin(angle)])
    walk = np.array([4.0, 6.0]) + np.cumsum(rng.normal(0, 0.003, (10_000, 2)), axis=0)
    certify_path(robot, smooth[:10])
    rows.append(("certification of a 10,000-vertex smooth path, all 8 charts",
                 f"{_median(lambda: certify_path(robot, smooth)) * 1e3:.0f} ms", "< 50 ms"))
    rows.append(("certification of a 10,000-vertex random walk (turns at every vertex)",
                 f"{_median(lambda: certify_path(robot, walk)) * 1e3:.0f} ms", "< 50 ms"))
    plan_map = free_aspects(robot, depth=9, joint_space=False)
    queries, bad = choose_queries(robot, plan_map)
    for a, b, _ in queries:  # one-time costs per aspect (cell lookup, route graph)
        plan(robot, a, b, aspect_map=plan_map)
    per_query, uniform, before, plain, certified = [], [], [], [], 0
    for a, b, k in queries:
        times = {"aspect": [], "uniform": [], "before": []}
        for seed in range(1, 6):
            for config, options in CONFIGS.items():
                reseed(seed)
                res = plan(robot, a, b, aspect_map=plan_map, time=2.0, **options)
                times[config].append(res.time_s)
                if config == "aspect":
                    certified += bool(res.solved and res.verification["certified"])
        per_query.append(statistics.median(times["aspect"]))
        uniform.append(statistics.median(times["uniform"]))
        before.append(statistics.median(times["before"]))
        aspect = plan_map.aspects[k]
        reseed(1)
        began = time.perf_counter()
        solved, _, _ = plain_solve(robot, aspect.working_mode, aspect.det_sign, np.asarray(a),
                                   np.asarray(b), 10.0)
        plain.append(time.perf_counter() - began if solved else float("inf"))
    aware_ms = statistics.median(per_query) * 1e3
    rows.append((f"planning inside one aspect, {len(queries)} paper queries, PRM on the aspect "
                 "sampler (median per query; solved and certified)",
                 f"{aware_ms:.0f} ms ({certified}/{5 * len(queries)})", "< 40 ms, 100 %"))
    rows.append(("... the same with OMPL's sampling: PRM on its uniform sampler; RRTConnect "
                 "(the previous default)", f"{statistics.median(uniform) * 1e3:.0f} ms; "
                 f"{statistics.median(before) * 1e3:.0f} ms", "side by side"))
    solved = [t for t in plain if np.isfinite(t)]
    plain_median = statistics.median(plain)
    shown = f"{plain_median:.2f} s" if np.isfinite(plain_median) else ">= 10 s"
    rows.append(("... a plain constrained-OMPL setup (Newton projection, no aspect map, "
                 "RRTConnect), 10 s limit, one run per query",
                 f"{len(solved)}/{len(plain)} solved, median {shown}",
                 "success rate, median"))
    rpr3 = load_robot("rpr3")
    rpr3_map = free_aspects(rpr3, depth=7, joint_space=False)
    plan(rpr3, RPR3_START, RPR3_GOAL, aspect_map=rpr3_map, collisions=False, time=0.05,
         attempts=1)  # one-time costs
    changes = []
    for seed in range(1, 21):
        reseed(seed)
        changes.append(plan(rpr3, RPR3_START, RPR3_GOAL, aspect_map=rpr3_map, time=2.0,
                            collisions=False))
    done = sum(bool(r.solved and r.verification["certified"]) for r in changes)
    rows.append(("3-RPR assembly-mode change (examples/rpr3_assembly_mode_change.py), 20 "
                 "seeds, PRM on the aspect sampler: solved and certified, median",
                 f"{done}/20, {statistics.median(r.time_s for r in changes):.2f} s",
                 "20/20, < 2 s"))
    answers = [plan(robot, a, b, aspect_map=plan_map) for a, b in bad]
    if any(answer.status != "infeasible" for answer in answers):
        raise RuntimeError("a cross-aspect query was not answered 'infeasible': "
                           + ", ".join(answer.status for answer in answers))
    whole = [_best(lambda a=a, b=b: plan(robot, a, b, aspect_map=plan_map)) for a, b in bad]
    ran = max(answer.planner_time_s for answer in answers)
    rows.append((f"'infeasible' answers (start and goal in no common aspect, {len(bad)} "
                 "queries): the whole answer, worst query",
                 f"{max(whole) * 1e3:.1f} ms (planner time {ran * 1e3:.0f} ms)",
                 "no planner run"))
    # the 3-RPR map at depth 6 (< 5 s) is the certified row of _certified_rows
    rows += _deep_rpr3_rows()
    rows += _delta_rows()
    return rows


_DEEP_MAP = r"""
import json, resource, sys, time
from moveplan.aspects import free_aspects
from moveplan.robots import load_robot
robot = load_robot("rpr3")
free_aspects(robot, depth=4, min_depth=4, joint_space=False)  # warm-up: imports, caches
began = time.process_time()
amap = free_aspects(robot, depth=int(sys.argv[1]))
print(json.dumps({"cpu": time.process_time() - began,
                  "peak": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
                  "leaves": amap.w_tree.n_leaves,
                  "q_leaves": sum(t.n_leaves for t in amap.q_trees)}))
"""


def _deep_rpr3_rows() -> list[tuple[str, str, str]]:
    """The whole certified 3-RPR map at depths 7 and 8, each in a fresh process (its own CPU
    time, and its peak resident memory, the interpreter included)."""
    import json

    out = {}
    for depth in (7, 8):
        done = subprocess.run([sys.executable, "-c", _DEEP_MAP, str(depth)], cwd=ROOT,
                              capture_output=True, text=True, check=True)
        out[depth] = json.loads(done.stdout.strip().splitlines()[-1])
    return [("3-RPR aspect map, whole (W and Q, free and plain), certified, depth 7, fresh "
             "process, CPU", f"{out[7]['cpu']:.1f} s", "< 20 s"),
            ("3-RPR aspect map, whole, certified, depth 8, fresh process: peak resident memory "
             "(CPU)", f"{out[8]['peak'] / 1e9:.2f} GB ({out[8]['cpu']:.0f} s; "
             f"{out[8]['leaves']:,} W leaves, {out[8]['q_leaves']:,} Q leaves)", "< 2 GB")]


def _delta_rows() -> list[tuple[str, str, str]]:
    """The Delta: collision throughput with two boxes, and its certified map at depth 5."""
    from benchmarks.collision import DELTA_TWO_BOXES, configurations
    from moveplan.aspects import free_aspects
    from moveplan.geometry.collision import CollisionChecker
    from moveplan.robots import load_robot

    robot = load_robot(DELTA_TWO_BOXES)
    X, q = configurations(robot, 2**16)
    checker = CollisionChecker(robot)
    seconds = _best(lambda: checker.collision_free(X, q))
    rows = [("Delta collision checks, preset + 2 boxes, 65,536 configurations (numpy)",
             f"{len(X) / seconds:.2g} / s", ">= 10^5 / s")]
    began = time.perf_counter()
    amap = free_aspects(robot, joint_space=False)
    rows.append(("Delta certified aspect map, preset + 2 boxes, depth 5, W only "
                 f"({len(amap.aspects)} free aspects)", f"{time.perf_counter() - began:.0f} s",
                 "~60 s (the Delta's default depth)"))
    return rows


def _command_times(args: list[str], cwd: Path, env: dict | None = None
                   ) -> tuple[float, float, str]:
    """(wall s, CPU s, 1-minute load average at its end) of one fresh ``python -m moveplan
    ...`` process (a user's run: imports, OMPL's start-up and the figures included);
    RuntimeError when it fails."""
    import os
    import resource

    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    began = time.perf_counter()
    run = subprocess.run([sys.executable, "-m", "moveplan", *args], capture_output=True,
                         text=True, cwd=cwd, env={**os.environ, **(env or {})})
    seconds = time.perf_counter() - began
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if run.returncode != 0:
        raise RuntimeError(f"moveplan {' '.join(args)} failed: {run.stderr.strip()[-400:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return seconds, cpu, f"{os.getloadavg()[0]:.1f}"


def command_rows() -> list[tuple[str, str, str]]:
    """(command, wall (CPU) time, load) of the README's commands as a user runs them, each in
    a fresh process: the demo (best of 2), the Delta's map alone and with its figures, and
    ``plan delta`` building its map (and caching it), then reading it from the cache."""
    import tempfile

    rows = []

    def row(what: str, times: tuple[float, float, str]) -> None:
        wall, cpu, load = times
        rows.append((what, f"{wall:.0f} s ({cpu:.0f} s CPU)", load))

    for extra, what in (([], "`moveplan demo` (the main command: map at depth 10, Q at depth 9, "
                             "figures, three certificates, a planned motion, GIF), best of 2"),
                        (["--quick"], "`moveplan demo --quick` (depth 8, Q depth 7), best of 2")):
        with tempfile.TemporaryDirectory() as scratch:
            row(what, min((_command_times(["demo", "--quiet", "--out", "out", *extra],
                                          Path(scratch)) for _ in range(2)),
                          key=lambda t: t[0]))
    plan = ["plan", "delta", "--start", DELTA_START, "--goal", DELTA_GOAL, "--seed", "1",
            "--quiet"]
    with tempfile.TemporaryDirectory() as scratch:
        cache = {"MOVEPLAN_CACHE_DIR": str(Path(scratch) / "cache")}
        row("`moveplan aspects delta` (the certified map, depth 5, W only; summary)",
            _command_times(["aspects", "delta", "--quiet"], Path(scratch)))
        row("`moveplan aspects delta --out DIR` (the same map, its figures, aspects.npz)",
            _command_times(["aspects", "delta", "--quiet", "--out", "out"], Path(scratch)))
        row("`moveplan plan delta ...` (the README's query), first call: builds the map and "
            "caches it", _command_times(plan, Path(scratch), cache))
        row("`moveplan plan delta ...`, next calls: the map read from the cache",
            _command_times(plan, Path(scratch), cache))
        row("`moveplan plan delta ... --aspects DIR/aspects.npz` (the map `aspects --out` "
            "wrote)", _command_times([*plan, "--aspects", "out/aspects.npz"], Path(scratch),
                                     cache))
    return rows


def _commands_table(rows) -> str:
    from benchmarks._machine import machine

    lines = [f"Measured by `python -m benchmarks --commands-only` on {machine()} "
             f"({time.strftime('%Y-%m-%d')}): wall time, with the CPU time of the process "
             "beside it, and the 1-minute load average when the command ended (the command "
             "itself counts about 1; more means other jobs shared the 2 CPUs and the wall "
             "time grew with them).", "",
             "| command | wall (CPU) | load average |", "| --- | --- | --- |"]
    lines += [f"| {what} | {measured} | {load} |" for what, measured, load in rows]
    return "\n".join(lines)


def suite_seconds() -> float:
    """Wall time of the README's test command, ``python -m pytest -q`` (one run)."""
    began = time.perf_counter()
    run = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider"],
                         capture_output=True, text=True, cwd=ROOT)
    if run.returncode != 0:
        raise RuntimeError("the test suite failed: " + run.stdout.strip()[-400:])
    return time.perf_counter() - began


def _quick_start_sentence(demo_s: float, suite_s: float | None, machine: str,
                          demo_note: str = "", suite_note: str = "") -> str:
    """The Quick start's sentence: how long the two commands take, each with a note in
    parentheses on how it was measured (its CPU time, the load average it ran under)."""
    def note(text: str) -> str:
        return f" ({text})" if text else ""

    suite = "" if suite_s is None else (
        f" and the test command about {suite_s / 60:.0f} minutes{note(suite_note)}")
    return (f"Measured by `python -m benchmarks`: `moveplan demo` takes about {demo_s:.0f} s"
            f"{note(demo_note)}{suite} on {machine}; a load average above about 1 means "
            "other jobs shared the machine.")


def _quick_start_times(text: str) -> tuple[float | None, float | None]:
    """(demo s, test-command s) of the Quick start's sentence, None where it has none."""
    sentence = _sentence(text)
    demo = re.search(r"takes about (\d+) s", sentence)
    suite = re.search(r"the test command about (\d+) minutes", sentence)
    return (float(demo.group(1)) if demo else None,
            60.0 * float(suite.group(1)) if suite else None)


def _quick_start_notes(text: str) -> tuple[str, str]:
    """(demo note, test-command note) of the Quick start's sentence, "" where it has none."""
    sentence = _sentence(text)
    demo = re.search(r"takes about \d+ s \(([^)]*)\)", sentence)
    suite = re.search(r"minutes \(([^)]*)\)", sentence)
    return (demo.group(1) if demo else "", suite.group(1) if suite else "")


def _sentence(text: str) -> str:
    if TIMES_START not in text or TIMES_END not in text:
        return ""
    return text.split(TIMES_START, 1)[1].split(TIMES_END, 1)[0]


def _table(rows) -> str:
    lines = ["| what | measured | target |", "| --- | --- | --- |"]
    lines += [f"| {what} | {measured} | {target} |" for what, measured, target in rows]
    return "\n".join(lines)


def _write_readme(tables: dict[tuple[str, str], str], demo=None, suite=None) -> None:
    """Rewrite the README's generated parts: ``tables`` (markers -> body), and the Quick start's
    sentence with ``demo`` and ``suite`` ((seconds, load) each; None keeps the last one)."""
    from benchmarks._machine import machine
    from moveplan.core.files import atomic_write

    readme = ROOT / "README.md"
    text = readme.read_text()
    for (start, end), body in tables.items():
        text = _replace_between(text, start, end, body)
    times, notes = _quick_start_times(text), _quick_start_notes(text)
    demo = demo or (times[0], notes[0])
    suite = suite or (times[1], notes[1])
    if demo[0] is not None:
        text = _replace_between(text, TIMES_START, TIMES_END, _quick_start_sentence(
            demo[0], suite[0], machine(), demo_note=demo[1], suite_note=suite[1]))
    with atomic_write(readme) as handle:
        handle.write(text)


def _timed_suite() -> tuple[float, str]:
    from benchmarks._machine import load_average, machine

    print("timing the test suite ...", file=sys.stderr, flush=True)
    suite_s = suite_seconds()
    load = load_average().split(",")[0]
    print(f"the test command took {suite_s:.0f} s on {machine()} (load average {load})")
    return suite_s, f"load average {load}"


def _commands() -> tuple[str, tuple[float, str]]:
    """The commands table, and the demo's (seconds, note) for the Quick start."""
    print("timing the README's commands ...", file=sys.stderr, flush=True)
    rows = command_rows()
    table = _commands_table(rows)
    print(table)
    wall, cpu = re.match(r"(\d+) s \((\d+) s CPU\)", rows[0][1]).groups()
    return table, (float(wall), f"{cpu} s of CPU, load average {rows[0][2]}")


def main(argv=None) -> int:
    from moveplan.core.files import atomic_write

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--headline-only", action="store_true",
                        help="the performance table and the commands table only")
    parser.add_argument("--commands-only", action="store_true",
                        help="the commands table (the README's commands in fresh processes, "
                             "with the load) and the Quick start's demo time only")
    parser.add_argument("--no-readme", action="store_true", help="print, do not edit README")
    parser.add_argument("--suite-only", action="store_true",
                        help="time the test command alone and rewrite the Quick start's "
                             "sentence with it (the demo's time is kept)")
    args = parser.parse_args(argv)
    if args.suite_only:
        suite = _timed_suite()
        if not args.no_readme:
            _write_readme({}, suite=suite)
        return 0
    if args.commands_only:
        table, demo = _commands()
        if not args.no_readme:
            _write_readme({(COMMANDS_START, COMMANDS_END): table}, demo=demo)
        return 0
    if not args.headline_only:
        sections = []
        for name in SCRIPTS:
            print(f"running benchmarks/{name}.py ...", file=sys.stderr, flush=True)
            run = subprocess.run([sys.executable, str(ROOT / "benchmarks" / f"{name}.py")],
                                 capture_output=True, text=True, cwd=ROOT)
            if run.returncode != 0:
                tail = "\n".join(run.stderr.strip().splitlines()[-STDERR_LINES:])
                print(f"benchmarks/{name}.py failed (exit status {run.returncode}); "
                      f"RESULTS.md and README.md left unchanged. Its stderr ends:\n{tail}",
                      file=sys.stderr, flush=True)
                return 1
            output = "\n".join(line for line in run.stdout.splitlines()
                               if not line.startswith(("nanobind", " - leaked")))
            sections.append(f"## {name}\n\n```\n{output.strip()}\n```\n")
        with atomic_write(ROOT / "benchmarks" / "RESULTS.md") as handle:
            handle.write("# Benchmark results\n\nWritten by `python -m benchmarks`.\n\n"
                         + "\n".join(sections))
    from benchmarks._machine import describe

    suite = None if args.headline_only else _timed_suite()
    print("measuring the headline numbers ...", file=sys.stderr, flush=True)
    rows = headline()
    table = (f"Measured on {describe()} ({time.strftime('%Y-%m-%d')}); the measuring process "
             "itself counts about 1 of the load average.\n\n" + _table(rows))
    print(table)
    commands, demo = _commands()
    if not args.no_readme:
        _write_readme({(START, END): table, (COMMANDS_START, COMMANDS_END): commands},
                      demo=demo, suite=suite)
    return 0


if __name__ == "__main__":
    sys.exit(main())
