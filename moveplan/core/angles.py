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
           "wrap_slack", "wrap_steps", "wrap_to_pi"]

TWO_PI = 2 * math.pi


def wrap_to_pi(angle):
    """``angle`` mapped into [-pi, pi)."""
    return (angle + math.pi) % TWO_PI - math.pi


def wrap_steps(steps, periodic) -> np.ndarray:
    """Differences of coordinates (..., n), the periodic columns (``periodic``: (n,) bool)
    taken the short way, into [-pi, pi) (:func:`wrap_to_pi`); a new float array."""
    out = np.array(steps, dtype=float, copy=True)
    out[..., periodic] = wrap_to_pi(out[..., periodic])
    return out


def wrap_into(angle, low, period=TWO_PI):
    """``angle`` mapped into [low, low + period] (one period of a periodic coordinate).

    An angle already in [low, low + period] (both ends included) comes back unchanged, bit for
    bit: a pose given in range is the pose located and proven. Any other is shifted by whole
    periods into [low, low + period), which rounds (see :func:`wrap_slack`)."""
    shifted = low + np.mod(angle - low, period)
    with np.errstate(invalid="ignore"):
        return np.where((angle >= low) & (angle <= low + period), angle, shifted)


def wrap_slack(angle, wrapped, low, period=TWO_PI):
    """A bound on how far ``wrapped`` (:func:`wrap_into` of ``angle``) may be from the angle
    it stands for, ``angle`` minus whole turns of 2 pi exactly: 0 where it was not shifted.

    The shift rounds three times (``angle - low``, the remainder, ``low +`` it; half an ulp
    each) and takes k turns of the floating-point ``period`` for k turns of 2 pi (2 pi is
    within half an ulp of its float): at most ulp(|angle| + |low|) + (|k| / 2 + 1) ulp(2 pi),
    which (|k| + 3) ulp(|angle| + |low| + |wrapped| + |period|) exceeds."""
    angle, wrapped = np.asarray(angle, dtype=float), np.asarray(wrapped, dtype=float)
    turns = np.abs(np.round((angle - wrapped) / period))
    bound = (turns + 3) * np.spacing(np.abs(angle) + np.abs(low) + np.abs(wrapped)
                                     + abs(period))
    return np.where(angle == wrapped, 0.0, bound)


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
