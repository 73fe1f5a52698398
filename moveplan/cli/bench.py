"""``moveplan bench ROBOT``: OMPL benchmark logs, the Planner Arena database and a summary."""

from __future__ import annotations

from moveplan.cli.common import human, write_answer
from moveplan.parsing import real_number, whole_number

NAME = "bench"
HELP = "benchmark OMPL planners (logs, Planner Arena db)"
OUTPUTS = {"out": "dir"}


def add_arguments(parser) -> None:
    parser.add_argument("robot", metavar="ROBOT", help="preset name or robot file")
    parser.add_argument("--problems", metavar="FILE",
                        help="JSON problem set {\"problems\": [{name, start, goal, obstacles?}]} "
                             "(default: the shipped five-bar set)")
    parser.add_argument("--planners", metavar="A,B,...",
                        help="comma-separated OMPL planners (default: RRT,RRTConnect,PRM,"
                             "KPIECE1,BKPIECE1,BITstar,RRTstar)")
    parser.add_argument("--spaces", metavar="S,...",
                        help="comma-separated state spaces: projected,atlas,tangent (default all)")
    parser.add_argument("--runs", type=whole_number, default=5,
                        help="runs per planner and cell (5)")
    parser.add_argument("--time", type=real_number, default=1.0, help="seconds per run (1.0)")
    parser.add_argument("--out", metavar="DIR", default="bench", help="output directory (bench)")
    parser.add_argument("--jobs", type=whole_number, default=1, help="local worker processes (1)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="dask.distributed scheduler address (needs moveplan[distributed])")
    parser.add_argument("--seed", type=whole_number, default=1,
                        help="OMPL seed, set at the start of every cell (1)")
    parser.add_argument("--sampler", default="aspect", choices=("aspect", "uniform"),
                        help="valid states from the aspect's leaves and KPIECE's grid over X "
                             "(aspect, default) or OMPL's own (uniform)")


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
                       seed=args.seed, sampler=args.sampler)
    write_answer(args, {"command": "bench", **result.to_json()})
    if human(args):
        print(result.summary())
