"""The planar 3-RPR parallel manipulator (three prismatic legs between revolute joints).

Convention:

- base joints A_i (world frame), platform joints b_i (platform frame); pose X = (x, y, phi) is
  the position p of the platform frame's origin and its angle, radians; joints q = rho, the leg
  lengths, in the robot's length unit;
- platform joint C_i = p + R(phi) b_i and leg i is the segment A_i C_i, so rho_i = |C_i - A_i|;
- F_i(X, q) = |p + R(phi) b_i - a_i|^2 - rho_i^2;
- A = dF/dX has rows 2 (C_i - A_i) and 2 (C_i - A_i) . (J R b_i) with J the rotation by +90
  degrees; B = dF/drho is diagonal with B_ii = -2 rho_i, so there is one working mode (-,-,-).

The preset is the classic Innocenti & Parenti-Castelli geometry: A = (0, 0), (15.91, 0), (0, 10),
b1 = (0, 0), b2 = (17.04, 0), |b1 b3| = 20.84, |b2 b3| = 16.54 with b3 above b1 b2.

The kinematics is the leg library's (:class:`~moveplan.robots.legs.RP` legs on a
:class:`~moveplan.robots.platforms.PlanarPlatform`; its direct kinematics, up to six assembly
modes, is :class:`moveplan.robots.direct.PlanarDirect`); this class names the parameters,
checks them and writes the ``rpr3`` robot file.
"""

from __future__ import annotations

import numpy as np

from moveplan.errors import RobotDefinitionError
from moveplan.robots.base import Obstacle
from moveplan.robots.legs import RP
from moveplan.robots.parallel import ParallelRobot
from moveplan.robots.params import cross2 as _cross
from moveplan.robots.params import joint_limits as joint_limits_of
from moveplan.robots.params import length
from moveplan.robots.params import points as points_of
from moveplan.robots.platforms import PlanarPlatform

__all__ = ["RPR3"]

_PRESET_BASE = ((0.0, 0.0), (15.91, 0.0), (0.0, 10.0))
_PRESET_SIDES = (17.04, 20.84, 16.54)  # |b1 b2|, |b1 b3|, |b2 b3|


def _preset_platform() -> np.ndarray:
    side12, side13, side23 = _PRESET_SIDES
    x3 = (side13**2 - side23**2 + side12**2) / (2.0 * side12)
    return np.array([[0.0, 0.0], [side12, 0.0], [x3, np.sqrt(side13**2 - x3**2)]])


def _triangle(name: str, value) -> np.ndarray:
    points = points_of(name, value, (3, 2), "three points [[x, y], [x, y], [x, y]]")
    size = np.max(np.linalg.norm(points[:, None] - points[None], axis=-1))
    if size == 0 or abs(_cross(points[1] - points[0], points[2] - points[0])) <= 1e-9 * size**2:
        raise RobotDefinitionError(
            f"{name} triangle is degenerate (its three points are collinear or coincide); "
            f"got {value!r}"
        )
    return points


class RPR3(ParallelRobot):
    """The planar 3-RPR: 3 DOF, one working mode, up to six assembly modes.

    Parameters
    ----------
    base:
        Base joints A1, A2, A3, (3, 2), world frame; a non-degenerate triangle.
    platform:
        Platform joints b1, b2, b3, (3, 2), platform frame; None for the preset triangle.
    joint_limits:
        ((low, high),) * 3 leg-length limits with 0 <= low < high.
    link_radius:
        Legs are capsules of this radius (0: segments).
    platform_radius:
        The platform triangle is inflated by this radius.
    obstacles:
        Fixed obstacles.
    """

    type_name = "rpr3"
    PARAMETERS = frozenset(
        {"base", "platform", "joint_limits", "link_radius", "platform_radius", "obstacles"}
    )

    def __init__(
        self,
        base=_PRESET_BASE,
        platform=None,
        joint_limits=((10.0, 32.0),) * 3,
        link_radius: float = 0.0,
        platform_radius: float = 0.0,
        obstacles: tuple[Obstacle, ...] = (),
    ) -> None:
        obstacles = tuple(obstacles)
        for obstacle in obstacles:
            if not isinstance(obstacle, Obstacle):
                raise RobotDefinitionError(
                    f"obstacles must be Obstacle instances; got {obstacle!r}"
                )
        self.base_points = _triangle("base", base)
        self.platform_points = (
            _preset_platform() if platform is None else _triangle("platform", platform)
        )
        self.joint_limits = joint_limits_of(joint_limits, 3, "length")
        if self.joint_limits is None:
            raise RobotDefinitionError("joint_limits must be 3 pairs [low, high] of leg lengths "
                                       "(prismatic legs are always limited)")
        self.link_radius = length("link_radius", link_radius, allow_zero=True)
        platform_radius = length("platform_radius", platform_radius, allow_zero=True)
        legs = [RP(tuple(a), tuple(limits), self.link_radius)
                for a, limits in zip(self.base_points, self.joint_limits)]
        try:
            super().__init__(PlanarPlatform(), legs, self.platform_points, base_body="points",
                             platform_body="polygon", platform_radius=platform_radius,
                             obstacles=obstacles)
        except RobotDefinitionError:
            raise RobotDefinitionError(
                "this 3-RPR cannot close: the leg-length limits leave no reachable platform "
                f"position (joint_limits={self.joint_limits.tolist()})") from None

    @classmethod
    def preset(cls) -> RPR3:
        """The Innocenti & Parenti-Castelli 3-RPR with legs limited to [10, 32]."""
        return cls()

    def to_json(self) -> dict:
        """The robot file that describes this robot."""
        return {
            "type": "rpr3",
            "base": self.base_points.tolist(),
            "platform": self.platform_points.tolist(),
            "joint_limits": self.joint_limits.tolist(),
            "link_radius": self.link_radius,
            "platform_radius": self.platform_radius,
            "obstacles": [o.to_json() for o in self.obstacles],
        }

    def describe(self) -> str:
        return f"planar 3-RPR, {len(self.obstacles)} obstacle(s)"
