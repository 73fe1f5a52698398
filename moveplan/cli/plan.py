"""``moveplan plan ROBOT --start x,y --goal x,y``: a motion inside one free aspect, with OMPL."""

from __future__ import annotations

from moveplan.cli.common import (
    add_robot_argument,
    examples,
    human,
    load_aspect_map,
    pose_help,
    write_answer,
)
from moveplan.core.parsing import real_number, whole_number
from moveplan.errors import InputError

NAME = "plan"
HELP = "plan a motion inside one free aspect (OMPL)"
OUTPUTS = {"plot": "figure"}
EXAMPLES = examples(
    "moveplan plan fivebar --start 4,6 --goal 10,4 --seed 1 --plot plan.png",
    "moveplan plan fivebar --start 4,6 --goal 4,-6     # infeasible, proven; no planner runs",
    "moveplan plan fivebar --start 3,5 --goal 6,5 --via 4.5,3 --aspects "
    "maps/fivebar/aspects.npz",
    "moveplan plan examples/fivebar_tol.json --start 4,6 --goal 10,4 --seed 1  # every design",
    note="A robot file with design ranges is a box of designs: the plan is then a path "
         "certified for every design of the box, and a motion ruled out is ruled out for every "
         "design.")


def add_arguments(parser) -> None:
    add_robot_argument(parser)
    parser.add_argument("--start", required=True, metavar="POSE",
                        help=f"the start pose: {pose_help()}")
    parser.add_argument("--goal", required=True, metavar="POSE",
                        help="the goal pose, written as --start")
    parser.add_argument("--via", action="append", default=[], metavar="POSE",
                        help="a pose to pass through (repeat for several, in order)")
    parser.add_argument("--planner", default=None,
                        help="any ompl.geometric planner (default: plan()'s, PRM, which draws "
                             "from the aspect sampler)")
    parser.add_argument("--sampler", default="aspect", choices=("aspect", "uniform"),
                        help="valid states from the aspect's leaves (aspect, default) or OMPL's "
                             "uniform sampling")
    parser.add_argument("--space", default="projected",
                        choices=("projected", "atlas", "tangent"),
                        help="OMPL's constrained state space on the loop closure F(X, q) = 0 "
                             "(projected, default)")
    parser.add_argument("--time", type=real_number, default=2.0, help="seconds per attempt (2)")
    parser.add_argument("--seed", type=whole_number, default=None, help="seed for OMPL's RNG")
    parser.add_argument("--aspects", metavar="FILE.npz",
                        help="a saved aspect map ('moveplan aspects ROBOT --out DIR' writes "
                             "DIR/aspects.npz); default: the robot's map from the cache, "
                             "built and cached on first use (see --no-cache)")
    parser.add_argument("--no-cache", action="store_true",
                        help="build the aspect map afresh and keep it nowhere (the cache: "
                             "$MOVEPLAN_CACHE_DIR, else $XDG_CACHE_HOME/moveplan, else "
                             "~/.cache/moveplan, one file per robot fingerprint and map "
                             "settings)")
    parser.add_argument("--ignore-collisions", action="store_true",
                        help="plan in the aspects with collisions ignored (singularities only)")
    parser.add_argument("--plot", metavar="FILE.png", help="draw the path and the robot")
    parser.add_argument("--quiet", action="store_true",
                        help="no progress bar on stderr (while the aspect map is built)")


def run(args) -> None:
    from moveplan.core.parsing import parse_point
    from moveplan.planning import plan
    from moveplan.planning.motion import DEFAULT_PLANNER
    from moveplan.robots import load_robot

    robot = load_robot(args.robot)
    start = parse_point(args.start, robot, "--start")
    goal = parse_point(args.goal, robot, "--goal")
    via = [parse_point(v, robot, "--via") for v in args.via]
    planner = args.planner or DEFAULT_PLANNER
    if robot.design_box is not None:
        return _designs(args, robot, start, goal, via, planner)
    amap, origin = None, {"source": "computed, not cached (--no-cache)", "path": None,
                          "note": None}
    if args.aspects:
        amap = load_aspect_map(args.aspects, robot)
        origin = {"source": "file", "path": args.aspects, "note": None}
    elif robot.dof > _max_map_dof():
        origin = {"source": "none", "path": None,
                  "note": f"no global aspect map at {robot.dof} DOF: planned in the chart of the "
                          "start, states checked in floating point, the path certified"}
    elif not args.no_cache:
        from moveplan.aspects.cache import cached_aspect_map
        from moveplan.planning.problem import check_sampler, check_seed, check_time, planner_class

        # the cheap checks plan() makes, before a map is built for nothing
        check_time(args.time)
        planner_class(planner)
        check_sampler(args.sampler)
        if args.seed is not None:
            check_seed(args.seed)
        cached = cached_aspect_map(robot, progress=not args.quiet)
        amap, origin = cached.amap, cached.to_json()
    result = plan(robot, start, goal, via=via, aspect_map=amap, planner=planner,
                  space=args.space, time=args.time, seed=args.seed,
                  collisions=not args.ignore_collisions, sampler=args.sampler,
                  progress=not args.quiet)
    document = {"command": "plan", "robot": robot.to_json(), **result.to_json(),
                "aspect_map": origin}
    if args.plot:
        from moveplan.plot import save_plan_figure

        save_plan_figure(robot, result, args.plot)  # over the map the plan used
        document["plot"] = args.plot
    write_answer(args, document)
    if human(args):
        print(result.summary())
        print(_origin_line(origin))


def _designs(args, robot, start, goal, via, planner) -> None:
    """A robot file with ranges: a motion that every design of its box follows."""
    from moveplan.planning.tolerance import plan_designs

    if args.aspects:
        raise InputError("--aspects names aspects of one design; a robot file with ranges is a "
                         "box of designs: leave --aspects out (the map of every design is "
                         "built here)")
    answer = plan_designs(robot, start, goal, via=via, planner=planner, space=args.space,
                          time=args.time, seed=args.seed,
                          collisions=not args.ignore_collisions, sampler=args.sampler,
                          progress=not args.quiet)
    document = {"command": "plan", "robot": robot.to_json(), **answer.to_json(),
                "aspect_map": {"source": "computed, not cached (a map of every design)",
                               "path": None, "note": None}}
    if args.plot:
        from moveplan.plot import save_plan_figure

        save_plan_figure(robot, answer.result, args.plot)
        document["plot"] = args.plot
    write_answer(args, document)
    if human(args):
        print(answer.summary())
        print("aspect map: built for this call only (a map of every design of the box)")


def _max_map_dof() -> int:
    from moveplan.aspects.compute import MAX_MAP_DOF

    return MAX_MAP_DOF


def _origin_line(origin: dict) -> str:
    """Where the aspect map came from, in one line."""
    source, path = origin["source"], origin["path"]
    if source == "none":
        return f"aspect map: none ({origin['note']})"
    if source == "cache":
        return f"aspect map: read from the cache ({path})"
    if source == "computed":
        return f"aspect map: built and cached for the next call ({path}; --no-cache skips it)"
    if source == "file":
        return f"aspect map: {path}"
    return f"aspect map: built for this call only ({origin['note'] or source})"
