"""``moveplan aspects ROBOT``: the free aspects, the W/Q measures and, with --out, the files."""

from __future__ import annotations

from pathlib import Path

from moveplan.cli.common import human, write_answer

NAME = "aspects"
HELP = "free aspects, W/Q measures and figures"


def add_arguments(parser) -> None:
    parser.add_argument("robot", metavar="ROBOT")
    parser.add_argument("--depth", type=int, default=None,
                        help="finest workspace level (default: 9 for 2-DOF robots, 6 for 3-DOF, "
                        "5 for the Delta)")
    parser.add_argument("--min-depth", type=int, default=None,
                        help="coarsest level (default: 6 for 2-DOF robots, 4 for 3-DOF)")
    parser.add_argument("--q-depth", type=int, default=None,
                        help="finest joint-space level (default: --depth)")
    parser.add_argument("--out", metavar="DIR",
                        help="write figures, aspects.npz, GeoJSON (2-DOF robots)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def run(args) -> None:
    from moveplan.aspects import free_aspects
    from moveplan.robots import load_robot

    robot = load_robot(args.robot)
    amap = free_aspects(robot, depth=args.depth, min_depth=args.min_depth, q_depth=args.q_depth,
                        progress=not args.quiet)
    document = {"command": "aspects", **amap.to_json()}
    if args.out:
        from moveplan import plot
        from moveplan.geojson import write_geojson

        out = Path(args.out)
        amap.save(out / "aspects.npz")
        files = [str(out / "aspects.npz")]
        if robot.dof == 2:  # GeoJSON polygons exist for planar workspaces only
            write_geojson(out / "aspects.geojson", amap)
            files.append(str(out / "aspects.geojson"))
        document["files"] = [str(p) for p in plot.aspect_figures(amap, out)] + files
    write_answer(args, document)
    if human(args):
        print(amap.summary())
        if args.out:
            print(f"wrote {len(document['files'])} files to {args.out}")
