"""The platform kinds of the leg library: the pose X, where each leg meets the platform, A.

==============  =========================  ==========================  =====================
kind            X                          C_i(X)                      direct kinematics
==============  =========================  ==========================  =====================
``point``       (x, y)                     p                           two circles
``planar``      (x, y, phi), phi periodic  p + R(phi) attach_i         a degree-6 polynomial
``translation`` (x, y, z)                  p + attach_i                three spheres
==============  =========================  ==========================  =====================

For every kind A = dF/dX has rows 2 (C_i - B_i)^T dC_i/dX, and det A is written over
:mod:`moveplan.core.arith` with as little dependency as the algebra allows:

- point platform: with each leg's C_i - B_i = (P_i e_i + M_i e_i^perp) / D_i
  (:class:`~moveplan.robots.legs.LegSolution`.form), det A = 4 [(P_1 P_2 + M_1 M_2) e_1 x e_2 +
  (P_1 M_2 - M_1 P_2) e_1 . e_2] / (D_1 D_2), where e_1 x e_2 is linear in p and e_1 . e_2 a
  sum of squares;
- planar and translation platforms: rows r_i = (C_i - B_i, (p - B_i) . J R attach_i) (planar)
  or C_i - B_i (translation); det A = 8 r_1 . ((r_2 - r_1) x (r_3 - r_1)), the differences
  written without p (it cancels), so that two rows depend on the orientation and the legs'
  moving points only.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import ClassVar

import numpy as np

from moveplan.core import arith
from moveplan.robots.legs import _plus, _times

__all__ = ["PLATFORM_KINDS", "Platform", "PlanarPlatform", "PointPlatform",
           "TranslationPlatform"]


def _minus(value, constant: float):
    """value - constant, skipping an exact zero."""
    return value if constant == 0.0 else value - constant


def _constant(value):
    """A constant of the model: a float, or the interval the interval robot of a box of designs
    gives it (:mod:`moveplan.robots.interval`)."""
    return value if arith.is_interval(value) else float(value)


def _sub(a, b):
    """a - b of protocol values where either may be the exact float 0.0."""
    if type(b) is float and b == 0.0:
        return a
    if type(a) is float and a == 0.0:
        return -b
    return a - b


def _det3(r, d, e):
    """det [r; d; e] of three coordinate triples (r . (d x e))."""
    return (r[0] * _sub(d[1] * e[2], d[2] * e[1]) - r[1] * _sub(d[0] * e[2], d[2] * e[0])
            + r[2] * _sub(d[0] * e[1], d[1] * e[0]))


class Platform(ABC):
    """What a platform kind fixes: the pose coordinates, the platform points, A and det A,
    the direct kinematics, the workspace box."""

    kind: ClassVar[str] = ""
    dof: ClassVar[int] = 0
    #: coordinates of a point (2 planar, 3 spatial)
    dim: ClassVar[int] = 2
    pose_names: ClassVar[tuple[str, ...]] = ()
    pose_periodic: ClassVar[tuple[bool, ...]] = ()
    max_assembly_modes: ClassVar[int] = 1

    @abstractmethod
    def offsets(self, X: tuple, attach: np.ndarray) -> tuple[list[tuple], object]:
        """C_i - p for every leg, as coordinate tuples of the protocol, and whatever the
        platform computed on the way (the planar platform's cos and sin of phi)."""

    @abstractmethod
    def offsets_float(self, X: np.ndarray, attach: np.ndarray) -> np.ndarray:
        """C_i - p at poses X (N, dof): (N, legs, dim)."""

    @abstractmethod
    def jacobian(self, X: np.ndarray, v: np.ndarray, attach: np.ndarray) -> np.ndarray:
        """A (N, dof, dof) from v = C - B (N, legs, dim): rows 2 v_i^T dC_i/dX."""

    def normal(self, extra) -> tuple:
        """The platform's +z in the world (cones at the platform's joints)."""
        return (0.0, 0.0, 1.0)

    @abstractmethod
    def det(self, X: tuple, robot, solutions: list, w: list, extra) -> object:
        """det A at (X, q_s(X)) over the protocol (``w``: C_i - base_i of every leg)."""

    def bounds(self, boxes: list[np.ndarray], attach: np.ndarray) -> np.ndarray:
        """The workspace box: the poses whose every platform point lies in its leg's reach
        box (``boxes``: (dim, 2) per leg). Default: p = C_i - attach_i."""
        return _intersect([box - np.asarray(a, dtype=float)[:, None]
                           for box, a in zip(boxes, attach)])


def _intersect(boxes: list[np.ndarray]) -> np.ndarray:
    stacked = np.stack(boxes)
    return np.stack([stacked[:, :, 0].max(axis=0), stacked[:, :, 1].min(axis=0)], axis=1)


class PointPlatform(Platform):
    """Every leg ends at the platform point P: X = P = (x, y) (the five-bar, the biglide)."""

    kind = "point"
    dof = 2
    dim = 2
    pose_names = ("x", "y")
    pose_periodic = (False, False)
    max_assembly_modes = 2

    def offsets(self, X, attach):
        return [(0.0, 0.0) for _ in attach], None

    def offsets_float(self, X, attach):
        return np.zeros((len(X), len(attach), 2))

    def jacobian(self, X, v, attach):
        return 2.0 * v

    def det(self, X, robot, solutions, w, extra):
        x, y = X
        (P1, M1, D1, a1), (P2, M2, D2, a2) = (s.form for s in solutions)
        b1, b2 = (leg.base for leg in robot.legs)
        if a1 is None and a2 is None:  # e_i = w_i = p - base_i
            dx, dy = b1[0] - b2[0], b1[1] - b2[1]
            cross = _plus(_plus(_times(x, dy), _times(y, -dx)), b1[0] * b2[1] - b1[1] * b2[0])
            mx, my = 0.5 * (b1[0] + b2[0]), 0.5 * (b1[1] + b2[1])
            quarter = 0.25 * (dx * dx + dy * dy)
            dot = arith.sqr(_minus(x, mx)) + arith.sqr(_minus(y, my)) - quarter
        elif a1 is None:  # e_1 = w_1 = p - base_1, e_2 = a_2
            cross = _plus(_plus(_times(x, a2[1]), _times(y, -a2[0])),
                          -(b1[0] * a2[1] - b1[1] * a2[0]))
            dot = _plus(_plus(_times(x, a2[0]), _times(y, a2[1])),
                        -(b1[0] * a2[0] + b1[1] * a2[1]))
        elif a2 is None:  # e_1 = a_1, e_2 = w_2 = p - base_2
            cross = _plus(_plus(_times(y, a1[0]), _times(x, -a1[1])),
                          -(a1[0] * b2[1] - a1[1] * b2[0]))
            dot = _plus(_plus(_times(x, a1[0]), _times(y, a1[1])),
                        -(a1[0] * b2[0] + a1[1] * b2[1]))
        else:
            cross = a1[0] * a2[1] - a1[1] * a2[0]
            dot = a1[0] * a2[0] + a1[1] * a2[1]
        N = _plus(_times_any(_plus(_times_any(P1, P2), _times_any(M1, M2)), cross),
                  _times_any(_sub(_times_any(P1, M2), _times_any(M1, P2)), dot))
        return 4.0 * N / _times_any(D1, D2)

    def bounds(self, boxes, attach):
        return _intersect(boxes)  # C_i = p


def _times_any(a, b):
    """a * b of protocol values, either possibly an exact float 0.0 or 1.0."""
    if type(a) is float:
        if a == 0.0:
            return 0.0
        if a == 1.0:
            return b
    if type(b) is float:
        if b == 0.0:
            return 0.0
        if b == 1.0:
            return a
    return a * b


class PlanarPlatform(Platform):
    """A rigid planar platform: X = (x, y, phi), C_i = p + R(phi) attach_i (the 3-RPR, the
    3-RRR, the 3-PRR)."""

    kind = "planar"
    dof = 3
    dim = 2
    pose_names = ("x", "y", "phi")
    pose_periodic = (False, False, True)
    max_assembly_modes = 6

    def offsets(self, X, attach):
        c, s = arith.cos(X[2]), arith.sin(X[2])
        attach = [(_constant(ax), _constant(ay)) for ax, ay in attach]
        return [(_sub(_times(c, ax), _times(s, ay)), _plus(_times(s, ax), _times(c, ay)))
                for ax, ay in attach], (c, s)

    def offsets_float(self, X, attach):
        c, s = np.cos(X[:, 2])[:, None], np.sin(X[:, 2])[:, None]
        return np.stack([c * attach[:, 0] - s * attach[:, 1], s * attach[:, 0] + c * attach[:, 1]],
                        axis=-1)

    def bounds(self, boxes, attach):
        # p = C_i - R a_i lies within |a_i| of leg i's box whatever phi is
        radius = np.linalg.norm(np.asarray(attach, dtype=float), axis=1)
        box = _intersect([b + np.array([-r, r]) for b, r in zip(boxes, radius)])
        return np.vstack([box, [[-math.pi, math.pi]]])

    def jacobian(self, X, v, attach):
        rotated = self.offsets_float(X, attach)
        turned = np.stack([-rotated[..., 1], rotated[..., 0]], axis=-1)  # d(R a)/dphi
        return 2.0 * np.concatenate([v, np.einsum("nij,nij->ni", v, turned)[..., None]], axis=2)

    def det(self, X, robot, solutions, w, extra):
        x, y, _ = X
        c, s = extra
        legs, attach = robot.legs, robot.attach
        # t_i = J R a_i and m_i = (p - B_i) . t_i = (p - base_i) . t_i - moving_i . t_i
        attach = [(_constant(ax), _constant(ay)) for ax, ay in attach]
        t = [(-_plus(_times(s, ax), _times(c, ay)), _sub(_times(c, ax), _times(s, ay)))
             for ax, ay in attach]
        m = []
        for leg, sol, (tx, ty) in zip(legs, solutions, t):
            value = _minus(x, leg.base[0]) * tx + _minus(y, leg.base[1]) * ty
            if sol.moving is not None:
                value = value - (sol.moving[0] * tx + sol.moving[1] * ty)
            m.append(value)
        first = legs[0]
        rows = []
        for i in (1, 2):
            dax, day = (_constant(attach[i][k] - attach[0][k]) for k in (0, 1))
            dbx, dby = (_constant(legs[i].base[k] - first.base[k]) for k in (0, 1))
            dx = _minus(_sub(_times(c, dax), _times(s, day)), dbx)
            dy = _minus(_plus(_times(s, dax), _times(c, day)), dby)
            moving, moving1 = solutions[i].moving, solutions[0].moving
            if moving is not None or moving1 is not None:
                zero = (0.0, 0.0)
                mi, m1 = moving or zero, moving1 or zero
                dx, dy = _sub(dx, _sub(mi[0], m1[0])), _sub(dy, _sub(mi[1], m1[1]))
            rows.append((dx, dy, m[i] - m[0]))
        v1 = w[0] if solutions[0].moving is None else (
            w[0][0] - solutions[0].moving[0], w[0][1] - solutions[0].moving[1])
        return 8.0 * _det3((v1[0], v1[1], m[0]), rows[0], rows[1])


class TranslationPlatform(Platform):
    """A platform that only translates: X = P = (x, y, z), C_i = P + attach_i (the Delta, the
    linear Delta)."""

    kind = "translation"
    dof = 3
    dim = 3
    pose_names = ("x", "y", "z")
    pose_periodic = (False, False, False)
    max_assembly_modes = 2

    def offsets(self, X, attach):
        return [tuple(_constant(c) for c in a) for a in attach], None

    def offsets_float(self, X, attach):
        return np.broadcast_to(np.asarray(attach, dtype=float), (len(X), *np.shape(attach)))

    def jacobian(self, X, v, attach):
        return 2.0 * v

    def det(self, X, robot, solutions, w, extra):
        # rows C_i - B_i = p - g_i with g_i = base_i - attach_i + moving_i; subtracting row 1
        # leaves g_1 - g_i, free of p
        legs, attach = robot.legs, robot.attach
        g0 = [_constant(legs[0].base[k] - attach[0][k]) for k in range(3)]
        moving0 = solutions[0].moving
        first = tuple(_minus(X[k], g0[k]) if moving0 is None else
                      _sub(_minus(X[k], g0[k]), moving0[k]) for k in range(3))
        rows = []
        for i in (1, 2):
            gi = [_constant(legs[i].base[k] - attach[i][k]) for k in range(3)]
            moving = solutions[i].moving
            row = []
            for k in range(3):
                value = _constant(g0[k] - gi[k])
                parts = value
                if moving0 is not None:
                    parts = _plus(parts, moving0[k])
                if moving is not None:
                    parts = _sub(parts, moving[k])
                row.append(parts)
            rows.append(tuple(row))
        return 8.0 * _det3(first, rows[0], rows[1])


def _rotation(X: tuple):
    """R = Rz(yaw) Ry(pitch) Rx(roll) over the protocol, as 3 rows of 3 entries, and the
    cosines and sines (cr, sr, cp, sp, cy, sy)."""
    cr, sr = arith.cos(X[3]), arith.sin(X[3])
    cp, sp = arith.cos(X[4]), arith.sin(X[4])
    cy, sy = arith.cos(X[5]), arith.sin(X[5])
    spr, spc = sp * sr, sp * cr
    R = ((cy * cp, cy * spr - sy * cr, cy * spc + sy * sr),
         (sy * cp, sy * spr + cy * cr, sy * spc - cy * sr),
         (-sp, cp * sr, cp * cr))
    return R, (cr, sr, cp, sp, cy, sy)


def _rotation_float(X: np.ndarray) -> np.ndarray:
    """R (N, 3, 3) of poses X (N, 6)."""
    R, _ = _rotation(tuple(X[:, k] for k in range(6)))
    return np.stack([np.stack([np.broadcast_to(e, (len(X),)) for e in row], axis=-1)
                     for row in R], axis=1)


def _rotation_rates(X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """dR/droll, dR/dpitch, dR/dyaw, each (N, 3, 3), for R = Rz Ry Rx."""
    r, p, y = X[:, 3], X[:, 4], X[:, 5]
    zero, one = np.zeros(len(X)), np.ones(len(X))

    def matrix(rows):
        return np.stack([np.stack(row, axis=-1) for row in rows], axis=1)

    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    Rx = matrix([[one, zero, zero], [zero, cr, -sr], [zero, sr, cr]])
    Ry = matrix([[cp, zero, sp], [zero, one, zero], [-sp, zero, cp]])
    Rz = matrix([[cy, -sy, zero], [sy, cy, zero], [zero, zero, one]])
    dRx = matrix([[zero, zero, zero], [zero, -sr, -cr], [zero, cr, -sr]])
    dRy = matrix([[-sp, zero, cp], [zero, zero, zero], [-cp, zero, -sp]])
    dRz = matrix([[-sy, -cy, zero], [cy, -sy, zero], [zero, zero, zero]])
    return Rz @ Ry @ dRx, Rz @ dRy @ Rx, dRz @ Ry @ Rx


class SpatialPlatform(Platform):
    """A rigid body in space: X = (x, y, z, roll, pitch, yaw), R = Rz(yaw) Ry(pitch) Rx(roll),
    C_i = p + R attach_i (the Gough-Stewart platform, the 6-RUS).

    A = dF/dX is the twist Jacobian times the map from Euler rates to angular velocity, whose
    determinant is cos(pitch): pitch = +-90 deg is a parallel singularity of this X whatever
    the legs do. det A of a 6 x 6 matrix is not expanded over intervals (720 products, heavy
    dependency); on a box its sign is proven by the preconditioned regularity test
    (:func:`regular_sign`)."""

    kind = "spatial"
    dof = 6
    dim = 3
    pose_names = ("x", "y", "z", "roll", "pitch", "yaw")
    pose_periodic = (False,) * 6
    pose_angles = (False, False, False, True, True, True)
    max_assembly_modes = 40

    def offsets(self, X, attach):
        R, trig = _rotation(X)
        out = []
        for a in attach:
            a = [_constant(c) for c in a]
            out.append(tuple(_plus(_plus(_times(row[0], a[0]), _times(row[1], a[1])),
                                   _times(row[2], a[2])) for row in R))
        return out, (R, trig)

    def offsets_float(self, X, attach):
        return np.einsum("nij,kj->nki", _rotation_float(X), np.asarray(attach, dtype=float))

    def normal(self, extra) -> tuple:
        R, _ = extra
        return (R[0][2], R[1][2], R[2][2])

    def jacobian(self, X, v, attach):
        rates = _rotation_rates(X)
        columns = [np.einsum("nij,kj->nki", rate, np.asarray(attach, dtype=float))
                   for rate in rates]
        angular = np.stack([np.einsum("nki,nki->nk", v, c) for c in columns], axis=2)
        return 2.0 * np.concatenate([v, angular], axis=2)

    def bounds(self, boxes, attach):
        radius = np.linalg.norm(np.asarray(attach, dtype=float), axis=1)
        box = _intersect([b + np.array([-r, r]) for b, r in zip(boxes, radius)])
        return np.vstack([box, [[-math.pi, math.pi], [-0.5 * math.pi, 0.5 * math.pi],
                                [-math.pi, math.pi]]])

    def matrix(self, X, robot, solutions, w, extra) -> list[list]:
        """A's 36 entries over the protocol: row i is 2 (v_i, v_i . dR/dangle attach_i)."""
        R, (cr, sr, cp, sp, cy, sy) = extra
        attach = robot.attach
        # dR/droll, dR/dpitch, dR/dyaw of R = Rz Ry Rx, entry by entry
        d_roll = ((0.0, cy * sp * cr + sy * sr, -cy * sp * sr + sy * cr),
                  (0.0, sy * sp * cr - cy * sr, -sy * sp * sr - cy * cr),
                  (0.0, cp * cr, -cp * sr))
        d_pitch = ((-cy * sp, cy * cp * sr, cy * cp * cr),
                   (-sy * sp, sy * cp * sr, sy * cp * cr),
                   (-cp, -sp * sr, -sp * cr))
        d_yaw = ((-R[1][0], -R[1][1], -R[1][2]), (R[0][0], R[0][1], R[0][2]), (0.0, 0.0, 0.0))
        rows = []
        for i, sol in enumerate(solutions):
            v = w[i] if sol.moving is None else tuple(_sub(w[i][k], sol.moving[k])
                                                      for k in range(3))
            a = [_constant(c) for c in attach[i]]
            row = [2.0 * v[k] for k in range(3)]
            for rate in (d_roll, d_pitch, d_yaw):
                column = [_plus(_plus(_times_any(rate[k][0], a[0]), _times_any(rate[k][1], a[1])),
                                _times_any(rate[k][2], a[2])) for k in range(3)]
                row.append(2.0 * _plus(_plus(_times_any(v[0], column[0]),
                                             _times_any(v[1], column[1])),
                                       _times_any(v[2], column[2])))
            rows.append(row)
        return rows

    def det(self, X, robot, solutions, w, extra):
        return regular_sign(self.matrix(X, robot, solutions, w, extra))


def _ends(value, count: int) -> tuple[np.ndarray, np.ndarray]:
    if isinstance(value, arith.Dual):
        value = value.value
    return _interval_ends(value, count)


def _interval_ends(value, count: int) -> tuple[np.ndarray, np.ndarray]:
    if arith.is_interval(value):
        return (np.broadcast_to(np.asarray(value.lo, dtype=float), (count,)),
                np.broadcast_to(np.asarray(value.hi, dtype=float), (count,)))
    value = np.broadcast_to(np.asarray(value, dtype=float), (count,))
    return value, value


_EPS = float(np.finfo(float).eps)
_TINY = float(np.finfo(float).tiny)


def _up(x: np.ndarray, n: int) -> np.ndarray:
    """x (a float sum of at most n products of non-negative floats, or of such sums) moved up
    past its rounding error: relative 4 n eps plus n times the smallest normal number."""
    return x * (1.0 + 4.0 * n * _EPS) + n * _TINY


def _mid_rad(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A float midpoint m of [lo, hi] and a radius r, rounded up, with [lo, hi] in m +- r."""
    mid = 0.5 * lo + 0.5 * hi
    rad = np.nextafter(np.maximum(hi - mid, mid - lo), np.inf)
    return mid, rad


def _deviation(C: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Entry-wise upper bounds (N, n, n) on |I - C A| for every A in [lo, hi]: |I - C mid| plus
    its rounding error plus |C| rad."""
    n = C.shape[-1]
    mid, rad = _mid_rad(lo, hi)
    absC = np.abs(C)
    residual = np.abs(np.eye(n) - C @ mid)
    error = 2.0 * n * _EPS * (absC @ np.abs(mid) + 1.0)
    return _up(_up(residual + error, 2) + _up(absC @ rad, n), 2)


def _centred_deviation(C: np.ndarray, center: tuple[np.ndarray, np.ndarray], grads: list,
                       radius: list) -> np.ndarray:
    """Entry-wise upper bounds (N, n, n) on |I - C A(X)| over a box from A's centred form:
    A(X) in A(c) + sum_l G_l (X_l - c_l), |X_l - c_l| <= rho_l, G_l the interval matrix of
    dA/dX_l over the box. The products C G_l are taken as matrices (|C mid(G_l)|, not
    |C| |mid(G_l)|), so that entries of one column that move together cancel."""
    n = C.shape[-1]
    out = _deviation(C, *center)
    absC = np.abs(C)
    for (g_lo, g_hi), rho in zip(grads, radius):
        mid, rad = _mid_rad(g_lo, g_hi)
        product = np.abs(C @ mid)
        error = 2.0 * n * _EPS * (absC @ np.abs(mid))
        slope = _up(_up(product + error, 2) + _up(absC @ rad, n), 2)
        out = _up(out + slope * rho[:, None, None], 2)
    return out


def regular_sign(matrix: list[list]):
    """det A of an n x n matrix of protocol values: on floats the determinant itself; on
    intervals (or centred forms) an enclosure of it that proves its sign where the
    preconditioned regularity test holds, and is unbounded elsewhere.

    With C a float approximation of mid(A)^-1 and M = C A (an interval matrix), if
    delta = ||I - M||_inf < 1 then every matrix of A is regular (|lambda - 1| <= delta for
    every eigenvalue of every C A), so det A keeps the sign of det A(mid) on the whole box, and
    |det A| = |det M| / |det C| >= (1 - delta)^n / prod_i |C_i| (Hadamard's inequality on C's
    rows). The enclosure is then [that bound, +inf) with that sign, every bound rounded
    outward; otherwise (-inf, +inf): nothing proven (Neumaier, Interval methods for systems of
    equations, 1990). Centred forms (:class:`~moveplan.core.arith.Dual` entries) bound
    |I - M| entry by entry by the smaller of the interval product and the centred form of the
    matrix, C A(c) + sum_l (C dA/dX_l) (X_l - c_l), with C = A(c)^-1: on a small box M is
    then I plus a term linear in the box's half-widths."""
    n = len(matrix)
    entries = [v for row in matrix for v in row]
    duals = any(isinstance(v, arith.Dual) for v in entries)
    if not any(arith.is_interval(v) or duals for v in entries):
        with np.errstate(invalid="ignore", over="ignore"):
            return np.linalg.det(_float_matrix(matrix))
    count = max(np.size(np.asarray(arith.lower(v))) for v in entries)

    def stacked(pick) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = np.empty((count, n, n)), np.empty((count, n, n))
        for i, row in enumerate(matrix):
            for j, v in enumerate(row):
                lo[:, i, j], hi[:, i, j] = _interval_ends(pick(v), count)
        return lo, hi

    lo, hi = stacked(lambda v: v.value if isinstance(v, arith.Dual) else v)
    if duals:  # A at the box's centre, and the centre the preconditioner is taken at
        c_lo, c_hi = stacked(lambda v: v.center if isinstance(v, arith.Dual) else v)
        mid = 0.5 * c_lo + 0.5 * c_hi
    else:
        mid = 0.5 * lo + 0.5 * hi
    out_lo = np.full(count, -np.inf)
    out_hi = np.full(count, np.inf)
    with np.errstate(invalid="ignore", over="ignore"):
        finite = np.isfinite(lo) & np.isfinite(hi) & np.isfinite(mid)
        rows = np.flatnonzero(np.all(finite, axis=(1, 2)))
        if rows.size:
            sign_mid, _ = np.linalg.slogdet(mid[rows])
            rows, sign_mid = rows[sign_mid != 0], sign_mid[sign_mid != 0]
        if rows.size:
            C = np.linalg.inv(mid[rows])
            deviation = _deviation(C, lo[rows], hi[rows])
            if duals:
                base = next(v for v in entries if isinstance(v, arith.Dual))
                grads = []
                for k in range(len(base.grad)):
                    g_lo, g_hi = stacked(lambda v, k=k: v.grad[k]
                                         if isinstance(v, arith.Dual) else 0.0)
                    grads.append((g_lo[rows], g_hi[rows]))
                radius = [np.broadcast_to(np.asarray(r, dtype=float), (count,))[rows]
                          for r in base.radius]
                if all(np.isfinite(g).all() for pair in grads for g in pair):
                    centred = _centred_deviation(C, (c_lo[rows], c_hi[rows]), grads, radius)
                    deviation = np.fmin(deviation, centred)
                else:  # row by row: an unbounded slope leaves that row to the interval product
                    centred = _centred_deviation(
                        C, (c_lo[rows], c_hi[rows]),
                        [(np.nan_to_num(a, nan=-np.inf), np.nan_to_num(b, nan=np.inf))
                         for a, b in grads], radius)
                    deviation = np.where(np.isfinite(centred), np.fmin(deviation, centred),
                                         deviation)
            norm = _up(deviation.sum(axis=2), n).max(axis=1)  # ||I - C A||_inf, rounded up
            regular = norm < 1.0
            if regular.any():
                picked, C, norm = rows[regular], C[regular], norm[regular]
                # prod_i |C_i| rounded up, (1 - delta)^n rounded down
                hadamard = np.prod(_up(np.sqrt(_up((C * C).sum(axis=2), n)), 1), axis=1)
                hadamard = _up(hadamard, n)
                floor = np.nextafter(1.0 - norm, -np.inf) ** n * (1.0 - 4.0 * n * _EPS)
                bound = np.nextafter(floor / hadamard, -np.inf) * (1.0 - 4.0 * _EPS)
                positive = sign_mid[regular] > 0
                out_lo[picked] = np.where(positive, bound, -np.inf)
                out_hi[picked] = np.where(positive, np.inf, -bound)
    value = arith.Interval(out_lo, out_hi)
    if duals:
        base = next(v for v in entries if isinstance(v, arith.Dual))
        unknown = arith.Interval(np.full(count, -np.inf), np.full(count, np.inf))
        return arith.Dual(value, value, tuple(unknown for _ in base.grad), base.radius)
    return value


def _float_matrix(matrix: list[list]) -> np.ndarray:
    arrays = np.broadcast_arrays(*[np.asarray(v, dtype=float) for row in matrix for v in row])
    n = len(matrix)
    return np.stack(arrays, axis=-1).reshape(*arrays[0].shape, n, n)


#: the platform kinds by name
PLATFORM_KINDS: dict[str, type[Platform]] = {cls.kind: cls for cls in
                                             (PointPlatform, PlanarPlatform, TranslationPlatform,
                                              SpatialPlatform)}
