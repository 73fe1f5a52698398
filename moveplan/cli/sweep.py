"""``moveplan sweep ROBOT --param NAME=LO:HI:COUNT ... --out DIR``: a design sweep, locally or
on a dask cluster (the library side: :func:`moveplan.sweep.sweep` and
:func:`moveplan.sweep.atlas_figures`)."""

from __future__ import annotations

import sys

from moveplan.cli.common import add_robot_argument, examples, human, write_answer
from moveplan.core.parsing import whole_number
from moveplan.sweep.designs import DESIGN_KINDS

NAME = "sweep"
HELP = "design sweeps over robot parameters (Parquet table, atlases)"
EXAMPLES = examples(
    "moveplan sweep fivebar --param L1=5:9:21 --param L3=4:6:11 --out sweep",
    "moveplan sweep fivebar --param L1=5:9 --design sobol --samples 64 --jobs 2 --out sobol",
    "moveplan sweep fivebar --param L1=6:8:5 --paths paths.txt   # certify paths per design",
    "moveplan sweep fivebar --param L1=5:9 --param L3=3:7 --paths efg.txt --certified "
    "--depth 5 --jobs 2 --out atlas")

#: --out is checked before any work (a file, /dev/null or a read-only place is refused); it is
#: a directory that a rerun resumes, not a set replaced whole
OUTPUTS = {"out": "dir"}

__all__ = ["EXAMPLES", "HELP", "NAME", "OUTPUTS", "add_arguments", "run"]


def add_arguments(parser) -> None:
    add_robot_argument(parser)
    parser.add_argument("--param", action="append", required=True, metavar="NAME=LO:HI:COUNT",
                        help="a swept robot-file number (L1, link_radius, base[1][0], "
                             "obstacles[0].center[1], ...): LO:HI:COUNT for a grid, LO:HI for "
                             "sobol/lhs, VALUE to hold it fixed; repeat for each parameter")
    parser.add_argument("--design", choices=DESIGN_KINDS, default="grid",
                        help="grid (every combination, default), sobol or lhs (random)")
    parser.add_argument("--samples", type=whole_number, metavar="N",
                        help="designs of a sobol/lhs sweep")
    parser.add_argument("--seed", type=whole_number, default=0,
                        help="seed of a sobol/lhs design (0)")
    parser.add_argument("--paths", metavar="FILE",
                        help="paths to certify in every design: JSON {name: [[x, y], ...]} or "
                             "text lines 'NAME: x,y x,y ...'")
    parser.add_argument("--depth", type=whole_number, metavar="D",
                        help="finest workspace level (default: the aspect map's, 9 in 2-D)")
    parser.add_argument("--min-depth", type=whole_number, metavar="D", help="coarsest level")
    parser.add_argument("--q-depth", type=whole_number, metavar="D",
                        help="finest joint-space level (default: --depth)")
    parser.add_argument("--no-joint-space", action="store_true",
                        help="skip Q and Q_F (about half the time per design)")
    parser.add_argument("--out", metavar="DIR", default="sweep",
                        help="sweep directory: table, parts, atlases (sweep); a rerun resumes")
    parser.add_argument("--jobs", type=whole_number, default=1,
                        help="local worker processes (1)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="dask.distributed scheduler address (needs moveplan[distributed])")
    parser.add_argument("--no-atlas", action="store_true", help="do not draw the atlases")
    parser.add_argument("--pareto-against", metavar="[min:]COLUMN",
                        help="what the Pareto front trades the largest free aspect against "
                             "(default Q_F; min:NAME to minimise, e.g. min:L1)")
    parser.add_argument("--certified", action="store_true",
                        help="a certified design atlas: ranges NAME=LO:HI become a 2^k-tree "
                             "of boxes of designs, each proven feasible or infeasible for "
                             "every design in it, or undecided (needs --paths; --depth is the "
                             "tree's finest level, default 5, --min-depth its coarsest, "
                             "default 2)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def _note(text: str) -> None:
    """Say on stderr, at once, what the sweep mended (a damaged part file redone)."""
    print(f"moveplan: note: {text}", file=sys.stderr, flush=True)


def _certified(args) -> None:
    from moveplan.core.progress import progress_bar
    from moveplan.errors import InputError
    from moveplan.robots import load_robot
    from moveplan.sweep.certified import certified_atlas
    from moveplan.sweep.parameters import get_value

    refused = [flag for flag, given in (
        ("--design", args.design != "grid"), ("--samples", args.samples is not None),
        ("--q-depth", args.q_depth is not None), ("--no-joint-space", args.no_joint_space),
        ("--pareto-against", args.pareto_against is not None),
        ("--no-atlas", args.no_atlas)) if given]
    if refused:
        raise InputError(f"--certified builds a tree of boxes of designs and takes no "
                         f"{', '.join(refused)} (it takes --param NAME=LO:HI, --paths, "
                         "--depth, --min-depth, --jobs, --scheduler, --out)")
    if args.paths is None:
        raise InputError("--certified needs --paths: it labels boxes of designs by the "
                         "paths' verdicts")
    bar = progress_bar(not args.quiet, desc="boxes of designs", unit="boxes")
    try:
        atlas = certified_atlas(args.robot, args.param, args.paths,
                                depth=5 if args.depth is None else args.depth,
                                min_depth=2 if args.min_depth is None else args.min_depth,
                                jobs=args.jobs, scheduler=args.scheduler,
                                progress=None if bar is None else bar.update)
    finally:
        if bar is not None:
            bar.close()
    base = load_robot(args.robot).to_json()
    files = atlas.save(args.out, {n: get_value(base, n) for n in atlas.names})
    write_answer(args, {"command": "sweep", "certified": True, **atlas.to_json(),
                        "files": {k: str(v) for k, v in files.items()}})
    if human(args):
        print(atlas.summary())
        print(f"wrote {', '.join(f.name for f in files.values())} to {args.out}")


def run(args) -> None:
    from moveplan.sweep import atlas_figures, sweep

    if args.certified:
        _certified(args)
        return
    from moveplan.cli.common import load_nominal

    load_nominal(args, "sweep")  # a file with ranges: its nominal design, said on stderr
    from moveplan.sweep.atlas import check_against

    if args.pareto_against is not None:  # checked before hours of computing, not after
        check_against(args.pareto_against, args.robot, args.param, args.paths)
    result = sweep(args.robot, args.param, design=args.design, samples=args.samples,
                   seed=args.seed, paths=args.paths, depth=args.depth,
                   min_depth=args.min_depth, q_depth=args.q_depth,
                   joint_space=not args.no_joint_space, out_dir=args.out, jobs=args.jobs,
                   scheduler=args.scheduler, progress=not args.quiet, notify=_note)
    figures = [] if args.no_atlas else atlas_figures(result,
                                                     pareto_against=args.pareto_against)
    write_answer(args, {"command": "sweep", **result.to_json(),
                        "atlas": [str(f) for f in figures]})
    if human(args):
        print(result.summary())
        written = [result.files["table"], result.files["csv"], *figures]
        print(f"wrote {', '.join(f.name for f in written)} to {result.out_dir}")
