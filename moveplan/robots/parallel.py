"""A fully-parallel robot made of a platform kind and a leg per degree of freedom.

:class:`ParallelRobot` is the one implementation of the robot contract
(:class:`~moveplan.robots.base.ParallelManipulator`): every preset is one, and so is every robot
file of ``"type": "parallel"`` (:mod:`moveplan.robots.description`). Its kinematics is the leg
library's (:mod:`moveplan.robots.legs`, :mod:`moveplan.robots.platforms`,
:mod:`moveplan.robots.direct`), written once: the watched functions of :meth:`chart_terms` over
the arithmetic protocol, and beside them the float forward kinematics (B_i(q_i), d_i(q_i)) that
F, A, B, the bodies at (X, q) and the direct kinematics need.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from moveplan.core import arith
from moveplan.errors import InputError, RobotDefinitionError
from moveplan.robots import direct as _direct
from moveplan.robots.base import Body, ChartTerms, Obstacle, ParallelManipulator
from moveplan.robots.legs import Leg, _plus
from moveplan.robots.platforms import Platform, _constant, _minus

__all__ = ["ParallelRobot", "Plate", "hexagon_plate"]

_PI = math.pi
#: poses per axis of the grid on which every leg must reach some pose of the workspace box
_REACH_GRID = {2: 64, 3: 24, 6: 5}


@dataclass(frozen=True)
class Plate:
    """A flat plate: a regular hexagon of apothem ``radius`` - ``thickness`` / 2, swept by a
    sphere of radius ``thickness`` / 2 (so that it has the thickness and, towards each flat
    side, the radius of a disc), centred on ``center`` (the base's frame, or the platform's)."""

    radius: float
    thickness: float
    center: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def to_json(self) -> dict:
        return {"kind": "plate", "radius": self.radius, "thickness": self.thickness,
                "center": list(self.center)}


def hexagon_plate(center, radius: float, thickness: float) -> tuple:
    """The core hexagon of a plate of ``radius`` and ``thickness`` centred on ``center`` (a
    coordinate triple of protocol values), horizontal: apothem radius - thickness / 2 (the
    sweeping sphere adds the rest), flat sides at angles 0, 60, ... deg, counter-clockwise
    about +z."""
    circumradius = (radius - 0.5 * thickness) / math.cos(_PI / 6)
    return tuple((_plus(center[0], circumradius * math.cos(_PI / 6 + j * _PI / 3)),
                  _plus(center[1], circumradius * math.sin(_PI / 6 + j * _PI / 3)), center[2])
                 for j in range(6))


def _batch(values, n: int, what: str) -> np.ndarray:
    """``values`` as an (N, n) float array (NaN rows allowed: they propagate as invalid)."""
    array = np.asarray(values, dtype=float)
    if array.ndim == 1:
        array = array[None, :]
    if array.ndim != 2 or array.shape[1] != n:
        raise InputError(f"{what} must have shape ({n},) or (N, {n}); got shape "
                         f"{np.shape(values)}")
    return array


def _turn(points):
    """(b - a) x (c - a) of the first three points (floats, or intervals in the interval robot
    of a box of designs): > 0 when they turn counter-clockwise."""
    (ax, ay), (bx, by), (cx, cy) = (tuple(p[:2]) for p in points[:3])
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


class ParallelRobot(ParallelManipulator):
    """A fully-parallel robot from a platform and its legs.

    Parameters
    ----------
    platform:
        The platform kind (:mod:`moveplan.robots.platforms`).
    legs:
        One leg per degree of freedom, of the platform's dimension.
    attach:
        (n, dim) platform points of the legs in the platform's frame (zeros for a point
        platform).
    base_body:
        The fixed base: ``"segment"`` (between the first two base joints, the five-bar's),
        ``"points"`` (each base joint a point ``base{i}``, the 3-RPR's), a :class:`Plate`
        (spatial robots, the Delta's) or ``"none"``.
    platform_body:
        ``"point"`` (a point platform: the disk of ``platform_radius`` about P),
        ``"polygon"`` (a planar platform: the polygon of its attach points inflated by
        ``platform_radius``), a :class:`Plate` (spatial) or ``"none"``.
    platform_radius:
        Inflation of the point or polygon platform.
    obstacles:
        Fixed obstacles (planar robots: circle, polygon; spatial robots: box, sphere, cylinder,
        mesh).
    layers, thickness:
        Planar robots whose links are stacked: body name -> height of its mid-plane, and the
        thickness of every body across its layer (bodies in layers further apart never meet).
    length_unit:
        The unit of lengths, as figures label their axes.
    aspect_depth:
        Finest level of its aspect maps by default (None: the default of its dimension).
    name:
        What :meth:`describe` says of it.
    """

    type_name = "parallel"

    def __init__(self, platform: Platform, legs, attach=None, *, base_body="none",
                 platform_body="none", platform_radius: float = 0.0,
                 obstacles: tuple[Obstacle, ...] = (), layers: dict | None = None,
                 thickness: float = 0.0, length_unit: str = "length",
                 aspect_depth: int | None = None, name: str = "") -> None:
        super().__init__(obstacles)
        self.platform = platform
        self.legs: tuple[Leg, ...] = tuple(legs)
        n, dim = platform.dof, platform.dim
        if len(self.legs) != n:
            raise RobotDefinitionError(
                f"a {platform.kind} platform has {n} degrees of freedom and needs {n} legs; "
                f"got {len(self.legs)}")
        for i, leg in enumerate(self.legs):
            if leg.dim != dim:
                raise RobotDefinitionError(
                    f"legs[{i}]: a {leg.kind} leg is {'spatial' if leg.dim == 3 else 'planar'};"
                    f" a {platform.kind} platform takes {'spatial' if dim == 3 else 'planar'} "
                    "legs")
        self.attach = (np.zeros((n, dim)) if attach is None
                       else np.array(attach, dtype=float).reshape(n, dim))
        self.base_body, self.platform_body = base_body, platform_body
        self.platform_radius = float(platform_radius)
        self.layers = dict(layers or {})
        self.thickness = float(thickness)
        self.length_unit = length_unit
        self.aspect_depth = aspect_depth
        self.name = name
        self.spatial = dim == 3
        self.pose_names = platform.pose_names
        self.pose_periodic = platform.pose_periodic
        self.max_assembly_modes = platform.max_assembly_modes
        self.joint_names = tuple(
            f"{'theta' if leg.revolute else 'rho' if leg.fixed_point else 'p'}{i + 1}"
            for i, leg in enumerate(self.legs))
        self.joint_periodic = tuple(leg.periodic for leg in self.legs)
        self._cones = any(leg.cones != (None, None) for leg in self.legs)
        self._bounds = platform.bounds([leg.reach_box() for leg in self.legs], self.attach)
        if np.any(self._bounds[:, 0] >= self._bounds[:, 1]):
            raise RobotDefinitionError(
                "this robot cannot close: the legs' reach leaves no platform pose (their "
                "reach boxes do not overlap)")
        self._constants()

    def _constants(self) -> None:
        """Expressions of constants alone, computed once (part of the model)."""
        self._offset_minus_base = None
        if self.platform.kind in ("point", "translation"):
            self._offset_minus_base = [tuple(_constant(a[k] - leg.base[k]) for k in range(len(a)))
                                       for a, leg in zip(self.attach, self.legs)]
        if self.platform_body == "polygon":  # the polygon's vertices in counter-clockwise order
            turn = self._polygon_turn = _turn(self.attach)
            self._polygon_order = list(range(len(self.legs)))
            if not (turn.lo > 0 if arith.is_interval(turn) else turn > 0):
                self._polygon_order = [0, *self._polygon_order[:0:-1]]

    # ------------------------------------------------------------------------------- sizes
    @property
    def pose_angles(self) -> tuple[bool, ...]:
        """The platform's angle coordinates (the spatial platform's roll, pitch and yaw are
        bounded, not periodic, and still angles)."""
        angles = getattr(self.platform, "pose_angles", None)
        return tuple(bool(a) for a in (angles if angles is not None else self.pose_periodic))

    @property
    def joint_angles(self) -> tuple[bool, ...]:
        """Revolute legs' joints are angles (limited or not); the others lengths."""
        return tuple(leg.revolute for leg in self.legs)

    @property
    def workspace_bounds(self) -> np.ndarray:
        return self._bounds.copy()

    @property
    def joint_bounds(self) -> np.ndarray:
        return np.array([leg.joint_range for leg in self.legs], dtype=float)

    def working_modes(self) -> np.ndarray:
        """Every combination of the legs' signs, (M, n) (the first leg's sign varies
        slowest)."""
        return np.array(list(itertools.product(*(leg.signs for leg in self.legs))), dtype=int)

    # ----------------------------------------------------------------------- platform points
    def _points(self, X: tuple):
        """C_i and w_i = C_i - base_i as coordinate tuples, and the platform's extra."""
        offsets, extra = self.platform.offsets(X, self.attach)
        C, w = [], []
        for i, (offset, leg) in enumerate(zip(offsets, self.legs)):
            C.append(tuple(_plus(x, o) for x, o in zip(X, offset)))
            if self._offset_minus_base is not None:
                w.append(tuple(_plus(x, c) for x, c in zip(X, self._offset_minus_base[i])))
            else:
                w.append(tuple(_minus(c, b) for c, b in zip(C[-1], leg.base)))
        return C, w, extra

    def _solve(self, X: tuple, working_mode):
        C, w, extra = self._points(X)
        with np.errstate(divide="ignore", invalid="ignore"):  # floats: NaN off the reach
            solutions = [leg.solve(wi, s) for leg, wi, s in zip(self.legs, w, working_mode)]
            if self._cones:
                normal = self.platform.normal(extra)
                for leg, sol, wi in zip(self.legs, solutions, w):
                    link = wi if sol.moving is None else tuple(
                        a - b for a, b in zip(wi, sol.moving))
                    sol.limits = sol.limits + leg.cone_terms(link, normal)
        return C, w, extra, solutions

    # ---------------------------------------------------------------------------- kinematics
    def chart_terms(self, X: tuple, working_mode) -> ChartTerms:
        """The watched functions of one working mode at poses X (n coordinate arrays of the
        protocol): the legs' reach terms, then their joint-limit terms; s_j B_jj per leg;
        det A; the bodies at (X, q_s(X))."""
        X = tuple(X)
        C, w, extra, solutions = self._solve(X, working_mode)
        reach = tuple(t for sol in solutions for t in sol.reach) + tuple(
            t for sol in solutions for t in sol.limits)
        serial = tuple(sol.serial for sol in solutions)

        def joints():
            return [leg.base if sol.moving is None else
                    tuple(_plus(b, m) for b, m in zip(leg.base, sol.moving))
                    for leg, sol in zip(self.legs, solutions)]

        return ChartTerms(reach=reach, serial=serial,
                          det=lambda: self.platform.det(X, self, solutions, w, extra),
                          bodies=lambda: self._body_list(X, C, joints()))

    def inverse(self, X: np.ndarray, working_mode) -> tuple[np.ndarray, np.ndarray]:
        mode = self.check_working_mode(working_mode)
        X = _batch(X, self.dof, "X")
        _, _, _, solutions = self._solve(tuple(X[:, k] for k in range(self.dof)), mode)
        valid = np.ones(len(X), dtype=bool)
        with np.errstate(invalid="ignore"):
            for sol in solutions:
                for term in (*sol.reach, *sol.limits):
                    valid &= np.asarray(term) > 0
            q = np.stack([np.broadcast_to(sol.q(), (len(X),)) for sol in solutions], axis=1)
        q = np.array(q, dtype=float)
        q[~valid] = np.nan
        return q, valid

    def inverse_one(self, X, working_mode) -> tuple[float, ...] | None:
        # Python floats: OMPL projects one state at a time, and numpy's per-call overhead would
        # dominate; off the reach a square root or a quotient fails (ValueError,
        # ZeroDivisionError), which is the answer None
        X = tuple(float(v) for v in X)
        try:
            if self._cones:
                solutions = self._solve(X, working_mode)[3]
            else:
                _, w, _ = self._points(X)
                solutions = [leg.solve(wi, float(s))
                             for leg, wi, s in zip(self.legs, w, working_mode)]
            for sol in solutions:
                for term in (*sol.reach, *sol.limits):
                    if not term > 0:
                        return None
        except (ValueError, ZeroDivisionError):
            return None
        return tuple(sol.q() for sol in solutions)

    def leg_points(self, q: np.ndarray) -> np.ndarray:
        """The legs' actuated points B_i(q_i), (N, n, dim)."""
        q = _batch(q, self.dof, "q")
        return np.stack([leg.point(q[:, i]) for i, leg in enumerate(self.legs)], axis=1)

    def platform_joints(self, X: np.ndarray) -> np.ndarray:
        """The platform points C_i(X), (N, n, dim)."""
        X = _batch(X, self.dof, "X")
        offsets = self.platform.offsets_float(X, self.attach)
        return X[:, None, : self.platform.dim] + offsets

    def _closing(self, X: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """v = C - B (N, n, dim) and d (N, n)."""
        q = _batch(q, self.dof, "q")
        v = self.platform_joints(X) - self.leg_points(q)
        d = np.stack([leg.length(q[:, i]) for i, leg in enumerate(self.legs)], axis=1)
        return v, d

    def constraint(self, X: np.ndarray, q: np.ndarray) -> np.ndarray:
        v, d = self._closing(X, q)
        return np.einsum("nij,nij->ni", v, v) - d**2

    def jacobians(self, X: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        X, q = _batch(X, self.dof, "X"), _batch(q, self.dof, "q")
        v, d = self._closing(X, q)
        A = self.platform.jacobian(X, v, self.attach)
        rates = np.stack([leg.point_rate(q[:, i]) for i, leg in enumerate(self.legs)], axis=1)
        stretch = np.stack([leg.length_rate(q[:, i]) for i, leg in enumerate(self.legs)],
                           axis=1)
        B = -2.0 * np.einsum("nij,nij->ni", v, rates) - 2.0 * d * stretch
        return A, B

    def direct(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Every assembly mode X of joints q (N, n): (N, K, n) with K =
        ``max_assembly_modes``, and the validity mask (N, K) (:mod:`moveplan.robots.direct`)."""
        q = _batch(q, self.dof, "q")
        kind = self.platform.kind
        if kind == "point":
            return _direct.circles(self, q)
        if kind == "translation":
            return _direct.spheres(self, q)
        if kind == "spatial":
            return _direct.spatial(self, q)
        return _direct.planar(self, q)

    # -------------------------------------------------------------------------------- bodies
    def bodies(self, X: np.ndarray, q: np.ndarray) -> list[Body]:
        X = _batch(X, self.dof, "X")
        C = self.platform_joints(X)
        B = self.leg_points(q)
        coords = tuple(X[:, k] for k in range(self.dof))
        points = [tuple(C[:, i, k] for k in range(C.shape[2])) for i in range(len(self.legs))]
        joints = [tuple(B[:, i, k] for k in range(B.shape[2])) for i in range(len(self.legs))]
        return [b.as_arrays(len(X)) for b in self._body_list(coords, points, joints)]

    def _platform_joint(self, index: int) -> str:
        return "P" if self.platform.kind == "point" else f"C{index}"

    def _body_list(self, X: tuple, C: list, B: list) -> list[Body]:
        """The bodies in coordinate form from the pose, the platform points C_i and the legs'
        actuated points B_i (coordinate tuples)."""
        n = len(self.legs)
        out: list[Body] = []
        bases = [leg.base for leg in self.legs]
        if self.base_body == "segment":
            out.append(Body("base", "segment", (bases[0], bases[1]), 0.0,
                            frozenset({"A1", "A2"}), fixed=True))
        elif isinstance(self.base_body, Plate):
            plate = self.base_body
            out.append(Body("base", "plate", hexagon_plate(plate.center, plate.radius,
                                                           plate.thickness),
                            0.5 * plate.thickness, frozenset(f"A{i + 1}" for i in range(n)),
                            fixed=True))
        for i, leg in enumerate(self.legs):
            index = i + 1
            out.extend(leg.fixed_links(index))
            out.extend(leg.links(index, B[i], C[i], self._platform_joint(index)))
        platform_joints = frozenset(self._platform_joint(i + 1) for i in range(n))
        if self.platform_body == "point":
            out.append(Body("platform", "point", (tuple(X[:2]),), self.platform_radius,
                            frozenset({"P"})))
        elif self.platform_body == "polygon":
            out.append(Body("platform", "polygon", tuple(C[k] for k in self._polygon_order),
                            self.platform_radius, platform_joints))
        elif isinstance(self.platform_body, Plate):
            plate = self.platform_body
            center = tuple(_plus(X[k], plate.center[k]) for k in range(3))
            out.append(Body("platform", "plate", hexagon_plate(center, plate.radius,
                                                               plate.thickness),
                            0.5 * plate.thickness, platform_joints))
        if self.base_body == "points":
            out.extend(Body(f"base{i + 1}", "point", (bases[i],), 0.0,
                            frozenset({f"A{i + 1}"}), fixed=True) for i in range(n))
        if self.layers or self.thickness:
            out = [Body(b.name, b.kind, b.vertices, b.radius, b.joints,
                        self.layers.get(b.name), self.thickness, b.fixed) for b in out]
        return out

    def body_names(self) -> tuple[str, ...]:
        """The names of the robot's bodies, in order."""
        dim = self.platform.dim
        zero = (0.0,) * dim
        bodies = self._body_list((0.0,) * self.dof, [zero] * len(self.legs),
                                 [zero] * len(self.legs))
        return tuple(b.name for b in bodies)

    def check_reach(self) -> None:
        """Refuse a robot with a leg that reaches no pose of the workspace box (on a grid of
        the box, in each of the leg's working-mode signs): a RobotDefinitionError naming it."""
        count = _REACH_GRID.get(self.dof, 8)
        box = self.workspace_bounds
        axes = [np.linspace(low, high, count) for low, high in box]
        grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, self.dof)
        _, w, _ = self._points(tuple(grid[:, k] for k in range(self.dof)))
        for i, (leg, wi) in enumerate(zip(self.legs, w)):
            reached = False
            with np.errstate(divide="ignore", invalid="ignore"):
                for sign in leg.signs:
                    sol = leg.solve(wi, float(sign))
                    ok = np.ones(len(grid), dtype=bool)
                    for term in (*sol.reach, *sol.limits):
                        ok &= np.asarray(term) > 0
                    reached = reached or bool(ok.any())
            if not reached:
                raise RobotDefinitionError(
                    f"legs[{i}] ({leg.kind}) reaches no pose of the workspace box "
                    f"{np.round(box, 6).tolist()} (checked on a grid of {len(grid)} poses): "
                    "the robot cannot close; check its lengths, limits and base point")

    # ------------------------------------------------------------------------------ files
    def to_json(self) -> dict:
        """The robot file of this robot (``"type": "parallel"``)."""
        data = {"type": "parallel", "platform": self.platform.kind,
                "legs": [dict(leg.to_json(),
                              **({"attach": list(map(float, a))} if np.any(a) else {}))
                         for leg, a in zip(self.legs, self.attach)],
                "base_body": _body_json(self.base_body),
                "platform_body": _body_json(self.platform_body),
                "obstacles": [o.to_json() for o in self.obstacles]}
        if self.platform_radius:
            data["platform_radius"] = self.platform_radius
        if self.layers:
            data["layers"] = dict(self.layers)
        if self.thickness:
            data["thickness"] = self.thickness
        if self.length_unit != "length":
            data["unit"] = self.length_unit
        if self.aspect_depth is not None:
            data["aspect_depth"] = self.aspect_depth
        if self.name:
            data["name"] = self.name
        return data

    def describe(self) -> str:
        kinds = "-".join(leg.kind for leg in self.legs)
        what = self.name or f"{self.platform.kind}-platform robot with {kinds} legs"
        return f"{what}, {len(self.obstacles)} obstacle(s)"


def _body_json(spec):
    return spec.to_json() if isinstance(spec, Plate) else spec
