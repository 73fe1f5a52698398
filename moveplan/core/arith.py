"""A small arithmetic protocol: one formula, evaluated on floats, on intervals, or on both with
derivatives.

A robot's kinematics is written once, as functions of coordinate arrays built only from the
operators ``+ - * /`` and the functions of this module (:func:`sqr`, :func:`sqrt`, :func:`cos`,
:func:`sin`, :func:`minimum`, :func:`maximum`). Called with float64 arrays it is the exact
(floating-point) evaluation; called with :class:`Interval` arrays it returns guaranteed
enclosures; called with :class:`Dual` values it also encloses the gradient. The same code serves
the three, so the predicate and its proof cannot drift apart.

Object arrays of mpmath numbers work too (high-precision references for the tests).

Intervals are those of ``crival`` (imported as ``ival``): IEEE 1788.1 intervals over numpy arrays,
each operation correctly rounded outward (CORE-MATH), so rounding never flips a sign. The empty
interval is [nan, nan]; a function evaluated on a box that leaves its domain is enclosed on the
part of the box where it is defined (``sqrt`` of [-1, 4] is [0, 2]), which is what a chart needs:
its other conditions exclude the rest. Why crival and not another package is measured in
``benchmarks/intervals.py`` and recorded in docs/design.md.
"""

from __future__ import annotations

import math

import ival
import numpy as np

__all__ = [
    "Constant", "Dual", "Interval", "box", "constant", "cos", "hull", "is_interval", "lower",
    "maximum", "minimum",
    "concat", "lift", "point", "sign3", "sin", "sqr", "sqrt", "take", "take_points", "upper",
    "where_known",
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


class Constant(Interval):
    """An interval constant of a model (a design parameter known to a range: the interval
    robot of a box of designs, :mod:`moveplan.robots.interval`): an interval, except that with
    a centred form (:class:`Dual`) on the other side it defers to the centred form's operator
    (``constant - dual``), and that what it computes, with constants and floats or through
    this module's functions, stays a constant."""

    @staticmethod
    def of(value) -> Constant:
        out = Constant.__new__(Constant)
        out.lo, out.hi = value.lo, value.hi
        return out

    def _apply(self, name: str, other):
        if isinstance(other, Dual):
            return NotImplemented
        result = getattr(Interval, name)(self, other)
        if result is NotImplemented or (is_interval(other) and not isinstance(other, Constant)):
            return result
        return Constant.of(result)

    def __add__(self, other):
        return self._apply("__add__", other)

    def __radd__(self, other):
        return self._apply("__radd__", other)

    def __sub__(self, other):
        return self._apply("__sub__", other)

    def __rsub__(self, other):
        return self._apply("__rsub__", other)

    def __mul__(self, other):
        return self._apply("__mul__", other)

    def __rmul__(self, other):
        return self._apply("__rmul__", other)

    def __truediv__(self, other):
        return self._apply("__truediv__", other)

    def __rtruediv__(self, other):
        return self._apply("__rtruediv__", other)

    def __neg__(self):
        return Constant.of(Interval.__neg__(self))


def constant(low: float, high: float) -> Constant:
    """The interval constant [low, high] (see :class:`Constant`)."""
    return Constant.of(Interval(low, high))


def _kept(result, *operands):
    """``result`` as a :class:`Constant` when every interval among ``operands`` is one."""
    intervals = [x for x in operands if is_interval(x)]
    if intervals and all(isinstance(x, Constant) for x in intervals):
        return Constant.of(result)
    return result


def _as_interval(x) -> Interval:
    if is_interval(x):
        return x
    x = np.asarray(x, dtype=np.float64)
    return Interval(x, x)


# ----------------------------------------------------------------------------------- functions
def _is_object(x) -> bool:
    """An object array (e.g. of mpmath numbers, a high-precision reference in the tests)."""
    return isinstance(x, np.ndarray) and x.dtype == object


def _object_apply(name: str, x):
    import mpmath

    function = getattr(mpmath, name)

    def real(v):
        if name == "sqrt" and v < 0:
            raise ValueError("sqrt of a negative number: the formula is undefined here")
        return function(v)

    return np.frompyfunc(real, 1, 1)(x)


def sqr(x):
    """x squared (tight on intervals: [-1, 2] -> [0, 4], not [-2, 4])."""
    if isinstance(x, Dual):
        return x._square()
    if is_interval(x):
        return _kept(ival.sqr(x), x)
    return x * x


def sqrt(x):
    """Square root; on intervals, over the part of x that is >= 0; on a Python float, as
    :func:`math.sqrt` (ValueError below 0)."""
    if type(x) is float:  # one scalar (OMPL's callbacks): math raises ValueError below 0
        return math.sqrt(x)
    if isinstance(x, Dual):
        return x._sqrt()
    if is_interval(x):
        return _kept(ival.sqrt(x), x)
    if _is_object(x):
        return _object_apply("sqrt", x)
    with np.errstate(invalid="ignore"):
        return np.sqrt(x)


def cos(x):
    if type(x) is float:
        return math.cos(x)
    if isinstance(x, Dual):
        return x._trig(cos, lambda v: -sin(v))
    if _is_object(x):
        return _object_apply("cos", x)
    if is_interval(x):
        return _kept(ival.cos(x), x)
    return np.cos(x)


def sin(x):
    if type(x) is float:
        return math.sin(x)
    if isinstance(x, Dual):
        return x._trig(sin, cos)
    if _is_object(x):
        return _object_apply("sin", x)
    if is_interval(x):
        return _kept(ival.sin(x), x)
    return np.sin(x)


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


def _extreme2(a, b, smaller: bool):
    """min(a, b) (``smaller``) or max(a, b) of two protocol values."""
    if isinstance(a, Dual) or isinstance(b, Dual):
        return Dual._extreme(a, b, smaller=smaller)
    if is_interval(a) or is_interval(b):
        x, y = _as_interval(a), _as_interval(b)
        if np.ndim(x.lo) == 0 and np.ndim(y.lo) == 0:  # two single intervals
            return _kept((ival.min if smaller else ival.max)(x, y), a, b)
        # min and max of intervals are those of their ends, exact: on the ends as numpy does
        # them (a NaN end, the empty interval, gives the empty interval as 1788 wants), several
        # times cheaper than crival's checked call
        pick = np.minimum if smaller else np.maximum
        return _kept(_checked_ends(pick(x.lo, y.lo), pick(x.hi, y.hi)), a, b)
    return np.minimum(a, b) if smaller else np.maximum(a, b)


def _min2(a, b):
    return _extreme2(a, b, True)


def _max2(a, b):
    return _extreme2(a, b, False)


def take(x, rows):
    """Rows ``rows`` (an index array) of a protocol value; constants (Python floats) pass."""
    if isinstance(x, Dual):
        return Dual(take(x.value, rows), take(x.center, rows),
                    tuple(take(g, rows) for g in x.grad), tuple(take(r, rows) for r in x.radius))
    if is_interval(x):
        if np.ndim(x.lo) == 0:
            return x
        return x[rows]  # (crival's own indexing: no re-validation of the ends)
    if np.ndim(x) == 0:
        return x
    return np.asarray(x)[rows]


def concat(values: list, lengths: list[int]):
    """Join protocol values of ``lengths`` rows each into one (constants are repeated)."""
    if any(isinstance(v, Dual) for v in values):
        if not all(isinstance(v, Dual) for v in values):
            raise TypeError("concat of centred forms needs every part as a Dual (lift "
                            "constants with the radius of their own rows)")
        lifted = values
        base = values[0]
        return Dual(concat([d.value for d in lifted], lengths),
                    concat([d.center for d in lifted], lengths),
                    tuple(concat([d.grad[k] for d in lifted], lengths)
                          for k in range(len(base.grad))),
                    tuple(concat([d.radius[k] for d in lifted], lengths)
                          for k in range(len(base.radius))))
    if any(is_interval(v) for v in values):
        los, his, finite = [], [], True
        for v, n in zip(values, lengths):
            if is_interval(v):
                lo, hi = v.lo, v.hi
            else:
                lo = hi = v
                finite = finite and bool(np.all(np.isfinite(v)))
            los.append(np.broadcast_to(np.asarray(lo, dtype=float), (n,)))
            his.append(np.broadcast_to(np.asarray(hi, dtype=float), (n,)))
        if finite:  # valid parts (finite constants are points): no re-validation needed
            return _checked_ends(np.concatenate(los), np.concatenate(his))
        return Interval(np.concatenate(los), np.concatenate(his))
    if all(type(v) is float for v in values) and len(set(values)) == 1:
        return values[0]
    return np.concatenate([np.broadcast_to(np.asarray(v, dtype=float), (n,))
                           for v, n in zip(values, lengths)])


def lift(value, radius: tuple) -> Dual:
    """A constant as a centred form over boxes of half-widths ``radius`` (n arrays, as
    :attr:`Dual.radius`)."""
    if isinstance(value, Dual):
        return value
    return Dual(value, value, tuple(0.0 for _ in radius), radius)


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
class Dual:
    """A centred form: a function's enclosure on a box, its enclosure at the box's centre and
    the enclosure of its gradient on the box (forward-mode differentiation over intervals).

    ``value`` encloses f on the box, ``center`` encloses f at the box's centre (a float point
    of the box: its midpoint, rounded; both intervals),
    ``grad`` is a tuple of n intervals enclosing the gradient on the whole box, which proves
    monotonicity, and ``radius`` a tuple of n float arrays rho_k >= 0, the box's half-widths
    about the centre rounded up (the box lies in centre + [-rho, rho]). After the nonlinear
    operations (products, quotients, roots, min, max) the value is intersected with the
    mean-value form center + grad . (box - centre), so that dependency does not pile up from
    one operation to the next. Where a function is not
    differentiable (min, max of two branches that the box does not separate), the gradient is
    the hull of the branches' gradients: a direction along which every branch increases is one
    along which the min or max increases too. Constants enter as floats or numpy arrays.
    """

    __slots__ = ("center", "grad", "radius", "value")
    __array_ufunc__ = None  # ndarray (op) Dual defers to Dual's reflected operator

    def __init__(self, value, center, grad: tuple, radius: tuple) -> None:
        self.value, self.center, self.grad, self.radius = value, center, grad, radius

    @classmethod
    def variables(cls, coordinates) -> tuple[Dual, ...]:
        """The coordinates of boxes (n intervals) as centred forms with unit gradients."""
        coordinates = tuple(coordinates)
        n = len(coordinates)
        mids = []
        for c in coordinates:
            lo, hi = np.asarray(c.lo, dtype=float), np.asarray(c.hi, dtype=float)
            # a float in the box (0.5 lo + 0.5 hi is rounded: not always the exact midpoint)
            mids.append(np.clip(0.5 * lo + 0.5 * hi, lo, hi))
        # box - centre, rounded outward (the float differences lo - m, hi - m can round inward
        # when lo and m differ in magnitude), then its larger half: centre +- radius holds the
        # whole box
        radius = []
        for c, m in zip(coordinates, mids):
            offset = c - m
            radius.append(np.maximum(-np.asarray(offset.lo, dtype=float),
                                     np.asarray(offset.hi, dtype=float)))
        radius = tuple(radius)
        return tuple(cls(c, Interval(m, m), tuple(1.0 if j == k else 0.0 for j in range(n)),
                         radius) for k, (c, m) in enumerate(zip(coordinates, mids)))

    # helpers --------------------------------------------------------------------------------
    def _lift(self, other) -> Dual:
        if isinstance(other, Dual):
            return other
        return Dual(other, other, tuple(0.0 for _ in self.grad), self.radius)

    def _tight(self, value, center, grad) -> Dual:
        """value intersected with the mean-value form (NaN ends, unbounded slopes, ignored).

        The mean-value form is centre + grad . (box - centre), enclosed as centre +- sum_k
        |grad_k| rho_k (rho_k = :attr:`radius`), the sum rounded up with a bound on its
        rounding error and the ends moved outward: a few numpy operations instead of 2n
        interval ones."""
        if not is_interval(value):
            return Dual(value, center, grad, self.radius)
        spread, terms = None, 0
        for g, rho in zip(grad, self.radius):
            if type(g) is float and g == 0.0:
                continue
            if is_interval(g):
                # max |g| over [lo, hi] (lo <= hi) is max(-lo, hi); NaN stays NaN
                magnitude = np.maximum(-np.asarray(g.lo, dtype=float), g.hi)
            else:
                magnitude = np.abs(np.asarray(g, dtype=float))
            part = magnitude * rho
            spread = part if spread is None else spread + part
            terms += 1
        value_lo = np.asarray(value.lo, dtype=float)
        value_hi = np.asarray(value.hi, dtype=float)
        if spread is None:
            mean_lo, mean_hi = lower(center), upper(center)
        else:
            # n products and n - 1 sums of non-negative terms: relative error < n eps
            # (and, below the normal range, at most half a subnormal per operation)
            spread = _up(spread * (1.0 + 2.0 * terms * _EPS) + terms * _TINY)
            mean_lo = _down(lower(center) - spread)
            mean_hi = _up(upper(center) + spread)
        lo = np.fmax(value_lo, mean_lo)  # (fmax, fmin: a NaN end of the form is ignored)
        hi = np.fmin(value_hi, mean_hi)
        if np.ndim(lo):
            crossed = lo > hi  # (two enclosures of one range always meet; kept as a guard)
            if crossed.any():
                lo, hi = np.where(crossed, value_lo, lo), np.where(crossed, value_hi, hi)
            empty = np.isnan(value_lo)
            if empty.any():
                lo[empty], hi[empty] = np.nan, np.nan
            return Dual(_checked_ends(lo, hi), center, grad, self.radius)
        if lo > hi:
            lo, hi = value_lo, value_hi
        if np.isnan(value_lo):
            lo = hi = np.nan
        return Dual(Interval(float(lo), float(hi)), center, grad, self.radius)

    # arithmetic -----------------------------------------------------------------------------
    def __add__(self, other):
        o = self._lift(other)
        return Dual(self.value + o.value, self.center + o.center,
                    tuple(_add(a, b) for a, b in zip(self.grad, o.grad)), self.radius)

    __radd__ = __add__

    def __neg__(self):
        return Dual(-self.value, -self.center, tuple(_neg(g) for g in self.grad), self.radius)

    def __sub__(self, other):
        o = self._lift(other)
        return Dual(self.value - o.value, self.center - o.center,
                    tuple(_sub(a, b) for a, b in zip(self.grad, o.grad)), self.radius)

    def __rsub__(self, other):
        return self._lift(other) - self

    def __mul__(self, other):
        if not isinstance(other, Dual):  # a constant: no dependency to tighten
            return Dual(self.value * other, self.center * other,
                        tuple(_mul(g, other) for g in self.grad), self.radius)
        grad = tuple(_add(_mul(ga, other.value), _mul(self.value, gb))
                     for ga, gb in zip(self.grad, other.grad))
        return self._tight(self.value * other.value, self.center * other.center, grad)

    __rmul__ = __mul__

    def __truediv__(self, other):
        if not isinstance(other, Dual):
            return Dual(self.value / other, self.center / other,
                        tuple(_div(g, other) for g in self.grad), self.radius)
        value = self.value / other.value
        grad = tuple(_div(_add(ga, _neg(_mul(value, gb))), other.value)
                     for ga, gb in zip(self.grad, other.grad))
        return self._tight(value, self.center / other.center, grad)

    def __rtruediv__(self, other):
        return self._lift(other) / self

    def _square(self):
        grad = tuple(_mul(2.0 * self.value, g) for g in self.grad)
        return self._tight(sqr(self.value), sqr(self.center), grad)

    def _sqrt(self):
        value = sqrt(self.value)
        grad = tuple(_div(g, 2.0 * value) for g in self.grad)
        return self._tight(value, sqrt(self.center), grad)

    def _trig(self, f, derivative):
        slope = derivative(self.value)
        return self._tight(f(self.value), f(self.center),
                           tuple(_mul(slope, g) for g in self.grad))

    @staticmethod
    def _extreme(a, b, smaller: bool):
        base = a if isinstance(a, Dual) else b
        a, b = base._lift(a), base._lift(b)
        pick = _min2 if smaller else _max2
        # which branch is proven to be the extreme one, entry by entry
        if smaller:
            a_wins = upper(a.value) < lower(b.value)
            b_wins = upper(b.value) < lower(a.value)
        else:
            a_wins = lower(a.value) > upper(b.value)
            b_wins = lower(b.value) > upper(a.value)
        grad = tuple(_select(a_wins, b_wins, ga, gb) for ga, gb in zip(a.grad, b.grad))
        return base._tight(pick(a.value, b.value), pick(a.center, b.center), grad)


_EPS = float(np.finfo(float).eps)
_TINY = float(np.finfo(float).smallest_subnormal)
_STEP = 0.75 * _EPS


def _up(x: np.ndarray) -> np.ndarray:
    """A float >= the float just above ``x`` (np.nextafter(x, inf)), for finite x: the next
    one for 99.8 % of floats, two steps above at most (three near 2^-1021, where the step is
    itself a subnormal); NaN for x = -inf (an end the callers ignore), +inf at +inf.

    x + (0.75 eps |x| + tiny), each operation rounded to nearest: the spacing s of the floats
    just above x is at most eps |x| (tiny below the normal range), and the step added is more
    than s / 2 (0.75 eps |x| is rounded by a relative eps / 2, or by at most tiny / 2 below the
    normal range, which the added tiny more than covers), so the sum rounds to x + s or
    above. About 20 times cheaper than np.nextafter, which the centred forms used to call
    three times per nonlinear operation."""
    return x + (np.abs(x) * _STEP + _TINY)


def _down(x: np.ndarray) -> np.ndarray:
    """The mirror of :func:`_up`: a float <= np.nextafter(x, -inf)."""
    return x - (np.abs(x) * _STEP + _TINY)


def _checked_ends(lo: np.ndarray, hi: np.ndarray) -> Interval:
    """An interval array from fresh end arrays already valid (lo <= hi, both NaN for empty),
    zeros made +0.0 in place as crival keeps them: its constructor re-validates every element,
    which costs as much as an operation."""
    out = Interval.__new__(Interval)
    lo += 0.0  # (-0.0 + 0.0 is +0.0)
    hi += 0.0
    out.lo, out.hi = lo, hi
    return out


# The gradient helpers: gradients of constants are float zeros (kept cheap); a gradient made of
# floats only (a linear expression with float coefficients) is enclosed as soon as an operation
# on two floats could round, so that every gradient stays a guaranteed enclosure.


def _plain(x) -> bool:
    return not is_interval(x)


def _add(a, b):
    if type(a) is float and a == 0.0:
        return b
    if type(b) is float and b == 0.0:
        return a
    if _plain(a) and _plain(b):
        return _as_interval(a) + b
    return a + b


def _neg(a):
    return -a


def _sub(a, b):
    if type(b) is float and b == 0.0:
        return a
    if type(a) is float and a == 0.0:
        return -b
    if _plain(a) and _plain(b):
        return _as_interval(a) - b
    return a - b


def _mul(a, b):
    if (type(a) is float and a == 0.0) or (type(b) is float and b == 0.0):
        return 0.0
    if _plain(a) and _plain(b):
        if type(a) is float and a == 1.0:  # (the variables' unit gradients: exact)
            return b
        if type(b) is float and b == 1.0:
            return a
        return _as_interval(a) * b
    return a * b


def _div(a, b):
    if type(a) is float and a == 0.0:
        return 0.0
    if _plain(a) and _plain(b):
        return _as_interval(a) / b
    return a / b


def _select(a_wins, b_wins, ga, gb):
    """ga where branch a is proven extreme, gb where b is, their hull elsewhere."""
    if type(ga) is float and type(gb) is float and ga == gb:
        return ga
    ga, gb = _as_interval(ga), _as_interval(gb)
    # (the ends of valid intervals and of their hull: valid ends, no re-validation needed)
    lo = np.where(a_wins, ga.lo, np.where(b_wins, gb.lo, np.fmin(ga.lo, gb.lo)))
    hi = np.where(a_wins, ga.hi, np.where(b_wins, gb.hi, np.fmax(ga.hi, gb.hi)))
    if np.ndim(lo):
        return _checked_ends(np.asarray(lo, dtype=float), np.asarray(hi, dtype=float))
    return Interval(float(lo), float(hi))
