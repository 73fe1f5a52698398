"""The ``bench`` subcommand: OMPL benchmark logs, the Planner Arena database and a summary."""

from __future__ import annotations

from moveplan.io import write_json

__all__ = ["register"]


def _list(text: str | None, default) -> list[str] | tuple[str, ...]:
    if text is None:
        return default
    return [name.strip() for name in text.split(",") if name.strip()]


def _cmd_bench(args) -> None:
    from moveplan.planning.bench import PLANNERS, benchmark
    from moveplan.planning.space import SPACES

    result = benchmark(args.robot, problems=args.problems,
                       planners=_list(args.planners, PLANNERS),
                       spaces=_list(args.spaces, SPACES), runs=args.runs, time=args.time,
                       out_dir=args.out, jobs=args.jobs, scheduler=args.scheduler,
                       seed=args.seed)
    if args.json:
        write_json(args.json, {"command": "bench", **result.to_json()})
    if args.json != "-":
        print(result.table(), end="")
        print(f"wrote {len(result.files)} files to {result.out_dir} (Planner Arena database: "
              f"{result.database})")


def register(commands, add_common) -> None:
    """Add ``moveplan bench ROBOT ...``."""
    bench = commands.add_parser("bench", help="benchmark OMPL planners (logs, Planner Arena db)")
    bench.add_argument("robot", metavar="ROBOT", help="preset name or robot file")
    bench.add_argument("--problems", metavar="FILE",
                       help="JSON problem set {\"problems\": [{name, start, goal, obstacles?}]} "
                            "(default: the shipped five-bar set)")
    bench.add_argument("--planners", metavar="A,B,...",
                       help="comma-separated OMPL planners (default: RRT,RRTConnect,PRM,"
                            "KPIECE1,BKPIECE1,BITstar,RRTstar)")
    bench.add_argument("--spaces", metavar="S,...",
                       help="comma-separated state spaces: projected,atlas,tangent (default all)")
    bench.add_argument("--runs", type=int, default=5, help="runs per planner and cell (5)")
    bench.add_argument("--time", type=float, default=1.0, help="seconds per run (1.0)")
    bench.add_argument("--out", metavar="DIR", default="bench", help="output directory (bench)")
    bench.add_argument("--jobs", type=int, default=1, help="local worker processes (1)")
    bench.add_argument("--scheduler", metavar="ADDRESS",
                       help="dask.distributed scheduler address (needs moveplan[distributed])")
    bench.add_argument("--seed", type=int, default=1, help="OMPL seed per cell process (1)")
    add_common(bench)
    bench.set_defaults(run=_cmd_bench)
