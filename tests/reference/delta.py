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

Without angles (the form :meth:`Delta.chart_terms` evaluates on floats, intervals and duals
alike): the elbow lies on the circle of radius L_a about A_i in the leg's plane (e_i, z) and at
distance d_i = sqrt(L_b^2 - v_i^2) from the point Q_i = (u_i, w_i) of that plane. With
r_i^2 = u_i^2 + w_i^2, k_i = L_a^2 - L_b^2 + |D_i|^2, Delta_i = 4 L_a^2 r_i^2 - k_i^2 and
S_i = sqrt(Delta_i), the elbow J_i - A_i = E_e e_i + E_z z has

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

import numpy as np

from moveplan.core import arith
from moveplan.errors import RobotDefinitionError
from moveplan.robots.base import Body, ChartTerms, Obstacle, ParallelManipulator
from moveplan.robots.obstacles3d import prism_boxes
from moveplan.robots.params import joint_limits as parse_limits
from moveplan.robots.params import length

__all__ = ["Delta", "hexagon_plate", "prism_boxes"]

_PI = math.pi
#: leg directions e_i: exact thirds of a turn (cos 120 deg = -1/2 exactly)
_LEG_COS = (1.0, -0.5, -0.5)
_LEG_SIN = (0.0, math.sqrt(3.0) / 2.0, -math.sqrt(3.0) / 2.0)
_NEWTON_STEPS = 3
_RESIDUAL_TOL = 1e-9  # accepted |F_i| / L_b^2 of a direct-kinematics solution


def hexagon_plate(center, radius: float, thickness: float) -> tuple:
    """The core hexagon of a plate of ``radius`` and ``thickness`` centred on ``center`` (a
    coordinate triple of protocol values), horizontal: apothem radius - thickness / 2 (the
    sweeping sphere adds the rest), flat sides facing the legs, counter-clockwise about +z."""
    circumradius = (radius - 0.5 * thickness) / math.cos(_PI / 6)
    return tuple((center[0] + circumradius * math.cos(_PI / 6 + j * _PI / 3),
                  center[1] + circumradius * math.sin(_PI / 6 + j * _PI / 3), center[2])
                 for j in range(6))


def _angle_range(low: float, high: float, function) -> tuple[float, float]:
    """Range of cos or sin over [low, high] (radians)."""
    points = [low, high] + [k * _PI / 2 for k in range(-4, 5) if low < k * _PI / 2 < high]
    values = [function(p) for p in points]
    return min(values), max(values)


class Delta(ParallelManipulator):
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
    pose_names = ("x", "y", "z")
    joint_names = ("theta1", "theta2", "theta3")
    pose_periodic = (False, False, False)
    joint_periodic = (False, False, False)
    #: the three actuated joints are revolute (limited, so not periodic)
    joint_angles = (True, True, True)
    max_assembly_modes = 2
    length_unit = "m"
    spatial = True
    #: a certified map of depth 5 (cells of 4 x 4 x 7 cm) takes 24-60 s here, depth 6 about
    #: 90 s for the workspace alone (every cell evaluates 16 charts' capsule, plate and box
    #: separations over intervals)
    aspect_depth = 5
    PARAMETERS = frozenset(
        {"R", "r", "L_a", "L_b", "joint_limits", "arm_radius", "forearm_radius", "base_radius",
         "base_thickness", "platform_radius", "platform_thickness", "obstacles"})
    BODY_NAMES = ("base", "leg1.arm", "leg1.forearm", "leg2.arm", "leg2.forearm", "leg3.arm",
                  "leg3.forearm", "platform")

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
        super().__init__(obstacles)
        self.R, self.r, self.L_a, self.L_b = (length(name, value) for name, value in
                                              (("R", R), ("r", r), ("L_a", L_a), ("L_b", L_b)))
        if self.r >= self.R:
            raise RobotDefinitionError(f"need r < R (platform joints inside the shoulders); got "
                                       f"R={self.R:g}, r={self.r:g}")
        self.arm_radius = length("arm_radius", arm_radius, allow_zero=True)
        self.forearm_radius = length("forearm_radius", forearm_radius, allow_zero=True)
        self.base_radius = length("base_radius", self.R + 0.02 if base_radius is None
                                  else base_radius)
        self.base_thickness = length("base_thickness", base_thickness)
        self.platform_radius = length("platform_radius", self.r if platform_radius is None
                                      else platform_radius)
        self.platform_thickness = length("platform_thickness", platform_thickness)
        for what, radius, thickness in (("base", self.base_radius, self.base_thickness),
                                        ("platform", self.platform_radius,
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
        if limits is None:
            self.joint_periodic = (True, True, True)
        self._bounds = self._workspace_box()

    # ----------------------------------------------------------------------- construction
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

    # ---------------------------------------------------------------------------------- bounds
    def _workspace_box(self) -> np.ndarray:
        """P lies within L_b of H_i = J_i - r e_i for every leg: the intersection over the legs
        of the boxes swept by those balls as theta_i runs through its limits."""
        bounds = self.joint_bounds
        low = np.full(3, -np.inf)
        high = np.full(3, np.inf)
        for i in range(3):
            c_lo, c_hi = _angle_range(*bounds[i], math.cos)
            s_lo, s_hi = _angle_range(*bounds[i], math.sin)
            radial = (self.R - self.r + self.L_a * c_lo, self.R - self.r + self.L_a * c_hi)
            for k, e in enumerate((_LEG_COS[i], _LEG_SIN[i])):
                ends = (radial[0] * e, radial[1] * e)
                low[k] = max(low[k], min(ends) - self.L_b)
                high[k] = min(high[k], max(ends) + self.L_b)
            low[2] = max(low[2], -self.L_a * s_hi - self.L_b)
            high[2] = min(high[2], -self.L_a * s_lo + self.L_b)
        if np.any(low >= high):
            raise RobotDefinitionError("this Delta cannot close: no platform position is "
                                       "reachable by the three legs")
        return np.stack([low, high], axis=1)

    @property
    def workspace_bounds(self) -> np.ndarray:
        return self._bounds.copy()

    @property
    def joint_bounds(self) -> np.ndarray:
        if self.joint_limits is None:
            return np.array([[-_PI, _PI]] * 3)
        return self.joint_limits.copy()

    @property
    def length_scale(self) -> float:
        return float(self.R + self.L_a + self.L_b)

    # ------------------------------------------------------------------------------ kinematics
    def elbows(self, q: np.ndarray) -> np.ndarray:
        """The elbows J_i, (N, 3, 3)."""
        q = np.asarray(q, dtype=float)
        e = np.stack([np.array(_LEG_COS), np.array(_LEG_SIN), np.zeros(3)], axis=1)  # (3, 3)
        radial = self.R + self.L_a * np.cos(q)
        out = radial[..., None] * e
        out[..., 2] = -self.L_a * np.sin(q)
        return out

    def _platform_joints(self, X: np.ndarray) -> np.ndarray:
        e = np.stack([np.array(_LEG_COS), np.array(_LEG_SIN), np.zeros(3)], axis=1)
        return X[:, None, :] + self.r * e[None]

    def constraint(self, X: np.ndarray, q: np.ndarray) -> np.ndarray:
        diff = self._platform_joints(X) - self.elbows(q)
        return np.einsum("nij,nij->ni", diff, diff) - self.L_b ** 2

    def jacobians(self, X: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        q = np.asarray(q, dtype=float)
        f = self._platform_joints(X) - self.elbows(q)  # C_i - J_i
        e = np.stack([np.array(_LEG_COS), np.array(_LEG_SIN), np.zeros(3)], axis=1)
        # dJ_i/dtheta_i = -L_a (sin theta_i e_i + cos theta_i z)
        direction = np.sin(q)[..., None] * e[None]
        direction[..., 2] = np.cos(q)
        B = 2.0 * self.L_a * np.einsum("nij,nij->ni", f, direction)
        return 2.0 * f, B

    # --------------------------------------------------------------- angle-free legs (protocol)
    def _leg(self, x, y, z, i: int, s) -> dict:
        """Leg i in arithmetic-protocol form (see the module docstring)."""
        c, n = _LEG_COS[i], _LEG_SIN[i]
        offset = self.r - self.R
        u = x * c + y * n + offset
        v = y * c - x * n
        w = z
        r2 = arith.sqr(u) + arith.sqr(w)
        k = (arith.sqr(u) + arith.sqr(v) + arith.sqr(w)) + (self.L_a ** 2 - self.L_b ** 2)
        delta = (4.0 * self.L_a ** 2) * r2 - arith.sqr(k)
        S = arith.sqrt(delta)
        twice = 2.0 * r2
        Ee = (k * u + s * (S * w)) / twice
        Ez = (k * w - s * (S * u)) / twice
        return {"u": u, "v": v, "w": w, "r2": r2, "delta": delta, "S": S, "Ee": Ee, "Ez": Ez}

    def _legs(self, X, working_mode) -> list[dict]:
        x, y, z = X
        with np.errstate(divide="ignore", invalid="ignore"):  # floats: NaN off the reach
            return [self._leg(x, y, z, i, working_mode[i]) for i in range(3)]

    def _limit_terms(self, legs) -> list:
        """One function per leg with limits: > 0 strictly inside them, in length units."""
        if self.joint_limits is None:
            return []
        out = []
        for (low, high), leg in zip(self.joint_limits, legs):
            after_low = -(math.cos(low) * leg["Ez"]) - math.sin(low) * leg["Ee"]
            before_high = math.sin(high) * leg["Ee"] + math.cos(high) * leg["Ez"]
            out.append(arith.minimum(after_low, before_high))
        return out

    def _elbow_points(self, legs) -> list[tuple]:
        return [((self.R + leg["Ee"]) * _LEG_COS[i], (self.R + leg["Ee"]) * _LEG_SIN[i],
                 leg["Ez"]) for i, leg in enumerate(legs)]

    def chart_terms(self, X: tuple, working_mode) -> ChartTerms:
        legs = self._legs(X, working_mode)
        reach = tuple(leg["delta"] for leg in legs) + tuple(self._limit_terms(legs))
        serial = tuple(leg["delta"] for leg in legs)  # s_i B_ii = S_i, of the sign of S_i^2
        return ChartTerms(reach=reach, serial=serial, det=lambda: self._det(X, legs),
                          bodies=lambda: self._body_list(tuple(X), self._elbow_points(legs)))

    def _det(self, X, legs):
        """det A = 8 det[P - g_1; g_1 - g_2; g_1 - g_3] with g_i = J_i - r e_i (rows
        C_i - J_i = P - g_i; subtracting row 1 leaves two rows free of P)."""
        g = []
        for i, leg in enumerate(legs):
            radial = leg["Ee"] + (self.R - self.r)
            g.append((radial * _LEG_COS[i], radial * _LEG_SIN[i], leg["Ez"]))
        p = tuple(X[k] - g[0][k] for k in range(3))
        a = tuple(g[0][k] - g[1][k] for k in range(3))
        b = tuple(g[0][k] - g[2][k] for k in range(3))
        cross = (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
        return 8.0 * (p[0] * cross[0] + p[1] * cross[1] + p[2] * cross[2])

    def inverse(self, X: np.ndarray, working_mode) -> tuple[np.ndarray, np.ndarray]:
        mode = self.check_working_mode(working_mode)
        X = np.asarray(X, dtype=float)
        legs = self._legs(tuple(X[:, k] for k in range(3)), mode)
        valid = np.ones(len(X), dtype=bool)
        for leg in legs:
            valid &= leg["delta"] > 0
        with np.errstate(invalid="ignore"):
            for term in self._limit_terms(legs):
                valid &= term > 0
        q = np.stack([np.arctan2(-leg["Ez"], leg["Ee"]) for leg in legs], axis=1)
        q[~valid] = np.nan
        return q, valid

    def inverse_one(self, X, working_mode) -> tuple[float, ...] | None:
        # scalar arithmetic for OMPL's one-state callbacks
        x, y, z = float(X[0]), float(X[1]), float(X[2])
        q = []
        for i in range(3):
            c, n = _LEG_COS[i], _LEG_SIN[i]
            u = x * c + y * n + (self.r - self.R)
            v = y * c - x * n
            r2 = u * u + z * z
            k = u * u + v * v + z * z + (self.L_a ** 2 - self.L_b ** 2)
            delta = 4.0 * self.L_a ** 2 * r2 - k * k
            if not delta > 0:
                return None
            S = math.sqrt(delta)
            s = working_mode[i]
            Ee = (k * u + s * S * z) / (2 * r2)
            Ez = (k * z - s * S * u) / (2 * r2)
            if self.joint_limits is not None:
                low, high = self.joint_limits[i]
                if not (min(-math.cos(low) * Ez - math.sin(low) * Ee,
                            math.sin(high) * Ee + math.cos(high) * Ez) > 0):
                    return None
            q.append(math.atan2(-Ez, Ee))
        return tuple(q)

    def reach_margin(self, X: np.ndarray, working_mode) -> np.ndarray:
        """Per leg, in length units: min(L_b - d_min, d_max - L_b) with d_min, d_max the least
        and greatest distance from C_i to the elbow's circle, and, with joint limits,
        L_a sin of the angle to the nearer limit (signed); continuous in X."""
        mode = self.check_working_mode(working_mode)
        X = np.asarray(X, dtype=float)
        legs = self._legs(tuple(X[:, k] for k in range(3)), mode)
        margins = []
        for leg in legs:
            radius = np.sqrt(leg["r2"])
            near = np.sqrt((radius - self.L_a) ** 2 + leg["v"] ** 2)
            far = np.sqrt((radius + self.L_a) ** 2 + leg["v"] ** 2)
            margins.append(np.minimum(self.L_b - near, far - self.L_b))
        margin = np.stack(margins, axis=1)
        with np.errstate(invalid="ignore"):
            for j, term in enumerate(self._limit_terms(legs)):
                margin[:, j] = np.minimum(margin[:, j],
                                          np.where(np.isnan(term), margin[:, j], term))
        return margin

    def direct(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Both assembly modes of joints q (N, 3): P on the three spheres of radius L_b about
        H_i = J_i - r e_i.

        P = O +- h n / |n| with O the circumcentre of H_1 H_2 H_3, n the normal of their plane
        and h = sqrt(L_b^2 - |O - H_1|^2); then a few Newton steps on F polish each solution
        (the closed form loses digits when the triangle is nearly degenerate), and a solution
        is kept only where its residual vanishes. Returns X (N, 2, 3), the lower platform
        (smaller z) first, and the validity mask (N, 2); a degenerate triangle (collinear
        centres: a circle of solutions, or none) is invalid.
        """
        q = np.asarray(q, dtype=float)
        e = np.stack([np.array(_LEG_COS), np.array(_LEG_SIN), np.zeros(3)], axis=1)
        H = self.elbows(q) - self.r * e[None]
        a = H[:, 1] - H[:, 0]
        b = H[:, 2] - H[:, 0]
        n = np.cross(a, b)
        n2 = np.einsum("ni,ni->n", n, n)
        scale = np.einsum("ni,ni->n", a, a) * np.einsum("ni,ni->n", b, b)
        regular = n2 > 1e-12 * scale
        with np.errstate(divide="ignore", invalid="ignore"):
            safe = np.where(regular, n2, 1.0)
            offset = (np.einsum("ni,ni->n", a, a)[:, None] * np.cross(b, n)
                      + np.einsum("ni,ni->n", b, b)[:, None] * np.cross(n, a)) / (2 * safe[:, None])
            h2 = self.L_b ** 2 - np.einsum("ni,ni->n", offset, offset)
            valid = regular & (h2 >= 0)
            h = np.sqrt(np.where(valid, h2, np.nan))
            unit = n / np.sqrt(safe)[:, None]
        center = H[:, 0] + offset
        X = np.stack([center - h[:, None] * unit, center + h[:, None] * unit], axis=1)
        X = self._polish(X, q)
        residual = np.abs(self.constraint(X.reshape(-1, 3), np.repeat(q, 2, axis=0)))
        ok = (np.max(residual, axis=1) <= _RESIDUAL_TOL * self.L_b ** 2).reshape(-1, 2)
        valid2 = np.repeat(valid[:, None], 2, axis=1) & ok
        # lower platform first
        swap = valid2.all(axis=1) & (X[:, 0, 2] > X[:, 1, 2])
        X[swap] = X[swap][:, ::-1]
        X[~valid2] = np.nan
        return X, valid2

    def _polish(self, X: np.ndarray, q: np.ndarray) -> np.ndarray:
        flat = X.reshape(-1, 3).copy()
        joints = np.repeat(q, 2, axis=0)
        finite = np.isfinite(flat).all(axis=1)
        for _ in range(_NEWTON_STEPS):
            if not finite.any():
                break
            A, _ = self.jacobians(flat[finite], joints[finite])
            F = self.constraint(flat[finite], joints[finite])
            det = np.linalg.det(A)
            good = np.abs(det) > 1e-12 * np.prod(np.linalg.norm(A, axis=2), axis=1)
            step = np.zeros_like(F)
            if good.any():
                step[good] = np.linalg.solve(A[good], F[good][..., None])[..., 0]
            rows = np.flatnonzero(finite)
            flat[rows] -= step
        return flat.reshape(X.shape)

    # ---------------------------------------------------------------------------------- bodies
    def bodies(self, X: np.ndarray, q: np.ndarray) -> list[Body]:
        """The named bodies at (X, q), float vertices (N, k, 3): ``base`` and ``platform``
        (kind ``plate``: the six corners of the core hexagon, radius half the thickness),
        ``leg{i}.arm`` and ``leg{i}.forearm`` (capsules, kind ``segment``)."""
        X = np.asarray(X, dtype=float)
        N = len(X)
        J = self.elbows(q)
        e = np.stack([np.array(_LEG_COS), np.array(_LEG_SIN), np.zeros(3)], axis=1)
        C = X[:, None, :] + self.r * e[None]
        A = self.R * e
        base = np.broadcast_to(np.array(hexagon_plate((0.0, 0.0, 0.5 * self.base_thickness),
                                                      self.base_radius, self.base_thickness)),
                               (N, 6, 3))
        plate = np.array(hexagon_plate((0.0, 0.0, 0.0), self.platform_radius,
                                       self.platform_thickness))
        out = [Body("base", "plate", base, 0.5 * self.base_thickness,
                    frozenset({"A1", "A2", "A3"}), fixed=True)]
        for i in range(3):
            arm = np.empty((N, 2, 3))
            arm[:, 0], arm[:, 1] = A[i], J[:, i]
            forearm = np.stack([J[:, i], C[:, i]], axis=1)
            out.append(Body(f"leg{i + 1}.arm", "segment", arm, self.arm_radius,
                            frozenset({f"A{i + 1}", f"J{i + 1}"})))
            out.append(Body(f"leg{i + 1}.forearm", "segment", forearm, self.forearm_radius,
                            frozenset({f"J{i + 1}", f"C{i + 1}"})))
        out.append(Body("platform", "plate", X[:, None, :] + plate[None],
                        0.5 * self.platform_thickness, frozenset({"C1", "C2", "C3"})))
        return out

    def _body_list(self, P, elbows) -> list[Body]:
        """The bodies in coordinate form from P and the elbows J_i (coordinate triples)."""
        shoulders = [(self.R * _LEG_COS[i], self.R * _LEG_SIN[i], 0.0) for i in range(3)]
        joints = [tuple(P[k] + self.r * (_LEG_COS[i], _LEG_SIN[i], 0.0)[k] for k in range(3))
                  for i in range(3)]
        base = hexagon_plate((0.0, 0.0, 0.5 * self.base_thickness), self.base_radius,
                             self.base_thickness)
        platform = hexagon_plate(tuple(P), self.platform_radius, self.platform_thickness)
        out = [Body("base", "plate", base, 0.5 * self.base_thickness,
                    frozenset({"A1", "A2", "A3"}), fixed=True)]
        for i in range(3):
            out.append(Body(f"leg{i + 1}.arm", "segment", (shoulders[i], tuple(elbows[i])),
                            self.arm_radius, frozenset({f"A{i + 1}", f"J{i + 1}"})))
            out.append(Body(f"leg{i + 1}.forearm", "segment", (tuple(elbows[i]), joints[i]),
                            self.forearm_radius, frozenset({f"J{i + 1}", f"C{i + 1}"})))
        out.append(Body("platform", "plate", platform, 0.5 * self.platform_thickness,
                        frozenset({"C1", "C2", "C3"})))
        return out
