"""``moveplan certify ROBOT --path ...``: is a Cartesian path feasible, and in which chart?"""

from __future__ import annotations

import sys

from moveplan.cli.common import human, load_aspect_map, write_answer

NAME = "certify"
HELP = "is a Cartesian path feasible?"


def add_arguments(parser) -> None:
    parser.add_argument("robot", metavar="ROBOT")
    parser.add_argument("--path", help="points \"x,y x,y ...\"")
    parser.add_argument("--path-file", metavar="F.csv", help="CSV file, one point per line")
    parser.add_argument("--aspects", metavar="FILE.npz",
                        help="an aspect map saved by 'moveplan aspects --out' (names aspects)")
    parser.add_argument("--ignore-collisions", action="store_true",
                        help="watch singularities and reachability only")
    parser.add_argument("--trajectory", action="store_true",
                        help="include the sampled joint trajectory in the JSON")


def _load_path(args, robot):
    """The path of ``--path`` or ``--path-file``; a header the file holds is said on stderr."""
    from moveplan.errors import InputError
    from moveplan.parsing import load_path_file, parse_path

    if (args.path is None) == (args.path_file is None):
        raise InputError("give exactly one of --path \"x,y x,y ...\" and --path-file F.csv")
    if args.path is not None:
        return parse_path(args.path, robot)
    read = load_path_file(args.path_file, robot)
    if read.header is not None:
        line, text = read.header
        print(f"moveplan: note: {read.source}:{line}: skipped the header {text!r} (column "
              "names, not a point)", file=sys.stderr)
    return read.points


def run(args) -> None:
    from moveplan.certify import certify_path
    from moveplan.robots import load_robot

    robot = load_robot(args.robot)
    path = _load_path(args, robot)
    amap = None
    if args.aspects:
        amap = load_aspect_map(args.aspects, robot)
    cert = certify_path(robot, path, aspect_map=amap, collisions=not args.ignore_collisions)
    write_answer(args, {"command": "certify", "robot": robot.to_json(), "path": path.tolist(),
                        **cert.to_json(samples=args.trajectory)})
    if human(args):
        print(cert.summary())
