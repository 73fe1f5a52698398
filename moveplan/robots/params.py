"""Validation of robot parameters, shared by every robot model."""

from __future__ import annotations

import numpy as np

from moveplan.errors import RobotDefinitionError

__all__ = ["cross2", "length", "joint_limits"]


def cross2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Planar cross product a_x b_y - a_y b_x over the last axis."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def length(name: str, value, allow_zero: bool = False) -> float:
    """A finite length: > 0, or >= 0 with ``allow_zero`` (radii, thicknesses)."""
    if isinstance(value, (str, bytes, bool)):
        raise RobotDefinitionError(f"{name} must be a number; got {value!r}")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise RobotDefinitionError(f"{name} must be a number; got {value!r}") from None
    if not np.isfinite(number) or number < 0 or (number == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise RobotDefinitionError(f"{name} must be a finite length {bound}; got {value!r}")
    return number


def joint_limits(value, n: int, kind: str) -> np.ndarray | None:
    """n pairs [low, high] with low < high; None means unlimited.

    ``kind`` is ``"angle"`` (radians within [-pi, pi]) or ``"length"`` (prismatic, low >= 0).
    """
    if value is None:
        return None
    unit = "angles in radians" if kind == "angle" else "leg lengths"
    try:
        limits = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise RobotDefinitionError(
            f"joint_limits must be {n} pairs [low, high] of {unit}; got {value!r}") from None
    if limits.shape != (n, 2) or not np.all(np.isfinite(limits)):
        raise RobotDefinitionError(
            f"joint_limits must be {n} pairs [low, high] of finite {unit}; got {value!r}")
    if np.any(limits[:, 0] >= limits[:, 1]):
        raise RobotDefinitionError(f"joint_limits need low < high for every joint; got {value!r}")
    if kind == "angle" and (np.any(limits < -np.pi - 1e-9) or np.any(limits > np.pi + 1e-9)):
        raise RobotDefinitionError(
            f"angular joint_limits must lie in [-pi, pi] (radians); got {value!r}")
    if kind == "length" and np.any(limits[:, 0] < 0):
        raise RobotDefinitionError(
            f"joint_limits need 0 <= low < high for every leg; got {value!r}")
    return limits
