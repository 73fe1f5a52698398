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
mode and sign of det A). Give exactly one of --path and --path-file.

A robot file that gives parameters as ranges ([lo, hi] or {"nominal": v, "tol":
t}) is a box of designs: the verdict is then feasible or infeasible for every
design (proven), or depends (a proven witness design on each side, found by a
search), or undecided. --largest-tol bisects on a common tolerance of some
parameters for the largest one proven feasible for every design."""
EXAMPLES = examples(
    'moveplan certify fivebar --path "4,6 10,4"             # the paper\'s CD: feasible',
    'moveplan certify fivebar --path "3,5 6,5 10,4"         # EFG: in W_F, yet infeasible',
    "moveplan certify fivebar --path-file path.csv --aspects maps/fivebar/aspects.npz",
    "printf '3,5\\n6,5\\n10,4\\n' | moveplan certify fivebar --path-file -",
    "moveplan certify examples/fivebar_tol.json --path \"4,6 10,4\"  # for every design",
    "moveplan certify fivebar --path \"4,6 10,4\" --largest-tol L1,L2,L3,L4")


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
    parser.add_argument("--samples", metavar="N", type=int, default=32,
                        help="robots with ranges: random designs the witness search tries "
                             "after the nominal design, the centre and the corners (default "
                             "32)")
    parser.add_argument("--largest-tol", metavar="NAMES",
                        help="bisect on one tolerance t given to each of these numeric "
                             "parameters of the robot file (comma-separated addresses, e.g. "
                             "L1,L2,L3,L4 or legs[0].base[0],obstacles[0].center[1]: each "
                             "nominal +- t) for the largest t proven feasible for every design")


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
    if args.largest_tol is not None:
        return _largest(args, robot, path)
    if robot.design_box is not None:
        return _designs(args, robot, path)
    amap = None
    if args.aspects:
        amap = load_aspect_map(args.aspects, robot)
    cert = certify_path(robot, path, aspect_map=amap, collisions=not args.ignore_collisions)
    write_answer(args, {"command": "certify", "robot": robot.to_json(), "path": path.tolist(),
                        **cert.to_json(samples=args.trajectory)})
    if human(args):
        print(cert.summary())


def _designs(args, robot, path) -> None:
    """A robot file with ranges: the verdict for every design of its box."""
    from moveplan.certify.tolerance import certify_designs
    from moveplan.errors import InputError

    if args.aspects:
        raise InputError("--aspects names aspects of one design; a robot file with ranges is a "
                         "box of designs: leave --aspects out")
    from moveplan.core.progress import stage

    with stage(True, "certify: every design"):
        cert = certify_designs(robot, path, samples=args.samples,
                               collisions=not args.ignore_collisions)
    write_answer(args, {"command": "certify", "robot": robot.to_json(), "path": path.tolist(),
                        **cert.to_json()})
    if human(args):
        print(cert.summary())


def _largest(args, robot, path) -> None:
    """--largest-tol: bisect on a common tolerance."""
    from moveplan.certify.tolerance import largest_tolerance
    from moveplan.errors import InputError

    if robot.design_box is not None:
        raise InputError("--largest-tol gives the parameters their ranges itself: give the "
                         "nominal robot (a preset or a robot file without ranges)")
    names = [name.strip() for name in args.largest_tol.split(",") if name.strip()]
    search = largest_tolerance(robot.to_json(), path, names, samples=args.samples,
                               collisions=not args.ignore_collisions, progress=True)
    write_answer(args, {"command": "certify", "robot": robot.to_json(), "path": path.tolist(),
                        "largest_tolerance": search.to_json()})
    if human(args):
        print(search.headline())
