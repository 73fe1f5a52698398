"""``moveplan pose ROBOT --X x,y``: every configuration of the robot at one pose."""

from __future__ import annotations

from moveplan.cli.common import add_robot_argument, examples, human, pose_help, write_answer

NAME = "pose"
HELP = "all configurations at a pose"
EXAMPLES = examples(
    "moveplan pose fivebar --X 4,6            # four working modes reach (4, 6)",
    "moveplan pose rpr3 --X 15,10,30deg --json -   # the JSON document on stdout")


def add_arguments(parser) -> None:
    add_robot_argument(parser)
    parser.add_argument("--X", required=True, metavar="POSE", help=f"the pose: {pose_help()}")


def run(args) -> None:
    from moveplan.core.fmt import number, vector
    from moveplan.core.parsing import parse_point
    from moveplan.geometry.pose import configurations_at
    from moveplan.robots import load_robot
    from moveplan.robots.base import format_mode

    robot = load_robot(args.robot)
    X = parse_point(args.X, robot, "--X")
    configs = configurations_at(robot, X)
    write_answer(args, {"command": "pose", "robot": robot.to_json(), "X": X.tolist(),
                        "configurations": [c.to_json() for c in configs]})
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
        for c, mode, q in zip(configs, modes, joints):
            hits = "; ".join(f"{a}/{b}" for a, b in c.collisions) or "none"
            print(f"  {mode:<{mode_width}}{q:<{q_width}}{number(c.det_A):>11}  {hits}")
