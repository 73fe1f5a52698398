"""The Delta robot: three RUU legs (the forearm parallelogram as one rod), a translating platform.

Convention (metres, radians):

- leg i = 1, 2, 3 at angle phi_i = 2 pi (i - 1) / 3 about z, e_i = (cos phi_i, sin phi_i, 0);
  t_i = z x e_i completes the leg's frame (e_i, t_i, z);
- shoulder A_i = R e_i (on the base plate's lower face, z = 0); elbow
  J_i = A_i + L_a (cos theta_i e_i - sin theta_i z): theta_i = 0 is horizontal and outward,
  positive theta_i points the upper arm down; platform joint C_i = P + r e_i for the platform
  position P = X = (x, y, z) (the platform only translates);
- F_i = |C_i - J_i|^2 - L_b^2; A = dF/dX has rows 2 (C_i - J_i);
  B_ii = dF_i/dtheta_i = 2 L_a (u_i sin theta_i + w_i cos theta_i), with (u_i, v_i, w_i) the
  coordinates of D_i = C_i - A_i in the leg's frame; the working mode is s_i = sign B_ii
  (8 working modes).

The kinematics is the leg library's: three :class:`~moveplan.robots.legs.RUS` legs (axis
t_i = z x e_i, zero direction e_i, so that the arm turns down for theta > 0) on a
:class:`~moveplan.robots.platforms.TranslationPlatform`. Without angles (the form the leg
library evaluates on floats, intervals and duals alike): the elbow lies on the circle of
radius L_a about A_i in the leg's plane (e_i, z) and at distance d_i = sqrt(L_b^2 - v_i^2)
from the point Q_i = (u_i, w_i) of that plane. With r_i^2 = u_i^2 + w_i^2,
k_i = L_a^2 - L_b^2 + |D_i|^2, Delta_i = 4 L_a^2 r_i^2 - k_i^2 and S_i = sqrt(Delta_i), the
elbow J_i - A_i = E_e e_i + E_z z has

    E_e = (k_i u_i + s_i S_i w_i) / (2 r_i^2),    E_z = (k_i w_i - s_i S_i u_i) / (2 r_i^2),

(L_a cos theta_i = E_e, L_a sin theta_i = -E_z) and then s_i B_ii = S_i: leg i reaches P
exactly where Delta_i > 0 (which also forces |v_i| < L_b), and is then never serially singular.
A joint limit [lo, hi] (hi - lo <= pi) is sin(theta - lo) > 0 and sin(hi - theta) > 0, written
with E_e and E_z.

Bodies, named ``base``, ``leg{i}.arm``, ``leg{i}.forearm`` and ``platform``: the upper arms are
capsules A_i J_i, the forearms capsules J_i C_i. The base plate and the platform, discs of a
given radius and thickness, are modelled as *plates*: a flat regular hexagon swept by a sphere
of half the thickness, so that the plate has the disc's thickness and, along each leg direction
e_i (its flat sides face the legs), the disc's radius; between the legs its rounded corners
stand out by at most 15 % of the radius. A plate's separation from capsules, spheres, boxes and
other plates is exact over :mod:`moveplan.core.arith` (:mod:`moveplan.geometry.separation3d`); a
disc's is not (the distance from a segment to a circle is a root of a quartic). The same model
serves the proofs, the numpy and the fcl collision checks and the drawings.
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np

from moveplan.errors import RobotDefinitionError
from moveplan.robots.base import Obstacle
from moveplan.robots.legs import RUS
from moveplan.robots.obstacles3d import prism_boxes
from moveplan.robots.parallel import ParallelRobot, Plate, hexagon_plate
from moveplan.robots.params import joint_limits as parse_limits
from moveplan.robots.params import length
from moveplan.robots.platforms import TranslationPlatform

__all__ = ["Delta", "hexagon_plate", "prism_boxes"]

_PI = math.pi
#: leg directions e_i: exact thirds of a turn (cos 120 deg = -1/2 exactly)
_LEG_COS = (1.0, -0.5, -0.5)
_LEG_SIN = (0.0, math.sqrt(3.0) / 2.0, -math.sqrt(3.0) / 2.0)


class Delta(ParallelRobot):
    """The Delta robot: 3 translational DOF, 8 working modes, 2 assembly modes.

    Parameters
    ----------
    R, r:
        Radii of the shoulders A_i on the base and of the platform joints C_i about P.
    L_a, L_b:
        Upper arm |A_i J_i| and forearm |J_i C_i| lengths.
    joint_limits:
        Three pairs [low, high] in radians within [-pi, pi] with high - low <= pi (default
        [-pi/2, pi/2] each); ``None`` for unlimited joints.
    arm_radius, forearm_radius:
        Capsule radii of the upper arms and of the forearms.
    base_radius, base_thickness:
        The base plate: radius (default R + 0.02) and thickness; it occupies z in
        [0, base_thickness].
    platform_radius, platform_thickness:
        The platform plate: radius (default r) and thickness, centred on P.
    obstacles:
        Fixed 3-D obstacles (box, sphere, cylinder, mesh).
    """

    type_name = "delta"
    spatial = True
    PARAMETERS = frozenset(
        {"R", "r", "L_a", "L_b", "joint_limits", "arm_radius", "forearm_radius", "base_radius",
         "base_thickness", "platform_radius", "platform_thickness", "obstacles"})
    BODY_NAMES = ("base", "leg1.arm", "leg1.forearm", "leg2.arm", "leg2.forearm", "leg3.arm",
                  "leg3.forearm", "platform")

    #: the plates' radii when a file leaves them out: (the length they follow, a margin);
    #: a range on that length then changes the plate too (moveplan.robots.designs)
    DERIVED_RADII: ClassVar[dict] = {"base_radius": ("R", 0.02), "platform_radius": ("r", 0.0)}

    def __init__(
        self,
        R: float = 0.20,
        r: float = 0.05,
        L_a: float = 0.30,
        L_b: float = 0.80,
        *,
        joint_limits=((-_PI / 2, _PI / 2),) * 3,
        arm_radius: float = 0.015,
        forearm_radius: float = 0.010,
        base_radius: float | None = None,
        base_thickness: float = 0.02,
        platform_radius: float | None = None,
        platform_thickness: float = 0.02,
        obstacles: tuple[Obstacle, ...] = (),
    ) -> None:
        obstacles = tuple(obstacles)
        for obstacle in obstacles:
            if not isinstance(obstacle, Obstacle) or not obstacle.spatial:
                raise RobotDefinitionError(
                    "a Delta robot takes 3-D obstacles (box, sphere, cylinder, mesh); got "
                    f"{getattr(obstacle, 'kind', obstacle)!r}")
        self.R, self.r, self.L_a, self.L_b = (length(name, value) for name, value in
                                              (("R", R), ("r", r), ("L_a", L_a), ("L_b", L_b)))
        if self.r >= self.R:
            raise RobotDefinitionError(f"need r < R (platform joints inside the shoulders); got "
                                       f"R={self.R:g}, r={self.r:g}")
        self.arm_radius = length("arm_radius", arm_radius, allow_zero=True)
        self.forearm_radius = length("forearm_radius", forearm_radius, allow_zero=True)
        self.base_radius = length("base_radius", self._derived("base_radius")
                                  if base_radius is None else base_radius)
        self.base_thickness = length("base_thickness", base_thickness)
        platform_radius = length("platform_radius", self._derived("platform_radius")
                                 if platform_radius is None else platform_radius)
        self.platform_thickness = length("platform_thickness", platform_thickness)
        for what, radius, thickness in (("base", self.base_radius, self.base_thickness),
                                        ("platform", platform_radius,
                                         self.platform_thickness)):
            if not radius > 0.5 * thickness:
                raise RobotDefinitionError(f"{what}_radius must exceed half the "
                                           f"{what}_thickness; got {radius:g} and {thickness:g}")
        limits = parse_limits(joint_limits, 3, "angle")
        if limits is not None and np.any(limits[:, 1] - limits[:, 0] > _PI + 1e-12):
            raise RobotDefinitionError(
                "Delta joint_limits must span at most pi each (high - low <= pi); got "
                f"{limits.tolist()}")
        self.joint_limits = limits
        legs, attach = [], []
        for i in range(3):
            c, s = _LEG_COS[i], _LEG_SIN[i]
            legs.append(RUS((self.R * c, self.R * s, 0.0), axis=(-s, c, 0.0), zero=(c, s, 0.0),
                            arm=self.L_a, rod=self.L_b,
                            limits=None if limits is None else limits[i],
                            radius={"arm": self.arm_radius, "forearm": self.forearm_radius}))
            attach.append((self.r * c, self.r * s, 0.0))
        try:
            super().__init__(
                TranslationPlatform(), legs, attach,
                base_body=Plate(self.base_radius, self.base_thickness,
                                (0.0, 0.0, 0.5 * self.base_thickness)),
                platform_body=Plate(platform_radius, self.platform_thickness),
                obstacles=obstacles, length_unit="m",
                # depth 5: cells of 4 x 4 x 7 cm; its time is measured in the README's
                # commands table (python -m benchmarks --commands-only)
                aspect_depth=5)
        except RobotDefinitionError:
            raise RobotDefinitionError("this Delta cannot close: no platform position is "
                                       "reachable by the three legs") from None
        self.platform_radius = platform_radius  # (the plate's; the generic one is for 2-D)

    def _derived(self, radius: str) -> float:
        length, margin = self.DERIVED_RADII[radius]
        return getattr(self, length) + margin

    @classmethod
    def preset(cls) -> Delta:
        """R = 0.20, r = 0.05, L_a = 0.30, L_b = 0.80 (metres), theta_i in [-pi/2, pi/2]."""
        return cls()

    def to_json(self) -> dict:
        return {"type": "delta", "R": self.R, "r": self.r, "L_a": self.L_a, "L_b": self.L_b,
                "joint_limits": None if self.joint_limits is None
                else self.joint_limits.tolist(),
                "arm_radius": self.arm_radius, "forearm_radius": self.forearm_radius,
                "base_radius": self.base_radius, "base_thickness": self.base_thickness,
                "platform_radius": self.platform_radius,
                "platform_thickness": self.platform_thickness,
                "obstacles": [o.to_json() for o in self.obstacles]}

    def describe(self) -> str:
        return (f"Delta robot R={self.R:g} r={self.r:g} L_a={self.L_a:g} L_b={self.L_b:g}, "
                f"{len(self.obstacles)} obstacle(s)")

    @property
    def length_scale(self) -> float:
        return float(self.R + self.L_a + self.L_b)

    def elbows(self, q: np.ndarray) -> np.ndarray:
        """The elbows J_i, (N, 3, 3): the legs' actuated points."""
        return self.leg_points(q)
