"""Benchmark of moveplan.aspects: the free aspects of the paper's five-bar, depth 7..11.

Run as ``python benchmarks/aspects.py``. For each workspace depth d (joint-space depth
min(d, 10)) it prints

- the leaves and predicate evaluations of the W tree and the Q trees, against the points of a
  uniform grid of the same finest resolution ((2^d + 1)^2 in W; 2^q x 2^q in Q, whose axes are
  periodic) and the ratio;
- the build time, best of 3, wall clock and CPU (process time; the CPU figure is the one to
  trust on a loaded machine), for the workspace alone and for the whole map (W and Q);
- the peak traced memory of one whole build (tracemalloc);
- the relative error of the W, W_F and every major free-aspect measure (over MAJOR area units)
  against a depth-12 workspace-only reference;

then the first depth at which every one of those errors is under 0.5 %, with its time and
evaluation ratio (docs/design.md target: under 2 s and at least 5x fewer evaluations than the grid).
Then the 3-RPR octree at depth 5..7 (workspace only; its joint space:
benchmarks/joint_space.py). Last,
the Delta (preset, and with the two boxes of benchmarks/collision.py): its certified octree over
(x, y, z) at depths 4 and 5 (its default; workspace only, then with Q at depth 5) and the sampled
one at depths 5 and 6, with the free-aspect counts per chart: the time behind the Delta's
default depth.
"""

from __future__ import annotations

import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from moveplan.aspects import free_aspects
from moveplan.robots import load_robot

DEPTHS = range(7, 12)
REFERENCE_DEPTH = 12
RPR3_DEPTHS = range(5, 8)
MAX_Q_DEPTH = 10
TARGET = 0.005  # relative measure error
MAJOR = 5.0  # area units: the free aspects that count for the accuracy target
REPEAT = 3


def timed(build, repeat: int = REPEAT):
    """(best wall s, best CPU s, result) of ``repeat`` calls of ``build``."""
    walls, cpus, result = [], [], None
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        result = build()
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0)
    return min(walls), min(cpus), result


def peak_mib(build) -> float:
    tracemalloc.start()
    try:
        build()
        return tracemalloc.get_traced_memory()[1] / 2**20
    finally:
        tracemalloc.stop()


def uniform_points(bounds_periodic, depth: int) -> int:
    """Points of the uniform lattice with 2^depth cells per axis (periodic axes wrap)."""
    return int(np.prod([2**depth + (0 if periodic else 1) for periodic in bounds_periodic]))


def major_aspects(amap) -> dict[tuple[int, int], float]:
    """(chart, component) -> measure of the free aspects over MAJOR area units."""
    return {(a.chart, a.component): a.w_measure for a in amap.aspects if a.w_measure > MAJOR}


def relative(value: float, reference: float) -> float:
    return abs(value - reference) / reference


def fivebar() -> None:
    robot = load_robot("fivebar")
    w0 = time.perf_counter()
    reference = free_aspects(robot, depth=REFERENCE_DEPTH, joint_space=False)
    print(f"five-bar (paper preset): reference map at depth {REFERENCE_DEPTH} (workspace only) "
          f"in {time.perf_counter() - w0:.1f} s; W = {reference.workspace_measure[0]:.4f}, "
          f"W_F = {reference.free_workspace_measure[0]:.4f}")
    ref_major = major_aspects(reference)
    keys = sorted(ref_major)
    ids = {key: next(a.id for a in reference.aspects if (a.chart, a.component) == key)
           for key in keys}

    head = (f"{'d':>2} {'q':>2} {'W leaves':>8} {'Q leaves':>8} {'W evals':>8} {'Q evals':>8} "
            f"{'grid W':>9} {'grid Q':>9} {'W x':>5} {'all x':>5} {'W wall':>7} {'W cpu':>6} "
            f"{'all wall':>8} {'all cpu':>7} {'MiB':>6}")
    rows, errors, maps = [], [], {}
    for depth in DEPTHS:
        q_depth = min(depth, MAX_Q_DEPTH)

        def build_all(depth=depth, q_depth=q_depth):
            return free_aspects(robot, depth=depth, q_depth=q_depth)

        def build_w(depth=depth):
            return free_aspects(robot, depth=depth, joint_space=False)

        w_wall, w_cpu, _ = timed(build_w)
        all_wall, all_cpu, amap = timed(build_all)
        peak = peak_mib(build_all)
        maps[depth] = (amap, w_wall, w_cpu, all_wall, all_cpu)
        w_evals = amap.w_tree.evaluations
        q_evals = sum(t.evaluations for t in amap.q_trees)
        grid_w = uniform_points(robot.pose_periodic, depth)
        grid_q = uniform_points(robot.joint_periodic, q_depth)
        rows.append(
            f"{depth:2d} {q_depth:2d} {amap.w_tree.n_leaves:8d} "
            f"{sum(t.n_leaves for t in amap.q_trees):8d} {w_evals:8d} {q_evals:8d} "
            f"{grid_w:9d} {grid_q:9d} {grid_w / w_evals:5.1f} "
            f"{(grid_w + grid_q) / (w_evals + q_evals):5.1f} {w_wall:7.3f} {w_cpu:6.3f} "
            f"{all_wall:8.3f} {all_cpu:7.3f} {peak:6.1f}")
        major = major_aspects(amap)
        errors.append((depth,
                       relative(amap.workspace_measure[0], reference.workspace_measure[0]),
                       relative(amap.free_workspace_measure[0],
                                reference.free_workspace_measure[0]),
                       [relative(major[k], ref_major[k]) if k in major else np.inf
                        for k in keys]))
    print(head)
    print("-" * len(head))
    for row in rows:
        print(row)

    print()
    print(f"relative measure error (%) against depth {REFERENCE_DEPTH}; major free aspects "
          f"(> {MAJOR:g} area units) by reference id")
    head = (f"{'d':>2} {'W':>7} {'W_F':>7} "
            + " ".join(f"{'A' + str(ids[k]):>6}" for k in keys) + f" {'max':>7}  <0.5 %")
    print(head)
    print("-" * len(head))
    first = None
    for depth, ew, ewf, ea in errors:
        worst = max([ew, ewf, *ea])
        ok = worst < TARGET
        if ok and first is None:
            first = depth
        print(f"{depth:2d} {100 * ew:7.3f} {100 * ewf:7.3f} "
              + " ".join(f"{100 * e:6.3f}" for e in ea) + f" {100 * worst:7.3f}  "
              + ("yes" if ok else "no"))
    print("reference measures: " + ", ".join(
        f"A{ids[k]} {ref_major[k]:.3f}" for k in keys))
    # The estimates converge from below, the error shrinking by a factor r per level, so the
    # reference itself is low by about err(11) / (r - 1): add it back for a corrected error.
    by_depth = {depth: np.array([ew, ewf, *ea]) for depth, ew, ewf, ea in errors}
    last, before = DEPTHS.stop - 1, DEPTHS.stop - 2
    rate = by_depth[before] / np.maximum(by_depth[last], 1e-12)
    residual = by_depth[last] / np.maximum(rate - 1, 1e-12)
    corrected = {depth: err + residual for depth, err in by_depth.items()}
    print(f"error ratio depth {before}/{last}: {np.median(rate):.1f} per level (median); "
          "bias-corrected max error (%): " + ", ".join(
              f"d{depth} {100 * err.max():.3f}" for depth, err in corrected.items()))
    if first is None:
        print(f"no depth in {DEPTHS.start}..{DEPTHS.stop - 1} meets {100 * TARGET:g} %")
        return
    amap, w_wall, w_cpu, all_wall, all_cpu = maps[first]
    grid = uniform_points(robot.pose_periodic, first)
    print(f"first depth within {100 * TARGET:g} % on W, W_F and every major aspect: {first} "
          f"(workspace tree {w_wall:.2f} s wall / {w_cpu:.2f} s CPU, whole map with Q "
          f"{all_wall:.2f} s wall / {all_cpu:.2f} s CPU; {grid / amap.w_tree.evaluations:.1f}x "
          f"fewer workspace evaluations than the uniform grid). Target: < 2 s, >= 5x.")


def rpr3() -> None:
    print()
    robot = load_robot("rpr3")
    print(f"3-RPR ({robot.describe()}): octree over (x, y, phi), workspace only")
    head = (f"{'d':>2} {'leaves':>8} {'evals':>8} {'grid':>9} {'x':>5} {'wall s':>7} "
            f"{'cpu s':>6} {'aspects':>7} {'W':>10} {'W_F':>10}")
    print(head)
    print("-" * len(head))
    for depth in RPR3_DEPTHS:
        wall, cpu, amap = timed(lambda depth=depth: free_aspects(robot, depth=depth,
                                                                 joint_space=False))
        grid = uniform_points(robot.pose_periodic, depth)
        print(f"{depth:2d} {amap.w_tree.n_leaves:8d} {amap.w_tree.evaluations:8d} {grid:9d} "
              f"{grid / amap.w_tree.evaluations:5.1f} {wall:7.3f} {cpu:6.3f} "
              f"{len(amap.aspects):7d} {amap.workspace_measure[0]:10.2f} "
              f"{amap.free_workspace_measure[0]:10.2f}")


def delta() -> None:
    from benchmarks.collision import DELTA_TWO_BOXES

    print()
    head = (f"{'robot':<16}{'method':<10}{'d':>2} {'leaves':>8} {'evals':>8} {'wall s':>7} "
            f"{'cpu s':>6}  {'free aspects (chart: count)':<40} {'W':>7} {'W_F':>7}")
    print("Delta: octree over (x, y, z)")
    print(head)
    print("-" * len(head))
    for name, spec in (("preset", "delta"), ("2 boxes", DELTA_TWO_BOXES)):
        robot = load_robot(spec)
        runs = [("certified", 4, False), ("certified", 5, False), ("certified", 5, True),
                ("sampled", 5, False), ("sampled", 6, False)]
        for method, depth, joints in runs:
            wall, cpu, amap = timed(lambda method=method, depth=depth, joints=joints, robot=robot:
                                    free_aspects(robot, depth=depth, method=method,
                                                 joint_space=joints), 1)
            counts = ", ".join(f"{'+' if m[0] > 0 else '-'}{'+' if m[1] > 0 else '-'}"
                               f"{'+' if m[2] > 0 else '-'}/{'+' if s > 0 else '-'}: {c}"
                               for (m, s), c in amap.counts().items() if c)
            label = method + ("+Q" if joints else "")
            print(f"{name:<16}{label:<10}{depth:2d} {amap.w_tree.n_leaves:8d} "
                  f"{amap.w_tree.evaluations:8d} {wall:7.1f} {cpu:6.1f}  {counts or '-':<40} "
                  f"{amap.workspace_measure[0]:7.3f} {amap.free_workspace_measure[0]:7.3f}",
                  flush=True)
    print("(mode/det sign: count; the certified counts are proven exact at depth 5)")


def main() -> None:
    start = time.perf_counter()
    fivebar()
    rpr3()
    delta()
    print(f"\ntotal {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
