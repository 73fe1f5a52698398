"""The ``moveplan`` command line: argparse subcommands over the public API.

One module per subcommand (pose, aspects, certify, plan, demo, bench, sweep), each with ``NAME``,
``HELP``, ``add_arguments(parser)`` and ``run(args)``: it parses its arguments, calls the public
API, writes one JSON document with ``--json`` and prints the result's summary (unless the JSON
goes to stdout). The commands hold no logic of their own. A command that writes files beside
``--json`` names them in ``OUTPUTS`` (argument name -> ``file``, ``figure``, ``dir`` or
``set``): every output path is checked before the command starts any work.

Every command's ``--help`` ends with examples (``EXAMPLES``, an argparse epilog) and gives a help
text for every argument. Bare ``moveplan`` prints the help and exits 0, as ``pip`` does.

Exit status: 0 for any answer (including "infeasible"), 2 for bad input (one line on stderr,
``moveplan: error: ...`` for usage and input errors alike), 1 for an internal error.
"""

from __future__ import annotations

import argparse
import sys

from moveplan.cli import aspects, bench, certify, demo, plan, pose, sweep, verify
from moveplan.cli.common import Parser, UsageError, add_json_option, check_outputs, examples
from moveplan.errors import MoveplanError

__all__ = ["COMMANDS", "build_parser", "entry", "main"]

#: the subcommands, in the order ``moveplan --help`` lists them
COMMANDS = (pose, aspects, verify, certify, plan, demo, bench, sweep)


def build_parser() -> argparse.ArgumentParser:
    """The ``moveplan`` parser with every subcommand of :data:`COMMANDS`."""
    from moveplan import __version__

    parser = Parser(prog="moveplan", description=(
        "Moveability, free aspects and motion planning for fully-parallel manipulators."),
        epilog=examples(
            "moveplan pose fivebar --X 4,6",
            "moveplan aspects fivebar --out maps/fivebar",
            'moveplan certify fivebar --path "3,5 6,5 10,4"',
            "moveplan plan fivebar --start 4,6 --goal 10,4 --seed 1",
            "moveplan demo --quick",
            note="'moveplan COMMAND --help' gives a command's options and examples."))
    parser.add_argument("--version", action="version", version=f"moveplan {__version__}",
                        help="print the version and exit")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser,
                                     title="commands")
    commands.required = True
    for command in COMMANDS:
        sub = commands.add_parser(command.NAME, help=command.HELP,
                                  description=getattr(command, "DESCRIPTION", None)
                                  or command.HELP[0].upper() + command.HELP[1:] + ".",
                                  epilog=command.EXAMPLES)
        command.add_arguments(sub)
        add_json_option(sub)
        # the command's own parser comes along, to say a usage error found after parsing
        sub.set_defaults(run=command.run, command_parser=sub,
                         outputs={"json": "file", **getattr(command, "OUTPUTS", {})})
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        parser = build_parser()
        if not argv:  # bare 'moveplan': the help, as pip does (git prints usage, exits 1)
            parser.print_help()
            return 0
        args, unknown = parser.parse_known_args(argv)
        if unknown:  # said by the command's parser, so the hint names its --help
            args.command_parser.error(f"unrecognized arguments: {' '.join(unknown)}")
        check_outputs(args, args.outputs)
        args.run(args)
    except UsageError as error:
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
    """Console-script entry point: run, then exit with the status."""
    sys.exit(main())
