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
(:meth:`DesignBox.design`), and the :class:`IntervalRobot` whose parameters are intervals
(:meth:`DesignBox.interval_robot`), which the proofs under tolerance enclose boxes with. A
file without ranges is read exactly as before (same robot, same fingerprint).
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from moveplan.core import arith
from moveplan.errors import InputError, RobotDefinitionError
from moveplan.robots.base import ChartTerms, ParallelManipulator

__all__ = ["DesignBox", "DesignParameter", "IntervalRobot", "find_ranges"]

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
        return ", ".join(f"{p.name} in [{p.low:.10g}, {p.high:.10g}]" for p in self.parameters)

    # ------------------------------------------------------------------------ the interval robot
    def interval_robot(self, bodies: str = "outer") -> IntervalRobot:
        """The robot whose parameters are the box's intervals, for proofs over the box.

        Its kinematic parameters are intervals (chart functions on boxes are enclosed for every
        design); its bodies and obstacles, which the ranges of radii and obstacles change, are
        one set that holds every design's (``bodies="outer"``: no collision with them proves
        none for every design) or that every design's holds (``"inner"``: a collision with them
        is one for every design).

        Raises
        ------
        InputError
            A range the proofs do not enclose yet (see docs/design.md, tolerances).
        """
        if bodies not in ("outer", "inner"):
            raise InputError(f"bodies must be 'outer' or 'inner'; got {bodies!r}")
        from moveplan.robots import robot_from_dict

        data = copy.deepcopy(self.data)
        kinematic = {}
        for parameter in self.parameters:
            if parameter.role == "kinematic":
                kinematic[parameter.path] = _parameter(parameter.low, parameter.high)
            else:
                _collision_bound(data, parameter, bodies)
        _bound_obstacles(data, self, bodies)
        point = robot_from_dict(data, self.base_dir)
        if not kinematic:
            return IntervalRobot(point, point, self, bodies)
        return IntervalRobot(point, _enclosed(point, data, kinematic), self, bodies)


def _collision_bound(data: dict, parameter: DesignParameter, bodies: str) -> None:
    """Put a radius at the end that holds (outer) or is held by (inner) every design."""
    path = parameter.path
    if path[0] == "obstacles":
        return  # obstacles are bounded as a whole (:func:`_bound_obstacles`)
    _put(data, path, parameter.high if bodies == "outer" else parameter.low)


def _bound_obstacles(data: dict, box: DesignBox, bodies: str) -> None:
    """Each obstacle with ranges as one obstacle that holds (outer) or is held by (inner)
    every design's: a circle or a sphere about the centre box's middle, its radius grown or
    shrunk by the distance to the centre box's farthest corner; an axis-aligned box grown or
    shrunk by the centre's half-widths. An inner obstacle that vanishes is left out."""
    ranged: dict[int, list[DesignParameter]] = {}
    for parameter in box.parameters:
        if parameter.path[0] == "obstacles":
            ranged.setdefault(parameter.path[1], []).append(parameter)
    obstacles = data.get("obstacles", [])
    for i, obstacle in enumerate(obstacles):
        obstacle.setdefault("name", f"obstacle{i + 1}")  # (names stay when one is left out)
    drop = []
    for i, parameters in ranged.items():
        obstacle = obstacles[i]
        kind = obstacle.get("type")
        keys = {p.path[2] for p in parameters}
        if kind in ("circle", "sphere") and keys <= {"center", "radius"}:
            center, half = _centre_box(obstacle["center"], parameters, "center")
            spread = _up(math.sqrt(_up(float(np.sum(half * half)))))
            radius = [p for p in parameters if p.path[2] == "radius"]
            if bodies == "outer":
                r = _up((radius[0].high if radius else obstacle["radius"]) + spread)
            else:
                r = _down((radius[0].low if radius else obstacle["radius"]) - spread)
            obstacle["center"], obstacle["radius"] = center.tolist(), r
            if r <= 0:
                drop.append(i)
        elif kind == "box" and keys <= {"center", "size"} and not obstacle.get("rotation"):
            center, half = _centre_box(obstacle["center"], parameters, "center")
            size = np.array([float(s) for s in obstacle["size"]])
            for p in parameters:
                if p.path[2] == "size":
                    size[p.path[3]] = p.high if bodies == "outer" else p.low
            grown = np.array([_up(_up(s + 2 * h)) if bodies == "outer" else _down(s - 2 * h)
                              for s, h in zip(size, half)])
            obstacle["center"], obstacle["size"] = center.tolist(), grown.tolist()
            if np.any(grown <= 0):
                drop.append(i)
        else:
            names = ", ".join(p.name for p in parameters)
            raise InputError(f"the proofs under tolerance do not yet enclose ranges on {names} "
                             f"(a {kind}): ranges are enclosed on circle and sphere centres "
                             "and radii and on axis-aligned box centres and sizes; certify "
                             "point designs instead")
    data["obstacles"] = [o for i, o in enumerate(obstacles) if i not in drop]


def _centre_box(center, parameters, key: str) -> tuple[np.ndarray, np.ndarray]:
    """The middle of an obstacle's centre box and its half-widths, rounded up."""
    middle = np.array([float(c) for c in center])
    half = np.zeros_like(middle)
    for p in parameters:
        if p.path[2] == key:
            k = p.path[3]
            middle[k] = min(max(0.5 * p.low + 0.5 * p.high, p.low), p.high)
            half[k] = _up(max(middle[k] - p.low, p.high - middle[k]))
    return middle, half


def _up(x: float) -> float:
    return float(np.nextafter(np.nextafter(x, math.inf), math.inf))


def _down(x: float) -> float:
    return float(np.nextafter(np.nextafter(x, -math.inf), -math.inf))


# ---------------------------------------------------------------------- the enclosed kinematics
class _Parameter(arith.Interval):
    """An interval constant of the model: crival's interval, except that with a centred form
    (:class:`~moveplan.core.arith.Dual`) on the other side it defers to the centred form's own
    operator (``constant - dual``), and that what it computes stays a parameter."""

    @staticmethod
    def of(value) -> _Parameter:
        out = _Parameter.__new__(_Parameter)
        out.lo, out.hi = value.lo, value.hi
        return out

    def _apply(self, name: str, other):
        if isinstance(other, arith.Dual):
            return NotImplemented
        result = getattr(arith.Interval, name)(self, other)
        return result if result is NotImplemented else _Parameter.of(result)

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
        return _Parameter.of(arith.Interval.__neg__(self))


def _parameter(low: float, high: float) -> _Parameter:
    return _Parameter.of(arith.Interval(low, high))


def _enclosed(point, data: dict, kinematic: dict) -> ParallelManipulator:
    """A copy of ``point`` whose ranged kinematic parameters are intervals (chart_terms on
    boxes only). Supported: the five-bar's L0 ... L4, and on a point platform the base
    points, proximal and distal lengths of RR legs."""
    from moveplan.robots.fivebar import FiveBar
    from moveplan.robots.legs import RR
    from moveplan.robots.parallel import ParallelRobot

    # every ranged parameter as (leg index, attribute, coordinate or None)
    changes: dict[int, dict] = {}
    names = {path: ".".join(map(str, path)) for path in kinematic}
    if type(point) is FiveBar:
        where = {"L0": (1, "base", 0), "L1": (0, "arm", None), "L2": (0, "link", None),
                 "L3": (1, "arm", None), "L4": (1, "link", None)}
        for path, value in kinematic.items():
            leg, attribute, k = where[path[0]]
            changes.setdefault(leg, {})[(attribute, k)] = value
    elif (type(point) is ParallelRobot and point.platform.kind == "point"
          and all(isinstance(leg, RR) for leg in point.legs)):
        attributes = {"base": "base", "proximal": "arm", "distal": "link"}
        for path, value in kinematic.items():
            if path[0] != "legs" or path[2] not in attributes:
                raise InputError(f"the proofs under tolerance do not yet enclose a range on "
                                 f"{names[path]}: certify point designs instead")
            k = path[3] if len(path) > 3 else None
            changes.setdefault(path[1], {})[(attributes[path[2]], k)] = value
    else:
        listed = ", ".join(sorted(names.values()))
        raise InputError(f"the proofs under tolerance enclose ranges of lengths and base "
                         f"points on the five-bar and on point-platform robots of RR legs; "
                         f"not yet {listed} of this robot: certify point designs instead")
    enclosed = copy.copy(point)
    legs = list(point.legs)
    for i, leg_changes in changes.items():
        leg = copy.copy(legs[i])
        base = list(leg.base)
        for (attribute, k), value in leg_changes.items():
            if attribute == "base":
                base[k] = value
            else:
                setattr(leg, attribute, value)
        leg.base = tuple(base)
        # the constants RR.solve reads, from the interval lengths
        if arith.is_interval(leg.arm) or arith.is_interval(leg.link):
            arm, link = (v if arith.is_interval(v) else _parameter(v, v)
                         for v in (leg.arm, leg.link))
            leg._k0 = _Parameter.of(arith.sqr(arm) - arith.sqr(link))
            leg._inner0 = _Parameter.of(arith.sqr(arm - link))
            leg._outer0 = _Parameter.of(arith.sqr(arm + link))
        legs[i] = leg
    enclosed.legs = tuple(legs)
    enclosed._offset_minus_base = [
        tuple(_Parameter.of(float(a[k]) - c) if arith.is_interval(c) else float(a[k] - c)
              for k, c in enumerate(leg.base)) if any(
            arith.is_interval(c) for c in leg.base) else offset
        for a, leg, offset in zip(point.attach, legs, point._offset_minus_base)]
    return enclosed


class IntervalRobot(ParallelManipulator):
    """A robot whose parameters are intervals: the proofs over a box of designs.

    On boxes (interval and centred-form coordinates) :meth:`chart_terms` is that of the robot
    whose ranged kinematic parameters are intervals, so that every sign it proves holds for
    every design of the box; on floating-point poses, and for everything else a robot gives
    (inverse kinematics, bodies at (X, q), margins), it is the *point robot*: the nominal
    design with the bodies of ``bodies`` (floating-point values choose where the search
    splits; they decide nothing).

    Attributes
    ----------
    point:
        The point robot (an ordinary robot).
    design_box:
        The box of designs.
    bodies:
        ``"outer"`` or ``"inner"`` (see :meth:`DesignBox.interval_robot`).
    """

    def __init__(self, point: ParallelManipulator, enclosed: ParallelManipulator,
                 design_box: DesignBox, bodies: str) -> None:
        super().__init__(point.obstacles)
        self.point = point
        self._enclosed = enclosed
        self.design_box = design_box
        self.bodies_bound = bodies
        for name in ("pose_names", "pose_periodic", "joint_names", "joint_periodic", "spatial",
                     "max_assembly_modes", "aspect_depth", "length_unit"):
            if hasattr(point, name):
                setattr(self, name, getattr(point, name))

    @property
    def joint_angles(self) -> tuple[bool, ...]:
        return self.point.joint_angles

    @property
    def workspace_bounds(self) -> np.ndarray:
        return self.point.workspace_bounds

    @property
    def joint_bounds(self) -> np.ndarray:
        return self.point.joint_bounds

    @property
    def length_scale(self) -> float:
        return self.point.length_scale

    def working_modes(self) -> np.ndarray:
        return self.point.working_modes()

    def constraint(self, X, q):
        return self.point.constraint(X, q)

    def jacobians(self, X, q):
        return self.point.jacobians(X, q)

    def inverse(self, X, working_mode):
        return self.point.inverse(X, working_mode)

    def inverse_one(self, X, working_mode):
        return self.point.inverse_one(X, working_mode)

    def direct(self, q):
        return self.point.direct(q)

    def bodies(self, X, q):
        return self.point.bodies(X, q)

    def chart_terms(self, X: tuple, working_mode) -> ChartTerms:
        """The watched functions: enclosed for every design on boxes, the point robot's on
        floating-point poses."""
        X = tuple(X)
        if any(isinstance(c, arith.Dual) or arith.is_interval(c) for c in X):
            return self._enclosed.chart_terms(X, working_mode)
        return self.point.chart_terms(X, working_mode)

    def to_json(self) -> dict:
        return self.point.to_json()

    def describe(self) -> str:
        return f"{self.point.describe()}, for every design of {self.design_box.describe()}"

