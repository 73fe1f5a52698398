"""Numbers as people read them: significant digits, not fixed decimals.

A robot in metres and one in millimetres print alike: ``number(0.000123)`` is ``0.000123``, not
``0.0001``; zero is ``0``, not ``0.0000``. Every summary (aspect maps, certificates, plans,
poses, benchmarks, sweeps, the demo's page) formats its numbers here.

>>> number(0.0), number(-0.8), number(250.7788), number(1234567.0), number(2.5e-7)
('0', '-0.8', '250.8', '1234567', '2.5e-07')
>>> vector([0.0, 0.0, -0.8])
'(0, 0, -0.8)'
>>> percent(99.651, 100.0), percent(0.0, 5.0), percent(1.0, 0.0)
('99.65 %', '0 %', '-')
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["DIGITS", "count_of", "interval", "number", "percent", "vector"]

#: significant digits of a summary number
DIGITS = 4


def number(value, digits: int = DIGITS) -> str:
    """``value`` with ``digits`` significant digits, trailing zeros dropped; whole numbers of
    more digits print in full, very small ones in exponent form; NaN and infinities as words."""
    value = float(value)
    if not math.isfinite(value):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
    if value == 0:
        return "0"
    if abs(value) >= 10.0**digits:
        return f"{value:.0f}"
    text = f"{value:.{digits}g}"
    return "0" if text in ("-0", "0") else text


def vector(values, digits: int = DIGITS) -> str:
    """A pose or joint vector as ``(x, y, ...)``."""
    return "(" + ", ".join(number(v, digits) for v in np.atleast_1d(values)) + ")"


def interval(low, high, digits: int = DIGITS) -> str:
    """Bounds as ``[low, high]``."""
    return f"[{number(low, digits)}, {number(high, digits)}]"


def percent(part, whole, digits: int = DIGITS) -> str:
    """``part`` as a percentage of ``whole`` (``-`` when the whole is zero or missing)."""
    if whole is None or not float(whole) > 0:
        return "-"
    return f"{number(100.0 * float(part) / float(whole), digits)} %"


def count_of(count: int, noun: str, many: str | None = None) -> str:
    """``1 free aspect``, ``2 free aspects``; ``many`` when the plural is not noun + s
    (``count_of(3, "box", "boxes")``)."""
    return f"{count} {noun}" if count == 1 else f"{count} {many or noun + 's'}"
