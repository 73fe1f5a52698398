"""Benchmark of the certified aspect map beside the corner-sampled one, side by side in one run.

Run as ``python benchmarks/certified.py [--rounds 3] [--baseline REV] [--no-baseline]``. Maps:

- the five-bar preset at the demo resolution (W depth 10, Q depth 9) and at depth 9 (Q depth 9),
- the 3-RPR preset at its default depth (6), with Q,

each built by ``free_aspects`` certified (the default) and ``method="sampled"`` (the corner-sampled
fast mode, the same finest cell) in this process, and by the ``moveplan`` package of git revision
REV (default 9031779, before certification) in a fresh process per round, extracted with
``git archive`` into a temporary directory. Every round builds every map once, in turn
(interleaved, so that a busy neighbour on this shared machine slows all of them alike); the
tables give the median and the minimum over the rounds, CPU (process) time first, the figure to
trust on a shared machine, and wall time. They print

- the build times, the ratio to the sampled map of the same resolution and to the baseline;
- the time split of each in-process build, measured by wrapping the functions ``free_aspects``
  calls: the workspace tree (``RegionTree.certify`` or ``RegionTree.build``), the components
  and the proven links (``_prove_links``, ``_aspects_of``), the joint space
  (``cover_joint_space``) and the rest; with the interval enclosures
  (``ChartFunctions.box_statuses``): calls, boxes (one box is a cell in one working mode),
  time, cost per box and per tree cell evaluated;
- the measure bounds (inner, outer) of W and W_F and their width as a % of W (proven for the
  certified map; for the sampled map they are the corner samples' guess);
- per chart channel of the certified maps, the UNDECIDED volume (outer - inner) as a % of W
  and of the chart's estimate, and the aspect count range;
- with ``--profile``, a cProfile summary (own time) of one more certified build of the demo map.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import json
import pstats
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _machine import describe
from joint_space import baseline_tree, child

from moveplan.aspects import compute, free_aspects
from moveplan.aspects import joint_space as joint_space_module
from moveplan.geometry.charts import ChartFunctions
from moveplan.regions import RegionTree
from moveplan.robots import load_robot

BASELINE = "9031779"  # the last commit before certification, as joint_space.py's baseline
CONFIGS = (  # (name, robot, free_aspects keywords)
    ("five-bar d10 q9 (demo)", "fivebar", {"depth": 10, "q_depth": 9}),
    ("five-bar d9 q9", "fivebar", {"depth": 9, "q_depth": 9}),
    ("3-RPR d6 (default)", "rpr3", {}),
)
# certified / the corner-sampled map the target was set against (the baseline's, before
# certification), five-bar at the demo resolution; the ratio to this code's sampled map (itself
# faster since) is printed beside it
TARGET_RATIO = 2.0
TARGET_WIDTH = 1.0  # % of W, the proven bound width of W and W_F

# Runs in a child process whose cwd (first on sys.path) holds the baseline's moveplan.
WORKER = r"""
import json, sys, time
import moveplan
from moveplan.aspects import free_aspects
from moveplan.robots import load_robot

configs = json.loads(sys.argv[1])
for name in sorted({robot for robot, _ in configs}):  # warm-up: imports, caches
    free_aspects(load_robot(name), depth=4, min_depth=4, joint_space=False)
out = []
for robot_name, kwargs in configs:
    robot = load_robot(robot_name)
    c0, w0 = time.process_time(), time.perf_counter()
    amap = free_aspects(robot, **kwargs)
    out.append({"cpu": time.process_time() - c0, "wall": time.perf_counter() - w0,
                "aspects": len(amap.aspects), "W": list(amap.workspace_measure),
                "W_F": list(amap.free_workspace_measure)})
print(json.dumps({"package": moveplan.__file__, "results": out}))
"""


class Phases:
    """Times the phases of ``free_aspects`` while installed, by wrapping the functions it
    calls; a phase entered inside another (the Q trees' RegionTree.build inside the joint
    space) counts for the outer one. Also counts the boxes ChartFunctions.box_statuses
    encloses, and its time."""

    NAMES = ("tree", "links", "components", "joint space")

    def __init__(self) -> None:
        self.times: dict[str, list[float]] = {}
        self.active: str | None = None
        self.enclosure: dict[str, list] = {}  # phase -> [calls, boxes, wall, cpu]
        self._saved: list[tuple] = []

    def reset(self) -> None:
        self.times = {name: [0.0, 0.0] for name in self.NAMES}
        self.enclosure = {name: [0, 0, 0.0, 0.0] for name in self.NAMES}

    def _timed(self, phase: str, function):
        phases = self

        def wrapper(*args, **kwargs):
            if phases.active is not None:
                return function(*args, **kwargs)
            phases.active = phase
            w0, c0 = time.perf_counter(), time.process_time()
            try:
                return function(*args, **kwargs)
            finally:
                phases.times[phase][0] += time.perf_counter() - w0
                phases.times[phase][1] += time.process_time() - c0
                phases.active = None

        return wrapper

    def _patch(self, owner, name: str, value) -> None:
        self._saved.append((owner, name, owner.__dict__[name]))
        setattr(owner, name, value)

    def __enter__(self) -> Phases:
        self.reset()
        for name in ("certify", "build"):
            function = RegionTree.__dict__[name].__func__
            self._patch(RegionTree, name, classmethod(self._timed("tree", function)))
        self._patch(compute, "_prove_links", self._timed("links", compute._prove_links))
        self._patch(compute, "_aspects_of", self._timed("components", compute._aspects_of))
        self._patch(joint_space_module, "cover_joint_space",
                    self._timed("joint space", joint_space_module.cover_joint_space))
        original, phases = ChartFunctions.box_statuses, self

        def box_statuses(functions, lower, *args, **kwargs):
            w0, c0 = time.perf_counter(), time.process_time()
            try:
                return original(functions, lower, *args, **kwargs)
            finally:
                enclosure = phases.enclosure[phases.active or "tree"]
                enclosure[0] += 1
                enclosure[1] += len(lower)
                enclosure[2] += time.perf_counter() - w0
                enclosure[3] += time.process_time() - c0

        self._patch(ChartFunctions, "box_statuses", box_statuses)
        return self

    def __exit__(self, *_) -> None:
        for owner, name, value in reversed(self._saved):
            setattr(owner, name, value)
        self._saved.clear()


def build(robot, kwargs: dict, method: str, phases: Phases) -> dict:
    """One timed build with its phases."""
    with phases:
        w0, c0 = time.perf_counter(), time.process_time()
        amap = free_aspects(robot, method=method, **kwargs)
        wall, cpu = time.perf_counter() - w0, time.process_time() - c0
        split = {name: list(value) for name, value in phases.times.items()}
        enclosure = {name: list(value) for name, value in phases.enclosure.items()}
    return {"cpu": cpu, "wall": wall, "phases": split, "enclosure": enclosure, "map": amap}


def median_min(values) -> tuple[float, float]:
    return float(statistics.median(values)), float(min(values))


def bound_width(measure, w_estimate: float) -> float:
    """(outer - inner) as a % of W."""
    _, inner, outer = measure
    return 100.0 * (outer - inner) / w_estimate


def timing_table(runs: dict, configs, baseline: str | None) -> None:
    head = (f"{'map':24s} {'code':>9s} {'CPU s med':>9s} {'min':>7s} {'wall s med':>10s} "
            f"{'min':>7s} {'/sampled':>8s} {'/' + (baseline or 'base'):>8s} {'aspects':>7s} "
            f"{'proven':>6s}")
    print(head)
    print("-" * len(head))
    for name, _, _ in configs:
        sampled = statistics.median(r["cpu"] for r in runs[name, "sampled"])
        base = runs.get((name, baseline))
        base_cpu = statistics.median(r["cpu"] for r in base) if base else None
        for code in ("certified", "sampled", baseline):
            rows = runs.get((name, code))
            if not rows:
                continue
            cpu, cpu_min = median_min([r["cpu"] for r in rows])
            wall, wall_min = median_min([r["wall"] for r in rows])
            amap = rows[-1].get("map")
            aspects = len(amap.aspects) if amap is not None else rows[-1]["aspects"]
            proven = ("yes" if amap.certified else "no") if amap is not None else "-"
            to_base = f"{cpu / base_cpu:8.2f}" if base_cpu else f"{'-':>8s}"
            print(f"{name:24s} {code:>9s} {cpu:9.2f} {cpu_min:7.2f} {wall:10.2f} {wall_min:7.2f} "
                  f"{cpu / sampled:8.2f} {to_base} {aspects:7d} {proven:>6s}")
    print("CPU s: process time of one free_aspects call (median and min over the rounds); "
          "/sampled and /base: median CPU over that of the sampled map of the same resolution "
          "and of the baseline code; proven: AspectMap.certified (every count exact).")


def phase_table(runs: dict, configs) -> None:
    print()
    head = (f"{'map':24s} {'code':>9s} {'tree':>6s} {'links':>6s} {'comps':>6s} {'Q':>6s} "
            f"{'other':>6s} | {'calls':>5s} {'tree boxes':>10s} {'link boxes':>10s} "
            f"{'encl s':>7s} {'us/box':>6s} {'cells':>8s} {'us/cell':>7s}")
    print(head)
    print("-" * len(head))
    for name, _, _ in configs:
        for code in ("certified", "sampled"):
            rows = runs[name, code]
            phase = {p: statistics.median(r["phases"][p][1] for r in rows) for p in Phases.NAMES}
            other = statistics.median(r["cpu"] - sum(v[1] for v in r["phases"].values())
                                      for r in rows)
            last = rows[-1]["enclosure"]
            calls = sum(v[0] for v in last.values())
            boxes = sum(v[1] for v in last.values())
            seconds = statistics.median(sum(v[3] for v in r["enclosure"].values()) for r in rows)
            cells = rows[-1]["map"].w_tree.evaluations
            per_box = f"{1e6 * seconds / boxes:6.1f}" if boxes else f"{'-':>6s}"
            per_cell = f"{1e6 * seconds / cells:7.1f}" if boxes else f"{'-':>7s}"
            print(f"{name:24s} {code:>9s} {phase['tree']:6.2f} {phase['links']:6.2f} "
                  f"{phase['components']:6.2f} {phase['joint space']:6.2f} {other:6.2f} | "
                  f"{calls:5d} {last['tree'][1]:10d} {last['links'][1]:10d} {seconds:7.2f} "
                  f"{per_box} {cells:8d} {per_cell}")
    print("CPU s per phase (median over the rounds): tree = the workspace tree (RegionTree."
          "certify or .build); links = the connection proofs (_prove_links, with the "
          "components it needs first, cached for the next phase); comps = the aspects' "
          "components and measures (_aspects_of); Q = the joint space (cover_joint_space); "
          "other = the rest of free_aspects. Right of |: ChartFunctions.box_statuses calls, the "
          "boxes it enclosed (one cell, or one piece of a link path, in one working mode) in the "
          "tree and in the link proofs, its CPU s, and that time per box and per W-tree cell "
          "classified.")


def bounds_table(runs: dict, configs, baseline: str | None) -> None:
    print()
    head = (f"{'map':24s} {'code':>9s} {'W':>9s} {'inner':>9s} {'outer':>9s} {'width %W':>8s} "
            f"{'W_F':>9s} {'inner':>9s} {'outer':>9s} {'width %W':>8s}")
    print(head)
    print("-" * len(head))
    for name, _, _ in configs:
        for code in ("certified", "sampled", baseline):
            rows = runs.get((name, code))
            if not rows:
                continue
            amap = rows[-1].get("map")
            w = amap.workspace_measure if amap is not None else rows[-1]["W"]
            wf = amap.free_workspace_measure if amap is not None else rows[-1]["W_F"]
            print(f"{name:24s} {code:>9s} {w[0]:9.3f} {w[1]:9.3f} {w[2]:9.3f} "
                  f"{bound_width(w, w[0]):8.3f} {wf[0]:9.3f} {wf[1]:9.3f} {wf[2]:9.3f} "
                  f"{bound_width(wf, w[0]):8.3f}")
    print("(estimate, inner, outer) measures; width = (outer - inner) as a % of W's estimate: "
          "proven bounds for the certified map, the corner samples' guess otherwise.")


def undecided_table(runs: dict, configs) -> None:
    print()
    for name, _, _ in configs:
        amap = runs[name, "certified"][-1]["map"]
        w = amap.workspace_measure[0]
        tree = amap.w_tree
        print(f"{name}, certified: UNDECIDED volume per chart channel")
        head = (f"  {'chart':12s} {'free est':>9s} {'undec %W':>8s} {'% chart':>7s} "
                f"{'count':>7s} | {'plain est':>9s} {'undec %W':>8s} {'% chart':>7s} "
                f"{'count':>7s}")
        print(head)
        print("  " + "-" * (len(head) - 2))
        for c, chart in enumerate(amap.charts):
            cells = []
            for free in (True, False):
                estimate, inner, outer = tree.measure(amap.layout.chart_channel(c, free))
                lo, hi = amap.chart_count(c, collisions=free).count_range
                share = 100.0 * (outer - inner) / estimate if estimate > 0 else float("nan")
                cells.append(f"{estimate:9.3f} {100.0 * (outer - inner) / w:8.3f} "
                             f"{share:7.2f} {f'[{lo},{hi}]':>7s}")
            print(f"  {chart.label():12s} {cells[0]} | {cells[1]}")
        for label, channel in (("W", amap.layout.workspace),
                               ("W_F", amap.layout.free_workspace)):
            estimate, inner, outer = tree.measure(channel)
            print(f"  {label:12s} {estimate:9.3f} {100.0 * (outer - inner) / w:8.3f} "
                  f"{100.0 * (outer - inner) / estimate:7.2f}")


def profile(robot, kwargs: dict, lines: int = 18) -> None:
    """The functions with the most own time in one certified build."""
    profiler = cProfile.Profile()
    profiler.enable()
    free_aspects(robot, **kwargs)
    profiler.disable()
    out = io.StringIO()
    pstats.Stats(profiler, stream=out).sort_stats("tottime").print_stats(lines)
    text = out.getvalue().splitlines()
    start = next(i for i, line in enumerate(text) if line.strip().startswith("ncalls"))
    print()
    print(f"profile of one certified build, {CONFIGS[0][0]} (own time, top {lines}):")
    root = str(Path(__file__).resolve().parents[1]) + "/"
    for line in text[start:]:
        if line.strip():
            print("  " + line.replace(root, ""))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--baseline", default=BASELINE, help="git revision (default: %(default)s)")
    parser.add_argument("--no-baseline", action="store_true", help="skip the baseline code")
    parser.add_argument("--profile", action="store_true",
                        help="profile one more certified build of the demo map")
    args = parser.parse_args(argv)
    baseline = None if args.no_baseline else args.baseline
    started = time.perf_counter()
    print(f"machine: {describe()}")
    print(f"{args.rounds} rounds; each builds every map once, in turn (certified, sampled, then "
          f"the baseline {baseline or '(none)'} in a fresh process)")
    robots = {name: load_robot(name) for name in {robot for _, robot, _ in CONFIGS}}
    phases = Phases()
    for robot in robots.values():  # warm-up: imports and caches, for both methods
        for method in ("certified", "sampled"):
            free_aspects(robot, depth=4, min_depth=4, joint_space=False, method=method)
    runs: dict[tuple[str, str], list[dict]] = {}
    with tempfile.TemporaryDirectory() as scratch:
        old_root = baseline_tree(baseline, Path(scratch)) if baseline else None
        for _ in range(args.rounds):
            for name, robot_name, kwargs in CONFIGS:
                for method in ("certified", "sampled"):
                    result = build(robots[robot_name], kwargs, method, phases)
                    runs.setdefault((name, method), []).append(result)
                    if len(runs[name, method]) > 1:  # keep the last map only
                        runs[name, method][-2].pop("map", None)
            if old_root is not None:
                answer = child(WORKER, old_root,
                               json.dumps([[robot, kwargs] for _, robot, kwargs in CONFIGS]))
                if not answer["package"].startswith(str(old_root)):
                    raise SystemExit(f"the baseline child imported {answer['package']}, not "
                                     f"the code of {baseline}")
                for (name, _, _), result in zip(CONFIGS, answer["results"]):
                    runs.setdefault((name, baseline), []).append(result)
    print()
    timing_table(runs, CONFIGS, baseline)
    phase_table(runs, CONFIGS)
    bounds_table(runs, CONFIGS, baseline)
    undecided_table(runs, CONFIGS)
    demo = CONFIGS[0][0]
    cert = statistics.median(r["cpu"] for r in runs[demo, "certified"])
    sampled = statistics.median(r["cpu"] for r in runs[demo, "sampled"])
    amap = runs[demo, "certified"][-1]["map"]
    w = amap.workspace_measure[0]
    widths = (bound_width(amap.workspace_measure, w), bound_width(amap.free_workspace_measure, w))
    print()
    print(f"five-bar at the demo resolution: certified / sampled (this code) = "
          f"{cert / sampled:.2f}", end="")
    if baseline:
        before = statistics.median(r["cpu"] for r in runs[demo, baseline])
        print(f"; certified / {baseline}'s corner-sampled map (the target's reference) = "
              f"{cert / before:.2f} (target <= {TARGET_RATIO:g}: "
              f"{'met' if cert / before <= TARGET_RATIO else 'MISSED'})", end="")
    print(f"; proven bound width W {widths[0]:.3f} %, W_F {widths[1]:.3f} % of W (target <= "
          f"{TARGET_WIDTH:g} %: {'met' if max(widths) <= TARGET_WIDTH else 'MISSED'})")
    rpr3 = CONFIGS[2][0]
    if baseline:
        new = statistics.median(r["cpu"] for r in runs[rpr3, "certified"])
        old = statistics.median(r["cpu"] for r in runs[rpr3, baseline])
        print(f"3-RPR preset map: certified {new:.2f} s vs {baseline} {old:.2f} s CPU "
              f"(target: no slower: {'met' if new <= old else 'MISSED'})")
    if args.profile:
        profile(robots[CONFIGS[0][1]], CONFIGS[0][2])
    print(f"total {time.perf_counter() - started:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
