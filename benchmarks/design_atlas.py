"""Benchmark of the certified design atlas (issue 26, item 4) against the grid sweep it replaces.

Run as ``python benchmarks/design_atlas.py [--depth 5] [--side 21] [--jobs 2] [--no-sweep]``.
Both run in this one process, one after the other, on the README's example: the paper's
five-bar over L1 in [5, 9] x L3 in [3, 7], trajectory EFG.

- The certified atlas: ``certified_atlas`` to ``--depth`` (boxes of designs proven feasible or
  infeasible for every design, or undecided); its wall time, boxes, and the proven bounds on
  the measure of the designs where EFG is feasible (target: within 2 % of each other).
- The grid sweep: ``sweep`` of a side x side grid at the aspect map's default depth (as the
  README's atlas: 21 x 21 = 441 designs), timed; with ``--no-sweep`` only each grid design's
  path certificate (what the sweep's EFG column is) is computed, untimed as a comparison.
- Agreement: every grid design's verdict against what the atlas proves for it (the boxes whose
  closed box holds it): agreeing, undecided there, or contradicting (must be 0); split by
  whether the grid design's own verdict is proven.

It prints the load average at the end of each part and the machine.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks._machine import load_average, machine
from moveplan.certify import certify_path
from moveplan.robots import load_robot
from moveplan.sweep import sweep
from moveplan.sweep.certified import certified_atlas

EFG = [[3.0, 5.0], [6.0, 5.0], [10.0, 4.0]]
TARGET_GAP = 0.02


def grid_verdicts(side: int, jobs: int, run_sweep: bool) -> tuple[list[dict], float | None, str]:
    values = np.linspace(5, 9, side), np.linspace(3, 7, side)
    if run_sweep:
        with tempfile.TemporaryDirectory() as directory:
            began = time.perf_counter()
            result = sweep("fivebar", [f"L1=5:9:{side}", f"L3=3:7:{side}"],
                           paths={"EFG": EFG}, out_dir=directory, jobs=jobs)
            wall = time.perf_counter() - began
            table = result.table.to_pydict()
        rows = [{"L1": a, "L3": b, "feasible": f, "proof": p} for a, b, f, p in zip(
            table["L1"], table["L3"], table["EFG"], table["EFG_proof"])]
        return rows, wall, load_average().split(",")[0]
    rows = []
    for L1 in values[0]:
        for L3 in values[1]:
            robot = load_robot({"type": "fivebar", "L0": 8, "L1": float(L1), "L2": 7,
                                "L3": float(L3), "L4": 5})
            cert = certify_path(robot, EFG)
            rows.append({"L1": float(L1), "L3": float(L3), "feasible": cert.feasible,
                         "proof": cert.proof})
    return rows, None, load_average().split(",")[0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--depth", type=int, default=5, help="the atlas's finest level (5)")
    parser.add_argument("--side", type=int, default=21, help="grid side (21: 441 designs)")
    parser.add_argument("--jobs", type=int, default=2, help="workers of both (2)")
    parser.add_argument("--no-sweep", action="store_true",
                        help="certify the grid's paths only (no maps, untimed)")
    args = parser.parse_args()
    began = time.perf_counter()
    atlas = certified_atlas("fivebar", ["L1=5:9", "L3=3:7"], {"EFG": EFG}, depth=args.depth,
                            min_depth=2, jobs=args.jobs)
    atlas_wall = time.perf_counter() - began
    atlas_load = load_average().split(",")[0]
    rows, sweep_wall, sweep_load = grid_verdicts(args.side, args.jobs, not args.no_sweep)
    a = atlas.area("EFG")
    table = atlas.leaves()
    counts = {v: int(np.sum(table["EFG"] == v)) for v in ("feasible", "infeasible",
                                                           "undecided")}
    print(f"certified design atlas of EFG over L1 in [5, 9] x L3 in [3, 7], depth "
          f"{args.depth}, {args.jobs} worker(s); grid of {len(rows)} designs; on {machine()}\n")
    print("| run | wall s | load average (1 min, at its end) | what it gives |")
    print("|---|---:|---:|---|")
    print(f"| certified atlas | {atlas_wall:.1f} | {atlas_load} | {atlas.tree.n_leaves} boxes "
          f"({counts['feasible']} feasible, {counts['infeasible']} infeasible, "
          f"{counts['undecided']} undecided), {atlas.evaluations} asked about |")
    if sweep_wall is not None:
        print(f"| grid sweep (maps, default depth) | {sweep_wall:.1f} | {sweep_load} | "
              f"{len(rows)} designs |")
    print(f"\nEFG feasible for every design on a measure in [{a['inner']:.4g}, {a['outer']:.4g}]"
          f" of {a['total']:.4g} (proven bounds; {100 * a['gap']:.1f} % apart, target "
          f"{100 * TARGET_GAP:.0f} %: {'met' if a['gap'] <= TARGET_GAP else 'not met'}); "
          f"infeasible for every design on at least {a['infeasible_inner']:.4g}")
    if sweep_wall is not None:
        print(f"time: the atlas took {atlas_wall / sweep_wall:.2f} times the grid sweep's")
    tally = {}
    for row in rows:
        found = atlas.verdict_at((row["L1"], row["L3"]))["EFG"]
        grid = "feasible" if row["feasible"] else "infeasible"
        kind = ("undecided there" if found == "undecided" else
                "agrees" if found == grid else "CONTRADICTS")
        key = (kind, "proven" if row["proof"] else "not proven")
        tally[key] = tally.get(key, 0) + 1
    print("\n| grid verdict | agrees with its box | its box undecided | contradicts |")
    print("|---|---:|---:|---:|")
    for proof in ("proven", "not proven"):
        print(f"| {proof} | {tally.get(('agrees', proof), 0)} | "
              f"{tally.get(('undecided there', proof), 0)} | "
              f"{tally.get(('CONTRADICTS', proof), 0)} |")
    if any(kind == "CONTRADICTS" for kind, _ in tally):
        sys.exit("a grid verdict contradicts the box that holds it")


if __name__ == "__main__":
    main()
