"""What every subcommand shares: the parser with one-line usage errors and the --json answer."""

from __future__ import annotations

import argparse
import re

from moveplan.files import write_json

__all__ = ["Parser", "UsageError", "add_json_option", "human", "write_answer"]


class UsageError(Exception):
    """A command-line usage error, already worded as its one stderr line."""


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line and exit status 2."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        # Values such as "-4,6" or "-1,2 3,4" are points, not options.
        self._negative_number_matcher = re.compile(r"^-\.?\d")

    def error(self, message: str):
        raise UsageError(f"{self.prog}: {message}")


def add_json_option(parser: argparse.ArgumentParser) -> None:
    """``--json PATH``: every command writes exactly one JSON document there."""
    parser.add_argument("--json", metavar="PATH",
                        help="write the answer as one JSON document to PATH ('-' for stdout)")


def write_answer(args, document: dict) -> None:
    """Write ``document`` where ``--json`` says, if it says anywhere."""
    if args.json:
        write_json(args.json, document)


def human(args) -> bool:
    """Whether to print the human summary: always, unless the JSON goes to stdout."""
    return args.json != "-"
