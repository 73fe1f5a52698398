"""Real roots of many real trigonometric polynomials of degree 3, isolated and then polished.

A row of ``coefficients`` (N, 7) is (a0, a1, b1, a2, b2, a3, b3), the polynomial
f(t) = a0 + sum_k (a_k cos kt + b_k sin kt), t in [-pi, pi). With A_k = |(a_k, b_k)| every
derivative obeys |f^(j)| <= L_j = sum_k k^j A_k, so an interval is decided from f, f', f'' at
its two ends, each end's Taylor bound covering half the interval:

- no root when sigma f (sigma the sign of f at both ends) stays positive under
  sigma (f + f' s + f'' s^2 / 2) - L3 s^3 / 6;
- exactly one root when f changes sign while f' keeps its sign tau:
  tau (f' + f'' s) - L3 s^2 / 2 > 0.

Most intervals are cleared first by the cruder |f| > L2 h^2 / 8. Intervals that pass neither
test (roots closer than the sampling, or nearly merging) are split in four, down to
``subdivisions`` levels; rows with an interval still undecided are reported unresolved, for the
caller to solve another way. Every margin carries a rounding allowance, so a root that the
arithmetic cannot separate from its neighbour is reported unresolved rather than guessed. A
bracketed root is polished by Halley's method kept inside its bracket.
"""

from __future__ import annotations

import numpy as np

__all__ = ["evaluate", "real_roots"]

_SPLIT = 4  # an undecided interval becomes this many
_POLISH_STEPS = 40  # at most; bisection whenever a step would leave the bracket
_ROUNDING = 1e-13  # relative to sum_k A_k: values below this are rounding noise
_CUBIC_STEP = 1e-9  # radians: a Halley step this short leaves an error near its cube


def evaluate(columns, t: np.ndarray, derivatives: int = 1) -> tuple[np.ndarray, ...]:
    """f and its first ``derivatives`` (0 to 2) derivatives at angles t (R,).

    ``columns``: the seven coefficients, each an (R,) array (contiguous arrays, not the
    strided columns of an (R, 7) array, keep the arithmetic fast)."""
    a0, a1, b1, a2, b2, a3, b3 = columns
    c1, s1 = np.cos(t), np.sin(t)
    c2, s2 = c1 * c1 - s1 * s1, 2.0 * s1 * c1
    c3, s3 = c2 * c1 - s2 * s1, s2 * c1 + c2 * s1
    h1, h2, h3 = a1 * c1 + b1 * s1, a2 * c2 + b2 * s2, a3 * c3 + b3 * s3
    out = [a0 + h1 + h2 + h3]
    if derivatives >= 1:
        out.append(b1 * c1 - a1 * s1 + 2.0 * (b2 * c2 - a2 * s2) + 3.0 * (b3 * c3 - a3 * s3))
    if derivatives >= 2:
        out.append(-h1 - 4.0 * h2 - 9.0 * h3)
    return tuple(out)


def _grid_basis(samples: int) -> np.ndarray:
    """(7, 3 (samples + 1)): the f, then f', then f'' basis functions at -pi + 2 pi i /
    samples."""
    t = -np.pi + 2.0 * np.pi * np.arange(samples + 1) / samples
    basis = np.zeros((3, 7, samples + 1))
    basis[0, 0] = 1.0
    for k in (1, 2, 3):
        c, s = np.cos(k * t), np.sin(k * t)
        basis[:, 2 * k - 1] = [c, -k * s, -k * k * c]
        basis[:, 2 * k] = [s, k * c, -k * k * s]
    basis[..., -1] = basis[..., 0]  # pi is -pi: the same values at both ends, to the bit
    return basis.transpose(1, 0, 2).reshape(7, -1)


def _stays_positive(alpha, beta, gamma, delta, length):
    """alpha + beta s + gamma s^2 / 2 - delta s^3 / 6 > 0 for every s in [0, length]
    (delta > 0): at both ends, and at the cubic's local minimum if it falls in between."""

    def at(s):
        return alpha + s * (beta + s * (0.5 * gamma - delta * s / 6.0))

    with np.errstate(invalid="ignore"):
        # g' = beta + gamma s - delta s^2 / 2 = 0 at the local minimum (the smaller root)
        s_min = (gamma - np.sqrt(gamma * gamma + 2.0 * delta * beta)) / delta
    inside = (s_min > 0) & (s_min < length)  # False where g' has no root (NaN)
    return (alpha > 0) & (at(length) > 0) & ~(inside & ~(at(np.where(inside, s_min, 0)) > 0))


def _decide(h, f0, d0, e0, f1, d1, e1, bound, noise):
    """(one root, no root) masks of intervals of width h, from f, f', f'' at both ends and
    ``bound`` >= |f'''|."""
    s = 0.5 * h
    change = (f0 < 0) != (f1 < 0)
    sigma = np.where(f1 < 0, -1.0, 1.0)
    empty = ~change & _stays_positive(sigma * f0 - noise, sigma * d0, sigma * e0, bound, s)
    empty &= _stays_positive(sigma * f1 - noise, -sigma * d1, sigma * e1, bound, s)
    # tau f'(a + s) >= tau (f'(a) + f''(a) s) - bound s^2 / 2 is concave: its ends decide
    tau = np.where(d0 < 0, -1.0, 1.0)
    margin = 0.5 * bound * s * s + 3.0 * noise
    single = change & (tau * d0 > 3.0 * noise) & (tau * d1 > 3.0 * noise)
    single &= (tau * (d0 + e0 * s) > margin) & (tau * (d1 - e1 * s) > margin)
    return single, empty


def real_roots(coefficients: np.ndarray, samples: int = 32, subdivisions: int = 8):
    """Every real root in [-pi, pi) of each row's polynomial, where it can be certified.

    Parameters
    ----------
    coefficients:
        (N, 7) rows (a0, a1, b1, a2, b2, a3, b3), finite.
    samples:
        Intervals of the first grid on [-pi, pi).
    subdivisions:
        Levels of four-way splitting of an undecided interval before giving up on its row.

    Returns
    -------
    rows, angles:
        (R,) row index and root in [-pi, pi) of every root found (each simple and isolated),
        in no particular order.
    unresolved:
        (N,) bool: rows with an interval that stayed undecided (none of their roots is
        listed), including rows whose polynomial is zero.
    """
    coefficients = np.asarray(coefficients, dtype=float)
    columns = [np.ascontiguousarray(c) for c in coefficients.T]
    amplitude = np.column_stack([np.abs(columns[0])]
                                + [np.hypot(columns[2 * k - 1], columns[2 * k])
                                   for k in (1, 2, 3)])
    bound = amplitude[:, 1] + 8.0 * amplitude[:, 2] + 27.0 * amplitude[:, 3]
    noise = _ROUNDING * amplitude.sum(axis=1)
    unresolved = ~(amplitude.sum(axis=1) > 0)
    h = 2.0 * np.pi / samples
    # einsum, not matmul: BLAS threads would spin on the other core between calls
    values = np.einsum("nc,cm->nm", coefficients, _grid_basis(samples))  # f, f', f''
    f = values[:, :samples + 1]
    negative = f < 0
    change = negative[:, :-1] != negative[:, 1:]
    magnitude = np.abs(f)
    crude = (amplitude[:, 1] + 4.0 * amplitude[:, 2] + 9.0 * amplitude[:, 3]) * (h * h / 8.0)
    crude += noise
    clear = ~change & (np.minimum(magnitude[:, :-1], magnitude[:, 1:]) > crude[:, None])
    rows, starts = np.nonzero(~clear)
    flat, index = values.ravel(), rows * values.shape[1] + starts
    ends = tuple(flat[index + j + k * (samples + 1)] for j in (0, 1) for k in range(3))
    del values, f, negative, change, magnitude, clear
    low, width = -np.pi + h * starts, np.full(rows.size, h)
    brackets = []
    for level in range(subdivisions + 1):
        if level:  # split the undecided intervals
            width = width / _SPLIT
            cuts = low[:, None] + width[:, None] * np.arange(_SPLIT)  # (U, SPLIT) starts
            inner = np.repeat(rows, _SPLIT - 1)
            values = evaluate([c[inner] for c in columns], cuts[:, 1:].ravel(), 2)
            # f, f', f'' at the SPLIT + 1 ends of the pieces, (U, SPLIT + 1) each
            grid = [np.column_stack([ends[j], values[j].reshape(-1, _SPLIT - 1), ends[j + 3]])
                    for j in range(3)]
            rows, low, width = np.repeat(rows, _SPLIT), cuts.ravel(), np.repeat(width, _SPLIT)
            ends = (tuple(g[:, :-1].ravel() for g in grid)
                    + tuple(g[:, 1:].ravel() for g in grid))
        single, empty = _decide(width, *ends, bound[rows], noise[rows])
        brackets.append((rows[single], low[single], width[single], ends[0][single],
                         ends[3][single]))
        keep = ~single & ~empty
        rows, low, width = rows[keep], low[keep], width[keep]
        ends = tuple(v[keep] for v in ends)
        if rows.size == 0:
            break
    unresolved[rows] = True
    rows, low, width, f_low, f_high = (np.concatenate(x) for x in zip(*brackets))
    keep = ~unresolved[rows]
    rows, low, width, f_low, f_high = (x[keep] for x in (rows, low, width, f_low, f_high))
    angles = _polish([c[rows] for c in columns], low, width, f_low, f_high,
                     noise[rows] / 64.0)
    return rows, np.where(angles >= np.pi, angles - 2.0 * np.pi, angles), unresolved


def _polish(columns: list[np.ndarray], low: np.ndarray, width: np.ndarray, f_low: np.ndarray,
            f_high: np.ndarray, noise: np.ndarray) -> np.ndarray:
    """The one root of f in each bracket [low, low + width] (f monotone there, f_low and
    f_high its end values): Halley's method from the secant point, bisecting whenever a step
    would leave the bracket. A bracket is done when f is at rounding level (``noise``), the
    point stops moving, or a Halley step shorter than _CUBIC_STEP was taken (its error is then
    of the order of the step cubed)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        x = low + width * np.clip(f_low / (f_low - f_high), 0.0, 1.0)
    x = np.where(np.isfinite(x), x, low + 0.5 * width)
    result = x.copy()
    index = np.arange(x.size)  # the unfinished brackets
    state = (columns, x, low, low + width, f_low < 0, noise)
    for _ in range(_POLISH_STEPS):
        cols, x, lo, hi, negative_low, tiny = state
        value, slope, curvature = evaluate(cols, x, 2)
        below = (value < 0) == negative_low  # x lies on the lower end's side of the root
        lo, hi = np.where(below, x, lo), np.where(below, hi, x)
        with np.errstate(divide="ignore", invalid="ignore"):  # Halley's step
            step = x - 2.0 * value * slope / (2.0 * slope * slope - value * curvature)
        halley = (step > lo) & (step < hi)
        new = np.where(halley, step, 0.5 * (lo + hi))
        moved = np.abs(new - x)
        at_root = np.abs(value) <= tiny
        new = np.where(at_root, x, new)
        result[index] = new
        finished = at_root | (moved <= 1e-15 * (1.0 + np.abs(x)))
        finished |= halley & (moved <= _CUBIC_STEP)
        if finished.all():
            break
        if finished.mean() > 0.125:  # compact: fewer, shorter arrays from here on
            keep = np.flatnonzero(~finished)
            index = index[keep]
            state = ([c[keep] for c in cols], new[keep], lo[keep], hi[keep], negative_low[keep],
                     tiny[keep])
        else:  # finished brackets stay: their steps are (nearly) zero
            state = (cols, new, lo, hi, negative_low, tiny)
    return result
