"""``moveplan verify ROBOT --box NAME=LO:HI ...``: is every pose of a box in one chart?"""

from __future__ import annotations

from moveplan.cli.common import (
    add_robot_argument,
    examples,
    human,
    pose_help,
    write_answer,
)
from moveplan.errors import InputError

NAME = "verify"
HELP = "is every pose of a box in one chart?"
DESCRIPTION = """\
Prove that every pose of a box lies in one chart (working mode and sign of
det A): every leg reaches it within its strokes and joint cones, det A keeps one
sign and never vanishes, no body meets another; or refute it with a counterexample
proven at a pose (or two poses with det A of opposite signs); or say which part of
the box is left undecided. Give the box (--box, once per coordinate) or a pose to
grow the largest proven box around (--around).

A robot file that gives design ranges (e.g. {"nominal": 7, "tol": 0.05}) is a box
of designs: the box of poses is then proven or violated for every design, or
depends on the design (a proven witness design each way, found by a search);
--around grows the largest box proven for every design."""
EXAMPLES = examples(
    "moveplan verify gough --box x=-0.1:0.1 --box y=-0.1:0.1 --box z=0.95:1.15 "
    "--box roll=-10deg:10deg --box pitch=-10deg:10deg --box yaw=-10deg:10deg",
    "moveplan verify fivebar --box x=4:5 --box y=5.5:6.5 --json -",
    "moveplan verify gough --around 0,0,1,0,0,0        # the largest proven box, grown uniformly",
    "moveplan verify gough --around 0,0,1,0,0,0 --unit x=0.1 --unit y=0.1 --unit z=0.1 "
    "--unit roll=10deg --unit pitch=10deg --unit yaw=10deg",
    "moveplan verify examples/fivebar_tol.json --box x=4:5 --box y=5.5:6.5   # every design",
    note="A box proven is proven for every pose in it (outward-rounded interval arithmetic); "
         "--around's scale is a proven lower bound on the largest such uniform box.")


def add_arguments(parser) -> None:
    add_robot_argument(parser)
    what = parser.add_mutually_exclusive_group(required=True)
    what.add_argument("--box", action="append", metavar="NAME=LO:HI",
                      help="one coordinate's range, e.g. z=0.95:1.15 or yaw=-10deg:10deg "
                           "(angles in radians or deg); once per coordinate, every "
                           "coordinate of the robot")
    what.add_argument("--around", metavar="POSE",
                      help=f"grow the largest proven box about this pose ({pose_help()}; "
                           "gough: x,y,z,roll,pitch,yaw): grown uniformly, X +- scale * unit, "
                           "the scale found by bisection")
    parser.add_argument("--unit", action="append", metavar="NAME=HALF",
                        help="with --around: the unit box's half-width on one coordinate "
                             "(default: half the robot's workspace box on every coordinate; "
                             "a coordinate not given keeps the default)")
    parser.add_argument("--max-boxes", type=_positive, default=None, metavar="N",
                        help="most box enclosures per chart (default 100000; 10000 per step "
                             "of --around); what is left is undecided")
    parser.add_argument("--ignore-collisions", action="store_true",
                        help="watch reach, limits and singularities only")
    parser.add_argument("--samples", type=_count, default=16, metavar="N",
                        help="robots with ranges: random designs the witness search tries "
                             "after the nominal design, the centre and the corners (default 16)")


def _positive(text: str) -> int:
    import argparse

    from moveplan.core.parsing import whole_number

    value = whole_number(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r} is not a positive whole number")
    return value


def _count(text: str) -> int:
    import argparse

    from moveplan.core.parsing import whole_number

    value = whole_number(text)
    if not 0 <= value <= 10_000:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number in [0, 10000]")
    return value


def _pairs(entries: list[str], robot, option: str) -> dict[str, str]:
    """NAME=VALUE entries as a dict; InputError for a malformed or repeated one."""
    out = {}
    for entry in entries:
        name, sep, value = entry.partition("=")
        name = name.strip()
        if not sep or not name or not value.strip():
            raise InputError(f"{option}: {entry!r} is not NAME=" +
                             ("LO:HI" if option == "--box" else "HALF") +
                             f" (names: {', '.join(robot.pose_names)})")
        if name in out:
            raise InputError(f"{option}: {name} is given twice")
        if name not in robot.pose_names:
            raise InputError(f"{option}: {name!r} is not a coordinate of this robot (its "
                             f"coordinates: {', '.join(robot.pose_names)})")
        out[name] = value.strip()
    return out


def parse_box(entries: list[str], robot) -> dict[str, tuple[float, float]]:
    """``--box NAME=LO:HI`` entries as name -> (lo, hi)."""
    from moveplan.core.parsing import parse_coordinate

    box = {}
    for name, value in _pairs(entries, robot, "--box").items():
        low, sep, high = value.partition(":")
        if not sep or not low.strip() or not high.strip():
            raise InputError(f"--box: {name}={value!r} is not a range LO:HI (e.g. "
                             f"{name}=-0.1:0.1)")
        box[name] = (parse_coordinate(low, robot, name, f"--box {name}"),
                     parse_coordinate(high, robot, name, f"--box {name}"))
    return box


def run(args) -> None:
    from moveplan.core.parsing import parse_coordinate, parse_point
    from moveplan.robots import load_robot
    from moveplan.verification import largest_box, largest_box_designs, verify, verify_designs

    robot = load_robot(args.robot)
    designs = robot.design_box is not None
    collisions = not args.ignore_collisions
    if args.around is not None:
        X = parse_point(args.around, robot, "--around")
        unit = None
        if args.unit:
            unit = 0.5 * (robot.workspace_bounds[:, 1] - robot.workspace_bounds[:, 0])
            for name, value in _pairs(args.unit, robot, "--unit").items():
                half = parse_coordinate(value, robot, name, f"--unit {name}")
                if half < 0:
                    raise InputError(f"--unit {name}: a half-width must be >= 0; got {value}")
                unit[list(robot.pose_names).index(name)] = half
        kwargs = {} if args.max_boxes is None else {"max_boxes": args.max_boxes}
        grow = largest_box_designs if designs else largest_box
        result = grow(robot, X, unit=unit, collisions=collisions, **kwargs)
    else:
        if args.unit:
            raise InputError("--unit goes with --around (the box --box gives is used as is)")
        kwargs = {} if args.max_boxes is None else {"max_boxes": args.max_boxes}
        box = parse_box(args.box, robot)
        if designs:
            from moveplan.core.progress import stage

            with stage(True, "verify: every design"):
                result = verify_designs(robot, box, collisions=collisions,
                                        samples=args.samples, **kwargs)
        else:
            result = verify(robot, box, collisions=collisions, **kwargs)
    write_answer(args, {"command": "verify", "robot": robot.to_json(), **result.to_json()})
    if human(args):
        print(result.summary())
