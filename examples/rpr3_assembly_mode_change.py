"""A non-singular change of assembly mode of the cuspidal 3-RPR, planned and certified.

    python examples/rpr3_assembly_mode_change.py [OUT_DIR]

For the joint values rho = (14.98, 15.38, 12.00) the classic 3-RPR (Innocenti & Parenti-Castelli)
has six assembly modes; two of them, p = (14.674, -3.013), phi = 122.2 deg and
p = (-5.496, -13.935), phi = -2.7 deg, both have det A > 0 and lie in the same aspect. The robot
can therefore go from one to the other without crossing a parallel singularity: moveplan plans
that motion with OMPL inside the aspect, certifies that det A keeps its sign along the whole
path, and draws the motion and its joint trajectory, which starts and ends at the same rho.

Collisions are ignored, as in the classical analysis of this pair (an aspect here is a plain
aspect, singularities only): the published start pose itself collides (the platform meets the
base point A1), so with collisions counted no free aspect holds it. The script says so, with
how many states of the motion collide, and so does the figure's title.

The planner is plan()'s default, PRM, drawing its milestones from the aspect sampler (poses from
the map's leaves proven inside the aspect, most of them along the map's route between the two
assembly modes). The planner stops on a time limit, so the script tries a few seeds, keeps the
first solved and certified path, and exits with status 1 (saying why) when none gives one.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.figure import Figure

from moveplan.aspects import free_aspects
from moveplan.certify import certify_path
from moveplan.core.files import atomic_write
from moveplan.planning import plan
from moveplan.plot import legend, plot_motion
from moveplan.robots import load_robot

matplotlib.use("Agg")

START = (14.674, -3.013, np.radians(122.2))
GOAL = (-5.496, -13.935, np.radians(-2.7))
SEEDS = (1, 2, 3, 4, 5)  # tried in turn until one gives a certified path
TIME = 5.0  # seconds per planner run (plan() makes up to 3 runs per leg)


def _plan(robot, amap):
    """A solved, certified plan from START to GOAL, or None after every seed failed."""
    for seed in SEEDS:
        result = plan(robot, START, GOAL, aspect_map=amap, seed=seed, time=TIME,
                      collisions=False, sampler="aspect")
        print(f"plan (seed {seed}): {result.status}: {result.reason} ({len(result.X)} states, "
              f"{result.time_s:.1f} s, planner {result.planner} with the {result.sampler} "
              "sampler)")
        if result.solved and result.verification and result.verification["certified"]:
            return result
    return None


def main(out_dir: str = "rpr3-assembly-mode-change") -> int:
    robot = load_robot("rpr3")
    amap = free_aspects(robot, depth=7, joint_space=False)
    rho = robot.inverse(np.array([START, GOAL]), robot.working_modes()[0])[0]
    print(f"rho at the two poses: {np.round(rho, 3).tolist()}")
    _, valid = robot.direct(rho[:1])
    print(f"{int(valid.sum())} assembly modes for that rho")
    result = _plan(robot, amap)
    if result is None:
        print(f"no certified path with seeds {SEEDS} ({TIME:g} s per run): nothing drawn",
              file=sys.stderr)
        return 1
    cert = certify_path(robot, result.X, charts=[(result.working_mode, result.det_sign)],
                        collisions=False)
    det = robot.det_A(result.X, result.q)
    if not (cert.feasible and cert.proof and np.all(np.sign(det) == result.det_sign)):
        print("the planned path failed its independent certification", file=sys.stderr)
        return 1
    print(f"certified: {cert.feasible}; det A in [{det.min():.4g}, {det.max():.4g}] "
          f"(sign {result.det_sign:+d} throughout); max |F| = "
          f"{np.abs(robot.constraint(result.X, result.q)).max():.2e}")
    print(collision_note(robot, result.X, result.q))
    figure = Figure(figsize=(12, 6.2), layout="constrained")
    left, right = figure.subplots(1, 2)
    plot_motion(robot, result.X, result.q, ax=left, poses=8)
    left.set_aspect("equal")
    legend(left, outside=False, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=3,
           fontsize="x-small", frameon=False)
    left.set_title("Non-singular assembly-mode change (det A > 0 throughout)\n"
                   "collisions ignored: the start pose itself collides", fontsize="medium")
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(result.X[:, :2], axis=0),
                                                        axis=1))])
    for j, name in enumerate(robot.joint_names):
        right.plot(s, result.q[:, j], label=name)
    right.plot(s, np.degrees(result.X[:, 2]) / 10, "k--", label="phi / 10 (deg)")
    right.set_xlabel("platform path length (length)")
    right.set_ylabel("leg length rho (length); phi / 10 (deg)")
    right.legend()
    right.set_title("Joint trajectory: same rho at both ends")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    with atomic_write(out / "assembly_mode_change.png", "wb") as handle:
        figure.savefig(handle, format="png", dpi=110, bbox_inches="tight")
    print(f"wrote {out / 'assembly_mode_change.png'}")
    return 0


def collision_note(robot, X, q) -> str:
    """How the motion fares with collisions counted: the planning above ignores them."""
    from moveplan.geometry.collision import CollisionChecker

    report = CollisionChecker(robot).check(X, q)
    colliding = ~report.collision_free
    start = [f"{a}/{b}" for (a, b), hit in zip(report.pairs, report.colliding[0]) if hit]
    return (f"collisions ignored (the classical analysis): {int(colliding.sum())} of {len(X)} "
            f"states collide, the start pose among them ({', '.join(start) or 'none'})"
            if colliding[0] else f"collisions ignored: {int(colliding.sum())} of {len(X)} "
            "states collide")


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:2]))
