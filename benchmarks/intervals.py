"""The measured comparison that chose moveplan's interval arithmetic, on moveplan's own workload.

Run as ``python benchmarks/intervals.py [--sizes 1000 10000 100000] [--rounds 5]``. The workload
is the paper's five-bar in working mode (+,-) on N random small boxes of the workspace (centres
reachable in that mode, sides those of tree cells of depth 7..11): the enclosure of det A
(``FiveBar.chart_terms(boxes, (1, -1)).det``) and of the 16 watched functions of the mode
(:meth:`ChartFunctions.values_at`, :meth:`ChartFunctions.enclosures`). Candidates:

- **crival** (``import ival``), as the library uses it: the natural interval extension of the
  formula over numpy arrays, and ``ChartFunctions.enclosures`` (natural intersected with the
  centred form, :class:`moveplan.core.arith.Dual`);
- **numpy + nextafter**: :class:`NextafterInterval` below, a minimal interval class over numpy
  arrays. IEEE 754 + - * / and sqrt are correctly rounded to nearest, so the exact result lies
  within half an ulp of the computed one and one ``np.nextafter`` outwards encloses it. The
  class duck-types the protocol: :mod:`moveplan.core.arith` sends squares to ``x * x`` (the class
  sees ``x is x`` and squares tightly) and ``sqrt`` / ``minimum`` / ``maximum`` to numpy
  ufuncs, which the class takes over with ``__array_ufunc__``; so the robot's own formula code
  runs through it unchanged;
- **codac**: the same formula code run over :class:`CodacExpression` builds a codac expression
  (sqr, sqrt, min, max as codac's), compiled once into an ``AnalyticFunction``; one Python call
  per box, in codac's NATURAL mode and in its DEFAULT mode (natural intersected with centred);
- **python-flint** ``arb`` balls (53-bit midpoints), one box at a time through the same formula
  code (a square is the ball product, wider than a tight square when the ball holds 0);
- **numpy-flint-arb**: its arb dtype needs Python >= 3.12; it is reported as skipped otherwise.

The per-box candidates (codac, arb) are timed on the first ``--subset`` boxes: their cost per
box does not depend on N. Timings are interleaved (one call of every candidate per round, for
``--rounds`` rounds) and reported as the median and the minimum per box. Agreement: at 8 points
of every box (its 4 corners, its centre, 3 seeded random points) crival evaluates the formula on
zero-width intervals; every candidate's box enclosure must contain each of those point
enclosures where they are not empty (a point outside the leg's reach has none). Widths are
compared with crival's enclosure of the same mode (natural with natural, natural-and-centred
with codac's DEFAULT).
"""

from __future__ import annotations

import argparse
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _machine import describe

from moveplan.core import arith
from moveplan.geometry.charts import ChartFunctions
from moveplan.robots import load_robot

MODE = (1, -1)
DEPTHS = (7, 11)  # the box sides are those of tree cells of these depths
POINTS_PER_BOX = 8


# ------------------------------------------------------------------------ numpy + nextafter
def _down(v):
    return np.nextafter(v, -np.inf)


def _up(v):
    return np.nextafter(v, np.inf)


def _exact(x):
    """A protocol constant (float, int, array) as a zero-width NextafterInterval."""
    if isinstance(x, NextafterInterval):
        return x
    v = np.asarray(x, dtype=np.float64)
    return NextafterInterval(v, v)


class NextafterInterval:
    """Intervals [lo, hi] over float64 arrays, each operation rounded outward by one
    ``np.nextafter`` (sound because IEEE + - * / sqrt are correctly rounded). Empty is
    [nan, nan]; an undefined combination of infinite ends (inf - inf, 0 * inf) gives the
    whole line, never empty."""

    __slots__ = ("hi", "lo")

    def __init__(self, lo, hi) -> None:
        self.lo, self.hi = lo, hi

    @staticmethod
    def _made(lo, hi, a, b=None):
        """[lo, hi], with the NaN ends not due to an empty operand widened to the line."""
        empty = np.isnan(a.lo) if b is None else np.isnan(a.lo) | np.isnan(b.lo)
        undefined = (np.isnan(lo) | np.isnan(hi)) & ~empty
        if np.any(undefined):
            lo = np.where(undefined, -np.inf, lo)
            hi = np.where(undefined, np.inf, hi)
        return NextafterInterval(lo, hi)

    def __add__(self, other):
        o = _exact(other)
        return self._made(_down(self.lo + o.lo), _up(self.hi + o.hi), self, o)

    __radd__ = __add__

    def __neg__(self):
        return NextafterInterval(-self.hi, -self.lo)

    def __sub__(self, other):
        o = _exact(other)
        return self._made(_down(self.lo - o.hi), _up(self.hi - o.lo), self, o)

    def __rsub__(self, other):
        return _exact(other) - self

    def __mul__(self, other):
        if other is self:  # x * x is the square of x (arith.sqr sends it here)
            return self.square()
        o = _exact(other)
        if not isinstance(other, NextafterInterval):  # a constant: two products
            p, q = self.lo * o.lo, self.hi * o.lo
            return self._made(_down(np.minimum(p, q)), _up(np.maximum(p, q)), self, o)
        products = (self.lo * o.lo, self.lo * o.hi, self.hi * o.lo, self.hi * o.hi)
        lo = np.minimum(np.minimum(products[0], products[1]), np.minimum(*products[2:]))
        hi = np.maximum(np.maximum(products[0], products[1]), np.maximum(*products[2:]))
        return self._made(_down(lo), _up(hi), self, o)

    __rmul__ = __mul__

    def __truediv__(self, other):
        o = _exact(other)
        quotients = (self.lo / o.lo, self.lo / o.hi, self.hi / o.lo, self.hi / o.hi)
        lo = np.minimum(np.minimum(quotients[0], quotients[1]), np.minimum(*quotients[2:]))
        hi = np.maximum(np.maximum(quotients[0], quotients[1]), np.maximum(*quotients[2:]))
        zero = (o.lo <= 0) & (o.hi >= 0)  # a divisor holding 0: the whole line (sound)
        return self._made(np.where(zero, -np.inf, _down(lo)), np.where(zero, np.inf, _up(hi)),
                          self, o)

    def __rtruediv__(self, other):
        return _exact(other) / self

    def square(self):
        l2, h2 = self.lo * self.lo, self.hi * self.hi
        lo = np.where(self.lo > 0, l2, np.where(self.hi < 0, h2, 0.0))
        return NextafterInterval(np.maximum(_down(lo), 0.0), _up(np.maximum(l2, h2)))

    def sqrt(self):
        """Over the part of the interval that is >= 0 (empty when none is)."""
        empty = self.hi < 0
        lo = np.maximum(_down(np.sqrt(np.maximum(self.lo, 0.0))), 0.0)
        hi = _up(np.sqrt(np.maximum(self.hi, 0.0)))
        return NextafterInterval(np.where(empty, np.nan, lo), np.where(empty, np.nan, hi))

    def __array_ufunc__(self, ufunc, method, *inputs, **kwargs):
        if method != "__call__" or kwargs:
            return NotImplemented
        if ufunc is np.sqrt:
            return inputs[0].sqrt()
        if ufunc in (np.minimum, np.maximum):
            a, b = (_exact(v) for v in inputs)
            pick = ufunc  # min and max are exact on the ends
            return NextafterInterval(pick(a.lo, b.lo), pick(a.hi, b.hi))
        operators = {np.add: lambda a, b: _exact(a) + b, np.subtract: lambda a, b: _exact(a) - b,
                     np.multiply: lambda a, b: _exact(a) * b,
                     np.true_divide: lambda a, b: _exact(a) / b}
        if ufunc in operators:
            return operators[ufunc](*inputs)
        if ufunc is np.negative:
            return -inputs[0]
        return NotImplemented


# ------------------------------------------------------------------------------------ codac
class CodacExpression:
    """A codac ScalarExpr behind the protocol's operators, so that the robot's formula code
    builds a codac expression (x * x of one value becomes codac.sqr)."""

    __slots__ = ("e",)

    def __init__(self, e) -> None:
        self.e = e

    @staticmethod
    def _of(x):
        if isinstance(x, CodacExpression):
            return x.e
        return float(x)

    def __add__(self, o):
        return CodacExpression(self.e + self._of(o))

    def __radd__(self, o):
        return CodacExpression(self._of(o) + self.e)

    def __sub__(self, o):
        return CodacExpression(self.e - self._of(o))

    def __rsub__(self, o):
        return CodacExpression(self._of(o) - self.e)

    def __mul__(self, o):
        import codac

        if o is self:
            return CodacExpression(codac.sqr(self.e))
        return CodacExpression(self.e * self._of(o))

    def __rmul__(self, o):
        return CodacExpression(self._of(o) * self.e)

    def __truediv__(self, o):
        return CodacExpression(self.e / self._of(o))

    def __rtruediv__(self, o):
        return CodacExpression(self._of(o) / self.e)

    def __neg__(self):
        return CodacExpression(-self.e)

    def __array_ufunc__(self, ufunc, method, *inputs, **kwargs):
        import codac

        if method != "__call__" or kwargs:
            return NotImplemented
        if ufunc is np.sqrt:
            return CodacExpression(codac.sqrt(self._of(inputs[0])))
        if ufunc in (np.minimum, np.maximum):
            pick = codac.min if ufunc is np.minimum else codac.max
            return CodacExpression(pick(*(self._of(v) for v in inputs)))
        operators = {np.add: "__radd__", np.subtract: "__rsub__", np.multiply: "__rmul__",
                     np.true_divide: "__rtruediv__"}
        if ufunc in operators and isinstance(inputs[1], CodacExpression):
            return getattr(inputs[1], operators[ufunc])(inputs[0])
        if ufunc is np.negative:
            return -inputs[0]
        return NotImplemented


def codac_functions(robot, functions, mode_index):
    """det A as a codac AnalyticFunction of (x, y), and every watched function as a list of
    (vector AnalyticFunction, its length)."""
    import codac

    x, y = codac.ScalarVar(), codac.ScalarVar()
    coords = (CodacExpression(x), CodacExpression(y))
    det = robot.chart_terms(coords, functions.modes[mode_index]).det
    every = functions.values_at(coords, mode_index)
    det_f = codac.AnalyticFunction([x, y], det.e)
    # codac.vec takes at most 10 components: vector functions of up to 10 outputs each
    chunks = [every[k:k + 10] for k in range(0, len(every), 10)]
    every_f = [(codac.AnalyticFunction([x, y], codac.vec(*[v.e for v in chunk])), len(chunk))
               for chunk in chunks]
    return det_f, every_f


def codac_every(functions, lower, upper, mode):
    """(lo, hi), each (F, N), of the vector functions ``functions`` ((function, length) pairs),
    one call per box and function."""
    parts = [codac_eval(f, lower, upper, mode, width) for f, width in functions]
    return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])


def codac_eval(function, lower, upper, mode, width: int | None = None):
    """(lo, hi) of ``function`` on each box, one call per box; ``width``: a vector function's
    length (None: scalar)."""
    import codac

    n = len(lower)
    if width is None:
        lo, hi = np.empty(n), np.empty(n)
    else:
        lo, hi = np.empty((width, n)), np.empty((width, n))
    for k in range(n):
        value = function.eval(mode, codac.Interval(lower[k, 0], upper[k, 0]),
                              codac.Interval(lower[k, 1], upper[k, 1]))
        if width is None:
            lo[k], hi[k] = (np.nan, np.nan) if value.is_empty() else (value.lb(), value.ub())
        else:
            for f in range(width):
                v = value[f]
                lo[f, k], hi[f, k] = (np.nan, np.nan) if v.is_empty() else (v.lb(), v.ub())
    return lo, hi


# --------------------------------------------------------------------------- python-flint arb
def arb_det(robot, lower, upper):
    """(lo, hi) of det A on each box with arb balls, one box at a time. The bounds of a 53-bit
    ball are read with arb.lower() / arb.upper(), which round outward to 53 bits, so their float
    is exact."""
    import flint

    n = len(lower)
    lo, hi = np.empty(n), np.empty(n)
    for k in range(n):
        x = flint.arb(float(lower[k, 0])).union(flint.arb(float(upper[k, 0])))
        y = flint.arb(float(lower[k, 1])).union(flint.arb(float(upper[k, 1])))
        with np.errstate(invalid="ignore"):
            det = robot.chart_terms((x, y), MODE).det
        if not det.is_finite():  # an arb ball that is not finite stands for the whole line
            lo[k], hi[k] = -np.inf, np.inf
        else:
            lo[k], hi[k] = float(det.lower()), float(det.upper())
    return lo, hi


# ---------------------------------------------------------------------------------- workload
def random_boxes(robot, count: int, seed: int = 0):
    """(lower, upper), each (count, 2): centres reachable in MODE, square boxes whose side is
    that of a tree cell of a random depth in DEPTHS."""
    rng = np.random.default_rng(seed)
    bounds = robot.workspace_bounds
    centres = np.empty((0, 2))
    while len(centres) < count:
        X = rng.uniform(bounds[:, 0], bounds[:, 1], (2 * count, 2))
        centres = np.vstack([centres, X[robot.inverse(X, MODE)[1]]])
    centres = centres[:count]
    depth = rng.integers(DEPTHS[0], DEPTHS[1] + 1, count)
    half = 0.5 * (bounds[:, 1] - bounds[:, 0])[None] / 2.0 ** depth[:, None]
    return centres - half, centres + half


def box_points(lower, upper, seed: int = 1):
    """(N, POINTS_PER_BOX, 2): the corners, the centre and 3 random points of each box."""
    rng = np.random.default_rng(seed)
    unit = np.array([[0, 0], [1, 0], [0, 1], [1, 1], [0.5, 0.5]], dtype=float)
    unit = np.broadcast_to(unit, (len(lower), 5, 2))
    random = rng.uniform(0, 1, (len(lower), POINTS_PER_BOX - 5, 2))
    t = np.concatenate([unit, random], axis=1)
    return lower[:, None] + t * (upper - lower)[:, None]


def crival_points(evaluate, points):
    """Point enclosures (lo, hi), each (F, N, P) or (N, P), of a formula at the points."""
    N, P, _ = points.shape
    flat = points.reshape(N * P, 2)
    with np.errstate(invalid="ignore", divide="ignore"):
        value = evaluate(arith.point(flat))
    if isinstance(value, list):
        lo = np.stack([np.broadcast_to(arith.lower(v), (N * P,)) for v in value])
        hi = np.stack([np.broadcast_to(arith.upper(v), (N * P,)) for v in value])
        return lo.reshape(-1, N, P), hi.reshape(-1, N, P)
    return arith.lower(value).reshape(N, P), arith.upper(value).reshape(N, P)


def agreement(lo, hi, point_lo, point_hi):
    """(points checked, points not contained): point enclosures that are not empty must lie in
    [lo, hi] of their box (lo, hi: (..., N); point_lo, point_hi: (..., N, P))."""
    defined = ~np.isnan(point_lo)
    inside = (lo[..., None] <= point_lo) & (point_hi <= hi[..., None])
    return int(defined.sum()), int((defined & ~inside).sum())


def width_ratio(lo, hi, ref_lo, ref_hi):
    """Median, min and max of width / reference width over the entries where both are finite
    and the reference is not a point; and the shares narrower and wider than the reference by
    more than 1e-9 relative."""
    w, ref = hi - lo, ref_hi - ref_lo
    ok = np.isfinite(w) & np.isfinite(ref) & (ref > 0)
    if not ok.any():
        return (np.nan,) * 5
    ratio = w[ok] / ref[ok]
    return (float(np.median(ratio)), float(ratio.min()), float(ratio.max()),
            float(np.mean(ratio < 1 - 1e-9)), float(np.mean(ratio > 1 + 1e-9)))


def interleaved(calls: dict, rounds: int) -> dict:
    """name -> list of seconds, one call of each per round, in turn."""
    times = {name: [] for name in calls}
    for _ in range(rounds):
        for name, call in calls.items():
            began = time.perf_counter()
            call()
            times[name].append(time.perf_counter() - began)
    return times


def available(module: str) -> bool:
    try:
        __import__(module)
    except ImportError:
        return False
    return True


def _stacked(values, n: int, low) -> np.ndarray:
    """(F, n) lower (``low``) or upper ends of a list of F protocol values."""
    end = arith.lower if low else arith.upper
    return np.stack([np.broadcast_to(end(v), (n,)) for v in values])


class Workload:
    """The formulas of the benchmark and the candidates that evaluate them on N boxes.

    ``calls(lower, upper, subset)`` gives name -> callable, each storing its (lo, hi) in
    :attr:`results`; names say the workload ("det" or "every") and the candidate."""

    def __init__(self, robot, has_codac: bool, has_arb: bool) -> None:
        self.robot = robot
        self.functions = ChartFunctions(robot)
        self.mode_index = self.functions.modes.index(MODE)
        self.has_arb = has_arb
        self.codac = None
        if has_codac:
            import codac

            det, every = codac_functions(robot, self.functions, self.mode_index)
            self.codac = (det, every, codac.EvalMode.NATURAL, codac.EvalMode.DEFAULT)
        self.results: dict[str, tuple] = {}

    def det(self, coords):
        return self.robot.chart_terms(coords, MODE).det

    def every(self, coords):
        return self.functions.values_at(coords, self.mode_index)

    @staticmethod
    def nextafter_box(lower, upper):
        return tuple(NextafterInterval(np.ascontiguousarray(lower[:, k]),
                                       np.ascontiguousarray(upper[:, k])) for k in range(2))

    def vectorized(self, lower, upper) -> dict:
        n, keep = len(lower), self.results.__setitem__

        def crival_det():
            d = self.det(arith.box(lower, upper))
            keep("det crival", (arith.lower(d), arith.upper(d)))

        def nextafter_det():
            d = self.det(self.nextafter_box(lower, upper))
            keep("det nextafter", (d.lo, d.hi))

        def crival_every():
            values = self.every(arith.box(lower, upper))
            keep("every crival", (_stacked(values, n, True), _stacked(values, n, False)))

        def crival_enclosures():
            keep("every crival enclosures",
                 self.functions.enclosures(lower, upper, self.mode_index))

        def nextafter_every():
            values = self.every(self.nextafter_box(lower, upper))
            keep("every nextafter", (np.stack([np.broadcast_to(v.lo, (n,)) for v in values]),
                                     np.stack([np.broadcast_to(v.hi, (n,)) for v in values])))

        return {"det crival": crival_det, "det nextafter": nextafter_det,
                "every crival": crival_every, "every nextafter": nextafter_every,
                "every crival enclosures": crival_enclosures}

    def per_box(self, lower, upper) -> dict:
        keep, calls = self.results.__setitem__, {}
        if self.codac is not None:
            det, every, natural, default = self.codac
            for mode, label in ((natural, "natural"), (default, "default")):
                calls[f"det codac {label}"] = (
                    lambda mode=mode, label=label: keep(
                        f"det codac {label}", codac_eval(det, lower, upper, mode)))
                calls[f"every codac {label}"] = (
                    lambda mode=mode, label=label: keep(
                        f"every codac {label}", codac_every(every, lower, upper, mode)))
        if self.has_arb:
            calls["det arb"] = lambda: keep("det arb", arb_det(self.robot, lower, upper))
        return calls


def measure(work: Workload, lower, upper, subset: int, rounds: int, per_box: bool) -> list:
    """Rows (workload, candidate, boxes, median us, min us, points, not contained, width
    ratios..., unbounded) for N = len(lower) boxes; the per-box candidates on ``subset``."""
    N = len(lower)
    S = min(N, subset)
    vectorized = work.vectorized(lower, upper)
    scalar = work.per_box(lower[:S], upper[:S]) if per_box else {}
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        times = interleaved({**vectorized, **scalar}, rounds)
    points = box_points(lower, upper)
    enclosed = {"det": crival_points(work.det, points),
                "every": crival_points(work.every, points)}
    results = work.results
    det_row = work.functions.n_reach + work.functions.n_serial  # det A among the functions
    rows = []
    for name, seconds in times.items():
        workload, candidate = name.split(" ", 1)
        count = S if name in scalar else N
        lo, hi = results[name]
        point_lo, point_hi = (p[..., :count, :] for p in enclosed[workload])
        checked, failures = agreement(lo, hi, point_lo, point_hi)
        ref = results[f"{workload} crival"]
        if candidate.endswith("default"):  # natural and centred, like crival's enclosures
            ref = results["every crival enclosures"]
            if workload == "det":
                ref = (ref[0][det_row], ref[1][det_row])
        ratios = width_ratio(lo, hi, ref[0][..., :count], ref[1][..., :count])
        unbounded = int((np.isinf(lo) | np.isinf(hi)).sum())
        rows.append((workload, candidate, count, 1e6 * statistics.median(seconds) / count,
                     1e6 * min(seconds) / count, checked, failures, *ratios, unbounded))
    return rows


def skipped_candidates(has_codac: bool, has_arb: bool) -> list[str]:
    out = []
    if not has_codac:
        out.append("codac (not installed: pip install codac)")
    if not has_arb:
        out.append("python-flint (not installed: pip install python-flint)")
    if sys.version_info < (3, 12):
        out.append("numpy-flint-arb (its arb dtype needs Python >= 3.12; this is "
                   f"{platform.python_version()})")
    elif available("numpy_flint_arb"):
        out.append("numpy-flint-arb (installed, but this script has no adapter for it)")
    else:
        out.append("numpy-flint-arb (not installed)")
    return out


LEGEND = (
    "det: det A alone (FiveBar.chart_terms(box, (1, -1)).det; codac: the det expression only); "
    "every: the 16 watched functions of the mode (ChartFunctions.values_at, the natural "
    "extension; 'crival enclosures' is ChartFunctions.enclosures, natural and centred). "
    "points: crival point enclosures checked (8 points a box, the empty ones left out); not in: "
    "those outside the candidate's box enclosure (must be 0). width/ref: median width over "
    "crival's natural extension (codac's 'default': over crival enclosures, the same form); "
    "min / max: the extreme ratios; narrower / wider: shares of entries narrower / wider than "
    "the reference by > 1e-9 relative; unbounded: enclosures with an infinite end (a divisor "
    "holding 0; for arb, a ball that is not finite).")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1000, 10_000, 100_000])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--subset", type=int, default=1000,
                        help="boxes for the one-call-per-box candidates (default %(default)s)")
    args = parser.parse_args(argv)
    robot = load_robot("fivebar")
    has_codac, has_arb = available("codac"), available("flint")
    work = Workload(robot, has_codac, has_arb)
    print(f"machine: {describe()}; numpy {np.__version__}. The machine is shared with other "
          f"jobs: the candidates are interleaved, one call of each per round, {args.rounds} "
          "rounds")
    print(f"workload: five-bar preset, working mode (+,-), random boxes of tree-cell sides "
          f"(depth {DEPTHS[0]}..{DEPTHS[1]}), centres reachable in the mode; "
          f"{work.functions.n_functions} watched functions")
    for line in skipped_candidates(has_codac, has_arb):
        print(f"skipped: {line}")
    lower, upper = random_boxes(robot, max(args.sizes))
    rows = []
    for N in args.sizes:  # the per-box candidates once: their cost does not depend on N
        rows += measure(work, lower[:N], upper[:N], args.subset, args.rounds,
                        per_box=N == min(args.sizes))
    print()
    head = (f"{'workload':8s} {'candidate':18s} {'boxes':>7s} {'us/box med':>10s} "
            f"{'us/box min':>10s} {'points':>9s} {'not in':>6s} {'width/ref':>9s} "
            f"{'min':>6s} {'max':>7s} {'narrower':>8s} {'wider':>6s} {'unbounded':>9s}")
    print(head)
    print("-" * len(head))
    for (workload, name, count, median, best, checked, failures, ratio, low, top, narrower,
         wider, unbounded) in sorted(rows, key=lambda r: (r[0] != "det", r[2], r[1])):
        print(f"{workload:8s} {name:18s} {count:7d} {median:10.2f} {best:10.2f} {checked:9d} "
              f"{failures:6d} {ratio:9.4f} {low:6.3f} {top:7.3f} {100 * narrower:7.1f}% "
              f"{100 * wider:5.1f}% {unbounded:9d}")
    print(LEGEND)
    failures = sum(r[6] for r in rows)
    if failures:
        print(f"FAILED: {failures} point enclosures lie outside a box enclosure")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
