"""The ``plan``, ``bench`` and ``demo`` subcommands."""

from __future__ import annotations

from moveplan.io import write_json

__all__ = ["register"]


def _cmd_plan(args) -> None:
    from moveplan.io import parse_point
    from moveplan.planning import plan
    from moveplan.robots import load_robot

    robot = load_robot(args.robot)
    start = parse_point(args.start, robot.dof, "--start")
    goal = parse_point(args.goal, robot.dof, "--goal")
    via = [parse_point(v, robot.dof, "--via") for v in args.via]
    amap = None
    if args.aspects:
        from moveplan.aspects import AspectMap

        amap = AspectMap.load(args.aspects)
    result = plan(robot, start, goal, via=via, aspect_map=amap, planner=args.planner,
                  space=args.space, time=args.time, seed=args.seed,
                  collisions=not args.ignore_collisions)
    document = {"command": "plan", "robot": robot.to_json(), **result.to_json()}
    if args.plot:
        from moveplan.plot import save_plan_figure

        save_plan_figure(robot, result, args.plot)
        document["plot"] = args.plot
    if args.json:
        write_json(args.json, document)
    if args.json != "-":
        print(f"{result.status}: {result.reason}")
        for entry in result.certificate:
            ids = ", ".join(f"A{i}" for i in entry["aspects"]) or "none"
            print(f"  {entry['point']:<8} X = {entry['X']}  free aspects: {ids}")
        if result.solved:
            print(f"  {len(result.X)} states, length {result.path_length():.4f}, planner "
                  f"{result.planner} ({result.space}), {1000 * result.planner_time_s:.1f} ms "
                  f"planning, {1000 * result.time_s:.1f} ms total")


def _cmd_demo(args) -> None:
    from moveplan.demo import run_demo

    run_demo(args.out, quick=args.quick, quiet=args.quiet, json_path=args.json)


def register(commands, add_common) -> None:
    """Add the planning-side subcommands."""
    p = commands.add_parser("plan", help="plan a motion inside one free aspect (OMPL)")
    p.add_argument("robot", metavar="ROBOT")
    p.add_argument("--start", required=True, metavar="x,y")
    p.add_argument("--goal", required=True, metavar="x,y")
    p.add_argument("--via", action="append", default=[], metavar="x,y",
                   help="a via point (repeat for several, in order)")
    p.add_argument("--planner", default="RRTConnect", help="any ompl.geometric planner")
    p.add_argument("--space", default="projected", choices=("projected", "atlas", "tangent"))
    p.add_argument("--time", type=float, default=2.0, help="seconds per attempt (2)")
    p.add_argument("--seed", type=int, default=None, help="seed for OMPL's RNG")
    p.add_argument("--aspects", metavar="FILE.npz", help="a saved aspect map")
    p.add_argument("--ignore-collisions", action="store_true",
                   help="plan in the aspects with collisions ignored (singularities only)")
    p.add_argument("--plot", metavar="FILE.png", help="draw the path and the robot")
    add_common(p)
    p.set_defaults(run=_cmd_plan)

    d = commands.add_parser("demo", help="the paper's whole analysis, end to end")
    d.add_argument("--out", default="moveplan-demo", metavar="DIR",
                   help="output folder (default ./moveplan-demo)")
    d.add_argument("--quick", action="store_true", help="coarser and faster (for tests)")
    d.add_argument("--quiet", action="store_true", help="no progress on stderr")
    add_common(d)
    d.set_defaults(run=_cmd_demo)

    try:
        from moveplan import commands_bench
    except ImportError:  # pragma: no cover - ships with the package
        return
    commands_bench.register(commands, add_common)
