"""``python -m benchmarks``: every benchmark, then the README's performance table.

Each benchmark script runs in its own process and its table is saved in benchmarks/RESULTS.md; a
script that fails makes the whole run exit 1 (after the others have run). The headline numbers
are then measured side by side in this one process and written into README.md between the
performance-table markers, so the table there can always be regenerated. ``--headline-only``
skips the full scripts.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

SCRIPTS = ("collision", "regions", "aspects", "certify", "planning")
START, END = "<!-- performance-table:start -->", "<!-- performance-table:end -->"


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


def headline() -> list[tuple[str, str, str]]:
    """(what, measured, target) rows, all measured in this process."""
    from benchmarks.planning import choose_queries, plain_solve
    from moveplan.aspects import free_aspects
    from moveplan.certify import certify_path
    from moveplan.collision import CollisionChecker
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
    aware, plain = [], []
    for a, b, k in queries:
        aspect = plan_map.aspects[k]
        for _ in range(5):
            aware.append(plan(robot, a, b, aspect_map=plan_map, time=1.0).time_s)
        for _ in range(2):
            began = time.perf_counter()
            plain_solve(robot, aspect.working_mode, aspect.det_sign, np.asarray(a),
                        np.asarray(b), 1.0)
            plain.append(time.perf_counter() - began)
    aware_ms, plain_ms = statistics.median(aware) * 1e3, statistics.median(plain) * 1e3
    rows.append((f"planning inside one aspect, {len(queries)} paper queries, RRTConnect "
                 "(median per query, certified)", f"{aware_ms:.0f} ms", "< 100 ms"))
    rows.append(("... against a plain constrained-OMPL setup (Newton projection, no aspect map)",
                 f"{plain_ms:.0f} ms ({plain_ms / aware_ms:.1f}x slower)", ">= 3x slower"))
    infeasible = max(plan(robot, a, b, aspect_map=plan_map).planner_time_s for a, b in bad)
    rows.append(("'infeasible' answers (start and goal in no common aspect): planner time",
                 f"{infeasible * 1e3:.1f} ms", "no planner run"))
    return rows


def _table(rows) -> str:
    lines = ["| what | measured | target |", "| --- | --- | --- |"]
    lines += [f"| {what} | {measured} | {target} |" for what, measured, target in rows]
    return "\n".join(lines)


def main(argv=None) -> int:
    from moveplan.files import atomic_write

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--headline-only", action="store_true")
    parser.add_argument("--no-readme", action="store_true", help="print, do not edit README")
    args = parser.parse_args(argv)
    failed = []
    if not args.headline_only:
        sections = []
        for name in SCRIPTS:
            print(f"running benchmarks/{name}.py ...", file=sys.stderr, flush=True)
            run = subprocess.run([sys.executable, str(ROOT / "benchmarks" / f"{name}.py")],
                                 capture_output=True, text=True, cwd=ROOT)
            if run.returncode != 0:
                failed.append(name)
                print(f"benchmarks/{name}.py failed (exit {run.returncode}):\n{run.stderr}",
                      file=sys.stderr, flush=True)
            sections.append(f"## {name}\n\n```\n{run.stdout.strip()}\n```\n")
        with atomic_write(ROOT / "benchmarks" / "RESULTS.md") as handle:
            handle.write("# Benchmark results\n\nWritten by `python -m benchmarks`.\n\n"
                         + "\n".join(sections))
    print("measuring the headline numbers ...", file=sys.stderr, flush=True)
    table = _table(headline())
    print(table)
    if not args.no_readme:
        readme = ROOT / "README.md"
        text = readme.read_text()
        if START in text and END in text:
            head, rest = text.split(START, 1)
            _, tail = rest.split(END, 1)
            with atomic_write(readme) as handle:
                handle.write(f"{head}{START}\n{table}\n{END}{tail}")
    if failed:
        print(f"failed: {', '.join(failed)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
