"""The presets re-expressed in the leg library against the hand-written classes they replaced.

Run as ``python benchmarks/legs.py [--rounds 3]``. For the five-bar (demo resolution: W depth 10,
Q depth 9), the 3-RPR (depth 6, W and Q) and the Delta (its default depth 5, W only) it builds
the certified aspect map with the hand-written robot of commit 337ba1a (tests/reference) and
with the preset of the leg library, interleaved over ``--rounds`` rounds in this process, and
prints the least CPU time of each, their ratio (target: at most 1.2), and whether the two maps
agree (identical trees, or the same counts with overlapping proven bounds). It also times one
OMPL-style projection (``inverse_one``, one pose) of each, the planner's inner call.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from reference.delta import Delta as HandDelta  # noqa: E402
from reference.fivebar import FiveBar as HandFiveBar  # noqa: E402
from reference.rpr3 import RPR3 as HandRPR3  # noqa: E402

from benchmarks._machine import describe, load_average  # noqa: E402
from moveplan.aspects import free_aspects  # noqa: E402
from moveplan.robots import load_robot  # noqa: E402

CASES = (
    ("fivebar", HandFiveBar, dict(depth=10, q_depth=9)),
    ("rpr3", HandRPR3, dict(depth=6)),
    ("delta", HandDelta, dict(depth=5, joint_space=False)),
)
TARGET = 1.2


def _agree(a, b) -> str:
    trees_a, trees_b = [a.w_tree, *a.q_trees], [b.w_tree, *b.q_trees]
    if all(all(np.array_equal(x.to_arrays()[k], y.to_arrays()[k]) for k in x.to_arrays())
           for x, y in zip(trees_a, trees_b)):
        return "identical trees"
    same = [a.chart_count(c).count_range for c in range(len(a.charts))] == [
        b.chart_count(c).count_range for c in range(len(b.charts))]
    overlap = all(max(x.w_measure_bounds[0], y.w_measure_bounds[0])
                  <= min(x.w_measure_bounds[1], y.w_measure_bounds[1])
                  for x, y in zip(a.aspects, b.aspects))
    return ("same counts, bounds overlap" if same and overlap else
            f"DIFFER (counts {'same' if same else 'differ'}, bounds "
            f"{'overlap' if overlap else 'disjoint'})")


def _projection(robot, X, mode, count: int = 3000) -> float:
    began = time.perf_counter()
    for _ in range(count):
        robot.inverse_one(X, mode)
    return (time.perf_counter() - began) / count


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    print(f"Machine: {describe()}\n")
    print("| robot, map | hand-written | leg library | ratio | maps |")
    print("| --- | --- | --- | --- | --- |")
    worst = 0.0
    for name, hand_class, kwargs in CASES:
        hand, library = hand_class(), load_robot(name)
        times = {"hand": [], "library": []}
        maps = {}
        for _ in range(args.rounds):
            for which, robot in (("hand", hand), ("library", library)):
                began = time.process_time()
                maps[which] = free_aspects(robot, **kwargs)
                times[which].append(time.process_time() - began)
        a, b = min(times["hand"]), min(times["library"])
        worst = max(worst, b / a)
        settings = ", ".join(f"{k}={v}" for k, v in kwargs.items())
        print(f"| {name} ({settings}) | {a:.2f} s | {b:.2f} s | {b / a:.2f} | "
              f"{_agree(maps['hand'], maps['library'])} |")
    print()
    print("| robot | inverse_one, hand-written | leg library |")
    print("| --- | --- | --- |")
    for name, hand_class, _ in CASES:
        hand, library = hand_class(), load_robot(name)
        box = library.workspace_bounds
        rng = np.random.default_rng(0)
        for _ in range(1000):
            X = rng.uniform(box[:, 0], box[:, 1])
            modes = [m for m in library.working_modes()
                     if library.inverse_one(X, m) is not None]
            if modes:
                break
        X, mode = X.tolist(), modes[0]
        print(f"| {name} | {1e6 * _projection(hand, X, mode):.1f} us | "
              f"{1e6 * _projection(library, X, mode):.1f} us |")
    print(f"\nWorst map ratio {worst:.2f} (target <= {TARGET}): "
          f"{'met' if worst <= TARGET else 'NOT met'}.")
    # the rounds interleave, so a load that changes during the run weighs on both columns
    print(f"Load average at the end: {load_average()}.")


if __name__ == "__main__":
    main()
