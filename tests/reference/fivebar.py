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

Without angles (the form :meth:`FiveBar.chart_terms` evaluates on floats and on intervals alike):
with rel_i = P - A_i, r_i^2 = |rel_i|^2, Delta_i = (r_i^2 - (l_i - d_i)^2) ((l_i + d_i)^2 - r_i^2)
and S_i = sqrt(Delta_i) = 2 l_i r_i sin(alpha_i),

    l_i u_i = ((l_i^2 - d_i^2 + r_i^2) rel_i + s_i S_i rel_i^perp) / (2 r_i^2),

with rel^perp = rel turned by +90 degrees, and s_i B_ii = S_i: the leg reaches P exactly where
both factors of Delta_i are positive, and is then never serially singular. A joint limit [lo, hi]
is the arc of u_i from angle lo counterclockwise to hi: sin(theta - lo) > 0 and sin(hi - theta) > 0
(either one when the arc is longer than pi), written with cross products of unit vectors.
"""

from __future__ import annotations

import math

import numpy as np

from moveplan.core import arith
from moveplan.core.angles import wrap_to_pi
from moveplan.errors import RobotDefinitionError
from moveplan.robots.base import Body, ChartTerms, Obstacle, ParallelManipulator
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
    #: both joints are revolute, limited (not periodic) or not
    joint_angles = (True, True)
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
        if self.joint_limits is not None and np.all(
                self.joint_limits[:, 1] - self.joint_limits[:, 0] >= 2 * _PI):
            self.joint_limits = None  # [-pi, pi] on both joints: no limit at all
        # a limited joint is not periodic: its box is the limit box, whose faces are not glued
        self.joint_periodic = tuple(
            True if self.joint_limits is None
            else bool(self.joint_limits[j, 1] - self.joint_limits[j, 0] >= 2 * _PI)
            for j in range(2))
        self.thickness = length("thickness", thickness, allow_zero=True)
        self.layers = self._parse_layers(layers)
        self.base_points = np.array([[0.0, 0.0], [self.L0, 0.0]])
        self.proximal = np.array([self.L1, self.L3])
        self.distal = np.array([self.L2, self.L4])
        self._legs_geometry = ((0.0, self.L1, self.L2), (self.L0, self.L3, self.L4))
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

    # ------------------------------------------------------------------- angle-free legs
    def _legs(self, x, y, working_mode) -> list[dict]:
        """Per leg, in arithmetic-protocol form: rel = P - A_i, the two reach factors, S_i and
        l_i u_i (see the module docstring)."""
        legs = []
        with np.errstate(divide="ignore", invalid="ignore"):  # floats: NaN off the reach
            for (ax, l, d), s in zip(self._legs_geometry, working_mode):
                legs.append(self._leg(x, y, ax, l, d, s))
        return legs

    @staticmethod
    def _leg(x, y, ax: float, l: float, d: float, s: int) -> dict:
        dx = x - ax
        dy = y
        r2 = arith.sqr(dx) + arith.sqr(dy)
        inner = r2 - (l - d) ** 2
        outer = (l + d) ** 2 - r2
        S = arith.sqrt(inner * outer)
        c = r2 + (l * l - d * d)
        twice = 2.0 * r2
        lux = (c * dx - s * (S * dy)) / twice
        luy = (c * dy + s * (S * dx)) / twice
        return {"dx": dx, "dy": dy, "r2": r2, "inner": inner, "outer": outer, "S": S,
                "lux": lux, "luy": luy}

    def _limit_terms(self, legs) -> list:
        """One function per limited joint: > 0 strictly inside its arc, in length units."""
        if self.joint_limits is None:
            return []
        out = []
        for (low, high), leg in zip(self.joint_limits, legs):
            if high - low >= 2 * _PI:
                continue
            after_low = math.cos(low) * leg["luy"] - math.sin(low) * leg["lux"]
            before_high = math.sin(high) * leg["lux"] - math.cos(high) * leg["luy"]
            combine = arith.minimum if high - low <= _PI else arith.maximum
            out.append(combine(after_low, before_high))
        return out

    def chart_terms(self, X: tuple, working_mode) -> ChartTerms:
        x, y = X
        legs = self._legs(x, y, working_mode)
        reach = tuple(t for leg in legs for t in (leg["inner"], leg["outer"]))
        reach += tuple(self._limit_terms(legs))
        elbows = [((ax + leg["lux"]), leg["luy"])
                  for (ax, _, _), leg in zip(self._legs_geometry, legs)]
        # s_j B_jj = S_j >= 0 has the sign of S_j^2 = Delta_j, which has no unbounded slope
        serial = tuple(leg["inner"] * leg["outer"] for leg in legs)
        return ChartTerms(reach=reach, serial=serial,
                          det=lambda: self._det(x, y, legs, working_mode),
                          bodies=lambda: self._body_list((x, y), elbows))

    def _det(self, x, y, legs, working_mode):
        """det A = 4 (P - B1) x (P - B2) with P - B_i = (k_i rel_i - s_i S_i rel_i^perp) /
        (2 r_i^2), k_i = r_i^2 - l_i^2 + d_i^2, expanded so that x and y repeat as little as
        possible."""
        (s1, s2), (g1, g2) = working_mode, legs
        k1 = g1["r2"] - (self.L1**2 - self.L2**2)
        k2 = g2["r2"] - (self.L3**2 - self.L4**2)
        half = 0.5 * self.L0
        dot = arith.sqr(x - half) + arith.sqr(y) - half * half  # rel1 . rel2
        cross = self.L0 * y  # rel1 x rel2
        N = (k1 * k2 + (s1 * s2) * (g1["S"] * g2["S"])) * cross + (
            s1 * (g1["S"] * k2) - s2 * (g2["S"] * k1)) * dot
        return N / (g1["r2"] * g2["r2"])

    def inverse(self, X: np.ndarray, working_mode) -> tuple[np.ndarray, np.ndarray]:
        mode = self.check_working_mode(working_mode)
        legs = self._legs(X[:, 0], X[:, 1], mode)
        valid = np.ones(len(X), dtype=bool)
        for leg in legs:
            valid &= (leg["inner"] > 0) & (leg["outer"] > 0)
        for term in self._limit_terms(legs):
            valid &= term > 0
        q = np.stack([np.arctan2(leg["luy"], leg["lux"]) for leg in legs], axis=1)
        q[~valid] = np.nan
        return q, valid

    def inverse_one(self, X, working_mode) -> tuple[float, ...] | None:
        # Scalar arithmetic: OMPL projects one state at a time and numpy's per-call overhead
        # would dominate.
        x, y = float(X[0]), float(X[1])
        q = []
        for leg, (ax, l, d) in enumerate(self._legs_geometry):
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
        """Per leg, in length units: min(r_i - |l_i - d_i|, l_i + d_i - r_i) and, for a limited
        joint, l_i sin of the angle to the nearer limit (signed); continuous in X."""
        mode = self.check_working_mode(working_mode)
        legs = self._legs(X[:, 0], X[:, 1], mode)
        margins = []
        for leg, (_, l, d) in zip(legs, self._legs_geometry):
            r = np.sqrt(leg["r2"])
            margins.append(np.minimum(r - abs(l - d), (l + d) - r))
        margin = np.stack(margins, axis=1)
        if self.joint_limits is not None:
            # outside the reach the elbow is undefined; the reach margin decides there
            for j, term in zip(self._limited_joints(), self._limit_terms(legs)):
                margin[:, j] = np.minimum(margin[:, j], np.where(np.isnan(term), margin[:, j],
                                                                 term))
        return margin

    def _limited_joints(self) -> list[int]:
        if self.joint_limits is None:
            return []
        return [j for j in range(2)
                if self.joint_limits[j, 1] - self.joint_limits[j, 0] < 2 * _PI]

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
        elbows = self.elbows(q)
        P = (X[:, 0], X[:, 1])
        points = self._body_list(P, [(elbows[:, 0, 0], elbows[:, 0, 1]),
                                     (elbows[:, 1, 0], elbows[:, 1, 1])])
        return [b.as_arrays(len(X)) for b in points]

    def _body_list(self, P, elbows) -> list[Body]:
        """The bodies in coordinate form, from P and the elbows B1, B2 (coordinate pairs)."""
        a1 = (0.0, 0.0)
        a2 = (self.L0, 0.0)
        b1, b2 = (tuple(e) for e in elbows)
        layer, thick = self.layers.get, self.thickness
        r = self.link_radius

        def body(name, kind, points, radius, joints):
            return Body(name, kind, tuple(points), radius, frozenset(joints), layer(name), thick,
                        fixed=name == "base")

        return [
            body("base", "segment", (a1, a2), 0.0, ("A1", "A2")),
            body("leg1.proximal", "segment", (a1, b1), r, ("A1", "B1")),
            body("leg1.distal", "segment", (b1, P), r, ("B1", "P")),
            body("leg2.proximal", "segment", (a2, b2), r, ("A2", "B2")),
            body("leg2.distal", "segment", (b2, P), r, ("B2", "P")),
            body("platform", "point", (P,), self.platform_radius, ("P",)),
        ]
