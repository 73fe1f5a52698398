"""The abstract fully-parallel manipulator.

A fully-parallel manipulator of n degrees of freedom has n legs with one actuated joint each.
Its loop closure is F(X, q) = 0 with F_i depending on X and q_i only, so B = dF/dq is diagonal.

Every method is batch-first: poses ``X`` are (N, n) arrays, joint vectors ``q`` are (N, n)
arrays, and results carry a leading N axis. Scalars in radians, lengths in the robot's unit.
"""

from __future__ import annotations

import itertools
import warnings
from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np

from moveplan.core.angles import wrap_into
from moveplan.core.checks import short
from moveplan.errors import InputError

__all__ = ["MAX_COORDINATE", "SPATIAL_OBSTACLES", "Body", "ChartTerms", "Obstacle",
           "ParallelManipulator", "as_batch", "chart_label", "format_mode"]


@dataclass(frozen=True)
class Body:
    """One named rigid body of the manipulator, for a batch of N configurations.

    Attributes
    ----------
    name:
        Unique name, e.g. ``"leg1.proximal"``, ``"base"``, ``"platform"``.
    kind:
        ``"segment"`` (vertices (N, 2, d)), ``"point"`` (vertices (N, 1, d)), ``"polygon"``
        (vertices (N, k, d), a convex polygon in order); spatial only: ``"boxes"`` (a union of
        oriented boxes, (N, 4 m, 3): per box its centre and three orthogonal half-axis
        vectors), ``"plate"`` (vertices (N, k, 3): a flat, centrally symmetric convex polygon,
        swept by a sphere of the body's radius) and ``"triangle"`` (vertices (N, 3, 3), a
        triangle of a mesh surface).
    vertices:
        Vertex coordinates: an (N, k, d) float array with d = 2 (planar) or 3 (spatial), or, in
        the coordinate form that :meth:`ParallelManipulator.chart_terms` returns, a tuple of k
        points, each a tuple of d arrays of the arithmetic protocol (floats, intervals or
        duals; see :mod:`moveplan.core.arith`).
    radius:
        Inflation radius: a segment with radius r > 0 is a capsule, a point a disk/sphere.
    joints:
        Names of the joints the body carries; two bodies that share a joint are adjacent and are
        not checked against each other (they meet at that joint by construction).
    layer:
        Height of the body's mid-plane for planar robots whose links are stacked in layers
        (None: the common plane). Bodies whose layers do not overlap never meet.
    thickness:
        Extent of the body across its layer (used with ``layer`` and by the 3-D backend).
    fixed:
        The body never moves (the base). It is part of the environment: it is checked against
        the moving bodies but not against the obstacles, which may be mounted on it.
    """

    name: str
    kind: str
    vertices: object
    radius: float = 0.0
    joints: frozenset[str] = field(default_factory=frozenset)
    layer: float | None = None
    thickness: float = 0.0
    fixed: bool = False

    def coordinates(self) -> tuple:
        """The vertices in coordinate form: k points, each a tuple of d coordinate arrays."""
        if isinstance(self.vertices, tuple):
            return self.vertices
        v = np.asarray(self.vertices, dtype=float)
        return tuple(tuple(v[:, i, k] for k in range(v.shape[2])) for i in range(v.shape[1]))

    def array(self, count: int | None = None) -> np.ndarray:
        """The vertices as an (N, k, d) float array (coordinate form must hold floats);
        constant coordinates are repeated ``count`` times (default: the longest array)."""
        if not isinstance(self.vertices, tuple):
            return np.asarray(self.vertices, dtype=float)
        n = max(np.size(c) for p in self.vertices for c in p) if count is None else count
        return np.stack([np.stack([np.broadcast_to(np.asarray(c, dtype=float), (n,))
                                   for c in p], axis=-1) for p in self.vertices], axis=1)

    def as_arrays(self, count: int) -> Body:
        """The same body with its vertices as an (count, k, d) float array."""
        return Body(self.name, self.kind, self.array(count), self.radius, self.joints,
                    self.layer, self.thickness, self.fixed)


class ChartTerms:
    """The functions that decide whether poses lie in a chart of one working mode.

    Every entry is an array of the arithmetic protocol (:mod:`moveplan.core.arith`), of the kind the
    pose coordinates were given in: floats for an exact (floating-point) evaluation, intervals for
    guaranteed enclosures over boxes, duals for enclosures with gradients.

    Attributes
    ----------
    reach:
        Functions that are all > 0 exactly where the inverse kinematics of the working mode
        exists (every leg reaches X, within the joint limits).
    serial:
        s_j B_jj for every leg j: > 0 away from serial singularities.
    det:
        det A at (X, q_s(X)); the chart of sign sigma watches sigma det A > 0.
    bodies:
        The robot's bodies at (X, q_s(X)), vertices in coordinate form.

    ``det`` and ``bodies`` may be given as functions of no argument: each is then computed the
    first time it is read, so that a caller that needs only the kinematic conditions (or only
    the bodies) pays for nothing else.
    """

    __slots__ = ("_bodies", "_det", "reach", "serial")

    def __init__(self, reach: tuple, serial: tuple, det, bodies) -> None:
        self.reach, self.serial, self._det, self._bodies = reach, serial, det, bodies

    @property
    def det(self):
        if callable(self._det):
            self._det = self._det()
        return self._det

    @property
    def bodies(self) -> tuple:
        if callable(self._bodies):
            self._bodies = tuple(self._bodies())
        return self._bodies


@dataclass(frozen=True)
class Obstacle:
    """A fixed obstacle.

    Planar kinds: ``"circle"`` (center, radius) and ``"polygon"`` (points, (k, 2)). Spatial
    kinds (:mod:`moveplan.robots.obstacles3d`): ``"sphere"`` (center, radius), ``"box"``
    (center, size: full edge lengths, rotation: 3x3 rows or empty for axis-aligned),
    ``"cylinder"`` (center, radius, height, axis, sides of the circumscribed prism that models
    it) and ``"mesh"`` (vertices (k, 3), triangles (m, 3) vertex indices; source: the STL/OBJ
    file they were read from, if any).
    """

    kind: str
    center: tuple[float, ...] = ()
    radius: float = 0.0
    points: tuple[tuple[float, ...], ...] = ()
    name: str = "obstacle"
    size: tuple[float, ...] = ()
    rotation: tuple[tuple[float, ...], ...] = ()
    height: float = 0.0
    axis: tuple[float, ...] = ()
    sides: int = 0
    vertices: tuple[tuple[float, ...], ...] = ()
    triangles: tuple[tuple[int, ...], ...] = ()
    source: str = ""

    @property
    def spatial(self) -> bool:
        """A 3-D obstacle (for spatial robots) rather than a planar one."""
        return self.kind in SPATIAL_OBSTACLES

    def to_json(self) -> dict:
        if self.kind == "circle":
            data = {"type": "circle", "center": list(self.center), "radius": self.radius}
        elif self.kind == "polygon":
            data = {"type": "polygon", "points": [list(p) for p in self.points]}
        elif self.kind == "sphere":
            data = {"type": "sphere", "center": list(self.center), "radius": self.radius}
        elif self.kind == "box":
            data = {"type": "box", "center": list(self.center), "size": list(self.size)}
            if self.rotation:
                data["rotation"] = [list(row) for row in self.rotation]
        elif self.kind == "cylinder":
            data = {"type": "cylinder", "center": list(self.center), "radius": self.radius,
                    "height": self.height, "axis": list(self.axis), "sides": self.sides}
        elif self.source:
            data = {"type": "mesh", "file": self.source}
        else:
            data = {"type": "mesh", "vertices": [list(v) for v in self.vertices],
                    "triangles": [list(t) for t in self.triangles]}
        if self.name != "obstacle":  # keep a given name through a robot file round trip
            data["name"] = self.name
        return data


#: the obstacle kinds of spatial robots
SPATIAL_OBSTACLES = ("box", "sphere", "cylinder", "mesh")

#: the largest coordinate a pose or joint vector may hold (robots.params.LENGTH_RANGE)
MAX_COORDINATE = 1e12


def as_batch(values, width: int, what: str) -> tuple[np.ndarray, bool]:
    """Return ``values`` as a finite float64 (N, width) array and whether it was a single row.

    Raises
    ------
    InputError
        When ``values`` are not numbers (text, booleans, complex numbers, ragged lists), the
        shape is not (width,) or (N, width), a value is NaN or infinite, or larger in size than
        :data:`MAX_COORDINATE` (1e12, the largest robot length: beyond, squares overflow).
    """
    if isinstance(values, (str, bytes)):
        raise InputError(f"{what} must be numbers, shape ({width},) or (N, {width}); got the "
                         f"text {values!r} (parse text first, e.g. with the command line)")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # a ragged list or a lossy cast is not a pose
            raw = np.asarray(values)
            if raw.dtype.kind in "US":
                raise TypeError("text values")
            if raw.dtype.kind not in "iuf" and raw.dtype != object:
                raise TypeError(f"{raw.dtype.name} values")
            array = np.asarray(raw, dtype=float)
    except (TypeError, ValueError, OverflowError, Warning) as error:
        raise InputError(f"{what} must be finite numbers, shape ({width},) or (N, {width}); "
                         f"got {short(values)} ({str(error).split('.')[0]})") from None
    single = array.ndim == 1
    if single:
        array = array[None, :]
    if array.ndim != 2 or array.shape[1] != width:
        raise InputError(
            f"{what} must have shape ({width},) or (N, {width}); got shape {np.shape(raw)}"
        )
    if not np.all(np.isfinite(array)):
        raise InputError(f"{what} must be finite numbers; got NaN or infinity")
    if array.size and np.max(np.abs(array)) > MAX_COORDINATE:
        raise InputError(f"{what}: coordinates must be at most {MAX_COORDINATE:g} in size "
                         f"(the robots' lengths are); got {np.max(np.abs(array)):g}")
    return array, single


class ParallelManipulator(ABC):
    """The robot contract: what the layers above (regions, aspects, certification, planning,
    figures, sweeps) call on a fully-parallel manipulator, and nothing about them.

    The abstract members are exactly what those layers call and a robot must give: the boxes
    (:attr:`workspace_bounds`, :attr:`joint_bounds`), F and its derivatives
    (:meth:`constraint`, :meth:`jacobians`), the inverse kinematics on batches and on one pose
    (:meth:`inverse`, :meth:`inverse_one`), the watched functions over the arithmetic protocol
    (:meth:`chart_terms`, from which every proof comes), the direct kinematics
    (:meth:`direct`), the bodies (:meth:`bodies`) and the robot file (:meth:`to_json`). The
    data attributes below say what the coordinates are. Everything else here is derived from
    those members. :class:`moveplan.robots.parallel.ParallelRobot` implements the contract for
    every robot of the leg library; a robot of another kind subclasses this class.

    Every method takes (N, n) arrays and returns arrays with a leading N axis.
    """

    #: preset or type name, e.g. ``"fivebar"``
    type_name: str = ""
    #: names of the pose coordinates X and of the actuated joints q
    pose_names: tuple[str, ...] = ()
    joint_names: tuple[str, ...] = ()
    #: which pose coordinates / joints are angles (periodic with period 2 pi)
    pose_periodic: tuple[bool, ...] = ()
    joint_periodic: tuple[bool, ...] = ()
    #: largest number of assembly modes (direct kinematic solutions) for one q
    max_assembly_modes: int = 1
    #: the unit of lengths, as figures label their axes ("length": the robot's own unit)
    length_unit: str = "length"
    #: bodies and obstacles are 3-D (checked by moveplan.geometry.collision3d)
    spatial: bool = False
    #: finest level of its aspect maps by default (None: moveplan.aspects.default_depth)
    aspect_depth: int | None = None
    #: the box of designs its robot file gave as ranges (moveplan.robots.designs.DesignBox),
    #: or None; the robot itself is then the nominal design
    design_box = None

    @property
    def pose_angles(self) -> tuple[bool, ...]:
        """Which pose coordinates are angles, in radians (the others are lengths).

        The command line accepts ``deg`` on these only. Default: the periodic coordinates; a
        robot with a bounded, non-periodic angle overrides it.
        """
        return tuple(bool(p) for p in self.pose_periodic)

    @property
    def joint_angles(self) -> tuple[bool, ...]:
        """Which joints are angles (revolute), in radians; the others are lengths (prismatic).

        Default: the periodic joints; a robot whose revolute joints may be limited (and then
        stop being periodic) overrides it.
        """
        return tuple(bool(p) for p in self.joint_periodic)

    def __init__(self, obstacles: tuple[Obstacle, ...] = ()) -> None:
        self.obstacles = tuple(obstacles)

    # ----------------------------------------------------------------------------------- sizes
    @property
    def dof(self) -> int:
        """n, the number of degrees of freedom (= legs = actuated joints)."""
        return len(self.pose_names)

    @property
    @abstractmethod
    def workspace_bounds(self) -> np.ndarray:
        """(n, 2) box [lower, upper] that contains every reachable pose X."""

    @property
    @abstractmethod
    def joint_bounds(self) -> np.ndarray:
        """(n, 2) box of the joint space Q (joint limits, or one period for free angles)."""

    @property
    def length_scale(self) -> float:
        """A characteristic length, used to scale geometric tolerances."""
        bounds = self.workspace_bounds
        return float(np.max(bounds[:, 1] - bounds[:, 0]))

    # ------------------------------------------------------------------------------ kinematics
    @abstractmethod
    def constraint(self, X: np.ndarray, q: np.ndarray) -> np.ndarray:
        """Loop-closure residual F(X, q), (N, n)."""

    @abstractmethod
    def jacobians(self, X: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """A = dF/dX, (N, n, n), and the diagonal of B = dF/dq, (N, n)."""

    def working_modes(self) -> np.ndarray:
        """The working modes as sign vectors of diag(B), (M, n) array of +1/-1."""
        return np.array(list(itertools.product((1, -1), repeat=self.dof)), dtype=int)

    @abstractmethod
    def inverse(self, X: np.ndarray, working_mode) -> tuple[np.ndarray, np.ndarray]:
        """Inverse kinematics in one working mode: q (N, n) and a validity mask (N,).

        Invalid rows (pose unreachable in that working mode, or outside the joint limits) hold
        NaN. Valid rows satisfy F(X, q) = 0 and sign(diag B) = working_mode.
        """

    @abstractmethod
    def inverse_one(self, X, working_mode) -> tuple[float, ...] | None:
        """Inverse kinematics of one pose (n,) in a checked working mode: q or None.

        For callers that must work one pose at a time (OMPL's projections): it should cost
        microseconds, not the tens of microseconds of a batch of one.
        """

    @abstractmethod
    def chart_terms(self, X: tuple, working_mode) -> ChartTerms:
        """The watched functions of working mode ``working_mode`` at poses ``X``, given as a
        tuple of n coordinate arrays of the arithmetic protocol (floats, intervals, duals).

        Written over :mod:`moveplan.core.arith` only (no branches on values, no atan2), so that the
        same code gives the exact evaluation and the enclosures that certify the verdicts.
        """

    @abstractmethod
    def direct(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Direct kinematics: every assembly mode X, (N, K, n), and a validity mask (N, K) with
        K = ``max_assembly_modes``. Invalid entries hold NaN."""

    @abstractmethod
    def bodies(self, X: np.ndarray, q: np.ndarray) -> list[Body]:
        """The named bodies (base, links, platform) in configurations (X, q)."""

    # ------------------------------------------------------------------------- derived helpers
    def det_A(self, X: np.ndarray, q: np.ndarray) -> np.ndarray:
        """det A, (N,)."""
        A, _ = self.jacobians(X, q)
        return np.linalg.det(A)

    def working_mode_of(self, X: np.ndarray, q: np.ndarray) -> np.ndarray:
        """sign(diag B), (N, n) of -1/0/+1."""
        _, B = self.jacobians(X, q)
        return np.sign(B).astype(int)

    def within_joint_limits(self, q: np.ndarray) -> np.ndarray:
        """(N,) True where every joint is inside ``joint_bounds``; periodic joints are first
        wrapped into their period (so an unlimited angle is always inside); NaN is outside."""
        bounds = self.joint_bounds
        with np.errstate(invalid="ignore"):
            wrapped = self.wrap_joints(q)
            inside = (wrapped >= bounds[:, 0]) & (wrapped <= bounds[:, 1])
        return inside.all(axis=1)

    def wrap_joints(self, q: np.ndarray) -> np.ndarray:
        """Map periodic joints into their ``joint_bounds`` period."""
        q = np.array(q, dtype=float, copy=True)
        bounds = self.joint_bounds
        for j, periodic in enumerate(self.joint_periodic):
            if periodic:
                low = bounds[j, 0]
                q[..., j] = wrap_into(q[..., j], low)
        return q

    def wrap_poses(self, X: np.ndarray) -> np.ndarray:
        """Map periodic pose coordinates into their ``workspace_bounds`` period."""
        X = np.array(X, dtype=float, copy=True)
        bounds = self.workspace_bounds
        for j, periodic in enumerate(self.pose_periodic):
            if periodic:
                low = bounds[j, 0]
                X[..., j] = wrap_into(X[..., j], low)
        return X

    def check_poses(self, X, what: str = "X") -> tuple[np.ndarray, bool]:
        """Validate poses: finite, shape (n,) or (N, n). Returns the (N, n) array and a flag."""
        return as_batch(X, self.dof, what)

    def check_joints(self, q, what: str = "q") -> tuple[np.ndarray, bool]:
        """Validate joint vectors: finite, shape (n,) or (N, n)."""
        return as_batch(q, self.dof, what)

    def check_working_mode(self, working_mode) -> np.ndarray:
        """Validate a working mode given as a sign vector; returns it as an int array (n,)."""
        mode = np.asarray(working_mode)
        modes = self.working_modes()
        if mode.shape != (self.dof,) or not np.any(np.all(modes == mode, axis=1)):
            allowed = ", ".join(format_mode(m) for m in modes)
            raise InputError(f"unknown working mode {working_mode!r}; allowed: {allowed}")
        return mode.astype(int)

    @abstractmethod
    def to_json(self) -> dict:
        """The robot file that describes this robot (``load_robot`` of it gives it back)."""

    def identity(self) -> dict:
        """What :func:`moveplan.robots.fingerprint` hashes: the robot file (a robot that
        stands for more than its file, such as the interval robot of a box of designs, adds
        what sets it apart, so that no map or answer of it passes for its nominal design's)."""
        return self.to_json()

    def describe(self) -> str:
        """A one-line human description."""
        return f"{self.type_name} robot ({self.dof} DOF)"


def format_mode(mode) -> str:
    """A working mode as text: ``(+,-)``."""
    return "(" + ",".join("+" if m > 0 else "-" for m in mode) + ")"


def chart_label(working_mode, det_sign) -> str:
    """A chart (working mode, sign of det A) as text: ``(+,-) det+``."""
    return f"{format_mode(working_mode)} det{'+' if det_sign > 0 else '-'}"
