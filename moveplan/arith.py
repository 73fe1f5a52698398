"""A small arithmetic protocol: one formula, evaluated on floats, on intervals, or on both with
derivatives.

A robot's kinematics is written once, as functions of coordinate arrays built only from the
operators ``+ - * /`` and the functions of this module (:func:`sqr`, :func:`sqrt`, :func:`cos`,
:func:`sin`, :func:`minimum`, :func:`maximum`). Called with float64 arrays it is the exact
(floating-point) evaluation; called with :class:`Interval` arrays it returns guaranteed
enclosures; called with :class:`Dual` values it also encloses the gradient. The same code serves
the three, so the predicate and its proof cannot drift apart.

Intervals are those of ``crival`` (imported as ``ival``): IEEE 1788.1 intervals over numpy arrays,
each operation correctly rounded outward (CORE-MATH), so rounding never flips a sign. The empty
interval is [nan, nan]; a function evaluated on a box that leaves its domain is enclosed on the
part of the box where it is defined (``sqrt`` of [-1, 4] is [0, 2]), which is what a chart needs:
its other conditions exclude the rest. Why crival and not another package is measured in
``benchmarks/intervals.py`` and recorded in docs/design.md.
"""

from __future__ import annotations

from dataclasses import dataclass

import ival
import numpy as np

__all__ = [
    "Dual", "Interval", "box", "cos", "hull", "is_interval", "lower", "maximum", "minimum",
    "point", "sign3", "sin", "sqr", "sqrt", "take", "take_points", "upper", "where_known",
    "NEGATIVE", "POSITIVE", "UNKNOWN",
]

Interval = ival.Interval

#: three-valued signs: proven > 0, proven <= 0, not proven either way
POSITIVE, NEGATIVE, UNKNOWN = 1, -1, 0


def is_interval(x) -> bool:
    return isinstance(x, Interval)


def box(lower, upper) -> tuple[Interval, ...]:
    """Coordinate intervals of boxes with (N, n) ``lower`` and ``upper`` corners: n intervals of
    shape (N,)."""
    lo = np.asarray(lower, dtype=np.float64)
    hi = np.asarray(upper, dtype=np.float64)
    return tuple(Interval(np.ascontiguousarray(lo[:, k]), np.ascontiguousarray(hi[:, k]))
                 for k in range(lo.shape[1]))


def point(X) -> tuple[Interval, ...]:
    """Zero-width boxes at the (N, n) points ``X`` (a point is a box too)."""
    return box(X, X)


def lower(x) -> np.ndarray:
    """Lower end of an interval (the value itself for a float array)."""
    if isinstance(x, Dual):
        x = x.value
    return x.lo if is_interval(x) else np.asarray(x, dtype=float)


def upper(x) -> np.ndarray:
    """Upper end of an interval (the value itself for a float array)."""
    if isinstance(x, Dual):
        x = x.value
    return x.hi if is_interval(x) else np.asarray(x, dtype=float)


def sign3(x) -> np.ndarray:
    """int8 array: POSITIVE where x > 0 is proven, NEGATIVE where x <= 0 is proven, else UNKNOWN.

    For a float array every entry is decided (NaN, an undefined value, counts as NEGATIVE: the
    condition x > 0 does not hold)."""
    if isinstance(x, Dual):
        x = x.value
    if not is_interval(x):
        x = np.asarray(x, dtype=float)
        return np.where(x > 0, POSITIVE, NEGATIVE).astype(np.int8)
    lo, hi = np.asarray(x.lo), np.asarray(x.hi)
    out = np.full(np.shape(lo), UNKNOWN, dtype=np.int8)
    out[lo > 0] = POSITIVE
    out[hi <= 0] = NEGATIVE  # empty intervals (nan) stay UNKNOWN
    return out


def hull(a, b):
    """The smallest interval holding both ``a`` and ``b`` (floats: elementwise min / max)."""
    if is_interval(a) or is_interval(b):
        a, b = _as_interval(a), _as_interval(b)
        return Interval(np.fmin(a.lo, b.lo), np.fmax(a.hi, b.hi))
    return Interval(np.minimum(a, b), np.maximum(a, b))


def _as_interval(x) -> Interval:
    if is_interval(x):
        return x
    x = np.asarray(x, dtype=np.float64)
    return Interval(x, x)


# ----------------------------------------------------------------------------------- functions
def sqr(x):
    """x squared (tight on intervals: [-1, 2] -> [0, 4], not [-2, 4])."""
    if isinstance(x, Dual):
        return x._square()
    if is_interval(x):
        return ival.sqr(x)
    return x * x


def sqrt(x):
    """Square root; on intervals, over the part of x that is >= 0."""
    if isinstance(x, Dual):
        return x._sqrt()
    if is_interval(x):
        return ival.sqrt(x)
    with np.errstate(invalid="ignore"):
        return np.sqrt(x)


def cos(x):
    if isinstance(x, Dual):
        return x._trig(cos, lambda v: -sin(v))
    return ival.cos(x) if is_interval(x) else np.cos(x)


def sin(x):
    if isinstance(x, Dual):
        return x._trig(sin, cos)
    return ival.sin(x) if is_interval(x) else np.sin(x)


def minimum(a, *rest):
    """Elementwise minimum of one or more values."""
    out = a
    for b in rest:
        out = _min2(out, b)
    return out


def maximum(a, *rest):
    """Elementwise maximum of one or more values."""
    out = a
    for b in rest:
        out = _max2(out, b)
    return out


def _min2(a, b):
    if isinstance(a, Dual) or isinstance(b, Dual):
        return Dual._extreme(a, b, smaller=True)
    if is_interval(a) or is_interval(b):
        return ival.min(_as_interval(a), _as_interval(b))
    return np.minimum(a, b)


def _max2(a, b):
    if isinstance(a, Dual) or isinstance(b, Dual):
        return Dual._extreme(a, b, smaller=False)
    if is_interval(a) or is_interval(b):
        return ival.max(_as_interval(a), _as_interval(b))
    return np.maximum(a, b)


def take(x, rows):
    """Rows ``rows`` (an index array) of a protocol value; constants (Python floats) pass."""
    if isinstance(x, Dual):
        return Dual(take(x.value, rows), tuple(take(g, rows) for g in x.grad))
    if is_interval(x):
        lo, hi = np.asarray(x.lo), np.asarray(x.hi)
        if lo.ndim == 0:
            return x
        return Interval(lo[rows], hi[rows])
    if np.ndim(x) == 0:
        return x
    return np.asarray(x)[rows]


def take_points(points, rows):
    """:func:`take` over a nested tuple of coordinates (a body's vertices)."""
    if isinstance(points, tuple):
        return tuple(take_points(p, rows) for p in points)
    return take(points, rows)


def where_known(condition: np.ndarray, a, b):
    """``a`` where ``condition`` (a bool array) holds, else ``b``: for float arrays only.

    Interval code never branches on values; this exists for the float-only helpers (joint
    angles for output) that sit beside the protocol functions."""
    return np.where(condition, a, b)


# -------------------------------------------------------------------------------- dual numbers
@dataclass(frozen=True, eq=False)
class Dual:
    """A value with its gradient with respect to the n box coordinates: forward-mode automatic
    differentiation over intervals (or floats).

    ``value`` is an interval (or float) array; ``grad`` a tuple of n arrays of the same kind. On
    a box, ``grad`` encloses the gradient at every point of the box, which proves monotonicity.
    Where a function is not differentiable (min, max of two branches that the box does not
    separate), the gradient is the hull of the branches' gradients: a direction along which
    every branch increases is one along which the min or max increases too.
    """

    value: object
    grad: tuple
    __array_ufunc__ = None  # ndarray (op) Dual defers to Dual's reflected operator

    @classmethod
    def variables(cls, coordinates) -> tuple[Dual, ...]:
        """The box coordinates as dual numbers with unit gradients."""
        coordinates = tuple(coordinates)
        n = len(coordinates)
        out = []
        for k, c in enumerate(coordinates):
            out.append(cls(c, tuple(1.0 if j == k else 0.0 for j in range(n))))
        return tuple(out)

    # arithmetic -----------------------------------------------------------------------------
    def _lift(self, other) -> Dual:
        if isinstance(other, Dual):
            return other
        return Dual(other, tuple(0.0 for _ in self.grad))

    def __add__(self, other):
        o = self._lift(other)
        return Dual(self.value + o.value, tuple(a + b for a, b in zip(self.grad, o.grad)))

    __radd__ = __add__

    def __neg__(self):
        return Dual(-self.value, tuple(-g for g in self.grad))

    def __sub__(self, other):
        return self + (-self._lift(other))

    def __rsub__(self, other):
        return self._lift(other) - self

    def __mul__(self, other):
        o = self._lift(other)
        grad = tuple(_mul(ga, o.value) + _mul(self.value, gb) for ga, gb in zip(self.grad,
                                                                               o.grad))
        return Dual(self.value * o.value, grad)

    __rmul__ = __mul__

    def __truediv__(self, other):
        o = self._lift(other)
        value = self.value / o.value
        grad = tuple((ga - _mul(value, gb)) / o.value for ga, gb in zip(self.grad, o.grad))
        return Dual(value, grad)

    def __rtruediv__(self, other):
        return self._lift(other) / self

    def _square(self):
        return Dual(sqr(self.value), tuple(2.0 * _mul(self.value, g) for g in self.grad))

    def _sqrt(self):
        value = sqrt(self.value)
        return Dual(value, tuple(g / (2.0 * value) for g in self.grad))

    def _trig(self, f, derivative):
        slope = derivative(self.value)
        return Dual(f(self.value), tuple(_mul(slope, g) for g in self.grad))

    @staticmethod
    def _extreme(a, b, smaller: bool):
        base = a if isinstance(a, Dual) else b
        a, b = base._lift(a), base._lift(b)
        value = _min2(a.value, b.value) if smaller else _max2(a.value, b.value)
        # which branch is proven to be the extreme one, entry by entry
        if smaller:
            a_wins = upper(a.value) < lower(b.value)
            b_wins = upper(b.value) < lower(a.value)
        else:
            a_wins = lower(a.value) > upper(b.value)
            b_wins = lower(b.value) > upper(a.value)
        grad = tuple(_select(a_wins, b_wins, ga, gb) for ga, gb in zip(a.grad, b.grad))
        return Dual(value, grad)


def _mul(a, b):
    # 0.0 * anything is kept cheap: constant operands have float zero gradients
    if type(a) is float and a == 0.0 or type(b) is float and b == 0.0:
        return 0.0
    return a * b


def _select(a_wins, b_wins, ga, gb):
    """ga where branch a is proven extreme, gb where b is, their hull elsewhere."""
    if not (is_interval(ga) or is_interval(gb)):
        ga = np.asarray(ga, dtype=float)
        gb = np.asarray(gb, dtype=float)
        both = hull(ga, gb)
        lo = np.where(a_wins, ga, np.where(b_wins, gb, both.lo))
        hi = np.where(a_wins, ga, np.where(b_wins, gb, both.hi))
        return Interval(lo, hi) if not np.array_equal(lo, hi) else lo
    both = hull(ga, gb)
    ga, gb = _as_interval(ga), _as_interval(gb)
    lo = np.where(a_wins, ga.lo, np.where(b_wins, gb.lo, both.lo))
    hi = np.where(a_wins, ga.hi, np.where(b_wins, gb.hi, both.hi))
    return Interval(np.ascontiguousarray(lo, dtype=float), np.ascontiguousarray(hi, dtype=float))
