"""The Gough-Stewart platform (preset ``gough``): its nominal workspace verified, a
motion-cueing path certified, and the figures of both.

Run as ``python examples/gough_hexapod.py [OUT_DIR]`` (default ``gough-hexapod``). It writes
``hexapod.png`` (the platform at a pose of the path, legs coloured by their stroke, the base
joint cones), ``verified_slices.png`` (slices of the nominal workspace: positions at zero
orientation, orientations at the centre position; cells proven in the chart green, proven out
red, undecided grey, over a box twice the workspace's size so that its edge shows) and
``cueing_path.png`` (the certified path's leg lengths and |det A| against t).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from moveplan.certify import certify_path
from moveplan.core.files import atomic_write
from moveplan.plot.files import provenance
from moveplan.plot.hexapod import plot_box_slice, plot_hexapod, plot_path_margins
from moveplan.robots import load_robot
from moveplan.verification import verify

DEG = np.pi / 180
NOMINAL = np.array([[-0.1, 0.1], [-0.1, 0.1], [0.95, 1.15], [-10 * DEG, 10 * DEG],
                    [-10 * DEG, 10 * DEG], [-10 * DEG, 10 * DEG]])


def _save(figure, robot, path: Path) -> None:
    with atomic_write(path, "wb") as handle:
        figure.savefig(handle, format="png", dpi=110, bbox_inches="tight",
                       **provenance(robot, "png"))


def cueing_path(vertices: int = 1000) -> np.ndarray:
    t = np.linspace(0.0, 1.0, vertices)
    return np.column_stack([
        0.08 * np.sin(6 * np.pi * t), 0.08 * np.sin(4 * np.pi * t + 1.0),
        1.05 + 0.08 * np.sin(10 * np.pi * t), 8 * DEG * np.sin(8 * np.pi * t),
        8 * DEG * np.sin(6 * np.pi * t + 0.5), 8 * DEG * np.sin(4 * np.pi * t + 2)])


def main(out_dir: str = "gough-hexapod") -> None:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    robot = load_robot("gough")
    result = verify(robot, NOMINAL)
    print(result.summary())
    path = cueing_path()
    cert = certify_path(robot, path)
    print(cert.summary().splitlines()[0])

    figure = Figure(figsize=(6, 6), layout="constrained")
    plot_hexapod(robot, path[130], ax=figure.add_subplot(projection="3d"))
    figure.suptitle("gough at a pose of the cueing path (legs: share of the stroke, viridis)")
    _save(figure, robot, out / "hexapod.png")

    figure = Figure(figsize=(11, 4.5), layout="constrained")
    wide = NOMINAL.copy()
    wide[:, 0], wide[:, 1] = 1.5 * NOMINAL[:, 0] - 0.5 * NOMINAL[:, 1], \
        1.5 * NOMINAL[:, 1] - 0.5 * NOMINAL[:, 0]
    centre = NOMINAL.mean(axis=1)
    level = centre.copy()
    level[3:] = 0.0
    left, right = figure.subplots(1, 2)
    plot_box_slice(robot, wide, (0, 2), level, ax=left)
    left.add_patch(_rectangle(NOMINAL, (0, 2), False))
    left.set_title("positions x, z at y = 0, zero orientation")
    plot_box_slice(robot, wide, (3, 4), centre, ax=right)
    right.add_patch(_rectangle(NOMINAL, (3, 4), True))
    right.set_title("roll, pitch at the centre position, yaw = 0")
    figure.suptitle(f"nominal workspace (black): {result.status} in one chart; cells proven in "
                    "(green), out (red), undecided (grey)")
    _save(figure, robot, out / "verified_slices.png")

    figure = Figure(figsize=(9, 5), layout="constrained")
    plot_path_margins(robot, path, axes=figure.subplots(2, 1, sharex=True))
    figure.suptitle(f"1,000-vertex cueing path: {'feasible' if cert.feasible else 'infeasible'}"
                    f", proof {cert.proof}")
    _save(figure, robot, out / "cueing_path.png")
    print(f"wrote {out}/hexapod.png, verified_slices.png, cueing_path.png")


def _rectangle(box: np.ndarray, axes, degrees: bool):
    from matplotlib.patches import Rectangle

    i, j = axes
    scale = 1 / DEG if degrees else 1.0
    return Rectangle((box[i, 0] * scale, box[j, 0] * scale), (box[i, 1] - box[i, 0]) * scale,
                     (box[j, 1] - box[j, 0]) * scale, fill=False, lw=1.5, color="k")


if __name__ == "__main__":
    main(*sys.argv[1:2])
