"""``moveplan bench ROBOT``: OMPL benchmark logs, the Planner Arena database and a summary."""

from __future__ import annotations

from moveplan.cli.common import add_robot_argument, examples, human, write_answer
from moveplan.core.parsing import real_number, whole_number

NAME = "bench"
HELP = "benchmark OMPL planners (logs, Planner Arena db)"
OUTPUTS = {"out": "set"}  # replaced as a whole: moveplan.core.files.output_set
EXAMPLES = examples(
    "moveplan bench fivebar --planners RRTConnect,PRM --runs 5 --time 1 --out bench",
    "moveplan bench fivebar --spaces projected --jobs 2 --json bench.json")


def add_arguments(parser) -> None:
    add_robot_argument(parser)
    parser.add_argument("--problems", metavar="FILE",
                        help="JSON problem set {\"problems\": [{name, start, goal, obstacles?}]} "
                             f"(default: the robot type's shipped set: {default_sets()})")
    parser.add_argument("--planners", metavar="A,B,...",
                        help="comma-separated OMPL planners (default: RRT,RRTConnect,PRM,"
                             "KPIECE1,BKPIECE1,BITstar,RRTstar)")
    parser.add_argument("--spaces", metavar="S,...",
                        help="comma-separated state spaces: projected,atlas,tangent (default all)")
    parser.add_argument("--runs", type=whole_number, default=5,
                        help="runs per planner and cell (5)")
    parser.add_argument("--time", type=real_number, default=1.0, help="seconds per run (1.0)")
    parser.add_argument("--out", metavar="DIR", default="bench",
                        help="output directory (bench), its earlier set replaced as a whole; "
                        "it must be new, empty or written by moveplan")
    parser.add_argument("--jobs", type=whole_number, default=1, help="local worker processes (1)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="dask.distributed scheduler address (needs moveplan[distributed])")
    parser.add_argument("--seed", type=whole_number, default=1,
                        help="OMPL seed, set at the start of every cell (1)")
    parser.add_argument("--sampler", default="aspect", choices=("aspect", "uniform"),
                        help="valid states from the aspect's leaves and KPIECE's grid over X "
                             "(aspect, default) or OMPL's own (uniform)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar on stderr")


def default_sets() -> str:
    """The shipped problem set of each preset, as ``preset: name, name, ...``.

    Read from the package data that ``load_problems`` reads (``problems/<preset>.json``)
    without importing the planning package, which would slow every command's start.
    """
    import json
    from importlib import resources

    from moveplan.robots import PRESETS

    folder = resources.files("moveplan").joinpath("planning", "problems")
    sets = []
    for name in PRESETS:
        shipped = folder.joinpath(f"{name}.json")
        if shipped.is_file():
            names = [p["name"] for p in json.loads(shipped.read_text("utf-8"))["problems"]]
            sets.append(f"{name}: {', '.join(names)}")
    return "; ".join(sets) + "; any other robot: pairs of poses far apart in its largest free " \
        "aspects"


def _list(text: str | None, default) -> list[str] | tuple[str, ...]:
    if text is None:
        return default
    return [name.strip() for name in text.split(",") if name.strip()]


def run(args) -> None:
    from moveplan.planning.bench import PLANNERS, benchmark
    from moveplan.planning.space import SPACES

    result = benchmark(args.robot, problems=args.problems,
                       planners=_list(args.planners, PLANNERS),
                       spaces=_list(args.spaces, SPACES), runs=args.runs, time=args.time,
                       out_dir=args.out, jobs=args.jobs, scheduler=args.scheduler,
                       seed=args.seed, sampler=args.sampler, progress=not args.quiet)
    write_answer(args, {"command": "bench", **result.to_json()})
    if human(args):
        print(result.summary())
