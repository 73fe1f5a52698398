"""A Delta robot's pick-and-place cycle past a crate, planned in one free aspect and certified.

    python examples/delta_pick_and_place.py [OUT_DIR]

The preset Delta (R = 0.20, r = 0.05, L_a = 0.30, L_b = 0.80 m) works above two conveyors; a
crate stands between the pick position on the first and the place position on the second.
moveplan computes the certified free aspects, finds the one that holds both positions (the
usual lower working mode (-,-,-), det A < 0), plans pick -> place -> pick with OMPL inside it
and certifies the motion (proven: no singularity, no collision, within the joint limits). The
straight pick-to-place line is certified infeasible, with the place where it first fails: it
runs into the crate. Figures: the cycle in 3-D, a z-slice of the aspect with both paths, and an
animated GIF of the motion, and the free aspects as voxels.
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
from moveplan.plot import draw_path, legend, plot_w_aspects
from moveplan.plot.spatial import aspects_3d_figure, plot_motion_3d, save_animation_3d
from moveplan.robots import load_robot

matplotlib.use("Agg")

PICK = (-0.30, -0.05, -0.93)
PLACE = (0.30, -0.05, -0.93)
ROBOT = {
    "type": "delta",
    "obstacles": [
        {"type": "box", "name": "conveyor_in", "center": [-0.30, 0.0, -1.03],
         "size": [0.18, 0.9, 0.04]},
        {"type": "box", "name": "conveyor_out", "center": [0.30, 0.0, -1.03],
         "size": [0.18, 0.9, 0.04]},
        {"type": "box", "name": "crate", "center": [0.0, -0.05, -0.93],
         "size": [0.16, 0.30, 0.20]},
    ],
}


def _save(figure, path: Path) -> None:
    with atomic_write(path, "wb") as handle:
        figure.savefig(handle, format="png", dpi=110, bbox_inches="tight")
    print(f"wrote {path}")


def main(out_dir: str = "delta-pick-and-place") -> None:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    robot = load_robot(ROBOT)
    amap = free_aspects(robot, joint_space=False)
    print(amap.headline())
    _save(aspects_3d_figure(amap, "Free W-aspects of the Delta with conveyors and a crate "
                                  "(proven cells)"), out / "delta_aspects_3d.png")
    ends = np.array([PICK, PLACE])
    common = set(amap.aspect_ids(ends[:1])[0]) & set(amap.aspect_ids(ends[1:])[0])
    print(f"free aspects holding the pick and the place positions: {sorted(common)}")

    # the straight line: certified infeasible, and where
    line = np.linspace(PICK, PLACE, 50)
    straight = certify_path(robot, line, aspect_map=amap)
    lower = next(c for c in straight.candidates if tuple(c.working_mode) == (-1, -1, -1)
                 and c.det_sign < 0)
    v = lower.violation
    print(f"straight line: feasible={straight.feasible} (proof: {straight.proof}); in "
          f"(-,-,-) det- it fails at t = {v.t:.3f}, X = ({', '.join(f'{c:.3f}' for c in v.X)})"
          f": {v.reason} ({v.detail})")

    # the cycle: pick -> place -> pick, planned inside one free aspect and certified
    result = plan(robot, PICK, PICK, via=[PLACE], aspect_map=amap, seed=3, time=2.0)
    print(f"plan: {result.status}, aspect A{result.aspect}, {len(result.X)} states, "
          f"proof: {result.proof} ({result.time_s:.1f} s)")
    if not result.solved:
        return
    cycle = certify_path(robot, result.X, charts=[(result.working_mode, result.det_sign)])
    clearance = robot_clearance(robot, result.X, result.q)
    print(f"cycle certified: {cycle.feasible} (proof: {cycle.proof}); "
          f"min |det A| = {np.abs(robot.det_A(result.X, result.q)).min():.3g}, "
          f"min clearance = {clearance:.3f} m")

    figure = Figure(figsize=(13, 6), layout="constrained")
    left = figure.add_subplot(1, 2, 1, projection="3d")
    left.view_init(elev=16, azim=-72)
    plot_motion_3d(robot, result.X, result.q, ax=left, poses=5)
    left.plot(*line.T, ":", color="k", lw=1.5, label="straight line")
    left.scatter(*v.X, s=60, color="C3", marker="x", label="straight line fails")
    left.legend(loc="upper left", fontsize="small")
    left.set_title(f"Certified pick-and-place cycle in free aspect A{result.aspect}")
    right = figure.add_subplot(1, 2, 2)
    plot_w_aspects(amap, result.working_mode, result.det_sign, ax=right, axis=1,
                   value=PICK[1], show_legend=False,
                   avoid=np.stack([result.X[:-1, [0, 2]], result.X[1:, [0, 2]]], axis=1))
    right.plot(line[:, 0], line[:, 2], ":", color="k", lw=1.5, label="straight line", zorder=6)
    place = int(np.argmin(np.linalg.norm(result.X - np.array(PLACE), axis=1)))
    right.set_aspect("equal")
    right.set_ylim(-1.12, -0.35)
    draw_path(right, robot, result.X, labels={0: "pick", place: "place"}, violation=v,
              dims=(0, 2))
    for obstacle in ROBOT["obstacles"]:  # name the sections: the conveyors below, the crate
        x, _, z = obstacle["center"]  # on its top face, clear of the straight line through it
        height = obstacle["size"][2]
        below = obstacle["name"].startswith("conveyor")
        right.text(x, z - 0.5 * height - 0.015 if below else z + 0.5 * height - 0.012,
                   obstacle["name"].replace("_", " "), ha="center", va="top", fontsize="small",
                   color="0.15", zorder=6)
    legend(right, outside=False, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=4,
           fontsize="small", frameon=False)
    right.set_title(f"Slice y = {PICK[1]:g} m through free aspect A{result.aspect}:\n"
                    "the planned cycle and the straight line, which fails")
    _save(figure, out / "delta_pick_and_place.png")
    gif = save_animation_3d(robot, result.X, result.q, out / "delta_pick_and_place.gif",
                            frames=36, azimuth=-72.0, elevation=16.0)
    print(f"wrote {gif}")


def robot_clearance(robot, X, q) -> float:
    """The least clearance of any checked pair along the motion (metres)."""
    from moveplan.geometry.collision import CollisionChecker

    return float(CollisionChecker(robot).check(X, q).min_clearance.min())


if __name__ == "__main__":
    main(*sys.argv[1:2])
