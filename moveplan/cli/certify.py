"""``moveplan certify ROBOT --path ...``: is a Cartesian path feasible, and in which chart?"""

from __future__ import annotations

import sys

from moveplan.cli.common import (
    add_robot_argument,
    examples,
    human,
    load_aspect_map,
    pose_help,
    write_answer,
)

NAME = "certify"
HELP = "is a Cartesian path feasible?"
DESCRIPTION = """\
Prove whether the robot can follow a Cartesian path (the polyline through its
points) without crossing a singularity or a collision, in every chart (working
mode and sign of det A). Give exactly one of --path and --path-file."""
EXAMPLES = examples(
    'moveplan certify fivebar --path "4,6 10,4"             # the paper\'s CD: feasible',
    'moveplan certify fivebar --path "3,5 6,5 10,4"         # EFG: in W_F, yet infeasible',
    "moveplan certify fivebar --path-file path.csv --aspects maps/fivebar/aspects.npz",
    "printf '3,5\\n6,5\\n10,4\\n' | moveplan certify fivebar --path-file -")


def add_arguments(parser) -> None:
    add_robot_argument(parser)
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--path", metavar="POINTS",
                        help=f"the path's points, separated by blanks: \"x,y x,y ...\" ("
                             f"{pose_help()})")
    source.add_argument("--path-file", metavar="FILE",
                        help="a file of points, one per line, numbers separated by commas or "
                             "blanks ('#' comments; the first line may be a header of names); "
                             "'-' reads stdin")
    parser.add_argument("--aspects", metavar="FILE.npz",
                        help="an aspect map saved by 'moveplan aspects --out' (names aspects)")
    parser.add_argument("--ignore-collisions", action="store_true",
                        help="watch singularities and reachability only")
    parser.add_argument("--trajectory", action="store_true",
                        help="include the sampled joint trajectory in the JSON (null, with "
                             "trajectory_reason, when no chart holds the path)")


def _load_path(args, robot):
    """The path of ``--path`` or ``--path-file`` (the parser takes exactly one); a header the
    file holds is said on stderr."""
    from moveplan.core.parsing import load_path_file, parse_path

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
