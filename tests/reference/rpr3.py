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

Direct kinematics: for fixed phi, F_2 - F_1 and F_3 - F_1 are linear in p; substituting their
solution into F_1 leaves a trigonometric polynomial of degree 3 in phi, i.e. a degree-6
polynomial in z = exp(i phi) whose roots on the unit circle are the assembly modes. Using z
rather than tan(phi / 2) leaves no singular parametrisation at phi = pi. Phi is also a quadratic
polynomial in (rho1^2, rho2^2, rho3^2), so its seven Fourier coefficients are one matrix product
away from the legs; its real roots are isolated and polished on the circle itself
(``_trig_roots``), and only the rare rows whose roots nearly merge fall back to the companion
matrix of the degree-6 polynomial.
"""

from __future__ import annotations

import numpy as np

from moveplan.core import arith
from moveplan.core.angles import wrap_to_pi
from moveplan.errors import InputError, RobotDefinitionError
from moveplan.robots._trig_roots import real_roots
from moveplan.robots.base import Body, ChartTerms, Obstacle, ParallelManipulator
from moveplan.robots.params import cross2 as _cross
from moveplan.robots.params import joint_limits as joint_limits_of
from moveplan.robots.params import length
from moveplan.robots.params import points as points_of

__all__ = ["RPR3"]

_PRESET_BASE = ((0.0, 0.0), (15.91, 0.0), (0.0, 10.0))
_PRESET_SIDES = (17.04, 20.84, 16.54)  # |b1 b2|, |b1 b3|, |b2 b3|
_SAMPLES = 16  # angles at which the trigonometric polynomial is sampled (>= 7 needed)
_NEWTON_STEPS = 16
_RESIDUAL_TOL = 1e-10  # accepted |F_i|, relative to the squared length scale of the row
_UNIT_CIRCLE_TOL = 1e-3  # candidate roots: | |z| - 1 | below this (polishing decides)
_DUPLICATE_TOL = 1e-7  # two solutions closer than this (relative) are one
_SINGULAR_SYSTEM = 1e-2  # |D| / (|u2| |u3|) below this: p from a line and a circle
_ROOT_SAMPLES = 32  # first grid of the root isolation on [-pi, pi)
_ROOT_SUBDIVISIONS = 8  # four-way splits of an undecided interval before the companion matrix
_CHUNK = 1 << 13  # joint vectors per batch: temporary arrays that stay in cache


def _preset_platform() -> np.ndarray:
    side12, side13, side23 = _PRESET_SIDES
    x3 = (side13**2 - side23**2 + side12**2) / (2.0 * side12)
    return np.array([[0.0, 0.0], [side12, 0.0], [x3, np.sqrt(side13**2 - x3**2)]])


def _rotate(phi: np.ndarray, points: np.ndarray) -> np.ndarray:
    """R(phi) applied to ``points`` (k, 2): result (phi.shape + (k, 2))."""
    c, s = np.cos(phi)[..., None], np.sin(phi)[..., None]
    return np.stack(
        [c * points[:, 0] - s * points[:, 1], s * points[:, 0] + c * points[:, 1]], axis=-1
    )


def _cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b for (N, 3) rows (np.cross's axis handling costs more than the arithmetic)."""
    return np.column_stack([a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
                            a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
                            a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]])


def _solve3(matrix: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """matrix^-1 rhs for (N, 3, 3) and (N, 3), by cofactors; 0 where matrix is singular."""
    r0, r1, r2 = matrix[:, 0], matrix[:, 1], matrix[:, 2]
    cofactors = (_cross3(r1, r2), _cross3(r2, r0), _cross3(r0, r1))
    det = np.einsum("ni,ni->n", r0, cofactors[0])
    numer = sum(rhs[:, i, None] * cofactors[i] for i in range(3))
    size = np.prod(np.linalg.norm(matrix, axis=2), axis=1)
    regular = np.abs(det) > 1e-14 * size
    return np.where(regular[:, None], numer / np.where(regular, det, 1.0)[:, None], 0.0)


def _monomials(squares: np.ndarray) -> np.ndarray:
    """(N, 10): 1, r_i, r_i^2, r_i r_j of r = (rho1^2, rho2^2, rho3^2), for squares (N, 3)."""
    r1, r2, r3 = squares.T
    return np.column_stack([np.ones_like(r1), r1, r2, r3, r1 * r1, r2 * r2, r3 * r3,
                            r1 * r2, r1 * r3, r2 * r3])


def _real_fourier(fourier: np.ndarray) -> np.ndarray:
    """(N, 7) real coefficients (a0, a1, b1, a2, b2, a3, b3) from the complex FFT ones."""
    out = np.empty((len(fourier), 7))
    out[:, 0] = fourier[:, 0].real
    out[:, 1::2] = 2.0 * fourier[:, 1:4].real
    out[:, 2::2] = -2.0 * fourier[:, 1:4].imag
    return out


def _triangle(name: str, value) -> np.ndarray:
    points = points_of(name, value, (3, 2), "three points [[x, y], [x, y], [x, y]]")
    size = np.max(np.linalg.norm(points[:, None] - points[None], axis=-1))
    if size == 0 or abs(_cross(points[1] - points[0], points[2] - points[0])) <= 1e-9 * size**2:
        raise RobotDefinitionError(
            f"{name} triangle is degenerate (its three points are collinear or coincide); "
            f"got {value!r}"
        )
    return points


def _rows(values, what: str) -> np.ndarray:
    """(N, 3) float array; NaN rows are allowed and propagate as invalid."""
    array = np.asarray(values, dtype=float)
    if array.ndim == 1:
        array = array[None, :]
    if array.ndim != 2 or array.shape[1] != 3:
        raise InputError(f"{what} must have shape (3,) or (N, 3); got shape {np.shape(values)}")
    return array


class RPR3(ParallelManipulator):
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
    pose_names = ("x", "y", "phi")
    joint_names = ("rho1", "rho2", "rho3")
    pose_periodic = (False, False, True)
    joint_periodic = (False, False, False)
    max_assembly_modes = 6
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
        super().__init__(obstacles)
        self.base_points = _triangle("base", base)
        self.platform_points = (
            _preset_platform() if platform is None else _triangle("platform", platform)
        )
        self.joint_limits = joint_limits_of(joint_limits, 3, "length")
        if self.joint_limits is None:
            raise RobotDefinitionError("joint_limits must be 3 pairs [low, high] of leg lengths "
                                       "(prismatic legs are always limited)")
        self.link_radius = length("link_radius", link_radius, allow_zero=True)
        self.platform_radius = length("platform_radius", platform_radius, allow_zero=True)
        b = self.platform_points
        ccw = _cross(b[1] - b[0], b[2] - b[0]) > 0
        self._platform_order = [0, 1, 2] if ccw else [0, 2, 1]
        # p = C_i - R b_i lies within rho_max_i + |b_i| of A_i whatever phi is.
        reach = self.joint_limits[:, 1] + np.linalg.norm(b, axis=1)
        low = (self.base_points - reach[:, None]).max(axis=0)
        high = (self.base_points + reach[:, None]).min(axis=0)
        if np.any(low >= high):
            raise RobotDefinitionError(
                "this 3-RPR cannot close: the leg-length limits leave no reachable platform "
                f"position (joint_limits={self.joint_limits.tolist()})"
            )
        self._bounds = np.array([[low[0], high[0]], [low[1], high[1]], [-np.pi, np.pi]])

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

    # ---------------------------------------------------------------------------------- bounds
    @property
    def workspace_bounds(self) -> np.ndarray:
        """(3, 2): x and y from the leg limits, phi in [-pi, pi]."""
        return self._bounds.copy()

    @property
    def joint_bounds(self) -> np.ndarray:
        """(3, 2): the leg-length limits."""
        return self.joint_limits.copy()

    def working_modes(self) -> np.ndarray:
        """(1, 3): rho > 0 makes every B_ii = -2 rho_i negative."""
        return np.array([[-1, -1, -1]], dtype=int)

    # ------------------------------------------------------------------------------ kinematics
    def platform_joints(self, X: np.ndarray) -> np.ndarray:
        """C1, C2, C3 in the world frame, (N, 3, 2), for poses X (N, 3)."""
        X = _rows(X, "X")
        return X[:, None, :2] + _rotate(X[:, 2], self.platform_points)

    def constraint(self, X: np.ndarray, q: np.ndarray) -> np.ndarray:
        """F(X, q) = |C_i - A_i|^2 - rho_i^2, (N, 3), squared length units."""
        legs = self.platform_joints(X) - self.base_points
        return np.einsum("nij,nij->ni", legs, legs) - _rows(q, "q") ** 2

    def jacobians(self, X: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """A = dF/dX, (N, 3, 3), and diag B = dF/drho = -2 rho, (N, 3)."""
        X = _rows(X, "X")
        rotated = _rotate(X[:, 2], self.platform_points)
        legs = X[:, None, :2] + rotated - self.base_points
        turned = np.stack([-rotated[..., 1], rotated[..., 0]], axis=-1)  # d(R b)/dphi
        A = 2.0 * np.concatenate([legs, np.einsum("nij,nij->ni", legs, turned)[..., None]], axis=2)
        return A, -2.0 * _rows(q, "q")

    # ----------------------------------------------------------- chart terms (arith protocol)
    def _joint_terms(self, x, y, phi):
        """C_i and rel_i = C_i - A_i in arithmetic-protocol form, with cos and sin of phi."""
        c, s = arith.cos(phi), arith.sin(phi)
        joints, rel = [], []
        for (bx, by), (ax, ay) in zip(self.platform_points, self.base_points):
            cx = x + (c * float(bx) - s * float(by))
            cy = y + (s * float(bx) + c * float(by))
            joints.append((cx, cy))
            rel.append((cx - float(ax), cy - float(ay)))
        return c, s, joints, rel

    def chart_terms(self, X: tuple, working_mode) -> ChartTerms:
        """Reach: low_i^2 < rho_i^2 < high_i^2; serial: rho_i^2 (s_i B_ii = 2 rho_i); det A =
        8 det [rel_i, (p - a_i) . J R b_i] after subtracting row 1, which leaves rows that
        depend on phi alone or linearly on p (less dependency in the enclosures)."""
        x, y, phi = X
        c, s, joints, rel = self._joint_terms(x, y, phi)
        rho2 = [arith.sqr(rx) + arith.sqr(ry) for rx, ry in rel]
        reach = []
        for (low, high), r2 in zip(self.joint_limits, rho2):
            reach += [r2 - float(low) ** 2, float(high) ** 2 - r2]
        return ChartTerms(reach=tuple(reach), serial=tuple(rho2),
                          det=lambda: self._chart_det(x, y, c, s, rel),
                          bodies=lambda: self._body_list(joints))

    def _chart_det(self, x, y, c, s, rel):
        """det A of :meth:`chart_terms` (c, s: cos and sin of phi; rel: p_i - a_i)."""
        # t_i = J R b_i and m_i = (p - a_i) . t_i
        t = [(-(s * float(bx) + c * float(by)), c * float(bx) - s * float(by))
             for bx, by in self.platform_points]
        m = [(x - float(ax)) * tx + (y - float(ay)) * ty
             for (ax, ay), (tx, ty) in zip(self.base_points, t)]
        a, b = self.base_points, self.platform_points
        rows = []
        for i in (1, 2):
            dbx, dby = float(b[i, 0] - b[0, 0]), float(b[i, 1] - b[0, 1])
            dx = (c * dbx - s * dby) - float(a[i, 0] - a[0, 0])
            dy = (s * dbx + c * dby) - float(a[i, 1] - a[0, 1])
            rows.append((dx, dy, m[i] - m[0]))
        (d2x, d2y, e2), (d3x, d3y, e3) = rows
        rx1, ry1 = rel[0]
        return 8.0 * (rx1 * (d2y * e3 - e2 * d3y) - ry1 * (d2x * e3 - e2 * d3x)
                      + m[0] * (d2x * d3y - d2y * d3x))

    def inverse(self, X: np.ndarray, working_mode) -> tuple[np.ndarray, np.ndarray]:
        """Leg lengths q (N, 3) and validity (N,): all legs within limits and rho > 0."""
        self.check_working_mode(working_mode)
        legs = self.platform_joints(X) - self.base_points
        q = np.linalg.norm(legs, axis=2)
        with np.errstate(invalid="ignore"):
            inside = (q >= self.joint_limits[:, 0]) & (q <= self.joint_limits[:, 1]) & (q > 0)
        valid = inside.all(axis=1)
        q[~valid] = np.nan
        return q, valid

    def inverse_one(self, X, working_mode) -> tuple[float, ...] | None:
        # (the contract's default before it became abstract)
        q, valid = self.inverse(np.asarray(X, dtype=float)[None], working_mode)
        return tuple(q[0].tolist()) if valid[0] else None

    def reach_margin(self, X: np.ndarray, working_mode) -> np.ndarray:
        """min(rho_i - low_i, high_i - rho_i), (N, 3), length units."""
        self.check_working_mode(working_mode)
        rho = np.linalg.norm(self.platform_joints(X) - self.base_points, axis=2)
        return np.minimum(rho - self.joint_limits[:, 0], self.joint_limits[:, 1] - rho)

    def _eliminated(self, phi: np.ndarray, rho: np.ndarray):
        """The linear system w . u_i = g_i (i = 2, 3, from F_i - F_1) in w = C1 - A1, for angles
        phi (N, M) and legs rho (N, 3): u (N, M, 2, 2), g (N, M, 2), D = det, N_w = D w and
        Phi = |N_w|^2 - rho1^2 D^2, all (N, M) but N_w (N, M, 2)."""
        a, b = self.base_points, self.platform_points
        offsets_b, offsets_a = b[1:] - b[0], a[1:] - a[0]  # d_i, e_i for i = 2, 3
        rotated = _rotate(phi, offsets_b)
        u = rotated - offsets_a
        k = rho[:, 1:] ** 2 - rho[:, :1] ** 2 - np.sum(offsets_b**2 + offsets_a**2, axis=1)
        g = 0.5 * k[:, None, :] + np.einsum("nmij,ij->nmi", rotated, offsets_a)
        u2, u3, g2, g3 = u[..., 0, :], u[..., 1, :], g[..., 0], g[..., 1]
        det = _cross(u2, u3)
        numer = np.stack(
            [u3[..., 1] * g2 - u2[..., 1] * g3, u2[..., 0] * g3 - u3[..., 0] * g2], axis=-1
        )
        return u, g, det, numer, np.sum(numer**2, axis=-1) - rho[:, :1] ** 2 * det**2

    def _positions(self, phi: np.ndarray, rho: np.ndarray) -> np.ndarray:
        """Starting guesses for w = C1 - A1 at root angles phi (N, M): (N, 2 M, 2).

        Where the linear system is well conditioned, w = N_w / D (second half NaN). Near D = 0
        w is ill-determined by it: both intersections of the circle |w| = rho1 with the better
        line w . u_i = g_i, for Newton to sort out. (The algebra of :meth:`_eliminated`, written
        out per coordinate: this runs once per root.)"""
        a, b = self.base_points, self.platform_points
        (d2x, d2y), (d3x, d3y) = b[1:] - b[0]
        (e2x, e2y), (e3x, e3y) = a[1:] - a[0]
        c, s = np.cos(phi), np.sin(phi)
        r2x, r2y = c * d2x - s * d2y, s * d2x + c * d2y  # R(phi) (b_i - b_1)
        r3x, r3y = c * d3x - s * d3y, s * d3x + c * d3y
        u2x, u2y, u3x, u3y = r2x - e2x, r2y - e2y, r3x - e3x, r3y - e3y
        k = rho[:, 1:] ** 2 - rho[:, :1] ** 2 - np.sum((b[1:] - b[0]) ** 2 + (a[1:] - a[0]) ** 2,
                                                       axis=1)
        g2 = 0.5 * k[:, :1] + (r2x * e2x + r2y * e2y)
        g3 = 0.5 * k[:, 1:] + (r3x * e3x + r3y * e3y)
        det = u2x * u3y - u2y * u3x
        length2, length3 = np.sqrt(u2x * u2x + u2y * u2y), np.sqrt(u3x * u3x + u3y * u3y)
        near = ~(np.abs(det) >= _SINGULAR_SYSTEM * length2 * length3)
        third = length3 > length2  # the longer u_i gives the better line (u2 on a tie)
        length = np.where(third, length3, length2)
        with np.errstate(divide="ignore", invalid="ignore"):
            unit_x = np.where(third, u3x, u2x) / length
            unit_y = np.where(third, u3y, u2y) / length
            foot = np.where(third, g3, g2) / length
            solved_x = (u3y * g2 - u2y * g3) / det
            solved_y = (u2x * g3 - u3x * g2) / det
        half = np.sqrt(np.maximum(rho[:, :1] ** 2 - foot**2, 0.0))
        first = np.stack([np.where(near, foot * unit_x - half * unit_y, solved_x),
                          np.where(near, foot * unit_y + half * unit_x, solved_y)], axis=-1)
        second = np.stack([np.where(near, foot * unit_x + half * unit_y, np.nan),
                           np.where(near, foot * unit_y - half * unit_x, np.nan)], axis=-1)
        return np.concatenate([first, second], axis=1)

    def _to_pose(self, phi: np.ndarray, w: np.ndarray) -> np.ndarray:
        """Pose (..., 3) from phi and w = C1 - A1: p = A1 + w - R(phi) b1."""
        p = self.base_points[0] + w - _rotate(phi, self.platform_points[:1])[..., 0, :]
        return np.concatenate([p, phi[..., None]], axis=-1)

    def direct(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Every real assembly mode of leg lengths q (N, 3).

        Returns
        -------
        X:
            (N, 6, 3) poses, phi in [-pi, pi), each row sorted by phi, invalid entries (NaN)
            last.
        valid:
            (N, 6) mask of the real assembly modes.
        """
        q = _rows(q, "q")
        X = np.full((len(q), self.max_assembly_modes, 3), np.nan)
        valid = np.zeros((len(q), self.max_assembly_modes), dtype=bool)
        for start in range(0, len(q), _CHUNK):
            batch = slice(start, start + _CHUNK)
            X[batch], valid[batch] = self._direct_batch(q[batch])
        return X, valid

    def _phi_basis(self) -> np.ndarray:
        """(10, 7): the real Fourier coefficients of Phi (see :meth:`_eliminated`) of each
        monomial of :func:`_monomials`; computed once, by interpolation at 10 leg vectors."""
        basis = getattr(self, "_phi_basis_cache", None)
        if basis is None:
            unit = np.eye(3)
            nodes = np.vstack([np.zeros(3), unit, 2.0 * unit, unit[[0, 0, 1]] + unit[[1, 2, 2]]])
            nodes *= float(self.joint_limits[:, 1].max()) ** 2  # squared legs of the right size
            samples = 2.0 * np.pi * np.arange(_SAMPLES) / _SAMPLES
            values = self._eliminated(np.broadcast_to(samples, (10, _SAMPLES)), np.sqrt(nodes))
            fourier = np.fft.fft(values[-1], axis=1) / _SAMPLES
            basis = np.linalg.solve(_monomials(nodes), _real_fourier(fourier))
            self._phi_basis_cache = basis
        return basis

    def _direct_batch(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`direct` of one batch of legs (N, 3): roots of Phi on the circle, then a pose
        per root (two where the linear system is near singular), Newton on F, duplicates
        removed; rows whose roots could not be isolated go to the companion matrix."""
        n, modes = len(q), self.max_assembly_modes
        finite = np.flatnonzero(np.all(np.isfinite(q), axis=1))  # NaN legs: no assembly mode
        coefficients = np.einsum("nm,mc->nc", _monomials(q[finite] ** 2), self._phi_basis())
        roots, phi, unresolved = real_roots(coefficients, _ROOT_SAMPLES, _ROOT_SUBDIVISIONS)
        rows = finite[roots]
        positions = self._positions(phi[:, None], q[rows])  # (R, 2, 2); second NaN if unused
        second = np.isfinite(positions[:, 1, 0])
        rows = np.concatenate([rows, rows[second]])
        phi = np.concatenate([phi, phi[second]])
        poses = self._to_pose(phi, np.concatenate([positions[:, 0], positions[second, 1]]))
        poses, found = self._polish(poses[:, None], q[rows])
        rows, poses = self._unique(rows[found[:, 0]], poses[found[:, 0], 0])
        # the k-th solution of its row (rows and phi ascending) goes to slot k
        starts = np.searchsorted(rows, rows)
        slot = np.arange(rows.size) - starts
        kept = slot < modes
        X = np.full((n, modes, 3), np.nan)
        X[rows[kept], slot[kept]] = poses[kept]
        valid = np.zeros((n, modes), dtype=bool)
        valid[rows[kept], slot[kept]] = True
        hard = finite[unresolved]
        if hard.size:
            X[hard], valid[hard] = self._direct_companion(q[hard])
        return X, valid

    def _unique(self, rows: np.ndarray, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Solutions (rows (R,), poses (R, 3)) sorted by row then phi, without repeats: a pose
        closer than _DUPLICATE_TOL (relative) to one of the three before it in its row, or to
        its row's first pose across phi = pi, is dropped."""
        order = np.lexsort((poses[:, 2], rows))
        rows, poses = rows[order], poses[order]
        phi = poses[:, 2]
        pairs = []  # (earlier, later) pairs close in phi: the only ones that can repeat
        for lag in (1, 2, 3):
            later = np.flatnonzero((rows[lag:] == rows[:-lag])
                                   & (phi[lag:] - phi[:-lag] < _DUPLICATE_TOL)) + lag
            pairs.append((later - lag, later))
        last = np.flatnonzero(np.r_[rows[1:] != rows[:-1], True]) if rows.size else rows
        first = np.searchsorted(rows, rows[last])
        wrapped = (last > first + 3) & (phi[first] + 2.0 * np.pi - phi[last] < _DUPLICATE_TOL)
        pairs.append((first[wrapped], last[wrapped]))
        earlier, later = (np.concatenate(x) for x in zip(*pairs))
        delta = poses[later] - poses[earlier]
        delta[:, 2] = np.angle(np.exp(1j * delta[:, 2]))  # phi modulo 2 pi
        scale = np.array([self.length_scale, self.length_scale, 1.0])
        repeat = np.zeros(rows.size, dtype=bool)
        repeat[later[np.max(np.abs(delta) / scale, axis=1) < _DUPLICATE_TOL]] = True
        return rows[~repeat], poses[~repeat]

    def _direct_companion(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`direct` by the eigenvalues of the companion matrix of the degree-6
        polynomial: slower, kept for the rows whose roots nearly merge."""
        n, modes = len(q), self.max_assembly_modes
        samples = 2.0 * np.pi * np.arange(_SAMPLES) / _SAMPLES
        values = self._eliminated(np.broadcast_to(samples, (n, _SAMPLES)), q)[-1]
        # Phi is a real trigonometric polynomial of degree 3: exact Fourier coefficients.
        fourier = np.fft.fft(np.nan_to_num(values), axis=1) / _SAMPLES
        # z^3 Phi(z) = sum_j alpha_(j-3) z^j, highest power first; alpha_(-k) = conj(alpha_k).
        coeffs = np.concatenate([fourier[:, 3::-1], np.conj(fourier[:, 1:4])], axis=1)
        scale = np.max(np.abs(coeffs), axis=1, keepdims=True)
        scale[~(scale > 0)] = 1.0  # Phi = 0 throughout: NaN legs, or a continuum of solutions
        coeffs = coeffs / scale
        # a vanishing leading coefficient (special designs) pushes spurious roots to infinity
        lead = np.where(np.abs(coeffs[:, :1]) < 1e-13, 1e-13, coeffs[:, :1])
        companion = np.zeros((n, modes, modes), dtype=complex)
        companion[:, 0, :] = -coeffs[:, 1:] / lead
        companion[:, np.arange(1, modes), np.arange(modes - 1)] = 1.0
        roots = np.linalg.eigvals(companion)
        candidate = np.abs(np.abs(roots) - 1.0) < _UNIT_CIRCLE_TOL
        phi = np.angle(roots)
        phi[~candidate] = np.nan
        phi = np.concatenate([phi, phi], axis=1)
        X, valid = self._polish(self._to_pose(phi, self._positions(phi[:, :modes], q)), q)
        X, valid = self._sorted(self._deduplicated(X, valid))
        return X[:, :modes], valid[:, :modes]

    def _residuals(self, X: np.ndarray, rho: np.ndarray) -> np.ndarray:
        """F(X, rho), (N, 3), as :meth:`constraint` computes it, without its checks (the
        polishing loop runs it on every candidate)."""
        a, b = self.base_points, self.platform_points
        c, s = np.cos(X[:, 2]), np.sin(X[:, 2])
        out = np.empty((len(X), 3))
        for i in range(3):
            dx = X[:, 0] + (c * b[i, 0] - s * b[i, 1]) - a[i, 0]
            dy = X[:, 1] + (s * b[i, 0] + c * b[i, 1]) - a[i, 1]
            out[:, i] = dx * dx + dy * dy - rho[:, i] ** 2
        return out

    def _polish(self, X: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Newton on F for every candidate (N, K, 3); keep those whose residual vanishes."""
        n, k = X.shape[:2]
        flat, legs = X.reshape(-1, 3), np.repeat(q, k, axis=0)
        valid = np.isfinite(flat[:, 0]) & np.isfinite(flat[:, 1]) & np.isfinite(flat[:, 2])
        pose, legs = flat[valid], legs[valid]
        # (maxima of three columns written out: reductions over a length-3 axis are slow)
        squares = legs**2
        sizes = np.maximum(np.maximum(squares[:, 0], squares[:, 1]), squares[:, 2])
        sizes += self.length_scale**2
        worst = np.zeros(len(pose))  # the last max |F_i| of each candidate
        active = np.arange(len(pose))
        for step in range(_NEWTON_STEPS + 1):  # until |F| is at rounding level, row by row
            residual = self._residuals(pose[active], legs[active])
            magnitude = np.abs(residual)
            worst[active] = np.maximum(np.maximum(magnitude[:, 0], magnitude[:, 1]),
                                       magnitude[:, 2])
            unfinished = worst[active] > 1e-14 * sizes[active]
            if step == _NEWTON_STEPS or not unfinished.any():
                break
            active, residual = active[unfinished], residual[unfinished]
            pose[active] -= _solve3(self.jacobians(pose[active], legs[active])[0], residual)
        converged = worst <= _RESIDUAL_TOL * sizes
        flat = np.full_like(flat, np.nan)
        valid[valid] = converged
        flat[valid] = self.wrap_poses(pose[converged])
        return flat.reshape(n, k, 3), valid.reshape(n, k)

    def _deduplicated(self, X: np.ndarray, valid: np.ndarray):
        """Invalidate every solution that repeats an earlier one in its row."""
        scale = np.array([self.length_scale, self.length_scale, 1.0])
        for j in range(1, X.shape[1]):
            for i in range(j):
                rows = np.flatnonzero(valid[:, i] & valid[:, j])
                delta = X[rows, j] - X[rows, i]
                delta[:, 2] = wrap_to_pi(delta[:, 2])  # phi modulo 2 pi
                valid[rows[np.max(np.abs(delta) / scale, axis=1) < _DUPLICATE_TOL], j] = False
        X[~valid] = np.nan
        return X, valid

    @staticmethod
    def _sorted(data: tuple[np.ndarray, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        X, valid = data
        order = np.argsort(np.where(valid, X[..., 2], np.inf), axis=1, kind="stable")
        X = np.take_along_axis(X, order[..., None], axis=1)
        return X, np.take_along_axis(valid, order, axis=1)

    # ---------------------------------------------------------------------------------- bodies
    def bodies(self, X: np.ndarray, q: np.ndarray) -> list[Body]:
        """Legs ``leg1..3`` (segments A_i C_i), ``platform`` (triangle C1 C2 C3 counter-
        clockwise) and ``base1..3`` (points A_i), for poses X (N, 3); q is not needed."""
        C = self.platform_joints(X)
        bodies = self._body_list([(C[:, i, 0], C[:, i, 1]) for i in range(3)])
        return [b.as_arrays(len(X)) for b in bodies]

    def _body_list(self, joints) -> list[Body]:
        """The bodies in coordinate form from the platform joints C_i (coordinate pairs)."""
        anchors = [(float(ax), float(ay)) for ax, ay in self.base_points]
        legs = [Body(f"leg{i + 1}", "segment", (anchors[i], joints[i]), self.link_radius,
                     frozenset({f"A{i + 1}", f"C{i + 1}"})) for i in range(3)]
        platform = Body("platform", "polygon", tuple(joints[k] for k in self._platform_order),
                        self.platform_radius, frozenset({"C1", "C2", "C3"}))
        bases = [Body(f"base{i + 1}", "point", (anchors[i],), 0.0, frozenset({f"A{i + 1}"}),
                      fixed=True) for i in range(3)]
        return [*legs, platform, *bases]
