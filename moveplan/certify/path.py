"""Prove whether a manipulator can follow a Cartesian path continuously.

A path is feasible exactly when one chart R_{s,sigma} (working mode s, sign sigma of det A, no
collision) holds all of it; then q(t) = q_s(X(t)). :func:`certify_path` decides this for every
chart at once, on the path itself and not only at its vertices.

What is proven
--------------
A chart holds a pose when every function it watches is > 0 there
(:class:`moveplan.geometry.charts.ChartFunctions`: each leg's reach functions, s_j B_jj, sigma det
A and the separation functions of every checked body pair and body-obstacle pair). The path is the
polyline through the given vertices; each straight piece of it, and each run of consecutive
vertices, lies in the bounding box of its end points and vertices, so guaranteed (outward-rounded)
interval enclosures of the watched functions on that box bound them on the whole piece.

- *Feasible in a chart* (``proof: true``): every piece of a partition of the path has every
  watched function proven > 0 on its box. Pieces that are undecided are split and evaluated
  again; the proof holds for every pose of the polyline, not only for samples.
- *A violation at t*: some watched function is proven <= 0 on a box that contains the path's
  pose at t (a point is a box of zero width; points between vertices are widened by a bound on
  the rounding of their interpolation). Each chart's first violation is located to the relative
  ``tolerance``: the path is proven in the chart for every t < ``t_ok`` and proven outside it at
  ``t``, with t - t_ok <= tolerance.
- *A contact*: a piece still undecided when it is no longer than half the tolerance (a function
  that touches zero, or crosses it too close to call), or when ``max_rounds`` is reached. It is
  reported as a violation with ``contact: true``, its location and the function concerned; the
  chart is then not certified feasible, and its infeasibility counts as proven only when a
  violation further on was proven as well (the search does not refine the path past a contact;
  it encloses, for each chart a contact left undecided, the poses where the chart's failing
  functions are most negative in floating point: the *deep probes* of
  :func:`moveplan.certify.search.deep_probes`).

Floating-point verdicts (at the vertices and at poses between them) only choose where the first
pieces end; they decide nothing. The search itself is in :mod:`moveplan.certify.search`.

The certificate's ``proof`` is true when its verdict is proven: feasible in the chosen chart, or
infeasible in every chart with a proven violation in each. What the proofs assume: the robot model
(its link lengths, bodies and obstacles exactly as given, touching counts as colliding), and the
polyline through the vertices as given (floating-point numbers) as the path.

Periodic pose coordinates (``robot.pose_periodic``, e.g. the 3-RPR's phi) take the short way
between two vertices: consecutive vertices are unwrapped so that no step exceeds pi (179 deg to
-179 deg is a 2 deg turn, not 358 deg). Poses reported along the path (``X``, the trajectory) are
on that unwrapped path; a step of exactly pi keeps its sign.

The margins (smallest |det A| and clearance) and the joint trajectory of the chosen chart are
floating-point values at samples of the path, refined around the smallest sample: estimates, not
proofs.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field

import numpy as np

from moveplan.certify.search import Pieces, Polyline, Search, deep_probes, seed_pieces
from moveplan.core.angles import unwrap_near
from moveplan.core.arith import NEGATIVE, POSITIVE, UNKNOWN
from moveplan.core.checks import check_flag, check_whole, shown
from moveplan.core.fmt import number, vector
from moveplan.errors import InputError
from moveplan.geometry.charts import ChartFunctions
from moveplan.robots.base import ParallelManipulator, as_batch, chart_label

__all__ = ["Certificate", "ChartVerdict", "MAX_STEPS", "REASONS", "Violation", "certify_path",
           "unwrap_path"]

#: most steps of length ``max_step`` a path may be cut into (a million steps of a five-bar
#: path take about 30 s and 4 GB; ten million would not fit in memory)
MAX_STEPS = 10**6

#: the reasons a Violation can give, in the order they are checked
REASONS = ("unreachable", "serial_singularity", "parallel_singularity", "collision")


@dataclass(frozen=True)
class Violation:
    """The first place a path leaves (or may leave) a chart.

    ``t`` is the normalised arc length in [0, 1], ``s`` the arc length and ``X`` the pose there.
    A proven violation (``contact`` false) has ``function`` proven <= 0 at X, and the path is
    proven inside the chart for every t' < ``t_ok`` (t - t_ok <= the tolerance). A contact has
    ``function`` undecided on a piece of the path starting at t, no longer than the tolerance.
    """

    t: float
    s: float
    X: np.ndarray
    reason: str
    detail: str
    bodies: tuple[tuple[str, str], ...] = ()
    contact: bool = False
    function: str = ""
    t_ok: float = 0.0

    def to_json(self) -> dict:
        return {"t": self.t, "s": self.s, "X": self.X.tolist(), "reason": self.reason,
                "detail": self.detail, "bodies": [list(b) for b in self.bodies],
                "contact": self.contact, "function": self.function, "t_ok": self.t_ok}


@dataclass(frozen=True)
class ChartVerdict:
    """Whether one chart holds the whole path, whether that is proven, and its margins.

    ``proof``: the verdict is proven (the chart holds every pose of the path, or a violation is
    proven somewhere on it). ``min_det`` and ``min_clearance`` are floating-point estimates along
    the path for a feasible chart, NaN otherwise; ``min_clearance`` is inf when no body pair is
    checked (collisions ignored, or no pair to check), which the summary says in words and the
    JSON writes as null.
    """

    working_mode: tuple[int, ...]
    det_sign: int
    feasible: bool
    violation: Violation | None
    min_det: float
    min_clearance: float
    proof: bool = False

    def to_json(self) -> dict:
        return {"working_mode": list(self.working_mode), "det_sign": self.det_sign,
                "feasible": self.feasible, "proof": self.proof,
                "violation": None if self.violation is None else self.violation.to_json(),
                "min_abs_det_A": self.min_det, "min_clearance": self.min_clearance}

    @property
    def label(self) -> str:
        """The chart as text: ``(+,-) det+``."""
        return chart_label(self.working_mode, self.det_sign)

    def describe(self) -> str:
        """The chart's verdict in one line: its margins, or where and why the path leaves it."""
        if self.feasible:
            return f"{self.label}: feasible, proven (min |det A| {number(self.min_det)}, " \
                   f"{_clearance_words(self.min_clearance)})"
        v = self.violation
        kind = "contact, unproven" if v.contact and not self.proof else (
            "contact; a later violation is proven" if v.contact else "proven")
        return f"{self.label}: {_words(v.reason)} at t={number(v.t)} X={vector(v.X)} " \
               f"({v.detail}; {kind})"


#: a headline names at most this many charts per reason, and counts beyond (the summary lists all)
_NAMED = 4


def _clearance_words(clearance: float) -> str:
    """The smallest clearance for people: its value, or that no body pair was checked (the
    JSON says null then: collisions ignored, or no pair to check)."""
    if math.isinf(clearance):
        return "no body pair checked"
    return f"min clearance {number(clearance)}"


def _words(reason: str) -> str:
    """A reason name as words: ``parallel singularity``."""
    return reason.replace("_", " ")


@dataclass
class Certificate:
    """The verdict of :func:`certify_path`.

    Attributes
    ----------
    feasible:
        One chart is proven to hold the whole path.
    proof:
        The verdict is proven: feasible in the chosen chart, or infeasible in every chart with
        a proven violation in each (no chart left undecided by a contact).
    candidates:
        One verdict per chart.
    chart_index:
        Index in ``candidates`` of the chosen feasible chart (largest relative det A margin), or
        None.
    aspect:
        Id of the free aspect that holds the path, when an aspect map was given.
    t, X, q:
        Samples along the (unwrapped) path: normalised arc length (M,), poses (M, n) and, for
        the chosen chart, the joint trajectory (M, n) (None when infeasible). The samples are
        the vertices and an even grid of steps no longer than ``max_step``.
    vertices:
        Number of vertices of the polyline that was certified.
    rounds, boxes:
        The work of the proof: rounds of enclosures, and boxes (pieces and poses) enclosed.
    """

    feasible: bool
    candidates: list[ChartVerdict]
    chart_index: int | None
    aspect: int | None
    t: np.ndarray
    X: np.ndarray
    q: np.ndarray | None
    path_length: float
    aspects_at_start: list[int] = field(default_factory=list)
    aspects_at_end: list[int] = field(default_factory=list)
    vertices: int = 0
    proof: bool = False
    rounds: int = 0
    boxes: int = 0

    @property
    def working_mode(self) -> tuple[int, ...] | None:
        return None if self.chart_index is None else self.candidates[self.chart_index].working_mode

    @property
    def det_sign(self) -> int | None:
        return None if self.chart_index is None else self.candidates[self.chart_index].det_sign

    def headline(self) -> str:
        """The verdict in one line: the chart (and aspect) that holds the path, and which other
        charts fail and why, e.g. ``FEASIBLE in aspect A0 of chart (+,+) det+; the other
        charts fail: collision in (-,+) det+; parallel singularity in (+,-) det-``."""
        failing: dict[str, list[str]] = {}
        for candidate in self.candidates:
            if not candidate.feasible:
                failing.setdefault(_words(candidate.violation.reason), []).append(candidate.label)
        why = "; ".join(f"{reason} in {', '.join(labels)}" if len(labels) <= _NAMED
                        else f"{reason} in {len(labels)} charts"
                        for reason, labels in failing.items())
        if not self.feasible:
            proven = "" if self.proof else " (not proven: a contact leaves a chart undecided)"
            return f"INFEASIBLE{proven}: no chart holds the whole path; {why}"
        chosen = self.candidates[self.chart_index]
        where = f"chart {chosen.label}"
        if self.aspect is not None:
            where = f"aspect A{self.aspect} of {where}"
        others = [c.label for k, c in enumerate(self.candidates)
                  if c.feasible and k != self.chart_index]
        text = f"FEASIBLE in {where}"
        if others:
            text += f"; it also holds in {', '.join(others)}"
        if failing:
            text += f"; the other charts fail: {why}"
        return text

    def summary(self) -> str:
        """The verdict in words: the headline, the path's size, then one line per chart (the
        chosen one first)."""
        order = list(range(len(self.candidates)))
        if self.chart_index is not None:
            order.remove(self.chart_index)
            order.insert(0, self.chart_index)
        lines = [self.headline(),
                 f"  path: {self.vertices} vertices, length {number(self.path_length)}"]
        lines += ["  " + self.candidates[k].describe() for k in order]
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.summary()

    def to_json(self, samples: bool = True) -> dict:
        """The certificate as a JSON document (docs/design.md section 4); ``samples`` adds
        ``trajectory`` (null, with ``trajectory_reason``, when no chart holds the path).
        Non-finite margins are written as null: ``min_clearance`` is null when no body pair
        is checked."""
        chosen = None if self.chart_index is None else self.candidates[self.chart_index]
        doc = {"feasible": self.feasible, "proof": self.proof, "aspect": self.aspect,
               "working_mode": None if chosen is None else list(chosen.working_mode),
               "det_sign": None if chosen is None else chosen.det_sign,
               "path_length": self.path_length,
               "margins": None if chosen is None else {"min_abs_det_A": chosen.min_det,
                                                       "min_clearance": chosen.min_clearance},
               "candidates": [c.to_json() for c in self.candidates],
               "aspects_at_start": self.aspects_at_start, "aspects_at_end": self.aspects_at_end,
               "search": {"rounds": self.rounds, "boxes": self.boxes}}
        if samples:  # the key is there whenever it is asked for: null says why not
            doc["trajectory"] = None if self.q is None else {
                "t": self.t.tolist(), "X": self.X.tolist(), "q": self.q.tolist()}
            doc["trajectory_reason"] = None if self.q is not None else (
                "no chart holds the whole path, so there is no joint trajectory (each chart's "
                "first violation is in candidates)")
        return doc


# ------------------------------------------------------------------------------------ the path
def unwrap_path(robot: ParallelManipulator, poses: np.ndarray) -> np.ndarray:
    """The path that takes the short way on periodic pose coordinates: (N, n) poses whose
    consecutive steps on each periodic axis lie in [-pi, pi]; the first pose is kept."""
    poses = np.array(poses, dtype=float, copy=True)
    periodic = np.flatnonzero(np.asarray(robot.pose_periodic, dtype=bool))
    if periodic.size and len(poses) > 1:
        step = np.diff(poses[:, periodic], axis=0)
        step = unwrap_near(step, 0.0)  # the short way: within half a turn of no step
        poses[1:, periodic] = poses[0, periodic] + np.cumsum(step, axis=0)
    return poses


# ------------------------------------------------------------------------------- the verdict
def certify_path(robot: ParallelManipulator | str | dict, path, *, aspect_map=None,
                 max_step: float | None = None, tolerance: float = 1e-9, charts=None,
                 collisions: bool = True, max_rounds: int = 60) -> Certificate:
    """Prove, for every chart, whether the whole polyline ``path`` stays in it.

    Parameters
    ----------
    robot:
        The manipulator, or anything :func:`moveplan.robots.load_robot` takes (a preset name
        such as ``"fivebar"``, a robot-file path, a robot-file dict), or an
        :class:`~moveplan.aspects.AspectMap`, whose robot is used (then ``aspect_map`` is not
        given); None with ``aspect_map`` given: the map's robot.
    path:
        (N, n) array of poses, a polyline followed vertex to vertex (N >= 1); periodic pose
        coordinates take the short way between vertices (see the module docstring).
    aspect_map:
        Optional :class:`moveplan.aspects.AspectMap` of ``robot``, or the path of its map file
        (``aspects.npz``), to name the aspect that holds the path (a map of another robot is
        refused: InputError).
    max_step:
        Longest first piece of the path, and longest step between the returned samples
        (default: 1/200 of the workspace box diagonal, or path length / :data:`MAX_STEPS`
        when that is longer). A finite positive real number (numpy scalars too), at least
        path length / :data:`MAX_STEPS` (InputError otherwise).
    tolerance:
        Relative tolerance (a fraction of the path length) to which each chart's first
        violation is located, and below which an undecided piece is reported as a contact.
    charts:
        Restrict to these (working_mode, det_sign) pairs (default: every chart).
    collisions:
        Watch collisions too (default). ``False`` certifies the plain charts: singularities
        and reachability only.
    max_rounds:
        Most rounds of splitting undecided pieces; pieces still undecided then are contacts.

    Returns
    -------
    Certificate

    Raises
    ------
    RobotDefinitionError
        ``robot`` is not a robot, nor anything :func:`~moveplan.robots.load_robot` takes.
    InputError
        An argument of the wrong type or out of range (each says what it takes).
    FileFormatError
        ``aspect_map`` names a file that is not an aspect map.

    Examples
    --------
    The paper's trajectories CD (feasible) and EFG (every point in W_F, yet no chart holds it):

    >>> import numpy as np
    >>> from moveplan.certify import certify_path
    >>> from moveplan.robots import load_robot
    >>> robot = load_robot("fivebar")
    >>> cd = certify_path(robot, np.array([[4.0, 6.0], [10.0, 4.0]]))
    >>> cd.feasible, cd.proof, cd.working_mode, cd.det_sign
    (True, True, (1, 1), 1)
    >>> efg = certify_path(robot, np.array([[3.0, 5.0], [6.0, 5.0], [10.0, 4.0]]))
    >>> efg.feasible, sorted({c.violation.reason for c in efg.candidates})
    (False, ['collision', 'parallel_singularity'])
    """
    from moveplan.aspects.compute import aspect_map_of, robot_and_map

    robot, aspect_map = robot_and_map(robot, aspect_map)
    poses, _ = as_batch(path, robot.dof, "path")
    if len(poses) == 0:
        raise InputError("the path is empty: give at least one pose")
    collisions = check_flag(collisions, "collisions")
    charts = _charts(robot, charts)
    tolerance = _real(tolerance, "tolerance")
    if not (0 < tolerance < 1e-2):
        raise InputError(f"tolerance must lie in (0, 0.01); got {tolerance!r}")
    max_rounds = check_whole(max_rounds, "max_rounds", 1)
    if max_step is not None:
        max_step = _real(max_step, "max_step")
        if not (max_step > 0 and math.isfinite(max_step)):
            raise InputError(f"max_step must be a finite positive length; got {max_step!r}")

    aspect_map = aspect_map_of(aspect_map, robot)  # (a file is read once the rest is checked)
    line = Polyline(unwrap_path(robot, poses))
    if not math.isfinite(line.length):
        raise InputError(f"the path's length overflows ({line.length}): give poses in the "
                         "robot's workspace")
    shortest = line.length / MAX_STEPS
    if max_step is None:
        bounds = robot.workspace_bounds
        max_step = max(float(np.linalg.norm(bounds[:, 1] - bounds[:, 0])) / 200, shortest)
    elif max_step < shortest:
        raise InputError(f"max_step must lie in [{_round_up(shortest)}, inf) for this path: at "
                         f"most {MAX_STEPS:,} steps along its length {line.length:.6g}; got "
                         f"{max_step!r}")
    functions = ChartFunctions(robot, collisions=collisions)
    search = Search(functions, line, charts, collisions, tolerance, max_step)
    pending, tails = seed_pieces(search, collisions)
    search.run(pending, max_rounds, tails)
    deep = deep_probes(search, collisions)
    if len(deep):  # charts a contact left undecided: a violation proven further on decides
        search.run(deep, search.rounds + 1, lambda _: Pieces.empty(functions.n_functions))
    verdicts = [_verdict(search, c) for c in range(len(charts))]

    u = _sample_parameters(line, max_step)
    s = line.s(u)
    t = s / line.length if line.length > 0 else np.zeros_like(s)
    X = line.pose(u)[0]
    probe = _margin_parameters(line, u)
    checker = None
    if collisions and functions.pairs:
        from moveplan.geometry.collision import CollisionChecker

        checker = CollisionChecker(robot)
    relative = {}
    for c, verdict in enumerate(verdicts):
        if verdict.feasible:
            min_det, max_det, min_clear = _margins(robot, checker, line, probe, *charts[c])
            verdicts[c] = ChartVerdict(verdict.working_mode, verdict.det_sign, True, None,
                                       min_det, min_clear, True)
            relative[c] = min_det / max_det if max_det > 0 else 0.0
    chosen = max(relative, key=relative.get) if relative else None
    q = None
    if chosen is not None:
        q, _ = robot.inverse(X, np.asarray(charts[chosen][0]))
    proof = chosen is not None or all(v.proof for v in verdicts)
    cert = Certificate(feasible=chosen is not None, candidates=verdicts, chart_index=chosen,
                       aspect=None, t=t, X=X, q=q, path_length=line.length, proof=bool(proof),
                       rounds=search.rounds, boxes=search.boxes, vertices=len(poses))
    if aspect_map is not None:
        _name_aspect(cert, aspect_map, poses, line.pose(probe)[0], charts,
                     collisions=collisions)
    return cert


def _charts(robot: ParallelManipulator, charts) -> list[tuple[tuple[int, ...], int]]:
    """The (working_mode, det_sign) pairs to certify: every chart for None; InputError when
    ``charts`` is not a sequence of such pairs."""
    if charts is None:
        modes = [tuple(int(m) for m in mode) for mode in robot.working_modes()]
        return [(mode, sign) for sign in (1, -1) for mode in modes]
    expected = ("charts must be a sequence of (working_mode, det_sign) pairs, e.g. "
                "[((1, 1), 1)]")
    if isinstance(charts, (str, bytes, dict)) or not hasattr(charts, "__iter__"):
        raise InputError(f"{expected}; got {shown(charts)}")
    out = []
    for pair in charts:
        if isinstance(pair, (str, bytes)) or not hasattr(pair, "__len__") or len(pair) != 2:
            raise InputError(f"{expected}; got the entry {shown(pair)}")
        mode, sign = pair
        mode = tuple(int(m) for m in robot.check_working_mode(mode))
        if isinstance(sign, (bool, np.bool_)) or not isinstance(sign, numbers.Real) \
                or sign not in (1, -1):
            raise InputError(f"det_sign must be +1 or -1; got {shown(sign)}")
        out.append((mode, int(sign)))
    if not out:
        raise InputError(f"{expected}; got no chart")
    return out


def _verdict(search: Search, c: int) -> ChartVerdict:
    """One chart's verdict from the search: feasible, a located violation, or a contact."""
    line, functions = search.path, search.functions
    mode, sign = search.charts[c]
    until = search.proven_until(c)
    bad = float(search.bad[c])
    if np.isinf(bad) and until >= line.n_vertices - 1:
        return ChartVerdict(mode, sign, True, None, np.nan, np.nan, True)
    u_ok = max(until, 0.0)
    slack = search.s_tolerance * (1 + 1e-6)
    if np.isfinite(bad) and (bad == 0 or line.s(bad) - line.s(u_ok) <= slack):
        status, target, where, contact = search.bad_status[c], NEGATIVE, bad, False
    else:
        status = search.open_at(c, u_ok)
        if status is None:  # nothing recorded: every function of the chart is in doubt
            status = np.where(search.watched[c], UNKNOWN, POSITIVE).astype(np.int8)
        target, where, contact = UNKNOWN, u_ok, True
    X = line.pose(np.array([where]))[0][0]
    s = float(line.s(where))
    t = s / line.length if line.length > 0 else 0.0
    t_ok = float(line.s(u_ok)) / line.length if line.length > 0 else 0.0
    reason, detail, bodies, name = _describe(functions, search.watched[c], status, target,
                                             at_start=where == 0 and not contact)
    if contact:
        detail += " (undecided down to the tolerance: a touch, or a crossing too close to call"
        if np.isfinite(bad):
            detail += f"; a violation is proven further on, at t={line.s(bad) / line.length:.6g}"
        detail += ")"
    violation = Violation(t, s, X, reason, detail, bodies, contact, name,
                          t_ok if until >= 0 else 0.0)
    return ChartVerdict(mode, sign, False, violation, np.nan, np.nan, bool(np.isfinite(bad)))


def _describe(functions: ChartFunctions, watched: np.ndarray, status: np.ndarray, target: int,
              at_start: bool) -> tuple[str, str, tuple, str]:
    """(reason, detail, colliding pairs, function name) of the first watched function whose
    status is ``target`` (NEGATIVE: proven violated; UNKNOWN: undecided)."""
    hits = np.flatnonzero(watched & (status == target))
    f = int(hits[0]) if hits.size else int(np.flatnonzero(watched)[0])
    r, serial, first_collision = functions.n_reach, functions.n_serial, functions.first_collision
    bodies: tuple = ()
    if f < r:
        reason = "unreachable"
        detail = "a leg cannot reach the pose in this working mode, or a joint limit is hit"
    elif f < r + serial:
        reason, detail = "serial_singularity", "a diagonal term of B vanishes"
    elif f < first_collision:
        reason = "parallel_singularity"
        detail = "det A has the other sign at the start" if at_start else "det A vanishes"
    else:
        terms = hits[hits >= first_collision] - first_collision
        pairs = dict.fromkeys(functions.pairs[p] for p in functions.pair_of_term[terms])
        bodies = tuple(pairs)
        reason, detail = "collision", "; ".join(f"{a} / {b}" for a, b in bodies)
        return reason, detail, bodies, functions.names[f]
    if at_start:
        detail = "the path starts outside this chart: " + detail
    return reason, detail, bodies, functions.names[f]


def _real(value, name: str) -> float:
    """``value`` as a float: a real number (Python or numpy; not a bool, a text or an array)
    that fits in one. InputError otherwise."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise InputError(f"{name} must be a real number; got {type(value).__name__} "
                         f"{str(value)[:40]!r}")
    try:
        return float(value)
    except OverflowError:
        raise InputError(f"{name} must be a finite number; got an integer of "
                         f"{int(value).bit_length()} bits") from None


def _round_up(value: float) -> str:
    """``value`` to 3 significant digits, rounded up (a bound that can be typed back)."""
    text = f"{value:.3g}"
    return text if float(text) >= value else f"{value * (1 + 1e-3):.3g}"


# ------------------------------------------------------------------------- samples, margins
def _sample_parameters(line: Polyline, max_step: float) -> np.ndarray:
    """u of the returned samples: every vertex and an even grid of steps <= max_step, with
    repeated poses (zero-length segments) once."""
    count = max(int(np.ceil(line.length / max_step)), 1)
    grid = line.u_at(np.linspace(0.0, line.length, count + 1))
    u = np.unique(np.concatenate([np.arange(line.n_vertices, dtype=float), grid]))
    _, first = np.unique(line.s(u), return_index=True)
    return u[first]


def _margin_parameters(line: Polyline, u: np.ndarray, most: int = 256) -> np.ndarray:
    """At most ``most`` of the samples, evenly spread, where the margins are measured."""
    if len(u) <= most:
        return u
    return u[np.unique(np.linspace(0, len(u) - 1, most).round().astype(np.int64))]


def _margins(robot, checker, line: Polyline, u: np.ndarray, mode, sign: int
             ) -> tuple[float, float, float]:
    """(min |det A|, max |det A|, min clearance) along the path in a chart that holds it:
    floating-point values at the samples ``u``, each minimum then located more closely."""
    mode = np.asarray(mode)

    def det(u):
        X = line.pose(u)[0]
        q, _ = robot.inverse(X, mode)
        return sign * robot.det_A(X, q)

    def clearance(u):
        X = line.pose(u)[0]
        q, _ = robot.inverse(X, mode)
        return checker.check(X, q).clearance.min(axis=1)

    values = det(u)
    max_det = float(np.nanmax(values))
    min_det = _minimum(det, line, u, values)
    min_clear = np.inf if checker is None else _minimum(clearance, line, u, clearance(u))
    return min_det, max_det, float(min_clear)


def _minimum(function, line: Polyline, u: np.ndarray, values: np.ndarray) -> float:
    """The smallest value of ``function`` along the path: the smallest sample, then up to four
    zooms of 128 points around the smallest one, down to 1e-7 of the path length."""
    j = int(np.nanargmin(values))
    best = float(values[j])
    lo, hi = u[max(j - 1, 0)], u[min(j + 1, len(u) - 1)]
    fractions = np.arange(129) / 128
    for _ in range(4):
        if line.s(hi) - line.s(lo) <= 1e-7 * line.length or hi <= lo:
            break
        probes = lo + (hi - lo) * fractions
        probes[-1] = hi
        v = function(probes)
        j = int(np.nanargmin(v))
        best = min(best, float(v[j]))
        lo, hi = probes[max(j - 1, 0)], probes[min(j + 1, len(probes) - 1)]
    return best


def _name_aspect(cert: Certificate, aspect_map, poses: np.ndarray, probes: np.ndarray, charts,
                 collisions: bool) -> None:
    aspects = aspect_map.aspects if collisions else aspect_map.plain_aspects
    ends = aspect_map.locate(poses[[0, -1]], collisions=collisions)
    cert.aspects_at_start, cert.aspects_at_end = (
        [aspects[k].id for k in np.flatnonzero(row)] for row in ends)
    if cert.chart_index is None:
        return
    mode, sign = charts[cert.chart_index]
    hits, sure = aspect_map.locate(probes, collisions=collisions, proven=True)
    # the path lies in one aspect: one probe proven in an aspect names it; else the most hits
    votes = hits.sum(axis=0) + len(probes) * (hits & sure).any(axis=0)
    for k in np.argsort(-votes, kind="stable"):
        aspect = aspects[k]
        if votes[k] and aspect.working_mode == mode and aspect.det_sign == sign:
            cert.aspect = aspect.id
            return
