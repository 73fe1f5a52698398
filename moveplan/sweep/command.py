"""``moveplan sweep ROBOT --param NAME=LO:HI:COUNT ... --out DIR``: a design sweep.

:func:`add_arguments` fills an argparse parser (a subcommand's); :func:`run` runs the sweep,
draws the atlases, prints a summary (unless ``--json -``) and writes ``--json PATH``.
"""

from __future__ import annotations

import argparse
import sys

from moveplan.core.files import write_json
from moveplan.sweep.designs import DESIGN_KINDS

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the sweep's arguments (and ``--json PATH`` unless the parser has it already)."""
    from moveplan.robots import PRESETS

    parser.add_argument("robot", metavar="ROBOT",
                        help=f"a preset ({', '.join(PRESETS)}) or a robot file")
    parser.add_argument("--param", action="append", required=True, metavar="NAME=LO:HI:COUNT",
                        help="a swept robot-file number (L1, link_radius, base[1][0], "
                             "obstacles[0].center[1], ...): LO:HI:COUNT for a grid, LO:HI for "
                             "sobol/lhs, VALUE to hold it fixed; repeat for each parameter")
    parser.add_argument("--design", choices=DESIGN_KINDS, default="grid",
                        help="grid (every combination, default), sobol or lhs (random)")
    parser.add_argument("--samples", type=int, metavar="N", help="designs of a sobol/lhs sweep")
    parser.add_argument("--seed", type=int, default=0, help="seed of a sobol/lhs design (0)")
    parser.add_argument("--paths", metavar="FILE",
                        help="paths to certify in every design: JSON {name: [[x, y], ...]} or "
                             "text lines 'NAME: x,y x,y ...'")
    parser.add_argument("--depth", type=int, metavar="D",
                        help="finest workspace level (default: the aspect map's, 9 in 2-D)")
    parser.add_argument("--min-depth", type=int, metavar="D", help="coarsest level")
    parser.add_argument("--q-depth", type=int, metavar="D",
                        help="finest joint-space level (default: --depth)")
    parser.add_argument("--no-joint-space", action="store_true",
                        help="skip Q and Q_F (about half the time per design)")
    parser.add_argument("--out", metavar="DIR", default="sweep",
                        help="sweep directory: table, parts, atlases (sweep); a rerun resumes")
    parser.add_argument("--jobs", type=int, default=1, help="local worker processes (1)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="dask.distributed scheduler address (needs moveplan[distributed])")
    parser.add_argument("--no-atlas", action="store_true", help="do not draw the atlases")
    parser.add_argument("--pareto-against", metavar="[min:]COLUMN",
                        help="what the Pareto front trades the largest free aspect against "
                             "(default Q_F; min:NAME to minimise, e.g. min:L1)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    try:
        parser.add_argument("--json", metavar="PATH",
                            help="write the answer as one JSON document to PATH ('-' for stdout)")
    except argparse.ArgumentError:  # the command line adds it to every command
        pass


def _note(text: str) -> None:
    """Say on stderr, at once, what the sweep mended (a damaged part file redone)."""
    print(f"moveplan: note: {text}", file=sys.stderr, flush=True)


def run(args: argparse.Namespace) -> None:
    """Run the sweep described by ``args`` (from :func:`add_arguments`)."""
    from moveplan.sweep.atlas import atlas_figures, parse_against
    from moveplan.sweep.parameters import parse_range
    from moveplan.sweep.run import sweep

    if args.pareto_against is not None:  # checked before hours of computing, not after
        names = [parse_range(p).name for p in args.param]
        from moveplan.robots import load_robot
        from moveplan.sweep.paths import read_paths

        paths = list(read_paths(args.paths, load_robot(args.robot)))
        parse_against(args.pareto_against, names, paths)
    result = sweep(args.robot, args.param, design=args.design, samples=args.samples,
                   seed=args.seed, paths=args.paths, depth=args.depth,
                   min_depth=args.min_depth, q_depth=args.q_depth,
                   joint_space=not args.no_joint_space, out_dir=args.out, jobs=args.jobs,
                   scheduler=args.scheduler, progress=not args.quiet, notify=_note)
    figures = [] if args.no_atlas else atlas_figures(result,
                                                     pareto_against=args.pareto_against)
    json_path = getattr(args, "json", None)
    if json_path:
        write_json(json_path, {"command": "sweep", **result.to_json(),
                               "atlas": [str(f) for f in figures]})
    if json_path != "-":
        print(result.summary())
        written = [result.files["table"], result.files["csv"], *figures]
        print(f"wrote {', '.join(f.name for f in written)} to {result.out_dir}")
