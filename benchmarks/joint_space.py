"""Benchmark of the joint-space coverage of the 3-RPR preset, today's code against a baseline.

Run as ``python benchmarks/joint_space.py [--depths 5 6 7] [--baseline REV] [--repeat N]``.
The baseline is the ``moveplan`` package of git revision REV (default: the last commit before
the fast joint-space coverage), extracted into a temporary directory; each (code, depth) runs
in a fresh process, one after the other, so the two are measured side by side on the same
machine in one run. For each depth it prints

- the workspace tree alone (W: octree, components) and the whole map (W and Q, free and
  plain aspects), best of N, CPU (process) time and wall time; Q = whole - W, and Q / W;
- the predicate evaluations of the W and Q trees;
- the peak resident memory of the process (ru_maxrss), whose largest build is the whole map;

then, per depth, the largest relative difference between the two codes over the Q and Q_F
measures and every aspect's Q measure (they should differ by rounding only), and last the
direct kinematics alone on the Q-tree lattice points of depth 6.

CPU time is the figure to trust on a shared machine: wall time includes waiting for the core.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tarfile
import tempfile
from io import BytesIO
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BASELINE = "9031779"  # the last commit before the fast joint-space coverage
TARGETS = {6: 5.0, 7: 20.0}  # whole map, seconds (issue 14)

# Runs in the child process, with the code under test first on sys.path (its cwd).
WORKER = r"""
import json, resource, sys, time
import numpy as np
from moveplan.aspects import free_aspects
from moveplan.robots import load_robot

depth, repeat = int(sys.argv[1]), int(sys.argv[2])
robot = load_robot("rpr3")

def best(build):
    cpu, wall, result = [], [], None
    for _ in range(repeat):
        c0, w0 = time.process_time(), time.perf_counter()
        result = build()
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - w0)
    return min(cpu), min(wall), result

w_cpu, w_wall, _ = best(lambda: free_aspects(robot, depth=depth, joint_space=False))
all_cpu, all_wall, amap = best(lambda: free_aspects(robot, depth=depth))
data = amap.to_json()
print(json.dumps({
    "w_cpu": w_cpu, "w_wall": w_wall, "all_cpu": all_cpu, "all_wall": all_wall,
    "rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    "w_evaluations": data["tree"]["w_evaluations"],
    "q_evaluations": data["tree"]["q_evaluations"],
    "measures": [data["joint_space_measure"], data["free_joint_space_measure"]]
                + [a["q_measure"] for a in data["aspects"] + data["plain_aspects"]],
}))
"""

DIRECT = r"""
import json, sys, time
import numpy as np
from moveplan.aspects import free_aspects
from moveplan.robots import load_robot

robot = load_robot("rpr3")
lattice = []
direct = robot.direct
robot.direct = lambda q: (lattice.append(np.array(q)), direct(q))[1]
free_aspects(robot, depth=6)
del robot.direct
q = np.concatenate(lattice)
robot.direct(q[:100])
times = []
for _ in range(int(sys.argv[1])):
    c0 = time.process_time()
    X, valid = robot.direct(q)
    times.append(time.process_time() - c0)
print(json.dumps({"rows": len(q), "cpu": min(times), "modes": int(valid.sum())}))
"""


def baseline_tree(revision: str, into: Path) -> Path:
    """Extract the ``moveplan`` package of ``revision`` into ``into``; returns ``into``."""
    try:
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", revision, "moveplan"],
                                 capture_output=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError) as error:
        detail = getattr(error, "stderr", b"") or b""
        raise SystemExit(f"cannot extract baseline revision {revision!r} with git archive: "
                         f"{detail.decode().strip() or error}") from None
    with tarfile.open(fileobj=BytesIO(archive)) as tar:
        tar.extractall(into, filter="data")
    return into


def child(code: str, root: Path, *args) -> dict:
    """Run ``code`` in a fresh interpreter whose first sys.path entry is ``root``."""
    env = {**os.environ, "PYTHONPATH": ""}
    run = subprocess.run([sys.executable, "-c", code, *map(str, args)], cwd=root, env=env,
                         capture_output=True, text=True)
    if run.returncode != 0:
        raise SystemExit(f"benchmark child failed in {root} (exit {run.returncode}):\n"
                         f"{run.stderr.strip()}")
    return json.loads(run.stdout.strip().splitlines()[-1])


def relative_difference(old: list, new: list) -> float:
    pairs = [(a, b) for a, b in zip(old, new) if a is not None and b is not None]
    if len(old) != len(new) or len(pairs) != len(old):
        return float("inf")
    return max((abs(a - b) / max(abs(a), abs(b)) for a, b in pairs if a != b), default=0.0)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--depths", type=int, nargs="+", default=[5, 6, 7])
    parser.add_argument("--baseline", default=BASELINE, help="git revision (default: %(default)s)")
    parser.add_argument("--repeat", type=int, default=2, help="builds per figure, best kept "
                        "(the baseline's depth >= 7 once: it takes minutes)")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as scratch:
        old_root = baseline_tree(args.baseline, Path(scratch))
        codes = (("old", old_root), ("new", ROOT))
        print(f"3-RPR preset, whole aspect map: old = {args.baseline}, new = working tree; "
              f"best of {args.repeat}, CPU s (wall s)")
        head = (f"{'d':>2} {'code':>4} {'W s':>13} {'Q s':>13} {'whole s':>13} {'Q/W':>5} "
                f"{'W evals':>8} {'Q evals':>8} {'peak RSS MiB':>12}")
        print(head)
        print("-" * len(head))
        results = {}
        for depth in args.depths:
            for name, root in codes:
                repeat = 1 if name == "old" and depth >= 7 else args.repeat
                r = child(WORKER, root, depth, repeat)
                results[depth, name] = r
                q_cpu, q_wall = r["all_cpu"] - r["w_cpu"], r["all_wall"] - r["w_wall"]
                print(f"{depth:2d} {name:>4} {r['w_cpu']:5.2f} ({r['w_wall']:5.2f}) "
                      f"{q_cpu:5.2f} ({q_wall:5.2f}) {r['all_cpu']:5.2f} ({r['all_wall']:5.2f}) "
                      f"{q_cpu / r['w_cpu']:5.1f} {r['w_evaluations']:8d} "
                      f"{r['q_evaluations']:8d} {r['rss_mib']:12.0f}",
                      flush=True)
        print()
        for depth in args.depths:
            old, new = results[depth, "old"], results[depth, "new"]
            target = TARGETS.get(depth)
            verdict = (f"; target < {target:g} s: {'met' if new['all_cpu'] < target else 'MISSED'}"
                       if target else "")
            print(f"depth {depth}: whole map {old['all_cpu'] / new['all_cpu']:.1f}x faster, "
                  f"Q {(old['all_cpu'] - old['w_cpu']) / (new['all_cpu'] - new['w_cpu']):.1f}x "
                  f"faster{verdict}; largest relative difference of Q, Q_F and the aspects' Q "
                  f"measures {relative_difference(old['measures'], new['measures']):.1e}")
        print()
        direct = {name: child(DIRECT, root, args.repeat) for name, root in codes}
        print(f"direct kinematics alone, the {direct['new']['rows']:,} Q-tree lattice points of "
              f"depth 6: old {direct['old']['cpu']:.2f} s, new {direct['new']['cpu']:.2f} s CPU "
              f"({direct['old']['cpu'] / direct['new']['cpu']:.1f}x); assembly modes found "
              f"{direct['old']['modes']:,} / {direct['new']['modes']:,}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
