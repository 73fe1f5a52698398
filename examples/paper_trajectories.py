"""The paper's three trajectories on the five-bar preset, certified and drawn.

    python examples/paper_trajectories.py [OUT_DIR]

AB: P crosses the base segment, infeasible in every chart (the chart holding A fails by a
collision). CD: inside one free W-aspect, feasible. EFG: every point lies in the
collision-free workspace W_F, yet no single free aspect holds the whole path, so it is
infeasible: E lies only in a (+,-), det A < 0 aspect, G only in det A > 0 aspects.
The same points are used by ``moveplan demo`` (moveplan.cli.demo_run.TRAJECTORIES).
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")

from moveplan.aspects import free_aspects
from moveplan.certify import certify_path
from moveplan.cli.demo_run import TRAJECTORIES
from moveplan.plot import save_path_figure
from moveplan.robots import load_robot


def main(out_dir: str = "paper-trajectories") -> None:
    robot = load_robot("fivebar")
    amap = free_aspects(robot, depth=10, joint_space=False)
    out = Path(out_dir)
    for name, spec in TRAJECTORIES.items():
        path = np.array(spec["points"])
        cert = certify_path(robot, path, aspect_map=amap)
        verdict = "feasible" if cert.feasible else "infeasible"
        figure = save_path_figure(amap, path, cert, out / f"trajectory_{name}.png",
                                  labels=spec["labels"], title=f"Trajectory {name}: {verdict}")
        print(f"{name}: {verdict}; aspects at start {cert.aspects_at_start}, at end "
              f"{cert.aspects_at_end} -> {figure}")
        for candidate in cert.candidates:
            print("   ", candidate.describe())


if __name__ == "__main__":
    main(*sys.argv[1:2])
