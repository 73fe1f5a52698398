"""The interval robot of a box of designs: kinematic parameters as intervals, bodies bounded.

:meth:`moveplan.robots.designs.DesignBox.interval_robot` builds it (docs/design.md, section 8):
on boxes of poses its watched functions are enclosed for every design of the box; radii and
obstacles are not intervals but one set of bodies that holds every design's (``"outer"``) or
that every design's holds (``"inner"``).
"""

from __future__ import annotations

import copy
import math

import numpy as np

from moveplan.core import arith
from moveplan.errors import InputError, MoveplanError
from moveplan.robots.base import ChartTerms, ParallelManipulator
from moveplan.robots.designs import DesignBox, DesignParameter, _put

__all__ = ["IntervalRobot", "interval_robot"]


def interval_robot(box: DesignBox, bodies: str = "outer") -> IntervalRobot:
    """The robot whose parameters are ``box``'s intervals (see
    :meth:`~moveplan.robots.designs.DesignBox.interval_robot`)."""
    if bodies not in ("outer", "inner"):
        raise InputError(f"bodies must be 'outer' or 'inner'; got {bodies!r}")
    from moveplan.robots import robot_from_dict

    data = copy.deepcopy(box.data)
    kinematic = {}
    for parameter in box.parameters:
        if parameter.role == "kinematic":
            kinematic[parameter.path] = _parameter(parameter.low, parameter.high)
        else:
            _collision_bound(data, parameter, bodies)
    _bound_obstacles(data, box, bodies)
    point = robot_from_dict(data, box.base_dir)
    if not kinematic:
        return IntervalRobot(point, point, box, bodies)
    return IntervalRobot(point, _enclosed(point, data, kinematic), box, bodies)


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
        self._bounds = None
        for name in ("pose_names", "pose_periodic", "joint_names", "joint_periodic", "spatial",
                     "max_assembly_modes", "aspect_depth", "length_unit"):
            if hasattr(point, name):
                setattr(self, name, getattr(point, name))

    @property
    def joint_angles(self) -> tuple[bool, ...]:
        return self.point.joint_angles

    @property
    def workspace_bounds(self) -> np.ndarray:
        """The hull of the workspace boxes of the box's corner designs, widened by 1e-9 of
        its size: for legs whose reach boxes are monotone in each parameter (RR legs: base +-
        (proximal + distal)) it holds every design's. Beyond 8 ranged parameters (2^k
        corners), the corners are those that push each bound outward: each parameter at the
        end that moves that bound out when it alone is at an end (for bounds that are sums of
        monotone terms, as the RR legs' are, the extreme corner of each bound)."""
        if self._bounds is None:
            box = self.design_box
            bounds = [self.point.workspace_bounds]
            if len(box) <= 8:
                bounds += [self._reach(box, values) for values in box.corners()]
            else:
                bounds += self._extreme_reaches(box, bounds[0].shape[0])
            bounds = [b for b in bounds if b is not None]
            hull = np.stack([np.min([b[:, 0] for b in bounds], axis=0),
                             np.max([b[:, 1] for b in bounds], axis=0)], axis=1)
            pad = 1e-9 * (hull[:, 1] - hull[:, 0]) + 1e-300
            self._bounds = np.stack([hull[:, 0] - pad, hull[:, 1] + pad], axis=1)
        return self._bounds.copy()

    @staticmethod
    def _reach(box, values) -> np.ndarray | None:
        """The workspace box of one design (None: a design that cannot be built reaches
        nothing)."""
        try:
            return box.design(values).workspace_bounds
        except MoveplanError:
            return None

    @classmethod
    def _extreme_reaches(cls, box, n: int) -> list:
        """The workspace boxes of the one-at-a-time designs and, per pose coordinate and
        side, of the corner with every parameter at the end that moved that bound outward
        alone (see workspace_bounds)."""
        count = len(box)
        ends = [(box.lower[k], box.upper[k]) for k in range(count)]
        single = [[cls._reach(box, np.where(np.arange(count) == k, end, box.nominal))
                   for end in ends[k]] for k in range(count)]
        out = [b for pair in single for b in pair]
        for j in range(n):
            for side, outward in ((0, -1.0), (1, 1.0)):
                corner = np.array(box.nominal, dtype=float)
                for k, (low, high) in enumerate(single):
                    if low is None or high is None:
                        continue
                    step = outward * (high[j, side] - low[j, side])
                    if step != 0:
                        corner[k] = ends[k][1] if step > 0 else ends[k][0]
                out.append(cls._reach(box, corner))
        return out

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

    def identity(self) -> dict:
        """The point robot's file, the box of designs and which bodies bound them: an interval
        robot's fingerprint is never its nominal design's (a map of every design is not the
        nominal's map, nor the outer bodies' the inner ones')."""
        return {"robot": self.point.to_json(), "for_every_design": self.design_box.to_json(),
                "bodies": self.bodies_bound}

    def describe(self) -> str:
        return f"{self.point.describe()}, for every design of {self.design_box.describe()}"

