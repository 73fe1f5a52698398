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

from moveplan.certify import certify_path
from moveplan.cli.demo_run import HEXAPOD_BOX as NOMINAL
from moveplan.cli.demo_run import cueing_path
from moveplan.plot.hexapod import save_hexapod_figures
from moveplan.robots import load_robot
from moveplan.verification import verify


def main(out_dir: str = "gough-hexapod") -> None:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    robot = load_robot("gough")
    result = verify(robot, NOMINAL)
    print(result.summary())
    path = cueing_path()
    cert = certify_path(robot, path)
    print(cert.summary().splitlines()[0])

    written = save_hexapod_figures(robot, NOMINAL, result, path, cert, out, pose_index=130)
    print(f"wrote {', '.join(str(p) for p, _ in written)}")


if __name__ == "__main__":
    main(*sys.argv[1:2])
