"""Benchmark of moveplan.geometry.collision: throughput of the numpy and python-fcl backends.

Run as ``python benchmarks/collision.py`` (a few minutes). For the paper's five-bar, for the
same five-bar with link and platform radii and two obstacles (a circle and a non-convex polygon),
and for the preset Delta with two box obstacles (moveplan.geometry.collision3d: capsules, plates,
boxes), it times

- ``CollisionChecker.collision_free`` (the verdict that aspects and planning use) on
  N = 10^3 ... 10^6 random valid configurations, fed in batches of at most ``BATCH`` (one call
  on 10^6 configurations needs several GB of temporaries and runs 2-3x slower), best of a few
  runs for the small N;
- ``FCLCollisionChecker.check`` (``FCLCollisionChecker3D.check`` for the Delta: two collision
  managers, objects moved by transforms) on 10^3 configurations, best of 2 (fcl has no batch
  interface, so it loops in Python and its cost per configuration does not depend on N),

and prints configurations per second with the ratio numpy / fcl side by side. At N = 10^3 it
also counts the pair verdicts on which the two backends agree (pairs within 1e-6 of contact are
left out). docs/design.md section 6 target: 10^6 configurations in a few seconds; issue 15:
>= 10^5 Delta configurations per second with two box obstacles.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

SIZES = (10**3, 10**4, 10**5, 10**6)
N_FCL = 10**3
BATCH = 2**16
FCL_BAND = 1e-6  # clearances this close to contact are not compared between backends


def robots():
    from moveplan.robots import FiveBar, Obstacle

    obstacles = (
        Obstacle("circle", center=(2.0, 5.0), radius=1.5, name="pillar"),
        Obstacle("polygon", points=((6.0, 3.0), (10.0, 3.0), (10.0, 7.0), (9.0, 7.0),
                                    (9.0, 4.0), (6.0, 4.0)), name="wall"),
    )
    from moveplan.robots import load_robot

    return {
        "preset": FiveBar.preset(),
        "radii + 2 obstacles": FiveBar(link_radius=0.3, platform_radius=0.5,
                                       obstacles=obstacles),
        "delta + 2 boxes": load_robot(DELTA_TWO_BOXES),
    }


#: the preset Delta with two box obstacles in its lower workspace (one rotated)
DELTA_TWO_BOXES = {"type": "delta", "obstacles": [
    {"type": "box", "name": "crate", "center": [0.0, -0.05, -0.93], "size": [0.16, 0.3, 0.2]},
    {"type": "box", "name": "shelf", "center": [-0.3, 0.25, -0.8], "size": [0.2, 0.2, 0.3],
     "rotation": [[0.8, -0.6, 0.0], [0.6, 0.8, 0.0], [0.0, 0.0, 1.0]]}]}


def configurations(robot, n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """n valid configurations: random poses in the workspace box, random working modes."""
    rng = np.random.default_rng(seed)
    bounds = robot.workspace_bounds
    modes = robot.working_modes()
    X_out, q_out, have = [], [], 0
    while have < n:
        X = rng.uniform(bounds[:, 0], bounds[:, 1], size=(2 * n, len(bounds)))
        pick = rng.integers(0, len(modes), len(X))
        q = np.full_like(X, np.nan)
        for k, mode in enumerate(modes):
            rows = pick == k
            q[rows], _ = robot.inverse(X[rows], mode)
        ok = np.isfinite(q).all(axis=1)
        X_out.append(X[ok])
        q_out.append(q[ok])
        have += int(ok.sum())
    return np.concatenate(X_out)[:n], np.concatenate(q_out)[:n]


def best_time(function, repeats: int):
    """(best wall time of ``repeats`` calls, the last result)."""
    best, result = np.inf, None
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        best = min(best, time.perf_counter() - start)
    return best, result


def batched(function, X: np.ndarray, q: np.ndarray) -> np.ndarray:
    return np.concatenate([function(X[i:i + BATCH], q[i:i + BATCH])
                           for i in range(0, len(X), BATCH)])


def main() -> int:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from moveplan.geometry.collision import CollisionChecker, FCLCollisionChecker
    from moveplan.geometry.collision3d import FCLCollisionChecker3D

    header = (f"{'robot':<21}{'pairs':>6}{'N':>10}{'numpy /s':>12}{'fcl /s':>10}"
              f"{'numpy/fcl':>11}{'free':>9}{'fcl agrees':>16}")
    print(header)
    print("-" * len(header))
    total = time.perf_counter()
    for name, robot in robots().items():
        checker = CollisionChecker(robot)
        X_all, q_all = configurations(robot, max(SIZES))
        checker.collision_free(X_all[:10], q_all[:10])  # plan the pairs outside the timing

        fcl_checker = (FCLCollisionChecker3D if robot.spatial else FCLCollisionChecker)(robot)
        X_f, q_f = X_all[:N_FCL], q_all[:N_FCL]
        seconds, hits = best_time(lambda check=fcl_checker.check, X=X_f, q=q_f: check(X, q), 2)
        fcl_rate = N_FCL / seconds
        report = checker.check(X_f, q_f)
        compared = np.abs(report.clearance) > FCL_BAND
        agree = np.count_nonzero(hits[compared] == report.colliding[compared])

        for n in SIZES:
            X, q = X_all[:n], q_all[:n]
            repeats = 5 if n <= 10**4 else 2 if n <= 10**5 else 1
            seconds, free = best_time(lambda X=X, q=q, check=checker.collision_free:
                                      batched(check, X, q), repeats)
            rate = n / seconds
            fcl_text = f"{fcl_rate:>10.3g}" if n == N_FCL else f"{'':>10}"
            agree_text = f"{agree:>9}/{compared.sum():<6}" if n == N_FCL else ""
            print(f"{name:<21}{len(checker.pairs):>6}{n:>10}{rate:>12.3g}{fcl_text}"
                  f"{rate / fcl_rate:>11.0f}{free.mean():>9.1%}{agree_text}", flush=True)
    print(f"\nnumpy: CollisionChecker.collision_free in batches of {BATCH}; fcl: "
          f"FCLCollisionChecker.check on {N_FCL} configurations (its rate is used for every N)."
          f"\nfree: share of collision-free configurations. Total time "
          f"{time.perf_counter() - total:.1f} s.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
