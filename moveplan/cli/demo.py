"""``moveplan demo``: the paper's analysis of the five-bar, end to end (see
moveplan.cli.demo_run)."""

from __future__ import annotations

from moveplan.cli.common import examples

NAME = "demo"
HELP = "the paper's whole analysis, end to end"
OUTPUTS = {"out": "set"}  # replaced as a whole: moveplan.core.files.output_set
EXAMPLES = examples(
    "moveplan demo                        # figures, report.json, index.html in moveplan-demo/",
    "moveplan demo --quick --out /tmp/demo")


def add_arguments(parser) -> None:
    parser.add_argument("--out", default="moveplan-demo", metavar="DIR",
                        help="output folder (default ./moveplan-demo), its earlier set "
                        "replaced as a whole; it must be new, empty or written by moveplan")
    parser.add_argument("--quick", action="store_true", help="coarser and faster (for tests)")
    parser.add_argument("--quiet", action="store_true", help="no progress on stderr")


def run(args) -> None:
    from moveplan.cli.demo_run import run_demo

    run_demo(args.out, quick=args.quick, quiet=args.quiet, json_path=args.json)
