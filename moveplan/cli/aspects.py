"""``moveplan aspects ROBOT``: the free aspects, the W/Q measures and, with --out, the files."""

from __future__ import annotations

from pathlib import Path

from moveplan.cli.common import (
    add_robot_argument,
    depth_help,
    examples,
    human,
    load_nominal,
    write_answer,
)
from moveplan.core.parsing import whole_number

NAME = "aspects"
HELP = "free aspects, W/Q measures and figures"
OUTPUTS = {"out": "set"}  # replaced as a whole: moveplan.core.files.output_set
EXAMPLES = examples(
    "moveplan aspects fivebar                  # the paper's ten free aspects, proven",
    "moveplan aspects fivebar --out maps/fivebar   # and figures, aspects.npz, GeoJSON",
    "moveplan aspects rpr3 --depth 5 --json rpr3.json",
    "moveplan aspects examples/fivebar_tol.json   # every design of a box of designs")


def add_arguments(parser) -> None:
    add_robot_argument(parser)
    parser.add_argument("--depth", type=whole_number, default=None,
                        help=f"finest workspace level (default: {depth_help()})")
    parser.add_argument("--min-depth", type=whole_number, default=None,
                        help="coarsest level (default: 6 for 2-DOF robots, 4 for 3-DOF)")
    parser.add_argument("--q-depth", type=whole_number, default=None,
                        help="finest joint-space level (default: --depth)")
    parser.add_argument("--out", metavar="DIR",
                        help="write figures, aspects.npz, GeoJSON (2-DOF robots) and "
                        "manifest.json into DIR, replacing its earlier set as a whole; DIR "
                        "must be new, empty or written by moveplan")
    parser.add_argument("--quiet", action="store_true", help="no progress bars on stderr")


def _check_measures(amap, depth) -> None:
    """Refuse a map whose W (or Q) has zero measure: no free aspect, no ratio to report."""
    from moveplan.errors import InputError

    spaces = [("workspace W", amap.workspace_measure[0])]
    if amap.q_trees:
        spaces.append(("joint space Q", amap.joint_space_measure[0]))
    for name, measure in spaces:
        if not measure > 0:
            raise InputError(
                f"the {name} of this robot has zero measure at depth {depth}: no pose is "
                "reachable and non-singular in any working mode on the tree's grid; check its "
                "lengths and joint limits, or give a larger --depth")


def _designs(args, robot) -> None:
    """A robot file with ranges: the map of every design (moveplan.aspects.tolerance)."""
    from moveplan.aspects.tolerance import design_aspects, design_figure
    from moveplan.errors import InputError

    if args.q_depth is not None:
        raise InputError("a map for every design covers no joint space (its trees would prove "
                         "nothing): leave out --q-depth")
    answer = design_aspects(robot, depth=args.depth, min_depth=args.min_depth,
                            progress=not args.quiet)
    document = {"command": "aspects", **answer.to_json()}
    if args.out:
        import json

        from moveplan.core.files import MANIFEST, output_set
        from moveplan.plot.files import _save

        with output_set(args.out, command="aspects", robot=robot.to_json()) as building:
            (building / "designs.json").write_text(json.dumps(answer.to_json(), indent=1))
            names = ["designs.json"]
            if robot.dof == 2:
                _save(design_figure(answer), building / "free_workspace_every_design.png", 130)
                names.append("free_workspace_every_design.png")
        document["files"] = [str(Path(args.out) / name) for name in [*names, MANIFEST]]
    write_answer(args, document)
    if human(args):
        print(answer.summary())
        if args.out:
            print(f"wrote {len(document['files'])} files to {args.out} (no aspects.npz: a map "
                  "of every design is no map of one robot)")


def run(args) -> None:
    from moveplan.aspects import free_aspects
    from moveplan.robots import fingerprint, load_robot

    ranged = load_robot(args.robot)
    if getattr(ranged, "design_box", None) is not None:
        _designs(args, ranged)
        return
    robot = load_nominal(args, "aspects")
    amap = free_aspects(robot, depth=args.depth, min_depth=args.min_depth, q_depth=args.q_depth,
                        progress=not args.quiet)
    _check_measures(amap, amap.settings["depth"])  # (the depth the map was built at)
    sha256 = fingerprint(robot)
    document = {"command": "aspects", **amap.to_json(), "robot_sha256": sha256}
    notes = []
    if args.out:
        from moveplan import plot
        from moveplan.core.files import MANIFEST, output_set
        from moveplan.core.progress import progress_bar, stage

        # built beside DIR, then swapped in whole: DIR never holds files of two maps
        with output_set(args.out, command="aspects", robot=robot.to_json(),
                        robot_sha256=sha256) as building:
            amap.save(building / "aspects.npz")
            with stage(not args.quiet, "aspects: figures"):
                names = [p.name for p in plot.aspect_figures(amap, building)]
            names.append("aspects.npz")
            if robot.dof == 2:
                from moveplan.aspects.geojson import write_geojson

                bar = progress_bar(not args.quiet, desc="aspects: GeoJSON", unit="aspects",
                                   total=len(amap.aspects))
                write_geojson(building / "aspects.geojson", amap,
                              progress=None if bar is None else bar.update)
                if bar is not None:
                    bar.close()
                names.append("aspects.geojson")
            else:
                notes.append(f"no GeoJSON: its polygons are for 2-D workspaces, this robot has "
                             f"{robot.dof} DOF")
        document["files"] = [str(Path(args.out) / name) for name in [*names, MANIFEST]]
        document["notes"] = notes
    write_answer(args, document)
    if human(args):
        print(amap.summary())
        if args.out:
            print(f"wrote {len(document['files'])} files to {args.out}"
                  + "".join(f" ({note})" for note in notes))
