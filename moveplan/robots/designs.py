"""Design parameters as ranges: a robot file that describes a box of designs.

A robot file may give a numeric parameter as a range, ``[lo, hi]`` or ``{"nominal": v, "tol":
t}`` (the range [v - t, v + t], its ends rounded outward)::

    {"type": "fivebar", "L0": 8, "L1": {"nominal": 7, "tol": 0.05}, "L2": [6.95, 7.05],
     "L3": 5, "L4": 5}

Ranges are allowed on lengths (the five-bar's L0 ... L4; a leg's ``proximal``, ``distal``,
``arm``, ``rod``; the Delta's R, r, L_a, L_b), on the coordinates of points (a leg's ``base``
and ``attach``, an obstacle's ``center``, ``size`` and polygon ``points``: each coordinate a
number or a range), and on radii (``link_radius``, ``platform_radius``, a leg's ``radius``, an
obstacle's ``radius`` and ``height``, the Delta's arm and forearm radii). A range anywhere else
(a count, a flag, a name, a joint limit) is a :class:`~moveplan.errors.RobotDefinitionError`.

:func:`~moveplan.robots.load_robot` then returns the *nominal design* (every range at its
nominal value: the midpoint of ``[lo, hi]``, or ``v``) as an ordinary robot, whose
``design_box`` is the :class:`DesignBox`: it builds any point design as an ordinary robot
(:meth:`DesignBox.design`), and the interval robot whose parameters are intervals
(:meth:`DesignBox.interval_robot`, :mod:`moveplan.robots.interval`), which the proofs under
tolerance enclose boxes with. A file without ranges is read exactly as before (same robot, same
fingerprint).
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from moveplan.core import arith
from moveplan.errors import InputError, RobotDefinitionError
from moveplan.robots.base import ParallelManipulator

__all__ = ["DesignBox", "DesignParameter", "describe_ranges", "find_ranges", "ranged_robot"]


def describe_ranges(designs: list[dict]) -> str:
    """A box of designs as JSON (:meth:`DesignBox.to_json`) in one line:
    ``L1 in [6.95, 7.05], L3 in [4.95, 5.05]``."""
    return ", ".join(f"{d['name']} in [{d['low']:.10g}, {d['high']:.10g}]" for d in designs)


def ranged_robot(robot, instead: str):
    """(nominal robot, its :class:`DesignBox`) of a robot with ranges (anything ``load_robot``
    takes); InputError naming ``instead`` (what to call for a robot without ranges)
    otherwise."""
    from moveplan.robots import load_robot

    nominal = load_robot(robot)
    box = getattr(nominal, "design_box", None)
    if box is None:
        raise InputError(f"this robot gives no ranges: {instead} (a robot file gives a range "
                         "as [lo, hi] or {\"nominal\": v, \"tol\": t})")
    return nominal, box

#: the lengths of each robot type's own parameters that may be ranges (kinematic)
_LENGTHS = {"fivebar": ("L0", "L1", "L2", "L3", "L4"), "delta": ("R", "r", "L_a", "L_b"),
            "rpr3": (), "parallel": ()}
#: the radii of each robot type that may be ranges (collision bodies)
_RADII = {"fivebar": ("link_radius", "platform_radius"),
          "delta": ("arm_radius", "forearm_radius", "platform_radius"),
          "rpr3": ("link_radius", "platform_radius"),
          "parallel": ("link_radius", "platform_radius")}
_LEG_LENGTHS = ("proximal", "distal", "arm", "rod")
_LEG_POINTS = ("base", "attach")
_OBSTACLE_POINTS = ("center", "size")
_OBSTACLE_SIZES = ("radius", "height")
#: corners of the design box checked to build when it has at most this many parameters
#: (beyond, the 2k designs with one parameter at an end and the others nominal)
_CORNER_LIMIT = 8
#: how many rows of designs :meth:`DesignBox.sample` draws per call at most
_MAX_SAMPLES = 100_000


@dataclass(frozen=True)
class DesignParameter:
    """One ranged parameter of a robot file.

    ``name`` is its place in the file (``L1``, ``legs[0].base[1]``, ``obstacles[0].radius``),
    ``path`` the keys and indices that reach it, ``low <= nominal <= high`` its range, and
    ``role`` ``"kinematic"`` (a length or a point of the model) or ``"collision"`` (a radius or
    an obstacle: only the bodies depend on it).
    """

    name: str
    path: tuple
    low: float
    high: float
    nominal: float
    role: str

    def to_json(self) -> dict:
        return {"name": self.name, "low": self.low, "high": self.high,
                "nominal": self.nominal, "role": self.role}


def _is_number(value: Any) -> bool:
    return not isinstance(value, bool) and isinstance(value, (int, float))


def _finite(value: Any, what: str) -> float:
    if not _is_number(value):
        raise RobotDefinitionError(f"{what} must be a number; got {value!r}"[:200])
    try:
        number = float(value)
    except OverflowError:
        number = math.inf
    if not math.isfinite(number):
        raise RobotDefinitionError(f"{what} must be a finite number; got {value!r}"[:200])
    return number


def _is_range(value: Any) -> bool:
    """Whether ``value`` is written as a range (a pair of numbers, or a nominal/tol object)."""
    if isinstance(value, dict):
        return "nominal" in value or "tol" in value
    return (isinstance(value, (list, tuple)) and len(value) == 2
            and all(_is_number(v) for v in value))


def _range(value: Any, where: str) -> tuple[float, float, float]:
    """(low, nominal, high) of a range as a robot file writes it."""
    if isinstance(value, dict):
        if set(value) != {"nominal", "tol"}:
            raise RobotDefinitionError(f"{where}: a range is {{\"nominal\": v, \"tol\": t}} or "
                                       f"[lo, hi]; got {value!r}"[:200])
        nominal = _finite(value["nominal"], f"{where}.nominal")
        tol = _finite(value["tol"], f"{where}.tol")
        if tol < 0:
            raise RobotDefinitionError(f"{where}.tol must be >= 0; got {value['tol']!r}")
        spread = arith.Interval(nominal, nominal) + arith.Interval(-tol, tol)  # outward
        return float(spread.lo), nominal, float(spread.hi)
    low = _finite(value[0], f"{where}[0]")
    high = _finite(value[1], f"{where}[1]")
    if low > high:
        raise RobotDefinitionError(f"{where}: a range [lo, hi] needs lo <= hi; got "
                                   f"{list(value)!r}")
    return low, min(max(0.5 * low + 0.5 * high, low), high), high


class _Scan:
    """Collects the ranges of a robot file while replacing each by its nominal value."""

    def __init__(self, data: dict) -> None:
        self.data = copy.deepcopy(data)
        self.parameters: list[DesignParameter] = []

    def scalar(self, container, key, where: str, path: tuple, role: str) -> None:
        if isinstance(container, dict) and key not in container:
            return
        value = container[key]
        if not _is_range(value):
            return
        low, nominal, high = _range(value, where)
        self.parameters.append(DesignParameter(where, path, low, high, nominal, role))
        container[key] = nominal

    def point(self, container, key, where: str, path: tuple, role: str) -> None:
        if isinstance(container, dict) and key not in container:
            return
        value = container[key]
        if not isinstance(value, list):
            return
        if all(_is_number(v) for v in value):
            return  # an ordinary point (the robot file's own checks follow)
        for k in range(len(value)):
            self.scalar(value, k, f"{where}[{k}]", (*path, k), role)

    def run(self) -> None:
        data = self.data
        kind = data.get("type")
        for key in _LENGTHS.get(kind, ()):
            self.scalar(data, key, key, (key,), "kinematic")
        for key in _RADII.get(kind, ()):
            self.scalar(data, key, key, (key,), "collision")
        legs = data.get("legs") if kind == "parallel" else None
        for i, leg in enumerate(legs if isinstance(legs, list) else ()):
            if not isinstance(leg, dict):
                continue
            where = f"legs[{i}]"
            for key in _LEG_LENGTHS:
                self.scalar(leg, key, f"{where}.{key}", ("legs", i, key), "kinematic")
            for key in _LEG_POINTS:
                self.point(leg, key, f"{where}.{key}", ("legs", i, key), "kinematic")
            radius = leg.get("radius")
            if isinstance(radius, dict) and not _is_range(radius):
                for name in list(radius):
                    self.scalar(radius, name, f"{where}.radius.{name}",
                                ("legs", i, "radius", name), "collision")
            else:
                self.scalar(leg, "radius", f"{where}.radius", ("legs", i, "radius"),
                            "collision")
        obstacles = data.get("obstacles")
        for i, obstacle in enumerate(obstacles if isinstance(obstacles, list) else ()):
            if not isinstance(obstacle, dict):
                continue
            where = f"obstacles[{i}]"
            for key in _OBSTACLE_POINTS:
                self.point(obstacle, key, f"{where}.{key}", ("obstacles", i, key), "collision")
            for key in _OBSTACLE_SIZES:
                self.scalar(obstacle, key, f"{where}.{key}", ("obstacles", i, key),
                            "collision")
            points = obstacle.get("points")
            for j in range(len(points) if isinstance(points, list) else 0):
                if isinstance(points[j], list):
                    self.point(points, j, f"{where}.points[{j}]", ("obstacles", i, "points", j),
                               "collision")
        _refuse_left(data, "")


def _refuse_left(value: Any, where: str) -> None:
    """A RobotDefinitionError for a nominal/tol object where no range is allowed."""
    if isinstance(value, dict):
        if "nominal" in value or "tol" in value:
            raise RobotDefinitionError(
                f"{where or 'robot file'}: a range is allowed only on lengths, point "
                f"coordinates, radii and obstacle sizes (docs/design.md, tolerances), not "
                f"here (a count, a flag, a name, a limit); got {value!r}"[:300])
        for key, item in value.items():
            _refuse_left(item, f"{where}.{key}" if where else str(key))
    elif isinstance(value, list):
        for k, item in enumerate(value):
            _refuse_left(item, f"{where}[{k}]")


def find_ranges(data: dict) -> tuple[dict, tuple[DesignParameter, ...]]:
    """The robot file ``data`` with every range replaced by its nominal value, and the ranges.

    Raises
    ------
    RobotDefinitionError
        A malformed range (lo > hi, a negative tol, a non-finite end) or a range where none
        is allowed.
    """
    scan = _Scan(data)
    scan.run()
    return scan.data, tuple(scan.parameters)


def _put(data: dict, path: tuple, value: float) -> None:
    target = data
    for key in path[:-1]:
        target = target[key]
    target[path[-1]] = value


class DesignBox:
    """The box of designs a robot file with ranges describes.

    Parameters
    ----------
    data:
        The robot file with every range replaced by its nominal value.
    parameters:
        The ranged parameters, in the order the file gives them.
    base_dir:
        Where mesh files named in it are read.

    Attributes
    ----------
    names, lower, upper, nominal:
        The parameters' names and their ranges, (k,) arrays.
    """

    def __init__(self, data: dict, parameters: tuple[DesignParameter, ...],
                 base_dir: str | None = None) -> None:
        self.data = data
        self.parameters = tuple(parameters)
        self.base_dir = base_dir
        self.names = tuple(p.name for p in self.parameters)
        self.lower = np.array([p.low for p in self.parameters], dtype=float)
        self.upper = np.array([p.high for p in self.parameters], dtype=float)
        self.nominal = np.array([p.nominal for p in self.parameters], dtype=float)

    def __len__(self) -> int:
        return len(self.parameters)

    def restricted(self, lower, upper) -> DesignBox:
        """The sub-box [lower, upper] ((k,) arrays within this box) of the same robot file;
        its nominal design is its centre."""
        lower, upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
        if lower.shape != (len(self),) or upper.shape != (len(self),) or np.any(
                lower > upper) or np.any(lower < self.lower) or np.any(upper > self.upper):
            raise InputError(f"a sub-box of the design box needs {len(self)} ranges within it")
        parameters = tuple(
            DesignParameter(p.name, p.path, float(lo), float(hi),
                            float(min(max(0.5 * lo + 0.5 * hi, lo), hi)), p.role)
            for p, lo, hi in zip(self.parameters, lower, upper))
        return DesignBox(self.data, parameters, self.base_dir)

    # ---------------------------------------------------------------------------- designs
    def values(self, design=None) -> np.ndarray:
        """A design as its (k,) parameter values: None for the nominal design, a (k,) vector,
        or a mapping name -> value (the others nominal). InputError outside the box."""
        if design is None:
            return self.nominal.copy()
        if isinstance(design, dict):
            values = self.nominal.copy()
            for name, value in design.items():
                if name not in self.names:
                    raise InputError(f"no ranged parameter {name!r}; the design box has "
                                     f"{', '.join(self.names)}")
                values[self.names.index(name)] = _finite(value, name)
        else:
            values = np.asarray(design, dtype=float)
            if values.shape != (len(self),):
                raise InputError(f"a design is {len(self)} values ({', '.join(self.names)}); "
                                 f"got shape {values.shape}")
        if not np.all(np.isfinite(values)):
            raise InputError("a design's values must be finite")
        outside = np.flatnonzero((values < self.lower) | (values > self.upper))
        if outside.size:
            k = int(outside[0])
            raise InputError(f"{self.names[k]} = {values[k]!r} lies outside its range "
                             f"[{self.lower[k]!r}, {self.upper[k]!r}]")
        return values

    def design_data(self, design=None) -> dict:
        """The robot file of one point design (see :meth:`values`)."""
        values = self.values(design)
        data = copy.deepcopy(self.data)
        for parameter, value in zip(self.parameters, values):
            _put(data, parameter.path, float(value))
        return data

    def design(self, design=None) -> ParallelManipulator:
        """One point design as an ordinary robot (see :meth:`values`); RobotDefinitionError
        when that design cannot be built."""
        from moveplan.robots import robot_from_dict

        return robot_from_dict(self.design_data(design), self.base_dir)

    def corner(self, index: int) -> np.ndarray:
        """Corner ``index`` of the box: bit j of the index puts parameter j at its upper end."""
        bits = (int(index) >> np.arange(len(self))) & 1
        return np.where(bits == 1, self.upper, self.lower)

    def corners(self) -> np.ndarray:
        """Every corner, (2^k, k)."""
        return np.array([self.corner(i) for i in range(1 << len(self))])

    def sample(self, count: int, rng: np.random.Generator) -> np.ndarray:
        """``count`` designs drawn uniformly from the box, (count, k)."""
        count = int(min(max(count, 0), _MAX_SAMPLES))
        return self.lower + (self.upper - self.lower) * rng.random((count, len(self)))

    def check_buildable(self) -> None:
        """RobotDefinitionError, saying which design, when a checked design of the box cannot
        be built: every corner for at most 8 parameters, else each parameter at each end with
        the others nominal (a check of those designs, not of the whole box)."""
        if len(self) <= _CORNER_LIMIT:
            designs = self.corners()
        else:
            designs = []
            for k in range(len(self)):
                for end in (self.lower[k], self.upper[k]):
                    values = self.nominal.copy()
                    values[k] = end
                    designs.append(values)
        for values in designs:
            try:
                self.design(values)
            except RobotDefinitionError as error:
                where = ", ".join(f"{n} = {v:.10g}" for n, v in zip(self.names, values))
                raise RobotDefinitionError(f"the design box holds a robot that cannot be "
                                           f"built, at {where}: {error}") from None

    def to_json(self) -> list[dict]:
        """The box as JSON: one entry per parameter (name, low, high, nominal, role)."""
        return [p.to_json() for p in self.parameters]

    def describe(self) -> str:
        """The box in one line: ``L1 in [6.95, 7.05], L3 in [4.95, 5.05]``."""
        return describe_ranges(self.to_json())

    @property
    def changes_bodies(self) -> bool:
        """Whether a range changes a body (a radius, an obstacle, a length a body's size
        follows): the outer and inner interval robots then differ, and a collision proven on
        the outer one is none for every design."""
        return any(p.role == "collision" for p in self.parameters) or bool(self.derived_radii())

    def derived_radii(self) -> list[tuple[str, DesignParameter, float]]:
        """The radii the robot type derives from a ranged length when the file leaves them out
        (the Delta's plates follow R and r: ``DERIVED_RADII`` of its class), as (radius key,
        the length's parameter, margin): radius = length + margin."""
        from moveplan.robots import ROBOT_TYPES

        derived = getattr(ROBOT_TYPES.get(self.data.get("type")), "DERIVED_RADII", {})
        return [(key, p, margin) for key, (length, margin) in derived.items()
                if self.data.get(key) is None for p in self.parameters if p.path == (length,)]

    # ------------------------------------------------------------------------ the interval robot
    def interval_robot(self, bodies: str = "outer"):
        """The robot whose parameters are the box's intervals, for proofs over the box.

        Its kinematic parameters are intervals (chart functions on boxes are enclosed for every
        design); its bodies and obstacles, which the ranges of radii and obstacles change, are
        one set that holds every design's (``bodies="outer"``: no collision with them proves
        none for every design) or that every design's holds (``"inner"``: a collision with them
        is one for every design).

        Raises
        ------
        InputError
            A range the proofs do not enclose yet (docs/design.md, section 8).

        Returns
        -------
        moveplan.robots.interval.IntervalRobot
        """
        from moveplan.robots.interval import interval_robot

        return interval_robot(self, bodies)
