"""Where does trajectory EFG become feasible? A design sweep of L1 and L3 of the paper's five-bar.

    python examples/sweep_efg.py [OUT_DIR] [--side N] [--jobs N]

On the preset (L1 = 7, L3 = 5) every point of E = (3, 5) -> F = (6, 5) -> G = (10, 4) lies in
the collision-free workspace, yet no free aspect holds the whole path: it is infeasible. This
sweeps L1 in [5, 9] and L3 in [3, 7] (a side x side grid, default 21 x 21, the other lengths as
the preset's) at the sweep's default depth, certifies EFG in every design, draws the design
atlas, then the EFG path in the design nearest to the preset where EFG is feasible with margins
(away from singularities and collisions): there one free aspect holds all of it. Everything is
written into OUT_DIR (the sweep's table, ``atlas.png``, ``efg_nearest_design.png``) and nowhere
else; ``python docs/figures.py --only sweep`` runs this script and copies the two figures the
README shows into docs/. Rerunning resumes: designs already in OUT_DIR are not recomputed.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")

from moveplan.aspects import free_aspects
from moveplan.certify import certify_path
from moveplan.cli.demo_run import TRAJECTORIES
from moveplan.plot import save_path_figure
from moveplan.robots import load_robot
from moveplan.robots.base import format_mode
from moveplan.sweep import atlas_figures, sweep

SPAN = {"L1": (5.0, 9.0), "L3": (3.0, 7.0)}
ANGLE = np.radians(10.0)  # margins of the design shown: from a parallel singularity
CLEARANCE = 0.1  # and from a collision (length units)


def nearest_robust(result, path: str) -> dict | None:
    """The row of the design nearest to the preset (lengths relative to the swept spans) in
    which ``path`` is feasible with margins: the distal links at least ANGLE from aligned
    (|det A| = 4 L2 L4 sin(angle between them) >= 4 L2 L4 sin ANGLE) and the bodies at least
    CLEARANCE apart all along it. Just across the feasibility boundary a path only grazes an
    aspect's edge (with L3 = 5.2, E clears a collision by 0.004)."""
    lengths = result.robot["L2"] * result.robot["L4"]
    robust = ((result.column(f"{path}_min_det") >= 4 * lengths * np.sin(ANGLE))
              & (result.column(f"{path}_min_clearance") >= CLEARANCE))
    if not robust.any():
        return None
    distance = sum(((result.column(n) - result.preset[n]) / (hi - lo)) ** 2
                   for n, (lo, hi) in SPAN.items())
    index = int(np.argmin(np.where(robust, distance, np.inf)))
    return result.table.slice(index, 1).to_pylist()[0]


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", nargs="?", default="sweep-efg",
                        help="sweep directory: the only place written to")
    parser.add_argument("--side", type=int, default=21, help="grid side (21)")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes (2)")
    args = parser.parse_args(argv)
    efg = TRAJECTORIES["EFG"]
    result = sweep("fivebar", [f"{n}={lo:g}:{hi:g}:{args.side}" for n, (lo, hi) in SPAN.items()],
                   paths={"EFG": efg["points"]}, out_dir=args.out, jobs=args.jobs,
                   progress=True)
    print(result.summary())
    print(f"load average at the end: {', '.join(f'{v:.1f}' for v in os.getloadavg())} "
          "(its own workers count in it)")
    atlas = atlas_figures(result)[0]
    print(f"atlas: {atlas}")
    row = nearest_robust(result, "EFG")
    if row is None:
        print("EFG is feasible with margins in no design of this sweep")
        return
    robot = load_robot(json.loads(row["robot"]))
    amap = free_aspects(robot, depth=10, joint_space=False)
    cert = certify_path(robot, np.array(efg["points"]), aspect_map=amap)
    aspect = next((a for a in amap.aspects if a.id == cert.aspect), None)
    where = f"L1 = {row['L1']:g}, L3 = {row['L3']:g}"
    held = "" if aspect is None else (
        f": free aspect A{aspect.id} {format_mode(aspect.working_mode)}, det A "
        f"{'>' if aspect.det_sign > 0 else '<'} 0, holds E, F and G")
    figure = save_path_figure(amap, np.array(efg["points"]), cert,
                              Path(args.out) / "efg_nearest_design.png", labels=efg["labels"],
                              title=f"Trajectory EFG with {where}: "
                                    f"{'feasible' if cert.feasible else 'infeasible'}")
    print(f"nearest design to the preset (L1 = 7, L3 = 5) where EFG is feasible with margins: "
          f"{where}{held} (min |det A| {row['EFG_min_det']:.3g}, min clearance "
          f"{row['EFG_min_clearance']:.3g}) -> {figure}")


if __name__ == "__main__":
    main()
