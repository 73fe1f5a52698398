"""Benchmark of moveplan.certify (proven verdicts) beside the sample-based certifier it replaced,
and of AspectMap.locate, on the paper's five-bar.

Run as ``python benchmarks/certify.py`` (``--no-profile`` skips the profile). It prints

- for the same paths, side by side in this one process: the median time (of 5 runs, wall clock
  and CPU) of ``certify_path`` on all 8 charts against the number of vertices (10 .. 10^4),
  proven (moveplan.certify) and sampled (benchmarks/_sampled_certify.py, the previous
  implementation), with both verdicts and, for the proof, its rounds of enclosures, the boxes
  enclosed, the time spent in the interval enclosures (ChartFunctions.box_statuses) and that
  time per box and per round (means over 5 runs). Paths: a smooth closed curve (an ellipse
  inside one free aspect), a seeded Gaussian random walk from its centre whose spread does not
  grow with the number of vertices (steps of 0.8 / sqrt(n)), and the paper's AB, CD and EFG;
- the throughput of ``AspectMap.locate`` (depth-9 map) on 10^5 uniform points of the
  workspace box, best of 3, and on 10^5 points inside the free workspace;
- when proven certification at 10^4 vertices misses the target (100 ms), a cProfile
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
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _sampled_certify import certify_path as sampled_certify_path

from moveplan.aspects import free_aspects
from moveplan.certify import certify_path
from moveplan.cli.demo_run import TRAJECTORIES
from moveplan.geometry.charts import ChartFunctions
from moveplan.robots import load_robot

SIZES = (10, 100, 1000, 10_000)
RUNS = 5
TARGET_S = 0.100  # a 10,000-vertex smooth path on all charts in under 100 ms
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


class EnclosureClock:
    """Adds up the time spent in ChartFunctions.box_statuses while installed."""

    def __init__(self) -> None:
        self.seconds = 0.0
        self._original = ChartFunctions.box_statuses

    def __enter__(self) -> EnclosureClock:
        original, clock = self._original, self

        def timed(functions, *args, **kwargs):
            began = time.perf_counter()
            try:
                return original(functions, *args, **kwargs)
            finally:
                clock.seconds += time.perf_counter() - began

        ChartFunctions.box_statuses = timed
        return self

    def __exit__(self, *_) -> None:
        ChartFunctions.box_statuses = self._original


def median_time(call, runs: int = RUNS):
    """(median wall s, median CPU s, last result)."""
    walls, cpus, result = [], [], None
    for _ in range(runs):
        w0, c0 = time.perf_counter(), time.process_time()
        result = call()
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0)
    return float(np.median(walls)), float(np.median(cpus)), result


def verdict_text(cert) -> str:
    if cert.feasible:
        v = cert.candidates[cert.chart_index]
        mode = "".join("+" if s > 0 else "-" for s in v.working_mode)
        return f"feasible ({mode}) det{'+' if v.det_sign > 0 else '-'}"
    return "infeasible"


def certify_table(robot) -> float:
    """Print the side-by-side table; return the proven certifier's median wall time on the
    largest smooth path."""
    paths = [(name, n, make(n)) for name, make in (("closed curve", ellipse),
                                                   ("random walk", random_walk))
             for n in SIZES]
    paths += [(name, len(points), np.array(points)) for name, points in
              ((k, v["points"]) for k, v in TRAJECTORIES.items())]
    head = (f"{'path':12s} {'vertices':>8s} | {'proven ms':>9s} {'cpu':>6s} {'rounds':>6s} "
            f"{'boxes':>6s} {'encl. ms':>8s} {'us/box':>6s} {'ms/round':>8s}  {'verdict':22s}"
            f" | {'sampled ms':>10s} {'cpu':>6s}  verdict")
    print(head)
    print("-" * len(head))
    smooth = 0.0
    for name, n, path in paths:
        certify_path(robot, path)  # warm-up
        sampled_certify_path(robot, path)
        wall, cpu, cert = median_time(lambda path=path: certify_path(robot, path))
        with EnclosureClock() as clock:
            for _ in range(RUNS):
                certify_path(robot, path)
        clock.seconds /= RUNS
        old_wall, old_cpu, old = median_time(lambda path=path: sampled_certify_path(robot,
                                                                                    path))
        proof = verdict_text(cert) + (", proof" if cert.proof else ", unproven")
        print(f"{name:12s} {n:8d} | {1e3 * wall:9.1f} {1e3 * cpu:6.1f} {cert.rounds:6d} "
              f"{cert.boxes:6d} {1e3 * clock.seconds:8.1f} "
              f"{1e6 * clock.seconds / max(cert.boxes, 1):6.0f} "
              f"{1e3 * clock.seconds / max(cert.rounds, 1):8.1f}  {proof:22s} | "
              f"{1e3 * old_wall:10.1f} {1e3 * old_cpu:6.1f}  {verdict_text(old)}")
        if name == "closed curve" and n == SIZES[-1]:
            smooth = wall
    print("(encl. ms: time in the interval enclosures, ChartFunctions.box_statuses; us/box and "
          "ms/round divide it by the boxes and rounds. A round's cost is mostly fixed: each "
          "interval operation costs tens of microseconds whatever the number of boxes.)")
    return smooth


def locate_table(robot, amap) -> None:
    rng = np.random.default_rng(1)
    box = robot.workspace_bounds
    uniform = rng.uniform(box[:, 0], box[:, 1], size=(LOCATE_POINTS, 2))
    inside = rng.uniform(box[:, 0], box[:, 1], size=(4 * LOCATE_POINTS, 2))
    inside = inside[amap.locate(inside).any(axis=1)][:LOCATE_POINTS]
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
    print("(target >= 1e5 points/s)")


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
    print("certify_path on all 8 charts of the five-bar preset, median of "
          f"{RUNS} runs (default max_step and tolerance): proven beside sampled")
    smooth = certify_table(robot)
    print(f"proven, smooth path of {SIZES[-1]} vertices: {1e3 * smooth:.1f} ms wall "
          f"(target < {1e3 * TARGET_S:.0f} ms)")
    amap = free_aspects(robot, depth=9)
    locate_table(robot, amap)
    if smooth > TARGET_S and "--no-profile" not in sys.argv:
        profile(robot)
    print(f"\ntotal {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
