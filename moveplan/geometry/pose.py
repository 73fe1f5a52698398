"""Every configuration of a robot at a pose: one per working mode that reaches it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from moveplan.geometry.collision import CollisionChecker
from moveplan.robots import load_robot
from moveplan.robots.base import ParallelManipulator, format_mode

__all__ = ["Configuration", "configurations_at"]


@dataclass(frozen=True)
class Configuration:
    """One mechanism configuration (X, q) with its working mode, det A and collisions."""

    X: np.ndarray
    q: np.ndarray
    working_mode: tuple[int, ...]
    det_A: float
    collisions: tuple[tuple[str, str], ...]

    @property
    def det_sign(self) -> int:
        return int(np.sign(self.det_A))

    @property
    def collision_free(self) -> bool:
        return not self.collisions

    def to_json(self) -> dict:
        return {"X": self.X.tolist(), "q": self.q.tolist(), "working_mode": list(self.working_mode),
                "det_A": self.det_A, "det_sign": self.det_sign,
                "collision_free": self.collision_free,
                "collisions": [list(pair) for pair in self.collisions]}

    def describe(self) -> str:
        return format_mode(self.working_mode)


def configurations_at(robot: ParallelManipulator | str | dict, X) -> list[Configuration]:
    """The configurations at pose X (shape (n,)): one per working mode that reaches it.

    ``robot`` is a robot or anything :func:`moveplan.robots.load_robot` takes (a preset name,
    a robot-file path or dict). An unreachable pose gives an empty list; a robot that is none
    is a RobotDefinitionError, a pose that is not one pose an InputError.
    """
    robot = load_robot(robot)
    poses, _ = robot.check_poses(X, "X")
    if len(poses) != 1:
        from moveplan.errors import InputError

        raise InputError(f"configurations_at takes one pose of shape ({robot.dof},)")
    modes = robot.working_modes()
    batch = np.repeat(poses, len(modes), axis=0)
    q = np.full_like(batch, np.nan)
    valid = np.zeros(len(modes), dtype=bool)
    for k, mode in enumerate(modes):  # a loop over working modes, not configurations
        q[k : k + 1], valid[k : k + 1] = robot.inverse(poses, mode)
    batch, q, modes = batch[valid], q[valid], modes[valid]
    if not len(batch):
        return []
    det = robot.det_A(batch, q)
    report = CollisionChecker(robot).check(batch, q)
    return [
        Configuration(batch[i], q[i], tuple(int(m) for m in modes[i]), float(det[i]),
                      tuple(report.colliding_pairs(i)))
        for i in range(len(batch))
    ]
