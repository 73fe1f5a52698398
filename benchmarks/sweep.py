"""Benchmark of moveplan.sweep: a 400-design five-bar sweep at the default depth, 1 and 2 workers.

Run as ``python benchmarks/sweep.py [--side 20] [--depth D] [--workers 1,2]``. The designs are
the example's: L1 in [5, 9] x L3 in [3, 7] of the paper's five-bar on a side x side grid, with
trajectory EFG certified in each, every aspect map at the sweep's default depth (the aspect
map's: 9 in 2-D, joint space included). Each worker count runs in a fresh sweep directory (no
resume). It prints, per worker count, the wall time of the whole sweep (process start-up
included), designs per second, designs per second per worker, the median time of one design
inside its worker, and the speed-up over the first worker count (1); then how many such workers a
10^5-design sweep would need to finish in one hour. Target (issue 16): 400 designs in under
5 minutes on the 2-core machine.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks._machine import load_average, machine
from moveplan.sweep import sweep

EFG = [[3.0, 5.0], [6.0, 5.0], [10.0, 4.0]]
TARGET_SECONDS = 300.0
BIG_SWEEP = 100_000


def run(side: int, depth: int | None, workers: int, root: Path) -> dict:
    began = time.perf_counter()
    result = sweep("fivebar", [f"L1=5:9:{side}", f"L3=3:7:{side}"], paths={"EFG": EFG},
                   depth=depth, out_dir=root / f"workers{workers}", jobs=workers)
    wall = time.perf_counter() - began
    seconds = [s for s in result.table.column("seconds").to_pylist() if s is not None]
    return {"workers": workers, "designs": len(result.design), "wall": wall,
            "load": load_average().split(",")[0],
            "rate": len(result.design) / wall, "per_worker": len(result.design) / wall / workers,
            "median": statistics.median(seconds), "depth": result.settings["depth"],
            "invalid": int((~result.valid).sum())}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--side", type=int, default=20, help="grid side (20: 400 designs)")
    parser.add_argument("--depth", type=int, default=None, help="aspect-map depth (default)")
    parser.add_argument("--workers", default="1,2", help="worker counts to measure (1,2)")
    args = parser.parse_args()
    counts = [int(w) for w in args.workers.split(",")]
    with tempfile.TemporaryDirectory() as directory:
        rows = [run(args.side, args.depth, w, Path(directory)) for w in counts]
    print(f"five-bar sweep: {rows[0]['designs']} designs (L1 x L3 grid, path EFG), depth "
          f"{rows[0]['depth']} with joint space, {rows[0]['invalid']} invalid; on {machine()} "
          "(load average: 1 minute, at the end of each run; the sweep's own workers count "
          "in it)\n")
    print("| workers | wall s | designs/s | designs/s per worker | median s per design "
          "| speed-up | load average |")
    print("| ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for row in rows:
        print(f"| {row['workers']} | {row['wall']:.1f} | {row['rate']:.2f} | "
              f"{row['per_worker']:.2f} | {row['median']:.3f} | "
              f"{rows[0]['wall'] / row['wall']:.2f} | {row['load']} |")
    best = max(rows, key=lambda r: r["per_worker"])
    needed = math.ceil(BIG_SWEEP / (best["per_worker"] * 3600))
    # the target is for 400 designs: a smaller grid is judged by its time scaled to 400
    scale = 400 / rows[0]["designs"]
    verdict = "met" if all(r["wall"] * scale < TARGET_SECONDS for r in rows
                           if r["workers"] >= 2) else "NOT met"
    if scale != 1:
        verdict += f" (judged on {rows[0]['designs']} designs, times scaled by {scale:.3g})"
    print(f"\nA {BIG_SWEEP:,}-design sweep in one hour needs {BIG_SWEEP / 3600:.1f} designs/s: "
          f"{needed} workers at {best['per_worker']:.2f} designs/s each.")
    print(f"Target (400 designs under {TARGET_SECONDS:.0f} s with 2 workers): {verdict}.")


if __name__ == "__main__":
    main()
