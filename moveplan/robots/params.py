"""Validation of robot parameters, shared by every robot model."""

from __future__ import annotations

import numpy as np

from moveplan.errors import RobotDefinitionError

__all__ = ["ANGLE_ROUNDING", "LENGTH_RANGE", "MIN_LIMIT_WIDTH", "annuli_overlap", "cross2",
           "joint_limits", "length", "points"]

#: the lengths a robot may give, in any unit, when not zero: squares, products and sums of
#: lengths stay far from float overflow and underflow (1e-12 to 1e12 spans a nanometre to a
#: million kilometres in metres)
LENGTH_RANGE = (1e-12, 1e12)

#: angular joint limits within this of +-pi (radians) are a printed rounding of pi (3.14159,
#: 3.1416) and are taken as +-pi; farther out they are refused
ANGLE_ROUNDING = 1e-4
#: the narrowest joint range (radians, or the length unit): a joint box thinner than this has
#: a measure that underflows and cells no tree can resolve
MIN_LIMIT_WIDTH = 1e-9
#: relative tolerance under which two reach circles count as touching (a single point)
_TOUCH = 1e-9


def cross2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Planar cross product a_x b_y - a_y b_x over the last axis."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def length(name: str, value, allow_zero: bool = False) -> float:
    """A length within :data:`LENGTH_RANGE`, or 0 with ``allow_zero`` (radii, thicknesses)."""
    if isinstance(value, (str, bytes, bool)):
        raise RobotDefinitionError(f"{name} must be a number; got {value!r}")
    try:
        number = float(value)
    except (TypeError, ValueError, OverflowError):
        raise RobotDefinitionError(f"{name} must be a number; got {value!r}") from None
    if not np.isfinite(number) or number < 0 or (number == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise RobotDefinitionError(f"{name} must be a finite length {bound}; got {value!r}")
    low, high = LENGTH_RANGE
    if number != 0 and not low <= number <= high:
        raise RobotDefinitionError(f"{name} must lie between {low:g} and {high:g} (any unit)"
                                   f"{' or be 0' if allow_zero else ''}; got {value!r}")
    return number


def points(name: str, value, shape: tuple[int, ...], form: str) -> np.ndarray:
    """Coordinates of the given ``shape``, finite and at most ``LENGTH_RANGE[1]`` in size.

    ``form`` says what is expected in messages, e.g. ``"three points [[x, y], ...]"``.
    """
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise RobotDefinitionError(f"{name} must be {form}; got {value!r}") from None
    if array.shape != shape or not np.all(np.isfinite(array)):
        raise RobotDefinitionError(f"{name} must be {form} of finite numbers; got {value!r}")
    if np.any(np.abs(array) > LENGTH_RANGE[1]):
        raise RobotDefinitionError(f"{name}: coordinates must be at most {LENGTH_RANGE[1]:g} in "
                                   f"size; got {value!r}")
    return array


def joint_limits(value, n: int, kind: str) -> np.ndarray | None:
    """n pairs [low, high] with low < high; None means unlimited.

    ``kind`` is ``"angle"`` (radians within [-pi, pi]) or ``"length"`` (prismatic, low >= 0).
    An angle within :data:`ANGLE_ROUNDING` (1e-4 rad) of +-pi is a printed rounding of pi
    (3.14159, 3.1416, -3.1416) and is taken as exactly +-pi, so the limits are clamped to
    [-pi, pi].
    """
    if value is None:
        return None
    unit = "angles in radians" if kind == "angle" else "leg lengths"
    try:
        limits = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise RobotDefinitionError(
            f"joint_limits must be {n} pairs [low, high] of {unit}; got {value!r}") from None
    if limits.shape != (n, 2) or not np.all(np.isfinite(limits)):
        raise RobotDefinitionError(
            f"joint_limits must be {n} pairs [low, high] of finite {unit}; got {value!r}")
    if np.any(limits[:, 0] >= limits[:, 1]):
        raise RobotDefinitionError(f"joint_limits need low < high for every joint; got {value!r}")
    if kind == "angle":
        if np.any(np.abs(limits) > np.pi + ANGLE_ROUNDING):
            raise RobotDefinitionError(
                f"angular joint_limits must lie in [-pi, pi] (radians; +-{ANGLE_ROUNDING:g} "
                f"allowed for a printed pi such as 3.1416); got {value!r}")
        # a printed rounding of pi (3.14159, 3.1416) means pi
        limits = np.where(np.abs(np.abs(limits) - np.pi) <= ANGLE_ROUNDING,
                          np.copysign(np.pi, limits), limits)
        if np.any(limits[:, 0] >= limits[:, 1]):
            raise RobotDefinitionError(
                f"joint_limits need low < high for every joint; got {value!r}")
    if np.any(limits[:, 1] - limits[:, 0] < MIN_LIMIT_WIDTH):
        raise RobotDefinitionError(
            f"joint_limits: every joint's range high - low must be at least "
            f"{MIN_LIMIT_WIDTH:g}; got {value!r}")
    if kind == "length" and np.any(limits[:, 0] < 0):
        raise RobotDefinitionError(
            f"joint_limits need 0 <= low < high for every leg; got {value!r}")
    if kind == "length" and np.any(limits > LENGTH_RANGE[1]):
        raise RobotDefinitionError(
            f"joint_limits: leg lengths must be at most {LENGTH_RANGE[1]:g}; got {value!r}")
    return limits


def annuli_overlap(gap: float, inner, outer, legs=("leg 1", "leg 2"),
                   bases=("A1", "A2")) -> None:
    """Refuse two planar legs whose reachable sets do not overlap in a region of positive area.

    Leg i reaches the annulus inner[i] <= |P - base_i| <= outer[i]; the bases are ``gap``
    apart. The open annuli meet exactly when outer[0] + outer[1] > gap, inner[0] < gap +
    outer[1] and inner[1] < gap + outer[0]; when one of these holds with equality (up to a
    relative 1e-9) the legs only touch and the workspace is a single point.
    """
    scale = gap + float(np.sum(outer))
    tolerance = _TOUCH * scale
    conditions = (
        (outer[0] + outer[1] - gap,
         f"{legs[0]} and {legs[1]} fully stretched reach {outer[0]:g} + {outer[1]:g} = "
         f"{outer[0] + outer[1]:g} while |{bases[0]}{bases[1]}| = {gap:g}"),
        (gap + outer[1] - inner[0],
         f"{legs[1]} reaches at most {gap + outer[1]:g} from {bases[0]} while {legs[0]} "
         f"cannot come closer than {inner[0]:g} to {bases[0]}"),
        (gap + outer[0] - inner[1],
         f"{legs[0]} reaches at most {gap + outer[0]:g} from {bases[1]} while {legs[1]} "
         f"cannot come closer than {inner[1]:g} to {bases[1]}"),
    )
    for margin, reason in conditions:
        if margin < -tolerance:
            raise RobotDefinitionError(
                f"this robot cannot close: no pose is reachable by both legs ({reason})")
        if margin <= tolerance:
            raise RobotDefinitionError(
                f"the workspace of this robot is a single point: its legs only touch "
                f"({reason}); make them overlap")
