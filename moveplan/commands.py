"""Subcommands beyond ``pose``: aspects, certify, plan, bench, demo.

Each command parses its arguments, calls the public API, prints a human summary (unless the JSON
goes to stdout) and writes one JSON document with ``--json``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from moveplan.io import write_json
from moveplan.robots.base import chart_label

__all__ = ["register", "print_aspect_table"]


def _human(args) -> bool:
    return args.json != "-"


def print_aspect_table(amap, out=sys.stdout) -> None:
    """The summary table of an aspect map: aspects per working mode and det sign, measures."""
    unit = "area" if amap.robot.dof == 2 else "volume"
    w, wf = amap.workspace_measure, amap.free_workspace_measure
    print(f"{amap.robot.describe()}", file=out)
    print(f"W   {unit} {w[0]:10.4f}  [{w[1]:.4f}, {w[2]:.4f}]", file=out)
    print(f"W_F {unit} {wf[0]:10.4f}  [{wf[1]:.4f}, {wf[2]:.4f}]  ({100 * wf[0] / w[0]:.2f} % "
          "of W)", file=out)
    if amap.q_trees:
        q, qf = amap.joint_space_measure, amap.free_joint_space_measure
        box = amap.joint_box_measure
        print(f"Q   {unit} {q[0]:10.4f}  [{q[1]:.4f}, {q[2]:.4f}]  ({100 * q[0] / box:.1f} % of "
              "the joint box)", file=out)
        print(f"Q_F {unit} {qf[0]:10.4f}  [{qf[1]:.4f}, {qf[2]:.4f}]  ({100 * qf[0] / q[0]:.1f}"
              " % of Q)", file=out)
    print(f"{len(amap.robot.working_modes())} working mode(s); {len(amap.aspects)} free "
          f"aspect(s), {len(amap.plain_aspects)} without collisions", file=out)
    print(f"  {'chart':<16}{'free':>5}{'plain':>6}   free aspects: id  W {unit} [bounds]"
          f"  Q {unit}", file=out)
    for index, chart in enumerate(amap.charts):
        free = [a for a in amap.aspects if a.chart == index]
        plain = [a for a in amap.plain_aspects if a.chart == index]
        first = True
        for a in free or [None]:
            head = (f"  {chart_label(chart.working_mode, chart.det_sign):<16}{len(free):>5}"
                    f"{len(plain):>6}   " if first else " " * 30)
            first = False
            if a is None:
                print(head + "-", file=out)
                continue
            print(f"{head}A{a.id:<3} {a.w_measure:9.4f} [{a.w_measure_bounds[0]:.3f}, "
                  f"{a.w_measure_bounds[1]:.3f}]  {a.q_measure:8.4f}", file=out)


# -------------------------------------------------------------------------------------- aspects
def _cmd_aspects(args) -> None:
    from moveplan.aspects import free_aspects
    from moveplan.robots import load_robot

    robot = load_robot(args.robot)
    amap = free_aspects(robot, depth=args.depth, min_depth=args.min_depth, q_depth=args.q_depth,
                        progress=not args.quiet)
    document = {"command": "aspects", **amap.to_json()}
    if args.out:
        out = Path(args.out)
        from moveplan import plot
        from moveplan.io import write_geojson

        amap.save(out / "aspects.npz")
        write_geojson(out / "aspects.geojson", amap)
        document["files"] = [str(p) for p in plot.aspect_figures(amap, out)] + [
            str(out / "aspects.npz"), str(out / "aspects.geojson")]
    if args.json:
        write_json(args.json, document)
    if _human(args):
        print_aspect_table(amap)
        if args.out:
            print(f"wrote {len(document['files'])} files to {args.out}")


# -------------------------------------------------------------------------------------- certify
def _load_path(args, robot) -> np.ndarray:
    from moveplan.errors import InputError
    from moveplan.io import parse_path, read_path_file

    if (args.path is None) == (args.path_file is None):
        raise InputError("give exactly one of --path \"x,y x,y ...\" and --path-file F.csv")
    if args.path is not None:
        return parse_path(args.path, robot.dof)
    return read_path_file(args.path_file, robot.dof)


def _cmd_certify(args) -> None:
    from moveplan.certify import certify_path
    from moveplan.robots import load_robot

    robot = load_robot(args.robot)
    path = _load_path(args, robot)
    amap = None
    if args.aspects:
        from moveplan.aspects import AspectMap

        amap = AspectMap.load(args.aspects)
    cert = certify_path(robot, path, aspect_map=amap, collisions=not args.ignore_collisions)
    document = {"command": "certify", "robot": robot.to_json(), "path": path.tolist(),
                **cert.to_json(samples=args.trajectory)}
    if args.json:
        write_json(args.json, document)
    if _human(args):
        verdict = "FEASIBLE" if cert.feasible else "INFEASIBLE"
        where = ""
        if cert.feasible:
            where = f" in {chart_label(cert.working_mode, cert.det_sign)}"
            if cert.aspect is not None:
                where += f", aspect A{cert.aspect}"
        print(f"{verdict}{where}: {len(path)} vertices, length {cert.path_length:.4f}")
        for verdict_line in cert.candidates:
            print("  " + verdict_line.describe())


# -------------------------------------------------------------------------------------- register
def register(commands, add_common) -> None:
    """Add the analysis, certification, planning, benchmark and demo subcommands."""
    aspects = commands.add_parser("aspects", help="free aspects, W/Q measures and figures")
    aspects.add_argument("robot", metavar="ROBOT")
    aspects.add_argument("--depth", type=int, default=None,
                         help="finest workspace level (default: 9 for 2-DOF robots, 6 for 3-DOF)")
    aspects.add_argument("--min-depth", type=int, default=None,
                         help="coarsest level (default: 6 for 2-DOF robots, 4 for 3-DOF)")
    aspects.add_argument("--q-depth", type=int, default=None,
                         help="finest joint-space level (default: --depth)")
    aspects.add_argument("--out", metavar="DIR", help="write figures, aspects.npz, GeoJSON")
    aspects.add_argument("--quiet", action="store_true", help="no progress bar")
    add_common(aspects)
    aspects.set_defaults(run=_cmd_aspects)

    certify = commands.add_parser("certify", help="is a Cartesian path feasible?")
    certify.add_argument("robot", metavar="ROBOT")
    certify.add_argument("--path", help="points \"x,y x,y ...\"")
    certify.add_argument("--path-file", metavar="F.csv", help="CSV file, one point per line")
    certify.add_argument("--aspects", metavar="FILE.npz",
                         help="an aspect map saved by 'moveplan aspects --out' (names aspects)")
    certify.add_argument("--ignore-collisions", action="store_true",
                         help="watch singularities and reachability only")
    certify.add_argument("--trajectory", action="store_true",
                         help="include the sampled joint trajectory in the JSON")
    add_common(certify)
    certify.set_defaults(run=_cmd_certify)

    from moveplan import commands_plan

    commands_plan.register(commands, add_common)
