"""The five-bar RR-RRR planar parallel manipulator of Chablat & Wenger.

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
"""

from __future__ import annotations

import math

import numpy as np

from moveplan.angles import wrap_to_pi
from moveplan.errors import RobotDefinitionError
from moveplan.robots.base import Body, Obstacle, ParallelManipulator
from moveplan.robots.params import annuli_overlap, length
from moveplan.robots.params import cross2 as _cross
from moveplan.robots.params import joint_limits as parse_limits

__all__ = ["FiveBar"]

_PI = np.pi


class FiveBar(ParallelManipulator):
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
    pose_names = ("x", "y")
    joint_names = ("theta1", "theta2")
    pose_periodic = (False, False)
    joint_periodic = (True, True)
    max_assembly_modes = 2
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
        super().__init__(obstacles)
        self.L0, self.L1, self.L2, self.L3, self.L4 = (
            length(name, value)
            for name, value in zip(("L0", "L1", "L2", "L3", "L4"), (L0, L1, L2, L3, L4))
        )
        self.link_radius = length("link_radius", link_radius, allow_zero=True)
        self.platform_radius = length("platform_radius", platform_radius, allow_zero=True)
        self.joint_limits = parse_limits(joint_limits, 2, "angle")
        self.thickness = length("thickness", thickness, allow_zero=True)
        self.layers = self._parse_layers(layers)
        self.base_points = np.array([[0.0, 0.0], [self.L0, 0.0]])
        self.proximal = np.array([self.L1, self.L3])
        self.distal = np.array([self.L2, self.L4])
        self._legs = ((0.0, self.L1, self.L2), (self.L0, self.L3, self.L4))
        self._check_closable()

    # ----------------------------------------------------------------------------- validation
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

    def _check_closable(self) -> None:
        # Each leg reaches an annulus around its base joint; the loop closes only where both
        # annuli overlap, in a region of positive area.
        annuli_overlap(self.L0, np.abs(self.proximal - self.distal),
                       self.proximal + self.distal)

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

    # ---------------------------------------------------------------------------------- bounds
    @property
    def workspace_bounds(self) -> np.ndarray:
        reach = self.proximal + self.distal
        low = (self.base_points - reach[:, None]).max(axis=0)
        high = (self.base_points + reach[:, None]).min(axis=0)
        return np.stack([low, high], axis=1)

    @property
    def joint_bounds(self) -> np.ndarray:
        if self.joint_limits is not None:
            return self.joint_limits.copy()
        return np.array([[-_PI, _PI], [-_PI, _PI]])

    @property
    def length_scale(self) -> float:
        return float(self.L0 + self.proximal.sum() + self.distal.sum())

    # ------------------------------------------------------------------------------ kinematics
    def elbows(self, q: np.ndarray) -> np.ndarray:
        """The passive joints B1, B2, (N, 2, 2)."""
        u = np.stack([np.cos(q), np.sin(q)], axis=-1)
        return self.base_points[None] + self.proximal[None, :, None] * u

    def constraint(self, X: np.ndarray, q: np.ndarray) -> np.ndarray:
        elbows = self.elbows(q)
        diff = X[:, None, :] - elbows
        return np.einsum("nij,nij->ni", diff, diff) - self.distal[None] ** 2

    def jacobians(self, X: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        elbows = self.elbows(q)
        A = 2.0 * (X[:, None, :] - elbows)
        u = np.stack([np.cos(q), np.sin(q)], axis=-1)
        B = -2.0 * self.proximal[None] * _cross(u, X[:, None, :] - self.base_points[None])
        return A, B

    def det_A(self, X: np.ndarray, q: np.ndarray) -> np.ndarray:
        elbows = self.elbows(q)
        return 4.0 * _cross(X - elbows[:, 0], X - elbows[:, 1])

    def _leg_geometry(self, X: np.ndarray):
        rel = X[:, None, :] - self.base_points[None]
        r = np.hypot(rel[..., 0], rel[..., 1])
        with np.errstate(divide="ignore", invalid="ignore"):
            cos_alpha = (self.proximal**2 + r**2 - self.distal**2) / (2 * self.proximal * r)
        return rel, r, cos_alpha

    def inverse(self, X: np.ndarray, working_mode) -> tuple[np.ndarray, np.ndarray]:
        mode = self.check_working_mode(working_mode)
        rel, r, cos_alpha = self._leg_geometry(X)
        reachable = (r > 0) & (np.abs(cos_alpha) < 1.0)
        with np.errstate(invalid="ignore"):
            alpha = np.arccos(np.where(reachable, cos_alpha, np.nan))
        q = self.wrap_joints(np.arctan2(rel[..., 1], rel[..., 0]) + mode[None] * alpha)
        valid = reachable.all(axis=1)
        if self.joint_limits is not None:
            valid &= self.within_joint_limits(q)
        q[~valid] = np.nan
        return q, valid

    def inverse_one(self, X, working_mode) -> tuple[float, ...] | None:
        # Scalar arithmetic: OMPL projects one state at a time and numpy's per-call overhead
        # would dominate.
        x, y = float(X[0]), float(X[1])
        q = []
        for leg, (ax, l, d) in enumerate(self._legs):
            dx = x - ax
            r = math.hypot(dx, y)
            if r <= 0:
                return None
            c = (l * l + r * r - d * d) / (2 * l * r)
            if not -1.0 < c < 1.0:
                return None
            theta = math.atan2(y, dx) + working_mode[leg] * math.acos(c)
            q.append(wrap_to_pi(theta))
        if self.joint_limits is not None and not self.within_joint_limits(np.array([q]))[0]:
            return None
        return tuple(q)

    def reach_margin(self, X: np.ndarray, working_mode) -> np.ndarray:
        mode = self.check_working_mode(working_mode)
        rel, r, cos_alpha = self._leg_geometry(X)
        inner = np.abs(self.proximal - self.distal)
        outer = self.proximal + self.distal
        margin = np.minimum(r - inner, outer - r)
        if self.joint_limits is not None:
            alpha = np.arccos(np.clip(cos_alpha, -1.0, 1.0))
            theta = self.wrap_joints(np.arctan2(rel[..., 1], rel[..., 0]) + mode * alpha)
            angle_margin = np.minimum(theta - self.joint_limits[:, 0],
                                      self.joint_limits[:, 1] - theta)
            margin = np.minimum(margin, self.proximal * angle_margin)
        return margin

    def direct(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        elbows = self.elbows(q)
        b1, b2 = elbows[:, 0], elbows[:, 1]
        d1, d2 = self.distal
        span = b2 - b1
        dist = np.hypot(span[:, 0], span[:, 1])
        with np.errstate(divide="ignore", invalid="ignore"):
            along = (d1**2 - d2**2 + dist**2) / (2 * dist)
            h2 = d1**2 - along**2
            valid = (dist > 0) & (h2 > 0)
            h = np.sqrt(np.where(valid, h2, np.nan))
            unit = span / dist[:, None]
        normal = np.stack([-unit[:, 1], unit[:, 0]], axis=1)
        middle = b1 + along[:, None] * unit
        # P = M + h n puts P left of B1->B2, which makes (P-B1) x (P-B2) > 0: det A > 0 first.
        X = np.stack([middle + h[:, None] * normal, middle - h[:, None] * normal], axis=1)
        valid2 = np.repeat(valid[:, None], 2, axis=1)
        X[~valid2] = np.nan
        return X, valid2

    # ---------------------------------------------------------------------------------- bodies
    def bodies(self, X: np.ndarray, q: np.ndarray) -> list[Body]:
        n = len(X)
        elbows = self.elbows(q)
        a1 = np.broadcast_to(self.base_points[0], (n, 2))
        a2 = np.broadcast_to(self.base_points[1], (n, 2))
        b1, b2 = elbows[:, 0], elbows[:, 1]
        layer, thick = self.layers.get, self.thickness
        r = self.link_radius

        def body(name, kind, points, radius, joints):
            return Body(name, kind, np.stack(points, axis=1), radius, frozenset(joints),
                        layer(name), thick, fixed=name == "base")

        return [
            body("base", "segment", (a1, a2), 0.0, ("A1", "A2")),
            body("leg1.proximal", "segment", (a1, b1), r, ("A1", "B1")),
            body("leg1.distal", "segment", (b1, X), r, ("B1", "P")),
            body("leg2.proximal", "segment", (a2, b2), r, ("A2", "B2")),
            body("leg2.distal", "segment", (b2, X), r, ("B2", "P")),
            body("platform", "point", (X,), self.platform_radius, ("P",)),
        ]
