"""The arithmetic protocol: one formula on floats, on intervals and on centred forms.

The enclosures are checked against a high-precision evaluation of the same formulas (mpmath at
50 digits), on random boxes that include boxes across singularities and reach limits: a proven
enclosure must contain every value of the function on the box.
"""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from moveplan.core import arith
from moveplan.geometry.charts import ChartFunctions
from moveplan.robots import load_robot

HYP = settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
mpmath.mp.dps = 50
ROBOTS = {name: load_robot(name) for name in ("fivebar", "rpr3")}
FUNCTIONS = {name: ChartFunctions(robot) for name, robot in ROBOTS.items()}


def high_precision_values(functions: ChartFunctions, X: np.ndarray, mode: int) -> np.ndarray:
    """(F, N) values at poses X, evaluated in 50-digit arithmetic, as floats (NaN: undefined)."""
    exact = np.empty(X.shape, dtype=object)
    for index, value in np.ndenumerate(X):
        exact[index] = mpmath.mpf(float(value))
    out = np.full((functions.n_functions, len(X)), np.nan)
    for i in range(len(X)):  # a reference, not a hot path
        row = exact[i : i + 1]
        try:
            with mpmath.workdps(50):
                values = functions.values_at(tuple(row[:, k] for k in range(row.shape[1])), mode)
        except (ValueError, ZeroDivisionError):  # outside the formula's domain
            continue
        for f, v in enumerate(values):
            v = np.asarray(v, dtype=object).ravel()[0]  # one pose (constants: scalars)
            v = mpmath.mpmathify(v)
            if mpmath.isfinite(v) and mpmath.im(v) == 0:
                out[f, i] = float(mpmath.re(v))
    return out


def random_boxes(robot, rng, count, scale):
    bounds = robot.workspace_bounds
    width = bounds[:, 1] - bounds[:, 0]
    centre = bounds[:, 0] + width * rng.random((count, robot.dof))
    half = width * scale * rng.random((count, robot.dof))
    return centre - half, centre + half


# --------------------------------------------------------------------------- elementary
def test_sign3_on_floats_and_intervals():
    assert arith.sign3(np.array([1.0, 0.0, -1.0, np.nan])).tolist() == [1, -1, -1, -1]
    box = arith.Interval(np.array([0.5, -1.0, -2.0, 0.0, np.nan]),
                         np.array([2.0, 1.0, 0.0, 0.0, np.nan]))
    assert arith.sign3(box).tolist() == [1, 0, -1, -1, 0]


def test_square_root_of_a_box_across_zero_is_the_part_that_is_defined():
    root = arith.sqrt(arith.Interval(np.array([-1.0]), np.array([4.0])))
    assert root.lo[0] == 0.0 and root.hi[0] == 2.0


@given(lo=st.floats(-10, 10), width=st.floats(0, 5), k=st.integers(0, 6))
@HYP
def test_dual_gradient_encloses_the_derivative(lo, width, k):
    """d/dx of a composite formula, from centred forms, encloses finite differences."""
    x = arith.Interval(np.array([lo]), np.array([lo + width]))
    (d,) = arith.Dual.variables((x,))

    def f(v):
        return [arith.sqr(v) * v - 3.0 * v, arith.sqrt(arith.sqr(v) + 1.0),
                arith.cos(v) * arith.sin(v), arith.maximum(v, 2.0 - v),
                arith.minimum(arith.sqr(v), v + 3.0), (v + 20.0) / (arith.sqr(v) + 1.0),
                arith.sqr(v - 1.0) - v][k]

    value = f(d)
    for t in np.linspace(lo, lo + width, 7)[1:-1] if width > 1e-6 else []:
        h = 1e-6
        slope = (float(f(np.array([t + h]))[0]) - float(f(np.array([t - h]))[0])) / (2 * h)
        g = value.grad[0]
        assert arith.lower(g)[0] - 1e-4 * (1 + abs(slope)) <= slope <= \
            arith.upper(g)[0] + 1e-4 * (1 + abs(slope))
        fx = float(f(np.array([t]))[0])
        tight = value._tight(value.value, value.center, value.grad).value
        assert tight.lo[0] <= fx <= tight.hi[0]


@HYP
@given(lo=st.floats(-1e6, 1e6, allow_subnormal=True), width=st.floats(0.0, 1e6),
       tiny=st.floats(-1e-12, 1e-12, allow_subnormal=True), pick=st.booleans())
def test_centre_plus_radius_holds_the_whole_box(lo, width, tiny, pick):
    # ends of very different magnitudes (a box from -1e-20 to 1): the float differences
    # lo - m and hi - m round; the centred form's radius must still reach both ends
    from fractions import Fraction

    lower = tiny if pick else lo
    upper = lower + width if pick else max(lo, lo + width)
    x = arith.Dual.variables(arith.box(np.array([[lower]]), np.array([[upper]])))[0]
    m = Fraction(float(x.center.lo[0]))
    assert Fraction(lower) <= m <= Fraction(upper)
    rho = Fraction(float(x.radius[0][0]))
    assert rho >= 0
    assert m - rho <= Fraction(lower)
    assert m + rho >= Fraction(upper)


finite = st.floats(-1e8, 1e8, allow_subnormal=True)


@HYP
@given(centre=st.tuples(finite, st.floats(0.0, 1e3)),
       slopes=st.lists(st.tuples(finite, st.floats(0.0, 1e8)), min_size=1, max_size=3),
       halves=st.lists(st.tuples(st.floats(0.0, 1e3), st.floats(0.0, 1e3)), min_size=3,
                       max_size=3),
       picks=st.lists(st.tuples(st.floats(0.0, 1.0), st.floats(0.0, 1.0)), min_size=3,
                      max_size=3))
def test_mean_value_form_holds_every_value_of_centre_plus_slope_times_step(centre, slopes,
                                                                          halves, picks):
    # the form centre + grad . (box - centre), rounded outward: every c + sum g_k r_k with c,
    # g_k, r_k in their intervals lies in it (checked exactly, with fractions)
    from fractions import Fraction

    n = len(slopes)
    c = arith.Interval(np.array([centre[0]]), np.array([centre[0] + centre[1]]))
    grad = tuple(arith.Interval(np.array([lo]), np.array([lo + w])) for lo, w in slopes)
    radius = tuple(np.array([max(a, b)]) for a, b in halves[:n])
    form = arith.Dual(c, c, grad, radius)._tight(
        arith.Interval(np.array([-np.inf]), np.array([np.inf])), c, grad).value
    lo, hi = Fraction(float(form.lo[0])), Fraction(float(form.hi[0]))
    for t, u in picks:  # corners and inner points of the intervals
        for corner in range(1 << n):
            total = Fraction(float(c.lo[0])) + Fraction(t) * (Fraction(float(c.hi[0]))
                                                              - Fraction(float(c.lo[0])))
            for k in range(n):
                g_lo, g_hi = Fraction(float(grad[k].lo[0])), Fraction(float(grad[k].hi[0]))
                a, b = halves[k]
                g = g_lo + Fraction(u) * (g_hi - g_lo)
                r = Fraction(b) if (corner >> k) & 1 else -Fraction(a)
                total += g * r
            assert lo <= total <= hi


@HYP
@given(centre=finite, slopes=st.lists(finite, min_size=1, max_size=3),
       halves=st.lists(st.floats(1e-9, 1e3), min_size=3, max_size=3))
def test_mean_value_form_is_rounded_outward_at_its_extremes(centre, slopes, halves):
    # point slopes, symmetric radii: the form's ends are c -+ sum |g_k| rho_k exactly, so a
    # rounding to nearest would put them inside the true range
    from fractions import Fraction

    n = len(slopes)
    c = arith.Interval(np.array([centre]), np.array([centre]))
    grad = tuple(arith.Interval(np.array([g]), np.array([g])) for g in slopes)
    radius = tuple(np.array([h]) for h in halves[:n])
    form = arith.Dual(c, c, grad, radius)._tight(
        arith.Interval(np.array([-np.inf]), np.array([np.inf])), c, grad).value
    spread = sum(abs(Fraction(g)) * Fraction(h) for g, h in zip(slopes, halves))
    assert Fraction(float(form.lo[0])) <= Fraction(centre) - spread
    assert Fraction(float(form.hi[0])) >= Fraction(centre) + spread


def test_min_and_max_of_intervals_match_crival_bit_for_bit():
    # arith takes interval min / max on the ends with numpy: the same intervals as crival's
    # 1788 min / max, empty ones (NaN), infinite ends and the sign of zero included
    import ival

    rng = np.random.default_rng(11)
    N = 50_000

    def intervals():
        lo = rng.standard_normal(N) * 10.0 ** rng.integers(-5, 5, N)
        hi = lo + np.abs(rng.standard_normal(N)) * rng.integers(0, 2, N)  # half are points
        lo[rng.random(N) < 0.02], hi[rng.random(N) < 0.02] = -np.inf, np.inf
        zero = rng.random(N) < 0.05
        lo[zero], hi[zero] = np.minimum(lo[zero], 0.0), 0.0
        empty = rng.random(N) < 0.02
        lo[empty] = hi[empty] = np.nan
        return ival.Interval(lo, hi)

    a, b = intervals(), intervals()
    for mine, theirs in ((arith.minimum(a, b), ival.min(a, b)),
                         (arith.maximum(a, b), ival.max(a, b)),
                         (arith.maximum(a, 0.0), ival.max(a, ival.Interval(0.0)))):
        for end in ("lo", "hi"):
            x, y = getattr(mine, end), getattr(theirs, end)
            assert np.array_equal(x, y, equal_nan=True)
            assert np.array_equal(np.signbit(x), np.signbit(y))


def test_outward_steps_pass_the_next_float_everywhere():
    # the centred forms round their ends with arith._up / _down instead of np.nextafter: each
    # must reach at least the next float, at every power of two (where the spacing changes),
    # just below each, in the subnormals, and on a million random floats of every magnitude
    rng = np.random.default_rng(7)
    powers = np.ldexp(1.0, np.arange(-1074, 1024))
    x = np.concatenate([powers, np.nextafter(powers, 0.0), [0.0, 5e-324, 1.7976931348623157e308],
                        rng.standard_normal(10**6) * 10.0 ** rng.integers(-320, 300, 10**6)])
    x = np.concatenate([x, -x])
    with np.errstate(over="ignore"):
        up, down = arith._up(x), arith._down(x)
        above, below = np.nextafter(x, np.inf), np.nextafter(x, -np.inf)
        steps = np.nextafter(np.nextafter(above, np.inf), np.inf)
    assert np.all(up >= above)
    assert np.all(down <= below)
    # and not far beyond: the next float for nearly all, a few steps at most
    assert np.mean(up == above) > 0.99
    finite = np.isfinite(up) & (np.abs(x) < 1e308)
    assert np.all(up[finite] <= steps[finite])
    assert arith._up(np.array([np.inf]))[0] == np.inf
    assert arith._down(np.array([-np.inf]))[0] == -np.inf


@HYP
@given(a=st.floats(-1e3, 1e3), b=st.floats(-1e3, 1e3), c=st.floats(-1e3, 1e3))
def test_gradients_of_float_coefficients_are_enclosures(a, b, c):
    # d/dx ((x a) b + x c) = a b + c, a product and a sum of floats that round: the gradient
    # must hold the exact value, not its rounding
    from fractions import Fraction

    x, _ = arith.Dual.variables(arith.box(np.array([[0.0, 0.0]]), np.array([[1.0, 1.0]])))
    grad = ((x * a) * b + x * c).grad[0]
    exact = Fraction(a) * Fraction(b) + Fraction(c)
    lo, hi = (arith.lower(grad), arith.upper(grad)) if arith.is_interval(grad) else (grad, grad)
    assert Fraction(float(np.ravel(lo)[0])) <= exact <= Fraction(float(np.ravel(hi)[0]))


def test_centred_form_is_tighter_than_the_natural_extension_on_small_boxes():
    robot, functions = ROBOTS["fivebar"], FUNCTIONS["fivebar"]
    rng = np.random.default_rng(2)
    lower, upper = random_boxes(robot, rng, 2000, 0.001)
    natural = robot.chart_terms(arith.box(lower, upper), (1, -1)).det
    dual = robot.chart_terms(arith.Dual.variables(arith.box(lower, upper)), (1, -1)).det
    tight = dual._tight(dual.value, dual.center, dual.grad).value
    ok = np.isfinite(natural.lo) & np.isfinite(tight.lo)
    ratio = (tight.hi - tight.lo)[ok] / np.maximum((natural.hi - natural.lo)[ok], 1e-300)
    assert np.median(ratio) < 0.5  # the natural extension of det A overestimates a lot
    del functions


# ------------------------------------------------------------------ enclosures vs 50 digits
@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(ROBOTS))
@pytest.mark.parametrize("scale", [0.002, 0.02])
def test_enclosures_contain_high_precision_values(name, scale):
    """Every watched function of every mode, on random boxes (some across singularities and
    reach limits): the proven signs never contradict a 50-digit evaluation at points of the
    box, and the interval enclosures contain those values."""
    robot, functions = ROBOTS[name], FUNCTIONS[name]
    rng = np.random.default_rng(int(scale * 1e4) + len(name))
    lower, upper = random_boxes(robot, rng, 40, scale)
    for m in range(len(functions.modes)):
        status, _ = functions.box_statuses(lower, upper, np.full(len(lower), m))
        enclosures = functions.enclosures(lower, upper, m)
        for trial in range(3):
            X = lower + (upper - lower) * rng.random(lower.shape)
            if trial == 0:
                X = lower.copy()  # corners are part of the closed box
            reference = high_precision_values(functions, X, m)
            defined = np.isfinite(reference)
            positive = (status == arith.POSITIVE).T
            negative = (status == arith.NEGATIVE).T
            assert not np.any(positive & defined & (reference <= 0)), (name, m)
            assert not np.any(negative & defined & (reference > 0)), (name, m)
            lo, hi = enclosures
            inside = (lo <= reference) & (reference <= hi)
            checked = defined & np.isfinite(lo) & np.isfinite(hi)
            assert np.all(inside[checked]), (name, m, np.argwhere(checked & ~inside)[:3])


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_box_statuses_agree_with_dense_float_points(name):
    robot, functions = ROBOTS[name], FUNCTIONS[name]
    rng = np.random.default_rng(5)
    lower, upper = random_boxes(robot, rng, 3000, 0.01)
    for m in range(len(functions.modes)):
        status, _ = functions.box_statuses(lower, upper, np.full(len(lower), m))
        for _ in range(4):
            X = lower + (upper - lower) * rng.random(lower.shape)
            values = functions.point_values(X, m).T
            # a sign is proven where the function is defined: NaN (outside a leg's reach,
            # where a reach function is <= 0 anyway) is no counterexample
            assert not np.any((status == arith.POSITIVE) & (values <= 0))
            assert not np.any((status == arith.NEGATIVE) & (values > 0))
        decided = (status != arith.UNKNOWN).mean()
        assert decided > 0.8  # small boxes: most signs are proven


def test_a_constant_defers_to_centred_forms_and_stays_a_constant():
    """An interval constant of a model (a design parameter) combines with a pose's centred form
    on either side, also after this module's functions, and encloses what it computes."""
    c = arith.constant(1.0, 2.0)
    (d,) = arith.Dual.variables(arith.box([[0.5]], [[1.5]]))
    for value in (c - d, d - c, c * d, d / c, arith.sqrt(c) + d, arith.sqr(c - 3.0) * d,
                  arith.minimum(c, 1.5) - d, arith.cos(c) + d):
        assert isinstance(value, arith.Dual)
    for value in (arith.sqrt(c), arith.sqr(c), c * 2.0, 1.0 - c, arith.maximum(c, 1.2), -c):
        assert isinstance(value, arith.Constant)
    plain = arith.box([[0.0]], [[1.0]])[0]
    assert not isinstance(c + plain, arith.Constant)  # a pose's interval is no constant
    enclosed = (arith.sqrt(c) + d).value
    for x, k in ((0.5, 1.0), (1.5, 2.0), (1.0, 1.44)):
        assert enclosed.lo <= math.sqrt(k) + x <= enclosed.hi


def test_object_arrays_of_mpmath_numbers_are_evaluated_in_mpmath():
    """The high-precision references of the tests evaluate the same formulas on mpmath
    numbers; sqrt below zero is an error there, not a NaN."""
    with mpmath.workdps(40):
        x = np.array([mpmath.mpf(2), mpmath.mpf("0.5")], dtype=object)
        for function, reference in ((arith.sqrt, mpmath.sqrt), (arith.cos, mpmath.cos),
                                    (arith.sin, mpmath.sin)):
            out = function(x)
            assert out.dtype == object
            assert all(abs(a - reference(b)) < mpmath.mpf(10) ** -35 for a, b in zip(out, x))
        with pytest.raises(ValueError, match="negative"):
            arith.sqrt(np.array([mpmath.mpf(-1)], dtype=object))


def test_a_centred_form_divided_by_a_float_keeps_its_gradient_enclosed():
    """x / 3 on a box: the unit gradient 1 / 3 rounds, so it becomes an interval holding the
    exact third (mpmath), and the ends of the value are read through lower() and upper()."""
    (x,) = arith.Dual.variables(arith.box([[1.0]], [[2.0]]))
    third = x / 3.0
    (grad,) = third.grad
    assert arith.is_interval(grad)
    exact = mpmath.mpf(1) / 3
    lo, hi = (float(np.ravel(end)[0]) for end in (grad.lo, grad.hi))
    assert mpmath.mpf(lo) <= exact <= mpmath.mpf(hi) and lo < hi
    assert float(arith.lower(third)[0]) <= 1 / 3 and float(arith.upper(third)[0]) >= 2 / 3
    assert float(arith.upper(third)[0]) == pytest.approx(2 / 3)
