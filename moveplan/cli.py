"""The ``moveplan`` command line: argparse subcommands over the public API.

Exit status: 0 for any answer (including "infeasible"), 2 for bad input (one line on stderr),
1 for an internal error.
"""

from __future__ import annotations

import argparse
import os
import re
import sys

import numpy as np

from moveplan.errors import MoveplanError
from moveplan.io import write_json

__all__ = ["main"]


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line and exit status 2."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        # Values such as "-4,6" or "-1,2 3,4" are points, not options.
        self._negative_number_matcher = re.compile(r"^-\.?\d")

    def error(self, message: str):
        raise _UsageError(f"{self.prog}: {message}")


class _UsageError(Exception):
    pass


def _fmt(values, digits: int = 4) -> str:
    return "(" + ", ".join(f"{v:.{digits}f}" for v in np.atleast_1d(values)) + ")"


# ------------------------------------------------------------------------------------ commands
def _cmd_pose(args) -> None:
    from moveplan.io import parse_point
    from moveplan.pose import configurations_at
    from moveplan.robots import load_robot
    from moveplan.robots.base import format_mode

    robot = load_robot(args.robot)
    X = parse_point(args.X, robot.dof, "--X")
    configs = configurations_at(robot, X)
    document = {"command": "pose", "robot": robot.to_json(), "X": X.tolist(),
                "configurations": [c.to_json() for c in configs]}
    if args.json:
        write_json(args.json, document)
    if args.json != "-":
        print(f"{robot.describe()}\npose X = {_fmt(X)}: {len(configs)} configuration(s)")
        if configs:
            names = ", ".join(robot.joint_names)
            print(f"  {'working mode':<13}{'q = (' + names + ')':<30}{'det A':>11}  collisions")
        for c in configs:
            hits = "; ".join(f"{a}/{b}" for a, b in c.collisions) or "none"
            print(f"  {format_mode(c.working_mode):<13}{_fmt(c.q):<30}{c.det_A:>11.4g}  {hits}")


def _add_common(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", metavar="PATH",
                        help="write the answer as one JSON document to PATH ('-' for stdout)")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="moveplan", description=(
        "Moveability, free aspects and motion planning for fully-parallel manipulators."))
    from moveplan import __version__

    parser.add_argument("--version", action="version", version=f"moveplan {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    commands.required = True

    pose = commands.add_parser("pose", help="all configurations at a pose")
    pose.add_argument("robot", metavar="ROBOT", help="preset name (fivebar, rpr3) or robot file")
    pose.add_argument("--X", required=True, metavar="x,y", help="the pose (angles: 30deg)")
    _add_common(pose)
    pose.set_defaults(run=_cmd_pose)

    from moveplan import commands as extra

    extra.register(commands, _add_common)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        args.run(args)
    except _UsageError as error:
        print(str(error), file=sys.stderr)
        return 2
    except MoveplanError as error:
        print(f"moveplan: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("moveplan: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0
    except Exception as error:  # an internal error: say so in one line, keep the exit status
        print(f"moveplan: internal error: {type(error).__name__}: {error}", file=sys.stderr)
        return 1
    return 0


def entry() -> None:
    """Console-script entry point: run, then exit with the status.

    OMPL's nanobind bindings print "leaked instances" reports when the interpreter shuts down
    (noise, not a result); once OMPL is loaded the process exits without that shutdown, after
    flushing its output, so stderr stays the one-line contract.
    """
    status = main()
    if "ompl" in sys.modules:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(status)
    sys.exit(status)


if __name__ == "__main__":  # pragma: no cover
    entry()
