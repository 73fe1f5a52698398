"""Six degrees of freedom: the Gough-Stewart platform proven where no map can reach.

Run as ``python benchmarks/verify.py [--quick]``. On the preset ``gough`` it measures, each
beside what a dense floating-point sampling of the same question finds:

1. ``verify`` of the nominal workspace (x, y in [-0.1, 0.1] m, z in [0.95, 1.15] m, roll,
   pitch, yaw in [-10, 10] deg), target under 10 s, beside the float checks of a 7^6 grid of
   the box (every watched function of the chart at every grid pose);
2. ``largest_box`` about the home pose, grown uniformly on the unit box (0.1 m, 0.1 m, 0.1 m,
   10 deg, 10 deg, 10 deg), beside the largest scale at which no random sample fails;
3. ``certify_path`` of a 1,000-vertex motion-cueing path (sinusoids within the nominal
   workspace), target under 0.5 s, and a yaw sweep at the home height through 90 deg on the
   preset with wide strokes and no cones (Fichter's singularity);
4. ``plan`` of 20 queries in the nominal workspace (start and goal drawn at random, seeded),
   median time, solved and certified count.

Times are wall-clock seconds of one process (best of ``--rounds``), on a machine shared with
other jobs: its load average is printed.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from benchmarks._machine import load_average, machine  # noqa: E402
from moveplan.certify import certify_path  # noqa: E402
from moveplan.geometry.charts import ChartFunctions  # noqa: E402
from moveplan.robots import load_robot  # noqa: E402
from moveplan.robots.base import chart_label  # noqa: E402
from moveplan.verification import largest_box, verify  # noqa: E402

DEG = np.pi / 180
NOMINAL = np.array([[-0.1, 0.1], [-0.1, 0.1], [0.95, 1.15], [-10 * DEG, 10 * DEG],
                    [-10 * DEG, 10 * DEG], [-10 * DEG, 10 * DEG]])
HOME = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
UNIT = np.array([0.1, 0.1, 0.1, 10 * DEG, 10 * DEG, 10 * DEG])


def wide_gough() -> dict:
    """The preset with strokes [0.5, 3] m and no joint cones (yaw = 90 deg is then reached)."""
    data = json.loads((ROOT / "moveplan/robots/presets/gough.json").read_text())
    for leg in data["legs"]:
        leg["limits"] = [0.5, 3.0]
        leg.pop("cone_deg")
    return data


def in_chart(functions: ChartFunctions, X: np.ndarray, sign: int, chunk: int = 20000
             ) -> np.ndarray:
    """Floating-point verdicts (N,) bool: every watched function of the chart (working mode 0,
    det sign ``sign``) > 0 at X."""
    idx = functions.chart_functions(sign, True)
    out = np.empty(len(X), dtype=bool)
    for start in range(0, len(X), chunk):
        values = functions.point_values(X[start:start + chunk], 0, True)
        out[start:start + chunk] = (values[idx] > 0).all(axis=0)
    return out


def grid(box: np.ndarray, per_axis: int) -> np.ndarray:
    axes = [np.linspace(lo, hi, per_axis) for lo, hi in box]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(box))


def best(call, rounds: int):
    times, result = [], None
    for _ in range(rounds):
        began = time.perf_counter()
        result = call()
        times.append(time.perf_counter() - began)
    return min(times), result


def cueing_path(vertices: int = 1000) -> np.ndarray:
    t = np.linspace(0.0, 1.0, vertices)
    amplitude = 8 * DEG
    return np.column_stack([
        0.08 * np.sin(2 * np.pi * 3 * t), 0.08 * np.sin(2 * np.pi * 2 * t + 1.0),
        1.05 + 0.08 * np.sin(2 * np.pi * 5 * t), amplitude * np.sin(2 * np.pi * 4 * t),
        amplitude * np.sin(2 * np.pi * 3 * t + 0.5), amplitude * np.sin(2 * np.pi * 2 * t + 2)])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--quick", action="store_true", help="fewer samples, no planning")
    args = parser.parse_args()
    robot = load_robot("gough")
    functions = ChartFunctions(robot)
    print(f"Machine: {machine()}; load average {load_average()}\n")
    print("| question | moveplan (proven) | time | dense float sampling (found) | time |")
    print("| --- | --- | --- | --- | --- |")

    # 1. the nominal workspace
    seconds, result = best(lambda: verify(robot, NOMINAL), args.rounds)
    per_axis = 5 if args.quick else 7
    began = time.perf_counter()
    poses = grid(NOMINAL, per_axis)
    sampled = in_chart(functions, poses, -1)
    sampled_s = time.perf_counter() - began
    print(f"| nominal workspace | {result.status}, chart {chart_label(*result.chart)}, "
          f"{result.boxes} boxes | {seconds:.2f} s (target < 10 s) | "
          f"{int(sampled.sum())} of {len(poses)} grid poses in the chart | {sampled_s:.2f} s |")

    # 2. the largest box about the home pose
    seconds, result = best(lambda: largest_box(robot, HOME, unit=UNIT, iterations=8), 1)
    a = result.around
    rng = np.random.default_rng(0)
    count = 2000 if args.quick else 20000
    unit_samples = np.concatenate([rng.uniform(-1, 1, (count, 6)),
                                   grid(np.array([[-1.0, 1.0]] * 6), 2)])
    began = time.perf_counter()
    low, high = 0.0, 2.0
    for _ in range(12):
        middle = 0.5 * (low + high)
        if in_chart(functions, HOME + middle * unit_samples * UNIT, -1).all():
            low = middle
        else:
            high = middle
    sampled_s = time.perf_counter() - began
    upper = (f"refuted at {a['scale_refuted']:.4f}" if a["scale_refuted"] is not None
             else f"not proven at {a['scale_upper']:.4f}")
    print(f"| largest box about home, grown uniformly (unit 0.1 m, 10 deg) | scale "
          f"{a['scale']:.4f} proven, {upper} | {seconds:.2f} s | no sample fails up to scale "
          f"{low:.4f} ({len(unit_samples)} samples per scale) | {sampled_s:.2f} s |")

    # 3. paths
    path = cueing_path()
    certify_path(robot, path)  # (warm: the first call builds the chart functions)
    seconds, cert = best(lambda: certify_path(robot, path), max(args.rounds, 3))
    began = time.perf_counter()
    dense = np.concatenate([path[:-1] + f * (path[1:] - path[:-1])
                            for f in np.linspace(0, 1, 10, endpoint=False)] + [path[-1:]])
    ok = in_chart(functions, dense, cert.det_sign or -1)
    sampled_s = time.perf_counter() - began
    print(f"| 1,000-vertex motion-cueing path | {'feasible' if cert.feasible else 'infeasible'}"
          f", proof {cert.proof} | {seconds * 1e3:.0f} ms (target < 500 ms) | "
          f"{int(ok.sum())} of {len(dense)} samples in the chart | {sampled_s * 1e3:.0f} ms |")
    wide = load_robot(wide_gough())
    sweep = np.zeros((2, 6))
    sweep[:, 2] = 1.0
    sweep[:, 5] = [0.0, 120 * DEG]
    seconds, cert = best(lambda: certify_path(wide, sweep), args.rounds)
    v = next(c.violation for c in cert.candidates if c.det_sign == -1)
    print(f"| yaw 0 to 120 deg at z = 1 (wide strokes, no cones) | "
          f"{'feasible' if cert.feasible else 'infeasible'}: {v.reason} at yaw "
          f"{v.X[5] / DEG:.6f} deg | {seconds * 1e3:.0f} ms | det A at yaw = 90 deg: "
          f"{_det_at(wide, 90 * DEG):.2e} | - |")

    if not args.quick:
        _planning(robot)


def _det_at(robot, yaw: float) -> float:
    X = np.array([[0.0, 0.0, 1.0, 0.0, 0.0, yaw]])
    q, _ = robot.inverse(X, robot.working_modes()[0])
    A, _ = robot.jacobians(X, q)
    return float(np.linalg.det(A)[0])


def _planning(robot) -> None:
    from moveplan.planning import plan

    rng = np.random.default_rng(7)
    times, solved, certified = [], 0, 0
    statuses = []
    for k in range(20):
        start, goal = (NOMINAL[:, 0] + (NOMINAL[:, 1] - NOMINAL[:, 0]) * rng.random((2, 6)))
        result = plan(robot, start, goal, seed=k + 1, time=5.0)
        times.append(result.time_s)
        statuses.append(result.status)
        solved += result.status == "solved"
        certified += bool(result.verification and result.verification.get("certified"))
    print(f"| plan, 20 random queries in the nominal workspace | {solved}/20 solved, "
          f"{certified}/20 certified | median {statistics.median(times):.2f} s, max "
          f"{max(times):.2f} s (target median < 1 s) | - | - |")


if __name__ == "__main__":
    main()
