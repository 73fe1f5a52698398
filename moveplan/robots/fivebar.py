"""The five-bar RR-RRR planar parallel manipulator of Chablat & Wenger, as two RR legs.

Convention (the paper's figure is lost; this follows the loop order A1-B1-P-B2-A2):

- base joints A1 = (0, 0) and A2 = (L0, 0); pose X = P = (x, y); joints q = (theta1, theta2),
  radians measured from +x at A1 and A2;
- leg 1: proximal link |A1 B1| = L1, distal link |B1 P| = L2; leg 2: proximal |A2 B2| = L3,
  distal |B2 P| = L4;
- B_i = A_i + l_i (cos theta_i, sin theta_i) and F_i = |P - B_i|^2 - d_i^2;
- A = dF/dP has rows 2 (P - B_i), so det A = 4 (P - B1) x (P - B2);
- B_ii = dF_i/dtheta_i = -2 l_i u_i x (P - A_i) with u_i = (cos theta_i, sin theta_i);
- the inverse kinematics in working mode s is theta_i = atan2(P - A_i) + s_i alpha_i with
  alpha_i in (0, pi) from the law of cosines, so that sign B_ii = s_i.

The kinematics is the leg library's (:class:`~moveplan.robots.legs.RR` on a
:class:`~moveplan.robots.platforms.PointPlatform`); this class names the paper's parameters,
checks them and writes the ``fivebar`` robot file.
"""

from __future__ import annotations

import numpy as np

from moveplan.errors import RobotDefinitionError
from moveplan.robots.base import Obstacle
from moveplan.robots.legs import RR
from moveplan.robots.parallel import ParallelRobot
from moveplan.robots.params import annuli_overlap, length
from moveplan.robots.params import joint_limits as parse_limits
from moveplan.robots.platforms import PointPlatform

__all__ = ["FiveBar"]

_PI = np.pi


class FiveBar(ParallelRobot):
    """The planar five-bar RR-RRR: 2 DOF, 4 working modes, 2 assembly modes.

    Parameters
    ----------
    L0, L1, L2, L3, L4:
        Base length |A1 A2|, leg 1 proximal and distal, leg 2 proximal and distal.
    link_radius:
        Links are capsules of this radius (0: segments).
    platform_radius:
        The platform is a disk of this radius centred on P (0: the point P).
    joint_limits:
        ((low1, high1), (low2, high2)) in radians within [-pi, pi], or None for unlimited joints.
    obstacles:
        Fixed obstacles.
    layers:
        Optional mapping body name -> layer height, for five-bars whose links are stacked;
        bodies in layers further apart than ``thickness`` never meet.
    thickness:
        Thickness of every body across its layer.
    """

    type_name = "fivebar"
    PARAMETERS = frozenset(
        {"L0", "L1", "L2", "L3", "L4", "link_radius", "platform_radius", "joint_limits",
         "obstacles", "layers", "thickness"}
    )
    #: keys a robot file must give (the others are optional)
    REQUIRED = ("L0", "L1", "L2", "L3", "L4")
    BODY_NAMES = ("base", "leg1.proximal", "leg1.distal", "leg2.proximal", "leg2.distal",
                  "platform")

    def __init__(
        self,
        L0: float = 8.0,
        L1: float = 7.0,
        L2: float = 7.0,
        L3: float = 5.0,
        L4: float = 5.0,
        *,
        link_radius: float = 0.0,
        platform_radius: float = 0.0,
        joint_limits=None,
        obstacles: tuple[Obstacle, ...] = (),
        layers: dict[str, float] | None = None,
        thickness: float = 0.0,
    ) -> None:
        self.L0, self.L1, self.L2, self.L3, self.L4 = (
            length(name, value)
            for name, value in zip(("L0", "L1", "L2", "L3", "L4"), (L0, L1, L2, L3, L4))
        )
        link_radius = length("link_radius", link_radius, allow_zero=True)
        platform_radius = length("platform_radius", platform_radius, allow_zero=True)
        limits = parse_limits(joint_limits, 2, "angle")
        if limits is not None and np.all(limits[:, 1] - limits[:, 0] >= 2 * _PI):
            limits = None  # [-pi, pi] on both joints: no limit at all
        self.joint_limits = limits
        self.base_points = np.array([[0.0, 0.0], [self.L0, 0.0]])
        self.proximal = np.array([self.L1, self.L3])
        self.distal = np.array([self.L2, self.L4])
        # each leg reaches an annulus around its base joint; the loop closes only where both
        # annuli overlap, in a region of positive area
        annuli_overlap(self.L0, np.abs(self.proximal - self.distal), self.proximal + self.distal)
        legs = [RR(base, l, d, None if limits is None else limits[i], link_radius)
                for i, (base, l, d) in enumerate(zip(((0.0, 0.0), (self.L0, 0.0)),
                                                     self.proximal, self.distal))]
        super().__init__(PointPlatform(), legs, base_body="segment", platform_body="point",
                         platform_radius=platform_radius, obstacles=obstacles,
                         layers=self._parse_layers(layers),
                         thickness=length("thickness", thickness, allow_zero=True))
        self.link_radius = link_radius

    def _parse_layers(self, layers) -> dict[str, float]:
        if layers is None:
            return {}
        if not isinstance(layers, dict):
            raise RobotDefinitionError(f"layers must map body names to heights; got {layers!r}")
        out = {}
        for name, height in layers.items():
            if name not in self.BODY_NAMES:
                allowed = ", ".join(self.BODY_NAMES)
                raise RobotDefinitionError(f"layers: unknown body {name!r}; allowed: {allowed}")
            try:
                out[name] = float(height)
            except (TypeError, ValueError, OverflowError):
                raise RobotDefinitionError(
                    f"layers[{name!r}] must be a number; got {height!r}"
                ) from None
            if not np.isfinite(out[name]):
                raise RobotDefinitionError(f"layers[{name!r}] must be finite; got {height!r}")
        return out

    @classmethod
    def preset(cls) -> FiveBar:
        """The paper's five-bar: L0 = 8, L1 = L2 = 7, L3 = L4 = 5, no obstacles."""
        return cls()

    def to_json(self) -> dict:
        data = {"type": "fivebar", "L0": self.L0, "L1": self.L1, "L2": self.L2, "L3": self.L3,
                "L4": self.L4, "link_radius": self.link_radius,
                "platform_radius": self.platform_radius,
                "joint_limits": None if self.joint_limits is None else self.joint_limits.tolist(),
                "obstacles": [o.to_json() for o in self.obstacles]}
        if self.layers:
            data["layers"] = dict(self.layers)
            data["thickness"] = self.thickness
        return data

    def describe(self) -> str:
        return (f"five-bar RR-RRR L0={self.L0:g} L1={self.L1:g} L2={self.L2:g} L3={self.L3:g} "
                f"L4={self.L4:g}, {len(self.obstacles)} obstacle(s)")

    @property
    def length_scale(self) -> float:
        return float(self.L0 + self.proximal.sum() + self.distal.sum())

    def elbows(self, q: np.ndarray) -> np.ndarray:
        """The passive joints B1, B2, (N, 2, 2): the legs' actuated points."""
        return self.leg_points(q)
