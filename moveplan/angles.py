"""Angles modulo 2 pi: the one place where periodic coordinates are wrapped and unwrapped.

Every function takes floats or numpy arrays (elementwise) and keeps the arithmetic of a plain
expression, so a scalar call from an OMPL callback costs no more than the expression itself.
``periodic`` arguments are boolean masks over the last axis: entries where it is False pass
through unchanged.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["TWO_PI", "nearest_turn", "turn_shift", "unwrap_near", "unwrap_path", "wrap_into",
           "wrap_to_pi"]

TWO_PI = 2 * math.pi


def wrap_to_pi(angle):
    """``angle`` mapped into [-pi, pi)."""
    return (angle + math.pi) % TWO_PI - math.pi


def wrap_into(angle, low, period=TWO_PI):
    """``angle`` mapped into [low, low + period) (one period of a periodic coordinate)."""
    return low + np.mod(angle - low, period)


def turn_shift(angle, reference, periodic=True):
    """The whole turns (a multiple of 2 pi) that bring ``angle`` nearest to ``reference``;
    0 where ``periodic`` is False."""
    return np.where(periodic, np.round((reference - angle) / TWO_PI) * TWO_PI, 0.0)


def unwrap_near(angle, reference, periodic=True):
    """``angle`` shifted by whole turns to be nearest to ``reference`` on periodic entries."""
    return np.where(periodic, angle + turn_shift(angle, reference), angle)


def nearest_turn(angle: float, reference: float) -> float:
    """Scalar :func:`unwrap_near` for one periodic float (per-state callbacks: no numpy)."""
    return angle + round((reference - angle) / TWO_PI) * TWO_PI


def unwrap_path(angles: np.ndarray, reference, periodic) -> np.ndarray:
    """Rows of ``angles`` (M, n) made continuous on the periodic columns, the whole path then
    shifted by whole turns so that its first row is nearest to ``reference`` (n,)."""
    periodic = np.asarray(periodic, dtype=bool)
    out = np.array(angles, dtype=float, copy=True)
    out[:, periodic] = np.unwrap(out[:, periodic], axis=0)
    return np.where(periodic, out + turn_shift(out[0], reference), angles)
