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
            kinematic[parameter.path] = arith.constant(parameter.low, parameter.high)
        else:
            _collision_bound(data, parameter, bodies)
    _bound_obstacles(data, box, bodies)
    for key, parameter, margin in box.derived_radii():  # a plate that follows a ranged length
        data[key] = (_up(parameter.high + margin) if bodies == "outer"
                     else _down(parameter.low + margin))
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
    every design's (docs/design.md, section 8):

    - a circle or a sphere about the centre box's middle, its radius grown or shrunk by the
      distance to the centre box's farthest corner;
    - a box (axis-aligned or rotated) about that middle, each edge grown or shrunk by twice the
      centre box's half-widths projected on that edge's axis;
    - a cylinder (the prism that models it) with its apothem grown or shrunk by the farthest
      corner's distance and its height by twice the projection on its axis;
    - a polygon whose vertices move within boxes: the polygon of the middles joined with (outer)
      or stripped of (inner) the hull of each edge's two vertex boxes (:func:`_bound_polygon`).

    An inner obstacle that vanishes is left out."""
    ranged: dict[int, list[DesignParameter]] = {}
    for parameter in box.parameters:
        if parameter.path[0] == "obstacles":
            ranged.setdefault(parameter.path[1], []).append(parameter)
    obstacles = data.get("obstacles", [])
    for i, obstacle in enumerate(obstacles):
        obstacle.setdefault("name", f"obstacle{i + 1}")  # (names stay when one is left out)
    drop = []
    outer = bodies == "outer"
    for i, parameters in ranged.items():
        obstacle = obstacles[i]
        kind = obstacle.get("type")
        value = {p.path[2]: (p.high if outer else p.low) for p in parameters
                 if len(p.path) == 3}  # a ranged radius or height at the end that bounds
        if kind == "polygon":
            points = _bound_polygon(obstacle["points"], parameters, outer)
            if points is None:
                drop.append(i)
            else:
                obstacle["points"] = points
            continue
        center, half = _centre_box(obstacle["center"], {p.path[3]: (p.low, p.high)
                                                        for p in parameters
                                                        if p.path[2] == "center"})
        spread = _up(math.sqrt(_up(float(np.sum(half * half)))))
        if kind in ("circle", "sphere", "cylinder"):
            r = value.get("radius", obstacle["radius"])
            obstacle["radius"] = _up(r + spread) if outer else _down(r - spread)
            sizes = [obstacle["radius"]]
            if kind == "cylinder":
                axis = np.array([float(a) for a in obstacle.get("axis", (0.0, 0.0, 1.0))])
                along = _projected(half, np.abs(axis) / np.linalg.norm(axis))
                h = value.get("height", obstacle["height"])
                obstacle["height"] = _up(_up(h + 2 * along)) if outer else _down(h - 2 * along)
                sizes.append(obstacle["height"])
        else:  # a box
            size = np.array([float(s) for s in obstacle["size"]])
            for p in parameters:
                if p.path[2] == "size":
                    size[p.path[3]] = p.high if outer else p.low
            rotation = np.abs(np.array(obstacle.get("rotation") or np.eye(3), dtype=float))
            sizes = [_up(_up(s + 2 * _projected(half, rotation[:, k]))) if outer
                     else _down(s - 2 * _projected(half, rotation[:, k]))
                     for k, s in enumerate(size)]
            obstacle["size"] = sizes
        obstacle["center"] = center.tolist()
        if min(sizes) <= 0:
            drop.append(i)
    data["obstacles"] = [o for i, o in enumerate(obstacles) if i not in drop]


def _projected(half: np.ndarray, direction: np.ndarray) -> float:
    """An upper bound of |d . u| over the box |d_j| <= half_j, for u = ±``direction``
    (absolute values), rounded up (with a relative 1e-12 for the direction's own rounding)."""
    return _up(float(np.sum(half * direction)) * (1.0 + 1e-12))


def _bound_polygon(points: list, parameters: list[DesignParameter], outer: bool):
    """The vertices of one polygon that holds (``outer``) or is held by (inner) the polygon of
    every design whose vertex j lies in its box B_j; None when the inner one is empty.

    Every design's boundary lies in H, the union of the hulls of B_j and B_j+1 (each edge
    point is a convex combination of its ends). Moving every vertex from the boxes' middles
    to a design's along a straight line, a point outside H never meets the boundary, so its
    winding number does not change: outside the middles' polygon P and outside H, it is outside
    every design's; inside P and outside H, inside every design's (and so are the limits of
    such points: polygons are closed). So P joined with H, its holes filled, is the outer
    polygon, and the largest part of P less H without holes the inner one. Shapely's overlays
    round the points where edges cross, so each answer is checked with its exact predicates
    (P and every hull covered; no hull's interior met) and moved out or in by 1e-12 of the
    polygon's size until it passes."""
    import shapely

    boxes = [_centre_box(point, {p.path[4]: (p.low, p.high) for p in parameters
                                 if p.path[3] == j}) for j, point in enumerate(points)]
    middle = np.array([m for m, _ in boxes])
    low = np.array([[_down(m - h) if h else m for m, h in zip(*b)] for b in boxes])
    high = np.array([[_up(m + h) if h else m for m, h in zip(*b)] for b in boxes])
    polygon = shapely.Polygon(middle)
    count = len(points)
    hulls = []
    for j in range(count):
        ends = [j, (j + 1) % count]
        if np.array_equal(low[ends], high[ends]):
            continue  # an edge that does not move: on P's boundary
        corners = np.array([[x, y] for k in ends for x in {low[k, 0], high[k, 0]}
                            for y in {low[k, 1], high[k, 1]}])
        hull = shapely.MultiPoint(corners).convex_hull  # (its vertices are corners: exact)
        if not isinstance(hull, shapely.Polygon):  # corners on one line
            hull = shapely.box(*corners.min(axis=0), *corners.max(axis=0))
            if hull.area == 0:
                hull = hull.buffer(1e-12 * _size(corners), cap_style="square",
                                   join_style="mitre")
        hulls.append(hull)
    step = 1e-12 * _size(np.vstack([low, high]))
    if outer:
        shape = shapely.Polygon(shapely.unary_union([polygon, *hulls]).exterior)
        for _ in range(8):
            if shape.covers(polygon) and all(shape.covers(h) for h in hulls):
                return _vertices(shape)
            shape = shapely.Polygon(shape.buffer(step, join_style="mitre",
                                                 mitre_limit=1e3).exterior)
            step *= 4
        raise MoveplanError("the outer bound of a polygon obstacle failed its check")
    parts = shapely.get_parts(polygon.difference(shapely.unary_union(hulls)))
    for _ in range(8):
        parts = [q for part in parts for q in shapely.get_parts(part)
                 if isinstance(q, shapely.Polygon) and not q.interiors and q.area > 0]
        if not parts:
            return None
        shape = max(parts, key=lambda q: q.area)
        if polygon.covers(shape) and not any(shapely.relate_pattern(shape, h, "T********")
                                             for h in hulls):
            return _vertices(shape)
        parts = [shape.buffer(-step, join_style="mitre", mitre_limit=1e3)]
        step *= 4
    raise MoveplanError("the inner bound of a polygon obstacle failed its check")


def _size(points: np.ndarray) -> float:
    return max(1.0, float(np.max(np.abs(points))))


def _vertices(shape) -> list[list[float]]:
    import shapely

    return [list(map(float, c)) for c in shapely.normalize(shape).exterior.coords[:-1]]


def _centre_box(center, ranges: dict) -> tuple[np.ndarray, np.ndarray]:
    """The middle of a point's box and its half-widths, rounded up: ``center``'s coordinates
    where ``ranges`` ({coordinate: (low, high)}) gives none."""
    middle = np.array([float(c) for c in center])
    half = np.zeros_like(middle)
    for k, (low, high) in ranges.items():
        middle[k] = min(max(0.5 * low + 0.5 * high, low), high)
        half[k] = _up(max(middle[k] - low, high - middle[k]))
    return middle, half


def _up(x: float) -> float:
    return float(np.nextafter(np.nextafter(x, math.inf), math.inf))


def _down(x: float) -> float:
    return float(np.nextafter(np.nextafter(x, -math.inf), -math.inf))


# ---------------------------------------------------------------------- the enclosed kinematics
def _enclosed(point, data: dict, kinematic: dict) -> ParallelManipulator:
    """A copy of ``point`` whose ranged kinematic parameters are intervals (chart_terms on
    boxes only): the legs' base points and lengths and the platform's attach points, with the
    constants its legs and its platform derive from them recomputed over the intervals
    (:meth:`Leg._derive`, :meth:`ParallelRobot._constants`). On a spatial platform det A is
    the regularity test of an interval matrix (:func:`~moveplan.robots.platforms.regular_sign`),
    whose entries then hold every design's."""
    names = {path: ".".join(map(str, path)) for path in kinematic}
    changes, attach = _changes(point, kinematic, names)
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
        leg._derive()
        legs[i] = leg
    enclosed.legs = tuple(legs)
    if attach:
        points = np.array(point.attach, dtype=object)
        for (i, k), value in attach.items():
            points[i, k] = value
        enclosed.attach = points
    enclosed._constants()
    if attach and point.platform_body == "polygon":  # (the turn _constants ordered it by)
        turn = enclosed._polygon_turn
        if not (turn.lo > 0 or turn.hi < 0):
            raise InputError("the platform's attach points turn both ways within the design "
                             "box (its polygon flips over): narrow their ranges")
    return enclosed


def _changes(point, kinematic: dict, names: dict) -> tuple[dict, dict]:
    """Every ranged kinematic parameter as {leg: {(attribute, coordinate or None): value}} and
    {(leg, coordinate): value} of the attach points."""
    from moveplan.robots.delta import _LEG_COS, _LEG_SIN, Delta
    from moveplan.robots.fivebar import FiveBar
    from moveplan.robots.legs import _Revolute, _Slider
    from moveplan.robots.parallel import ParallelRobot

    changes: dict[int, dict] = {}
    attach: dict[tuple, object] = {}
    for path, value in kinematic.items():
        if type(point) is FiveBar:
            leg, attribute, k = {"L0": (1, "base", 0), "L1": (0, "arm", None),
                                 "L2": (0, "link", None), "L3": (1, "arm", None),
                                 "L4": (1, "link", None)}[path[0]]
            changes.setdefault(leg, {})[(attribute, k)] = value
        elif type(point) is Delta:
            for i, (c, s) in enumerate(zip(_LEG_COS, _LEG_SIN)):
                if path[0] in ("R", "r"):  # the shoulders at R e_i, the platform's joints r e_i
                    x, y = (value * c if c else 0.0), (value * s if s else 0.0)
                    if path[0] == "R":
                        changes.setdefault(i, {}).update({("base", 0): x, ("base", 1): y})
                    else:
                        attach.update({(i, 0): x, (i, 1): y})
                else:
                    attribute = "arm" if path[0] == "L_a" else "link"
                    changes.setdefault(i, {})[(attribute, None)] = value
        elif type(point) is ParallelRobot and path[0] == "legs":
            i, key = path[1], path[2]
            leg = point.legs[i]
            if key == "attach":
                attach[(i, path[3])] = value
            elif key == "base":
                changes.setdefault(i, {})[("base", path[3])] = value
            elif isinstance(leg, _Revolute) and key in ("proximal", "arm"):
                changes.setdefault(i, {})[("arm", None)] = value
            elif isinstance(leg, (_Revolute, _Slider)) and key in ("distal", "rod"):
                changes.setdefault(i, {})[("link", None)] = value
            else:
                raise InputError(f"{names[path]}: a {leg.kind} leg has no length {key!r}")
        else:
            raise InputError(f"the proofs under tolerance do not yet enclose a range on "
                             f"{names[path]} of this robot: certify point designs instead")
    return changes, attach


def _leg_reaches(robot) -> np.ndarray:
    """The pose box each leg of ``robot`` allows (its reach box through the platform), (legs,
    dof, 2): their intersection is the robot's workspace box."""
    return np.stack([robot.platform.bounds([leg.reach_box()], robot.attach[i:i + 1])
                     for i, leg in enumerate(robot.legs)])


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
        """A box that holds every design's workspace box, widened by 1e-9 of its size: for each
        leg, the hull of the pose boxes that leg allows in the box's corner designs, then their
        intersection. Each leg's box is monotone in each parameter (a base coordinate plus or
        minus lengths, a length times a cosine's range, an attach point's norm: convex), so its
        hull over the corners holds its every design's; and the intersection of those hulls
        holds every design's intersection, even where a parameter moves several legs (the
        Delta's R). Beyond 8 ranged parameters (2^k corners), the corners are those that push
        each leg's bound outward: each parameter at the end that moves that bound out when it
        alone is at an end (for bounds that are sums of monotone terms, the extreme corner of
        each bound)."""
        if self._bounds is None:
            box = self.design_box
            reaches = [_leg_reaches(self.point)]
            if len(box) <= 8:
                reaches += [self._reach(box, values) for values in box.corners()]
            else:
                reaches += self._extreme_reaches(box, reaches[0].shape)
            reaches = np.stack([r for r in reaches if r is not None])
            hull = np.stack([reaches[..., 0].min(axis=0), reaches[..., 1].max(axis=0)], axis=-1)
            bounds = np.stack([hull[..., 0].max(axis=0), hull[..., 1].min(axis=0)], axis=1)
            pad = 1e-9 * (bounds[:, 1] - bounds[:, 0]) + 1e-300
            self._bounds = np.stack([bounds[:, 0] - pad, bounds[:, 1] + pad], axis=1)
        return self._bounds.copy()

    @staticmethod
    def _reach(box, values) -> np.ndarray | None:
        """The pose boxes each leg allows in one design, (legs, dof, 2) (None: a design that
        cannot be built reaches nothing)."""
        try:
            return _leg_reaches(box.design(values))
        except MoveplanError:
            return None

    @classmethod
    def _extreme_reaches(cls, box, shape: tuple) -> list:
        """The legs' pose boxes of the one-at-a-time designs and, per leg, pose coordinate and
        side, of the corner with every parameter at the end that moved that bound outward
        alone (see workspace_bounds)."""
        count = len(box)
        ends = [(box.lower[k], box.upper[k]) for k in range(count)]
        single = [[cls._reach(box, np.where(np.arange(count) == k, end, box.nominal))
                   for end in ends[k]] for k in range(count)]
        out = [b for pair in single for b in pair]
        legs, n, _ = shape
        for i in range(legs):
            for j in range(n):
                for side, outward in ((0, -1.0), (1, 1.0)):
                    corner = np.array(box.nominal, dtype=float)
                    for k, (low, high) in enumerate(single):
                        if low is None or high is None:
                            continue
                        step = outward * (high[i, j, side] - low[i, j, side])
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

