"""Benchmark of moveplan.regions: RegionTree on a disk and an annulus, max_depth 6..11.

Run as ``python benchmarks/regions.py``. For each shape and depth it prints the number of
leaves, classifier evaluations against the uniform grid of the same finest resolution, build
time (best of 3), locate throughput on 10^5 random points, relative error of the measure
estimate against the exact area, and the peak memory of a build (tracemalloc).
"""

from __future__ import annotations

import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

BOX = np.array([[-1.0, 1.0], [-1.0, 1.0]])
R_DISK, R_IN, R_OUT = 0.6, 0.3, 0.7
MIN_DEPTH = 4
DEPTHS = range(6, 12)
N_LOCATE = 100_000


def disk(p: np.ndarray) -> np.ndarray:
    """(N, 2) points -> (N,) int64, 1 inside the disk of radius R_DISK."""
    return (np.sum(p**2, axis=1) <= R_DISK**2).astype(np.int64)


def annulus(p: np.ndarray) -> np.ndarray:
    """(N, 2) points -> (N,) int64, 1 inside the annulus R_IN <= |p| <= R_OUT."""
    d2 = np.sum(p**2, axis=1)
    return ((d2 >= R_IN**2) & (d2 <= R_OUT**2)).astype(np.int64)


def run(region_tree: type, name: str, classify, exact: float) -> list[str]:
    """Return the table rows of one shape."""
    rows = []
    rng = np.random.default_rng(0)
    points = rng.uniform(BOX[:, 0], BOX[:, 1], size=(N_LOCATE, 2))
    for depth in DEPTHS:
        times = []
        for _ in range(3):
            t0 = time.perf_counter()
            tree = region_tree.build(BOX, classify, min_depth=MIN_DEPTH, max_depth=depth)
            times.append(time.perf_counter() - t0)
        tracemalloc.start()
        region_tree.build(BOX, classify, min_depth=MIN_DEPTH, max_depth=depth)
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        t0 = time.perf_counter()
        tree.locate(points)
        rate = N_LOCATE / (time.perf_counter() - t0)
        estimate, _, _ = tree.measure(0)
        uniform = (2**depth + 1) ** 2
        rows.append(
            f"{name:8s} {depth:5d} {tree.n_leaves:8d} {tree.evaluations:8d} "
            f"{uniform:9d} {uniform / tree.evaluations:6.1f} {1e3 * min(times):9.1f} "
            f"{rate / 1e6:10.2f} {abs(estimate - exact) / exact:10.2e} "
            f"{peak / 2**20:8.1f}"
        )
    return rows


def main() -> None:
    """Print the benchmark table."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from moveplan.regions import RegionTree

    header = (
        f"{'shape':8s} {'depth':>5s} {'leaves':>8s} {'evals':>8s} {'uniform':>9s} "
        f"{'ratio':>6s} {'build ms':>9s} {'locate M/s':>10s} {'rel err':>10s} "
        f"{'peak MiB':>8s}"
    )
    print(header)
    print("-" * len(header))
    for row in run(RegionTree, "disk", disk, np.pi * R_DISK**2):
        print(row)
    for row in run(RegionTree, "annulus", annulus, np.pi * (R_OUT**2 - R_IN**2)):
        print(row)


if __name__ == "__main__":
    main()
