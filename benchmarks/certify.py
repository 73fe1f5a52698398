"""Benchmark of moveplan.certify and of AspectMap.locate on the paper's five-bar.

Run as ``python benchmarks/certify.py`` (``--no-profile`` skips the profile). It prints

- the time of ``certify_path`` on all 8 charts against the number of vertices (10 .. 10^4),
  median of 5 runs, wall clock and CPU (process time; the figure to trust on a loaded
  machine), for two paths: a smooth closed curve (an ellipse inside one free aspect) and a
  seeded Gaussian random walk from the ellipse's centre whose spread does not grow with the
  number of vertices (steps of 0.8 / sqrt(n)); with the verdict and the number of samples;
- the throughput of ``AspectMap.locate`` (depth-9 map) on 10^5 uniform points of the
  workspace box, best of 3, and on 10^5 points inside the free workspace;
- when certification at 10^4 vertices misses the docs/design.md target (50 ms), a cProfile
  summary of one run on the closed curve: where the time goes.
"""

from __future__ import annotations

import cProfile
import io
import pstats
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from moveplan.aspects import free_aspects
from moveplan.certify import certify_path
from moveplan.robots import load_robot

SIZES = (10, 100, 1000, 10_000)
RUNS = 5
TARGET_S = 0.050  # docs/design.md: a 10,000-vertex path on all charts in under 50 ms
LOCATE_POINTS = 100_000
ELLIPSE = ((4.0, 3.2), (2.2, 0.9))  # centre, semi-axes: inside the large aspect of (+,-) det-


def ellipse(n: int) -> np.ndarray:
    (cx, cy), (a, b) = ELLIPSE
    theta = np.linspace(0.0, 2.0 * np.pi, n)
    return np.column_stack([cx + a * np.cos(theta), cy + b * np.sin(theta)])


def random_walk(n: int) -> np.ndarray:
    rng = np.random.default_rng(0)
    steps = rng.normal(scale=0.8 / np.sqrt(n), size=(n - 1, 2))
    return np.vstack([[ELLIPSE[0]], np.asarray(ELLIPSE[0]) + np.cumsum(steps, axis=0)])


def median_time(call, runs: int = RUNS):
    """(median wall s, median CPU s, last result)."""
    walls, cpus, result = [], [], None
    for _ in range(runs):
        w0, c0 = time.perf_counter(), time.process_time()
        result = call()
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0)
    return float(np.median(walls)), float(np.median(cpus)), result


def certify_table(robot, amap) -> float:
    """Print the certification table; return the median CPU time at the largest size."""
    head = (f"{'path':12s} {'vertices':>8s} {'samples':>8s} {'length':>8s} {'wall ms':>8s} "
            f"{'cpu ms':>7s} {'us/vertex':>9s}  verdict")
    print(head)
    print("-" * len(head))
    worst = 0.0
    for name, make in (("closed curve", ellipse), ("random walk", random_walk)):
        for n in SIZES:
            path = make(n)
            certify_path(robot, path)  # warm-up
            wall, cpu, cert = median_time(lambda path=path: certify_path(robot, path))
            named = certify_path(robot, path, aspect_map=amap)
            verdict = (f"feasible in aspect A{named.aspect}" if cert.feasible
                       else "infeasible")
            print(f"{name:12s} {n:8d} {len(cert.t):8d} {cert.path_length:8.2f} "
                  f"{1e3 * wall:8.1f} {1e3 * cpu:7.1f} {1e6 * cpu / n:9.1f}  {verdict}")
            if n == SIZES[-1]:
                worst = max(worst, cpu)
    return worst


def locate_table(robot, amap) -> None:
    rng = np.random.default_rng(1)
    box = robot.workspace_bounds
    uniform = rng.uniform(box[:, 0], box[:, 1], size=(LOCATE_POINTS, 2))
    inside = rng.uniform(box[:, 0], box[:, 1], size=(4 * LOCATE_POINTS, 2))
    inside = inside[amap.locate(inside).any(axis=1)][:LOCATE_POINTS]
    boundary_channel = None  # points in a boundary leaf of some free chart need exact checks
    leaves = amap.w_tree.locate(uniform)
    for c in range(len(amap.charts)):
        on = amap.w_tree.leaf_class(c)[leaves] == 2
        boundary_channel = on if boundary_channel is None else boundary_channel | on
    print()
    head = (f"{'locate: points':28s} {'N':>7s} {'best wall ms':>12s} {'cpu ms':>7s} "
            f"{'points/s':>10s}")
    print(head)
    print("-" * len(head))
    for name, points in (("uniform in the box", uniform), ("inside the free aspects", inside)):
        walls, cpus = [], []
        for _ in range(3):
            w0, c0 = time.perf_counter(), time.process_time()
            amap.locate(points)
            walls.append(time.perf_counter() - w0)
            cpus.append(time.process_time() - c0)
        print(f"{name:28s} {len(points):7d} {1e3 * min(walls):12.1f} {1e3 * min(cpus):7.1f} "
              f"{len(points) / min(walls):10.3g}")
    print(f"({100 * boundary_channel.mean():.1f} % of the uniform points fall in a boundary "
          f"leaf of some chart and are decided by the exact predicate; target >= 1e5 "
          f"points/s)")


def profile(robot) -> None:
    path = ellipse(SIZES[-1])
    profiler = cProfile.Profile()
    profiler.enable()
    certify_path(robot, path)
    profiler.disable()
    out = io.StringIO()
    stats = pstats.Stats(profiler, stream=out)
    stats.sort_stats("cumulative").print_stats(r"moveplan", 16)
    print()
    print(f"profile of one certify_path call, closed curve, {SIZES[-1]} vertices "
          "(cumulative, moveplan functions):")
    lines = out.getvalue().splitlines()
    start = next(i for i, line in enumerate(lines) if line.strip().startswith("ncalls"))
    for line in lines[start:]:
        if line.strip():
            print("  " + line.replace(str(Path(__file__).resolve().parents[1]) + "/", ""))


def main() -> None:
    start = time.perf_counter()
    robot = load_robot("fivebar")
    amap = free_aspects(robot, depth=9)
    print("certify_path on all 8 charts of the five-bar preset, median of "
          f"{RUNS} runs (default max_step and tolerance)")
    worst = certify_table(robot, amap)
    print(f"at {SIZES[-1]} vertices: {1e3 * worst:.1f} ms CPU (target < "
          f"{1e3 * TARGET_S:.0f} ms)")
    locate_table(robot, amap)
    if worst > TARGET_S and "--no-profile" not in sys.argv:
        profile(robot)
    print(f"\ntotal {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
