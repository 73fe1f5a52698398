"""The leg library: every leg of a fully-parallel robot is a *distance leg*.

Leg i joins a point B_i(q_i), which its actuated joint moves, to its platform point C_i(X) by a
length d_i(q_i) that closes it:

    F_i(X, q_i) = |C_i(X) - B_i(q_i)|^2 - d_i(q_i)^2.

======  ==========================================================  =========  ===============
kind    B_i(q)                                                      d_i(q)     working modes
======  ==========================================================  =========  ===============
RR      base + proximal (cos q, sin q)                              distal     +1, -1
RP      base                                                        q          -1
PR      base + q axis                                               distal     +1, -1
RUS     base + arm (cos q zero + sin q (axis x zero))               rod        +1, -1
PUS     base + q axis                                               rod        +1, -1
UPS     base                                                        q          -1
======  ==========================================================  =========  ===============

(RR, RP, PR are planar; RUS, PUS, UPS spatial.) A leg's working mode is the sign s of
B_ii = dF_i/dq_i for the F above (docs/design.md). With w = C_i - base, each kind's inverse
kinematics is closed form and angle-free, written over :mod:`moveplan.core.arith` so that floats,
intervals and centred forms share it:

- **revolute** (RR in the plane's frame x, y; RUS in the frame zero, axis x zero, axis): with
  (u, v) the coordinates of w in the arm's plane, r^2 = u^2 + v^2, k = |w|^2 + l^2 - d^2 and
  S = sqrt(4 l^2 r^2 - k^2), the arm is l (cos q, sin q) = (k (u, v) + s S (-v, u)) / (2 r^2)
  and s B_ii = S: the leg reaches C exactly where 4 l^2 r^2 - k^2 > 0 (for RR the product
  (r^2 - (l - d)^2) ((l + d)^2 - r^2) of two tighter factors), and is then never serially
  singular. A joint limit [lo, hi] is the arc from lo counterclockwise to hi:
  sin(q - lo) > 0 and sin(hi - q) > 0 (either one for an arc longer than pi), written with the
  arm's coordinates.
- **length** (RP, UPS): q = |w|, B_ii = -2 q: one working mode, reach lo^2 < |w|^2 < hi^2.
- **slider** (PR, PUS): with t = w . axis and h^2 = |w|^2 - t^2 the squared distance of C from
  the rail, S = sqrt(d^2 - h^2) and q = t + s S, B_ii = 2 s S; reach d^2 - h^2 > 0 and the
  slider's limits lo < q < hi (sliders are always limited).

Parameters (lengths, points, axes) are the leg's constants; expressions of them alone are
computed once here and are part of the model (docs/design.md, section 7).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from moveplan.core import arith
from moveplan.robots.base import Body

__all__ = ["LEG_KINDS", "Leg", "LegSolution", "PR", "PUS", "RP", "RR", "RUS", "UPS"]

_TWO_PI = 2.0 * math.pi


@dataclass
class LegSolution:
    """One leg's inverse kinematics at a batch of poses, in one working-mode sign.

    Every entry is a value of the arithmetic protocol, of the kind the poses came in.

    Attributes
    ----------
    reach:
        Functions that are all > 0 exactly where the leg reaches C (sliders and length legs:
        within their limits too).
    limits:
        Functions > 0 strictly inside a revolute joint's limits (none when unlimited).
    serial:
        A function of the sign of s B_ii: > 0 away from the leg's serial singularities.
    moving:
        B - base as d coordinates, or None when the actuated joint's point does not move.
    form:
        Planar legs, for the point platform's det A: (P, M, D, axis) with C - B =
        (P e + M e^perp) / D, where e is w = C - base (``axis`` None) or the constant unit
        ``axis``.
    angle:
        Revolute legs: (l cos q, l sin q), whose atan2 is q (floats only).
    joint:
        Length and slider legs: q itself.
    """

    reach: tuple
    limits: tuple
    serial: object
    moving: tuple | None
    form: tuple | None = None
    angle: tuple | None = None
    joint: object = None

    def q(self) -> np.ndarray:
        """The joint value q on floats."""
        if self.angle is not None:
            if type(self.angle[0]) is float:
                return math.atan2(self.angle[1], self.angle[0])
            return np.arctan2(self.angle[1], self.angle[0])
        return self.joint if type(self.joint) is float else np.asarray(self.joint, dtype=float)


def _dot(a, b):
    """a . b of coordinate tuples, skipping the exact zeros of constant vectors."""
    out = None
    for x, y in zip(a, b):
        if (type(y) is float and y == 0.0) or (type(x) is float and x == 0.0):
            continue
        term = x * y if type(y) is not float or y != 1.0 else x
        out = term if out is None else out + term
    return 0.0 if out is None else out


def _norm2(w):
    out = arith.sqr(w[0])
    for c in w[1:]:
        out = out + arith.sqr(c)
    return out


def _scaled(value, vector) -> tuple:
    """value * vector for a constant vector (exact zeros stay 0.0)."""
    return tuple(0.0 if c == 0.0 else value if c == 1.0 else value * c for c in vector)


def _square(x):
    """x^2 of a float (x * x, as the model always computed it) or of an interval (tight)."""
    return x * x if type(x) is float else arith.sqr(x)


def _trig_range(alpha: float, beta: float, low: float, high: float) -> tuple[float, float]:
    """Range of alpha cos q + beta sin q over q in [low, high] (radians)."""
    points = [low, high]
    if alpha or beta:
        phase = math.atan2(beta, alpha)  # the extremes sit at phase + k pi
        k = math.ceil((low - phase) / math.pi)
        while phase + k * math.pi < high:
            points.append(phase + k * math.pi)
            k += 1
    values = [alpha * math.cos(p) + beta * math.sin(p) for p in points]
    return min(values), max(values)


class Leg(ABC):
    """One leg of a fully-parallel robot: its actuated joint, its links, its limits.

    Subclasses fix the kind; instances hold the leg's constants. ``dim`` is 2 (planar legs)
    or 3 (spatial legs).
    """

    kind: ClassVar[str] = ""
    dim: ClassVar[int] = 2
    #: the actuated joint is an angle (revolute) rather than a length
    revolute: ClassVar[bool] = False
    #: the working-mode signs the leg admits
    signs: ClassVar[tuple[int, ...]] = (1, -1)
    #: link names, in the order of :meth:`links`
    link_names: ClassVar[tuple[str, ...]] = ()
    #: the actuated joint's point B does not move (length legs: the leg's length is q)
    fixed_point: ClassVar[bool] = False

    def __init__(self, base, limits=None, radius=0.0, cones=None) -> None:
        self.base = tuple(float(c) for c in base)
        #: (base, platform) largest angles (radians) between the leg's last link and the
        #: joint's normal (the base's +z, the platform's +z), or None where unlimited
        self.cones = tuple(cones) if cones is not None else (None, None)
        self._cone_cos = tuple(None if c is None else math.cos(c) for c in self.cones)
        self.limits = None if limits is None else (float(limits[0]), float(limits[1]))
        if isinstance(radius, dict):
            self.radii = {name: float(radius.get(name, 0.0)) for name in self.link_names}
        else:
            self.radii = {name: float(radius) for name in self.link_names}

    # ------------------------------------------------------------------------------- joints
    @property
    def periodic(self) -> bool:
        """The joint is an unlimited angle (periodic with period 2 pi)."""
        return self.revolute and self.limits is None

    @property
    def joint_range(self) -> tuple[float, float]:
        """The joint's box: its limits, or one period for an unlimited angle."""
        if self.limits is None:
            return (-math.pi, math.pi)
        return self.limits

    def _derive(self) -> None:
        """Recompute the constants :meth:`solve` derives from the leg's lengths (part of the
        model; none by default). Written over :mod:`moveplan.core.arith`, so that the interval
        robot of a box of designs (:mod:`moveplan.robots.interval`) derives them from interval
        lengths the same way."""
        return

    # --------------------------------------------------------------------- float kinematics
    @abstractmethod
    def point(self, q: np.ndarray) -> np.ndarray:
        """B(q): (N, dim)."""

    @abstractmethod
    def point_rate(self, q: np.ndarray) -> np.ndarray:
        """dB/dq: (N, dim)."""

    @abstractmethod
    def length(self, q: np.ndarray) -> np.ndarray:
        """d(q): (N,)."""

    def length_rate(self, q: np.ndarray) -> np.ndarray:
        """dd/dq: (N,) (zero for a constant length)."""
        return np.zeros_like(np.asarray(q, dtype=float))

    # ------------------------------------------------------------- protocol inverse kinematics
    @abstractmethod
    def solve(self, w: tuple, sign) -> LegSolution:
        """The leg's inverse kinematics for w = C - base (dim coordinates of the protocol) in
        working-mode sign ``sign`` (a constant or an array of +-1)."""

    # ---------------------------------------------------------------------------- geometry
    @abstractmethod
    def reach_box(self) -> np.ndarray:
        """(dim, 2) box holding every platform point C the leg can reach."""

    def links(self, index: int, B: tuple, C: tuple, platform_joint: str) -> list[Body]:
        """The leg's moving links at B (the actuated joint's point) and C, named
        ``leg{index}.<link>`` (``leg{index}`` for a one-link leg)."""
        base = self.base
        a, b = f"A{index}", f"B{index}"
        out = []
        if len(self.link_names) == 1:
            name = self.link_names[0]
            out.append(Body(f"leg{index}", "segment", (base, C), self.radii[name],
                            frozenset({a, platform_joint})))
            return out
        first, second = self.link_names
        if self.moves_base:  # a slider: its carriage rides the rail, the rod follows
            out.append(Body(f"leg{index}.{second}", "segment", (B, C), self.radii[second],
                            frozenset({b, platform_joint})))
            return out
        out.append(Body(f"leg{index}.{first}", "segment", (base, B), self.radii[first],
                        frozenset({a, b})))
        out.append(Body(f"leg{index}.{second}", "segment", (B, C), self.radii[second],
                        frozenset({b, platform_joint})))
        return out

    #: the actuated joint translates (a slider): its rail is a fixed body
    moves_base: ClassVar[bool] = False

    def fixed_links(self, index: int) -> list[Body]:
        """Fixed bodies of the leg (a slider's rail), named ``leg{index}.rail``."""
        return []

    # -------------------------------------------------------------------------------- files
    @abstractmethod
    def to_json(self) -> dict:
        """The leg's entry in a robot description."""

    def cone_terms(self, link: tuple, platform_normal: tuple) -> tuple:
        """One function per limited cone, > 0 strictly inside it: link . n - cos(cone) |link|,
        for the last link (C - B) at the base (n = +z) and at the platform (n = its +z)."""
        out = []
        base_cos, platform_cos = self._cone_cos
        if base_cos is None and platform_cos is None:
            return ()
        length = arith.sqrt(_norm2(link))
        if base_cos is not None:
            out.append(link[2] - base_cos * length)
        if platform_cos is not None:
            out.append(_dot(link, platform_normal) - platform_cos * length)
        return tuple(out)

    def _common_json(self) -> dict:
        data: dict = {"kind": self.kind, "base": list(self.base)}
        if self.limits is not None:
            data["limits"] = list(self.limits)
        if self.cones != (None, None):
            degrees = [None if c is None else math.degrees(c) for c in self.cones]
            data["cone_deg"] = (degrees[0] if degrees[0] == degrees[1] else
                                {k: v for k, v in zip(("base", "platform"), degrees)
                                 if v is not None})
        radii = set(self.radii.values())
        if len(radii) == 1:
            (radius,) = radii
            if radius:
                data["radius"] = radius
        else:
            data["radius"] = dict(self.radii)
        return data


# ------------------------------------------------------------------------------ revolute legs
class _Revolute(Leg):
    """A revolute actuated joint moving an arm of length l in a plane, then a link of length d
    to the platform point."""

    revolute = True
    link_names = ("proximal", "distal")

    def __init__(self, base, arm: float, link: float, limits=None, radius=0.0,
                 cones=None) -> None:
        super().__init__(base, limits, radius, cones)
        if self.limits is not None and self.limits[1] - self.limits[0] >= _TWO_PI:
            self.limits = None  # one whole turn: no limit at all
        self.arm, self.link = float(arm), float(link)
        self._derive()
        # constants (part of the model): the limit's cos and sin
        if self.limits is not None:
            low, high = self.limits
            self._limit = (math.cos(low), math.sin(low), math.cos(high), math.sin(high),
                           high - low <= math.pi)

    def _derive(self) -> None:
        """l^2 - d^2 (see :meth:`Leg._derive`)."""
        self._k0 = _square(self.arm) - _square(self.link)

    #: the arm's plane: (e1, e2) with q measured from e1 towards e2
    def frame(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        raise NotImplementedError

    def point(self, q):
        q = np.asarray(q, dtype=float)
        e1, e2 = (np.asarray(e) for e in self.frame())
        return (np.asarray(self.base) + self.arm * (np.cos(q)[:, None] * e1
                                                    + np.sin(q)[:, None] * e2))

    def point_rate(self, q):
        q = np.asarray(q, dtype=float)
        e1, e2 = (np.asarray(e) for e in self.frame())
        return self.arm * (-np.sin(q)[:, None] * e1 + np.cos(q)[:, None] * e2)

    def length(self, q):
        return np.full(np.shape(q), self.link)

    def _limits(self, lcos, lsin) -> tuple:
        if self.limits is None:
            return ()
        c_lo, s_lo, c_hi, s_hi, short = self._limit
        after_low = c_lo * lsin - s_lo * lcos  # l sin(q - lo)
        before_high = s_hi * lcos - c_hi * lsin  # l sin(hi - q)
        return ((arith.minimum if short else arith.maximum)(after_low, before_high),)

    def _arm(self, u, v, r2, k, S, sign):
        twice = 2.0 * r2
        lcos = (k * u - sign * (S * v)) / twice
        lsin = (k * v + sign * (S * u)) / twice
        return lcos, lsin

    def reach_box(self) -> np.ndarray:
        e1, e2 = self.frame()
        low, high = self.joint_range
        box = np.empty((len(self.base), 2))
        for k, origin in enumerate(self.base):
            lo, hi = _trig_range(self.arm * e1[k], self.arm * e2[k], low, high)
            box[k] = (origin + lo - self.link, origin + hi + self.link)
        return box


class RR(_Revolute):
    """Planar RR leg: an actuated revolute joint at ``base`` (q: the proximal link's angle from
    +x), a ``proximal`` link, a passive revolute joint, a ``distal`` link to the platform."""

    kind = "RR"
    dim = 2

    def __init__(self, base, proximal: float, distal: float, limits=None, radius=0.0) -> None:
        super().__init__(base, proximal, distal, limits, radius)

    def _derive(self) -> None:
        """l^2 - d^2, (l - d)^2 and (l + d)^2."""
        super()._derive()
        l, d = self.arm, self.link
        self._inner0 = _square(l - d)
        self._outer0 = _square(l + d)

    @property
    def proximal(self) -> float:
        return self.arm

    @property
    def distal(self) -> float:
        return self.link

    def frame(self):
        return (1.0, 0.0), (0.0, 1.0)

    def solve(self, w, sign) -> LegSolution:
        u, v = w
        r2 = arith.sqr(u) + arith.sqr(v)
        inner = r2 - self._inner0
        outer = self._outer0 - r2
        S = arith.sqrt(inner * outer)
        k = r2 + self._k0
        lcos, lsin = self._arm(u, v, r2, k, S, sign)
        # C - B = ((r^2 - l^2 + d^2) w - s S w^perp) / (2 r^2)
        form = (r2 - self._k0, -(sign * S), 2.0 * r2, None)
        # s B_ii = S >= 0 has the sign of S^2 = inner * outer, which has no unbounded slope
        return LegSolution(reach=(inner, outer), limits=self._limits(lcos, lsin),
                           serial=inner * outer, moving=(lcos, lsin), form=form,
                           angle=(lcos, lsin))

    def to_json(self) -> dict:
        data = self._common_json()
        data.update(proximal=self.arm, distal=self.link)
        return data


class RUS(_Revolute):
    """Spatial RUS leg: an actuated revolute joint at ``base`` about the unit ``axis``, an
    ``arm`` whose direction at q = 0 is the unit ``zero`` (perpendicular to the axis, turning
    right-handed about it), a universal joint, a ``rod`` to the platform's spherical joint."""

    kind = "RUS"
    dim = 3
    link_names = ("arm", "forearm")

    def __init__(self, base, axis, zero, arm: float, rod: float, limits=None,
                 radius=0.0, cones=None) -> None:
        super().__init__(base, arm, rod, limits, radius, cones)
        self.axis = tuple(float(c) for c in axis)
        self.zero = tuple(float(c) for c in zero)
        a, z = self.axis, self.zero
        self._side = (a[1] * z[2] - a[2] * z[1], a[2] * z[0] - a[0] * z[2],
                      a[0] * z[1] - a[1] * z[0])  # axis x zero

    def _derive(self) -> None:
        """l^2 - d^2 and 4 l^2."""
        super()._derive()
        self._four_l2 = 4.0 * _square(self.arm)

    @property
    def rod(self) -> float:
        return self.link

    def frame(self):
        return self.zero, self._side

    def solve(self, w, sign) -> LegSolution:
        u = _dot(w, self.zero)
        v = _dot(w, self._side)
        r2 = arith.sqr(u) + arith.sqr(v)
        k = _norm2(w) + self._k0
        delta = self._four_l2 * r2 - arith.sqr(k)
        S = arith.sqrt(delta)
        lcos, lsin = self._arm(u, v, r2, k, S, sign)
        moving = tuple(_plus(_times(lcos, z), _times(lsin, e)) for z, e in
                       zip(self.zero, self._side))
        return LegSolution(reach=(delta,), limits=self._limits(lcos, lsin), serial=delta,
                           moving=moving, angle=(lcos, lsin))

    def to_json(self) -> dict:
        data = self._common_json()
        data.update(axis=list(self.axis), zero=list(self.zero), arm=self.arm, rod=self.link)
        return data


def _times(value, constant: float):
    if constant == 0.0:
        return 0.0
    return value if constant == 1.0 else value * constant


def _plus(a, b):
    if type(a) is float and a == 0.0:
        return b
    if type(b) is float and b == 0.0:
        return a
    return a + b


# -------------------------------------------------------------------------------- length legs
class _Length(Leg):
    """The actuated joint is the leg's length, from a fixed ``base`` to the platform point."""

    signs = (-1,)
    link_names = ("leg",)
    fixed_point = True

    def __init__(self, base, limits, radius=0.0, cones=None) -> None:
        super().__init__(base, limits, radius, cones)
        low, high = self.limits
        self._low2, self._high2 = low * low, high * high

    def point(self, q):
        return np.broadcast_to(np.asarray(self.base), (np.size(q), self.dim)).copy()

    def point_rate(self, q):
        return np.zeros((np.size(q), self.dim))

    def length(self, q):
        return np.asarray(q, dtype=float)

    def length_rate(self, q):
        return np.ones_like(np.asarray(q, dtype=float))

    def solve(self, w, sign) -> LegSolution:
        r2 = _norm2(w)
        # s B_ii = 2 q > 0: of the sign of q^2
        return LegSolution(reach=(r2 - self._low2, self._high2 - r2), limits=(), serial=r2,
                           moving=None, form=(1.0, 0.0, 1.0, None), joint=arith.sqrt(r2))

    def reach_box(self) -> np.ndarray:
        high = self.limits[1]
        return np.array([[c - high, c + high] for c in self.base])

    def to_json(self) -> dict:
        return self._common_json()


class RP(_Length):
    """Planar RP leg: a passive revolute joint at ``base``, an actuated prismatic joint (q: the
    leg's length, within ``limits``), a passive revolute joint at the platform."""

    kind = "RP"
    dim = 2


class UPS(_Length):
    """Spatial UPS leg: a universal joint at ``base``, an actuated prismatic joint (q: the
    leg's length, within ``limits``), a spherical joint at the platform (the Gough-Stewart
    leg)."""

    kind = "UPS"
    dim = 3


# -------------------------------------------------------------------------------- slider legs
class _Slider(Leg):
    """An actuated slider from ``base`` along the unit ``axis`` (q: its position, within
    ``limits``), then a link of constant length to the platform point."""

    moves_base = True

    def __init__(self, base, axis, link: float, limits, radius=0.0, cones=None) -> None:
        super().__init__(base, limits, radius, cones)
        self.axis = tuple(float(c) for c in axis)
        self.link = float(link)
        self._derive()

    def _derive(self) -> None:
        """d^2 (see :meth:`Leg._derive`)."""
        self._d2 = _square(self.link)

    def point(self, q):
        q = np.asarray(q, dtype=float)
        return np.asarray(self.base) + q[:, None] * np.asarray(self.axis)

    def point_rate(self, q):
        return np.broadcast_to(np.asarray(self.axis), (np.size(q), self.dim)).copy()

    def length(self, q):
        return np.full(np.shape(q), self.link)

    def _offset2(self, w, t):
        """h^2: the squared distance of C from the rail's line."""
        raise NotImplementedError

    def solve(self, w, sign) -> LegSolution:
        t = _dot(w, self.axis)
        h2 = self._offset2(w, t)
        S2 = self._d2 - h2
        S = arith.sqrt(S2)
        q = t + sign * S
        low, high = self.limits
        moving = tuple(_times(q, a) for a in self.axis)
        form = None
        if self.dim == 2:  # C - B = h axis^perp - s S axis
            form = (-(sign * S), self._normal_offset(w), 1.0, self.axis)
        return LegSolution(reach=(S2, q - low, high - q), limits=(), serial=S2,
                           moving=moving, form=form, joint=q)

    def _normal_offset(self, w):
        ax, ay = self.axis
        return _plus(_times(w[0], -ay), _times(w[1], ax))  # w . axis^perp

    def reach_box(self) -> np.ndarray:
        low, high = self.limits
        ends = np.array([np.asarray(self.base) + low * np.asarray(self.axis),
                         np.asarray(self.base) + high * np.asarray(self.axis)])
        return np.stack([ends.min(axis=0) - self.link, ends.max(axis=0) + self.link], axis=1)

    def fixed_links(self, index: int) -> list[Body]:
        # (the base may be an interval: moveplan.robots.interval)
        ends = tuple(tuple(b + t * a for b, a in zip(self.base, self.axis)) for t in self.limits)
        return [Body(f"leg{index}.rail", "segment", ends, 0.0, frozenset({f"B{index}"}),
                     fixed=True)]

    def to_json(self) -> dict:
        data = self._common_json()
        data.update(axis=list(self.axis), **{self._link_key: self.link})
        return data

    _link_key: ClassVar[str] = "distal"


class PR(_Slider):
    """Planar PR leg: an actuated slider from ``base`` along the unit ``axis`` (q: the slider's
    coordinate, within ``limits``), a passive revolute joint, a ``distal`` link to the
    platform's revolute joint."""

    kind = "PR"
    dim = 2
    link_names = ("rail", "distal")
    _link_key = "distal"

    def __init__(self, base, axis, distal: float, limits, radius=0.0) -> None:
        super().__init__(base, axis, distal, limits, radius)

    @property
    def distal(self) -> float:
        return self.link

    def _offset2(self, w, t):
        return arith.sqr(self._normal_offset(w))


class PUS(_Slider):
    """Spatial PUS leg: an actuated slider from ``base`` along the unit ``axis`` (q: the
    slider's coordinate, within ``limits``), a universal joint, a ``rod`` to the platform's
    spherical joint (the linear Delta, the Hexaglide)."""

    kind = "PUS"
    dim = 3
    link_names = ("rail", "rod")
    _link_key = "rod"

    def __init__(self, base, axis, rod: float, limits, radius=0.0, cones=None) -> None:
        super().__init__(base, axis, rod, limits, radius, cones)

    @property
    def rod(self) -> float:
        return self.link

    def _offset2(self, w, t):
        a = self.axis
        cross = (_plus(_times(w[1], a[2]), _times(w[2], -a[1])),
                 _plus(_times(w[2], a[0]), _times(w[0], -a[2])),
                 _plus(_times(w[0], a[1]), _times(w[1], -a[0])))
        return _norm2(tuple(c for c in cross if not (type(c) is float and c == 0.0)) or (0.0,))


#: the leg kinds by name
LEG_KINDS: dict[str, type[Leg]] = {cls.kind: cls for cls in (RR, RP, PR, RUS, PUS, UPS)}
