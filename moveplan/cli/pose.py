"""``moveplan pose ROBOT --X x,y``: every configuration of the robot at one pose."""

from __future__ import annotations

from moveplan.cli.common import (
    add_robot_argument,
    examples,
    human,
    load_nominal,
    pose_help,
    write_answer,
)

NAME = "pose"
HELP = "all configurations at a pose"
EXAMPLES = examples(
    "moveplan pose fivebar --X 4,6            # four working modes reach (4, 6)",
    "moveplan pose rpr3 --X 15,10,30deg --json -   # the JSON document on stdout")


def add_arguments(parser) -> None:
    add_robot_argument(parser)
    parser.add_argument("--X", required=True, metavar="POSE", help=f"the pose: {pose_help()}")


def margins(robot, configs) -> list[dict]:
    """Per configuration, floating-point distances to the limits (estimates at the pose, not
    proofs): ``stroke_margin`` (the smallest distance of a limited joint to its limits),
    ``cone_margin_deg`` (the smallest angle left in a joint cone) and ``clearance`` (the
    smallest distance between checked bodies); None where the robot has no such limit."""
    import numpy as np

    if not configs:
        return []
    X = np.stack([c.X for c in configs])
    q = np.stack([c.q for c in configs])
    out = [{"stroke_margin": None, "cone_margin_deg": None, "clearance": None} for _ in configs]
    bounds = robot.joint_bounds
    limited = np.isfinite(bounds).all(axis=1) & ~np.asarray(robot.joint_periodic, dtype=bool)
    if limited.any():
        gap = np.minimum(q[:, limited] - bounds[limited, 0], bounds[limited, 1] - q[:, limited])
        for entry, value in zip(out, gap.min(axis=1)):
            entry["stroke_margin"] = float(value)
    legs = getattr(robot, "legs", ())
    if any(getattr(leg, "cones", (None, None)) != (None, None) for leg in legs) and \
            getattr(robot, "spatial", False):
        link = robot.platform_joints(X) - robot.leg_points(q)  # (N, n, 3), B to C
        link /= np.linalg.norm(link, axis=2, keepdims=True)
        normal = robot.platform.offsets_float(X, np.array([[0.0, 0.0, 1.0]]))[:, 0]
        left = np.full(len(X), np.inf)
        for i, leg in enumerate(legs):
            base_cone, platform_cone = leg.cones
            if base_cone is not None:
                angle = np.arccos(np.clip(link[:, i, 2], -1, 1))
                left = np.minimum(left, base_cone - angle)
            if platform_cone is not None:
                angle = np.arccos(np.clip(np.einsum("nk,nk->n", link[:, i], normal), -1, 1))
                left = np.minimum(left, platform_cone - angle)
        for entry, value in zip(out, np.degrees(left)):
            entry["cone_margin_deg"] = float(value)
    from moveplan.geometry.collision import CollisionChecker

    report = CollisionChecker(robot).check(X, q)
    clearance = getattr(report, "clearance", None)
    if clearance is not None and np.size(clearance) and np.shape(clearance)[1]:
        for entry, value in zip(out, np.min(clearance, axis=1)):
            entry["clearance"] = float(value)
    return out


def assembly_modes(robot, q) -> dict | None:
    """The assembly modes of joints q found by the robot's direct kinematics: found, never
    claimed to be all (a Newton search from many seeds for spatial platforms)."""
    import numpy as np

    direct = getattr(robot, "direct", None)
    if direct is None:
        return None
    X, mask = direct(np.asarray(q, dtype=float)[None])
    found = X[0][mask[0]]
    residual = float(np.abs(robot.constraint(found, np.repeat(np.asarray(q)[None], len(found),
                                                              axis=0))).max()) if len(found) \
        else None
    return {"q": list(map(float, q)), "found": found.tolist(), "count_found": len(found),
            "max_abs_F": residual, "proven_complete": False,
            "method": "direct kinematics (Newton from many seeds, polished) for spatial "
                      "platforms; found, not proven to be all"}


def run(args) -> None:
    from moveplan.core.fmt import number, vector
    from moveplan.core.parsing import parse_point
    from moveplan.geometry.pose import configurations_at
    from moveplan.robots.base import format_mode

    robot = load_nominal(args, "pose")
    X = parse_point(args.X, robot, "--X")
    configs = configurations_at(robot, X)
    extra = margins(robot, configs)
    direct = assembly_modes(robot, configs[0].q) if configs and robot.dof == 6 else None
    document = {"command": "pose", "robot": robot.to_json(), "X": X.tolist(),
                "configurations": [dict(c.to_json(), **e) for c, e in zip(configs, extra)]}
    if direct is not None:
        document["assembly_modes"] = direct
    write_answer(args, document)
    if human(args):
        print(f"{robot.describe()}\npose X = {vector(X)}: {len(configs)} configuration(s)")
        header = "q = (" + ", ".join(robot.joint_names) + ")"
        modes = [format_mode(c.working_mode) for c in configs]
        joints = [vector(c.q) for c in configs]
        # columns as wide as their widest entry (a 6-DOF mode and q overflow fixed widths)
        mode_width = max([len("working mode"), *map(len, modes)]) + 1
        q_width = max([len(header) + 1, 30, *(len(q) + 2 for q in joints)])
        if configs:
            print(f"  {'working mode':<{mode_width}}{header:<{q_width}}{'det A':>11}  collisions")
        for c, e, mode, q in zip(configs, extra, modes, joints):
            hits = "; ".join(f"{a}/{b}" for a, b in c.collisions) or "none"
            print(f"  {mode:<{mode_width}}{q:<{q_width}}{number(c.det_A):>11}  {hits}")
            words = [f"{label} {number(e[key])}{unit}" for key, label, unit in (
                ("stroke_margin", "joint limits", ""), ("cone_margin_deg", "joint cones",
                                                        " deg"),
                ("clearance", "body clearance", "")) if e[key] is not None]
            if words:
                print("    distance to the limits (floating point at this pose): "
                      + ", ".join(words))
        if direct is not None:
            print(f"  direct kinematics of these q: {direct['count_found']} assembly mode(s) "
                  f"found (Newton from many seeds, max |F| {number(direct['max_abs_F'] or 0)}; "
                  "found, not proven to be all)")
            for pose in direct["found"]:
                print(f"    X = {vector(pose)}")
