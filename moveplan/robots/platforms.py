"""The platform kinds of the leg library: the pose X, where each leg meets the platform, A.

==============  =========================  ==========================  =====================
kind            X                          C_i(X)                      direct kinematics
==============  =========================  ==========================  =====================
``point``       (x, y)                     p                           two circles
``planar``      (x, y, phi), phi periodic  p + R(phi) attach_i         a degree-6 polynomial
``translation`` (x, y, z)                  p + attach_i                three spheres
==============  =========================  ==========================  =====================

For every kind A = dF/dX has rows 2 (C_i - B_i)^T dC_i/dX, and det A is written over
:mod:`moveplan.arith` with as little dependency as the algebra allows:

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

from moveplan import arith
from moveplan.robots.legs import _plus, _times

__all__ = ["PLATFORM_KINDS", "Platform", "PlanarPlatform", "PointPlatform",
           "TranslationPlatform"]


def _minus(value, constant: float):
    """value - constant, skipping an exact zero."""
    return value if constant == 0.0 else value - constant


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
        return [(_sub(_times(c, float(ax)), _times(s, float(ay))),
                 _plus(_times(s, float(ax)), _times(c, float(ay)))) for ax, ay in attach], (c, s)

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
        t = [(-_plus(_times(s, float(ax)), _times(c, float(ay))),
              _sub(_times(c, float(ax)), _times(s, float(ay)))) for ax, ay in attach]
        m = []
        for leg, sol, (tx, ty) in zip(legs, solutions, t):
            value = _minus(x, leg.base[0]) * tx + _minus(y, leg.base[1]) * ty
            if sol.moving is not None:
                value = value - (sol.moving[0] * tx + sol.moving[1] * ty)
            m.append(value)
        first = legs[0]
        rows = []
        for i in (1, 2):
            dax, day = float(attach[i, 0] - attach[0, 0]), float(attach[i, 1] - attach[0, 1])
            dbx = float(legs[i].base[0] - first.base[0])
            dby = float(legs[i].base[1] - first.base[1])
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
        return [tuple(float(c) for c in a) for a in attach], None

    def offsets_float(self, X, attach):
        return np.broadcast_to(np.asarray(attach, dtype=float), (len(X), *np.shape(attach)))

    def jacobian(self, X, v, attach):
        return 2.0 * v

    def det(self, X, robot, solutions, w, extra):
        # rows C_i - B_i = p - g_i with g_i = base_i - attach_i + moving_i; subtracting row 1
        # leaves g_1 - g_i, free of p
        legs, attach = robot.legs, robot.attach
        g0 = [float(legs[0].base[k] - attach[0, k]) for k in range(3)]
        moving0 = solutions[0].moving
        first = tuple(_minus(X[k], g0[k]) if moving0 is None else
                      _sub(_minus(X[k], g0[k]), moving0[k]) for k in range(3))
        rows = []
        for i in (1, 2):
            gi = [float(legs[i].base[k] - attach[i, k]) for k in range(3)]
            moving = solutions[i].moving
            row = []
            for k in range(3):
                value = float(g0[k] - gi[k])
                parts = value
                if moving0 is not None:
                    parts = _plus(parts, moving0[k])
                if moving is not None:
                    parts = _sub(parts, moving[k])
                row.append(parts)
            rows.append(tuple(row))
        return 8.0 * _det3(first, rows[0], rows[1])


#: the platform kinds by name
PLATFORM_KINDS: dict[str, type[Platform]] = {cls.kind: cls for cls in
                                             (PointPlatform, PlanarPlatform, TranslationPlatform)}
