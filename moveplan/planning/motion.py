"""Plan motions inside one free aspect with OMPL, or prove that none exists.

A continuous motion stays in one chart (working mode, sign of det A, no collision), so
:func:`plan` first rules charts out, each with a proof: a given pose is proven outside the chart
(its cell is proven outside, or the pose itself, as a zero-width box, is), or two given poses
lie in different outer components of the chart (no region of the chart joins them, as the
certified map proves). When every chart is ruled out the answer is ``infeasible`` (or
``invalid_start`` / ``invalid_goal`` / ``invalid_via`` when that pose is proven outside every
chart), with ``proof: true`` and the reason for each chart, and no planner runs. Otherwise it
plans with OMPL in the constrained (X, q) space of the remaining charts, accepting the map's
proven-inside cells and evaluating every other pose exactly, drawing valid states from the
aspect's leaves (most of them along the map's route between the poses; the default planner, PRM,
builds its roadmap from them), copies the path out of OMPL and certifies it with
:func:`moveplan.certify.certify_path`: a path that fails certification is never returned as
solved. When no path is found the status is ``timeout`` if the poses are proven to lie in one
aspect (a motion exists; the planner ran out of time) and ``not_found`` otherwise (nothing is
proven either way).
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field

import numpy as np

from moveplan.core.angles import turn_shift, unwrap_near, unwrap_path
from moveplan.core.arith import NEGATIVE
from moveplan.core.checks import check_flag, check_whole
from moveplan.core.fmt import number, vector
from moveplan.errors import InputError, PlanningError
from moveplan.planning.problem import (
    PlanningProblem,
    check_sampler,
    check_time,
    planner_class,
    seed_ompl,
)
from moveplan.planning.space import SPACES
from moveplan.planning.validity import AspectValidity
from moveplan.robots.base import ParallelManipulator

__all__ = ["DEFAULT_PLANNER", "STATUSES", "PlanResult", "PlanSettings", "plan"]

STATUSES = ("solved", "infeasible", "timeout", "not_found", "invalid_start", "invalid_goal",
            "invalid_via")
#: PRM draws its milestones from the valid-state sampler, so it plans with the aspect sampler
#: (RRTConnect and most other planners draw from OMPL's uniform state sampler, which the
#: Python bindings cannot replace)
DEFAULT_PLANNER = "PRM"


@dataclass(frozen=True)
class PlanSettings:
    """How :func:`plan` plans, its arguments checked: the planner (a name in
    ``ompl.geometric``), the state ``space``, the ``time`` limit per run (seconds), the planner
    runs per aspect (``attempts``), whether paths are shortcut (``simplify``), whether the
    aspects are the free ones (``collisions``) and the valid-state ``sampler``."""

    planner: str
    space: str
    time: float
    attempts: int
    simplify: bool
    collisions: bool
    sampler: str


@dataclass
class PlanResult:
    """The answer of :func:`plan`.

    ``status`` is one of solved, infeasible, timeout, not_found, invalid_start, invalid_goal,
    invalid_via (``via_index``: which of the via poses, 0-based, is proven outside every chart;
    None otherwise). ``proof`` says whether the status is proven: a solved path certified
    feasible, or no motion at all (infeasible, invalid_*), with the reason every chart is ruled
    out in ``exclusions``. ``X`` and ``q`` are the path as (M, n) arrays (empty unless solved);
    ``point_aspects`` names, for every given point, the aspects that hold it (a list of
    ``{point, X, aspects}``; the proof of the path itself is ``verification``);
    ``collisions`` is False when the plan ignored collisions (its aspects are then not free
    ones); ``aspect_map`` is the map plan() located the points and planned in (not part of the
    JSON).
    """

    status: str
    reason: str
    aspect: int | None = None
    working_mode: tuple[int, ...] | None = None
    det_sign: int | None = None
    X: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    q: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    planner: str = ""
    space: str = ""
    sampler: str = ""
    time_s: float = 0.0
    planner_time_s: float = 0.0
    point_aspects: list[dict] = field(default_factory=list)
    verification: dict | None = None
    seed: int | None = None
    reproducible: bool = False
    route_waypoints: int = 0
    proof: bool = False
    exclusions: list[dict] = field(default_factory=list)
    collisions: bool = True
    via_index: int | None = None
    aspect_map: object = field(default=None, repr=False, compare=False)

    @property
    def solved(self) -> bool:
        return self.status == "solved"

    def path_length(self) -> float:
        if len(self.X) < 2:
            return 0.0
        return float(np.linalg.norm(np.diff(self.X, axis=0), axis=1).sum())

    def summary(self) -> str:
        """The answer in words: status and reason, the aspects of every given point and, when
        solved, the path's size, length and timings."""
        lines = [f"{self.status}: {self.reason}"]
        kind = "free aspects" if self.collisions else "aspects (collisions ignored)"
        for entry in self.point_aspects:
            ids = ", ".join(f"A{i}" for i in entry["aspects"]) or "none"
            lines.append(f"  {entry['point']:<8} X = {vector(entry['X'])}  {kind}: {ids}")
        if self.solved:
            lines.append(f"  {len(self.X)} states, length {number(self.path_length())}, planner "
                         f"{self.planner} ({self.space}), {number(1000 * self.planner_time_s, 3)}"
                         f" ms planning, {number(1000 * self.time_s, 3)} ms total")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.summary()

    def to_json(self) -> dict:
        return {"status": self.status, "reason": self.reason, "aspect": self.aspect,
                "working_mode": None if self.working_mode is None else list(self.working_mode),
                "det_sign": self.det_sign,
                "path": [{"X": x.tolist(), "q": q.tolist()} for x, q in zip(self.X, self.q)],
                "path_length": self.path_length(), "planner": self.planner,
                "space": self.space, "sampler": self.sampler, "time_s": self.time_s,
                "planner_time_s": self.planner_time_s, "point_aspects": self.point_aspects,
                "verification": self.verification, "seed": self.seed,
                "route_waypoints": self.route_waypoints,
                "reproducible": self.reproducible, "proof": self.proof,
                "collisions": self.collisions, "exclusions": self.exclusions,
                "via_index": self.via_index}


def _pose(robot: ParallelManipulator, value, what: str) -> np.ndarray:
    poses, single = robot.check_poses(value, what)
    if not single:  # an (N, n) batch is not one pose: never keep just its first row
        raise InputError(f"{what} must be one pose of {robot.dof} numbers; got shape "
                         f"{np.shape(value)}")
    return poses[0]


def _via_list(via) -> list:
    """The via poses as a list (None: none); InputError when ``via`` is not a sequence."""
    if via is None:
        return []
    if isinstance(via, (str, bytes, dict)) or not hasattr(via, "__iter__"):
        raise InputError(f"via must be a sequence of poses; got {type(via).__name__}")
    return list(via)


def _points(robot: ParallelManipulator, start, goal, via) -> np.ndarray:
    rows = [_pose(robot, start, "start")]
    rows += [_pose(robot, v, f"via point {i + 1}") for i, v in enumerate(via)]
    rows.append(_pose(robot, goal, "goal"))
    return np.stack(rows)


def plan(robot: ParallelManipulator | str | dict, start, goal, via=(), aspect_map=None,
         planner: str = DEFAULT_PLANNER, space: str = "projected", time: float = 2.0,
         seed: int | None = None, attempts: int = 3, simplify: bool = True,
         collisions: bool = True, sampler: str = "aspect", progress: bool = False) -> PlanResult:
    """Plan a motion from pose ``start`` to pose ``goal`` (through ``via`` poses, in order).

    Parameters
    ----------
    robot:
        The manipulator, or anything :func:`moveplan.robots.load_robot` takes (a preset name
        such as ``"fivebar"``, a robot-file path, a robot-file dict), or an
        :class:`~moveplan.aspects.AspectMap`, whose robot is used (then ``aspect_map`` is not
        given); None with ``aspect_map`` given: the map's robot.
    start, goal, via:
        Cartesian poses, (n,) each.
    aspect_map:
        A precomputed :class:`~moveplan.aspects.AspectMap` of ``robot``, or the path of its map
        file (``aspects.npz``) (default: computed here, W only); a map of another robot is
        refused (InputError).
    planner:
        Any planner of ``ompl.geometric`` by name.
    space:
        ``projected`` (default), ``atlas`` or ``tangent``.
    time:
        Planner time limit per attempt and leg, seconds.
    seed:
        Seed for OMPL's RNG, 1 to 2^32 - 1, applied at the start of this call: the same seed
        gives the same path, also twice in one process. None continues the RNG's stream and
        the result says ``reproducible=False``.
    attempts:
        Planner runs per candidate aspect before giving up on it.
    collisions:
        Plan in the free aspects (default). ``False`` plans in the plain aspects, free of
        singularities only, for robots whose bodies are known not to meet.
    sampler:
        ``"aspect"`` (default): valid states drawn from the aspect's leaves proven inside,
        three quarters of them from the leaves along the map's route between the two poses
        (:mod:`moveplan.planning.sampler`), and KPIECE's grid over X; used by the planners
        that draw valid states (PRM, PRMstar, BKPIECE1) and project states (KPIECE1,
        BKPIECE1, LBKPIECE1). ``"uniform"``: OMPL's own sampler and projection.
    progress:
        Show the progress of building the aspect map, when none is given, on stderr (in a
        terminal only).

    Returns
    -------
    PlanResult

    Raises
    ------
    RobotDefinitionError
        ``robot`` is not a robot, nor anything :func:`~moveplan.robots.load_robot` takes.
    InputError, PlanningError
        An argument of the wrong type or out of range (each says what it takes); an unknown
        planner, space or sampler.
    FileFormatError
        ``aspect_map`` names a file that is not an aspect map.

    Examples
    --------
    A certified motion inside a free aspect of the five-bar, and an answer without any planner
    run when no free aspect holds both ends:

    >>> from moveplan.aspects import free_aspects
    >>> from moveplan.planning import plan
    >>> from moveplan.robots import load_robot
    >>> robot = load_robot("fivebar")
    >>> amap = free_aspects(robot, depth=7, joint_space=False)
    >>> result = plan(robot, (4, 6), (10, 4), aspect_map=amap, seed=1)
    >>> result.status, result.verification["certified"]
    ('solved', True)
    >>> plan(robot, (4, 6), (4, -6), aspect_map=amap).status
    'infeasible'
    """
    from moveplan.aspects.compute import aspect_map_of, robot_and_map

    started = _time.perf_counter()
    robot, aspect_map = robot_and_map(robot, aspect_map)
    if not isinstance(space, str) or space not in SPACES:
        raise PlanningError(f"unknown state space {space!r}; allowed: {', '.join(SPACES)}")
    time = check_time(time)
    attempts = check_whole(attempts, "attempts", 1)
    simplify, collisions, progress = (check_flag(value, name) for value, name in (
        (simplify, "simplify"), (collisions, "collisions"), (progress, "progress")))
    points = _points(robot, start, goal, _via_list(via))
    reproducible = seed_ompl(seed)
    planner_class(planner)  # fail on a bad name before any map is computed
    check_sampler(sampler)
    from moveplan.aspects.compute import MAX_MAP_DOF

    if aspect_map is None and robot.dof > MAX_MAP_DOF:  # no global map: the start's chart
        from moveplan.planning.chart import plan_without_map

        fields = {"planner": planner, "space": space, "seed": seed,
                  "reproducible": reproducible, "collisions": bool(collisions)}
        names = ["start"] + [f"via {i + 1}" for i in range(len(points) - 2)] + ["goal"]
        return plan_without_map(robot, points, names, planner, space, time, attempts,
                                simplify, collisions, fields, started)
    settings = PlanSettings(planner=planner, space=space, time=time, attempts=int(attempts),
                            simplify=bool(simplify), collisions=bool(collisions),
                            sampler=sampler)
    if aspect_map is None:
        from moveplan.aspects import free_aspects

        aspect_map = free_aspects(robot, joint_space=False, progress=progress)
    else:
        aspect_map = aspect_map_of(aspect_map, robot)
    aspects = aspect_map.aspects if collisions else aspect_map.plain_aspects
    names = ["start"] + [f"via {i + 1}" for i in range(len(points) - 2)] + ["goal"]
    hits, sure = aspect_map.locate(points, collisions=collisions, proven=True)
    point_aspects = [{"point": name, "X": p.tolist(),
                      "aspects": [aspects[k].id for k in np.flatnonzero(row)]}
                     for name, p, row in zip(names, points, hits)]
    status = aspect_map.chart_status(points, collisions=collisions)
    excluded, reasons = _exclusions(aspect_map, points, names, status, collisions)

    def answer(status: str, reason: str, **outcome) -> PlanResult:
        return PlanResult(status=status, reason=reason, planner=planner, space=space,
                          sampler=sampler, seed=seed, reproducible=reproducible,
                          collisions=bool(collisions), aspect_map=aspect_map,
                          point_aspects=point_aspects, exclusions=reasons,
                          time_s=_time.perf_counter() - started, **outcome)

    order = [(0, "invalid_start"), (len(points) - 1, "invalid_goal")]
    order += [(index, "invalid_via") for index in range(1, len(points) - 1)]
    for index, outcome in order:  # (the ends first, as before via points had a status)
        if np.all(status[index] == NEGATIVE):
            where, via_index = names[index], None
            if outcome == "invalid_via":
                via_index = index - 1
                where += f" (via[{index - 1}])"
            return answer(outcome, f"the {where} pose is proven outside every chart: it is "
                          "unreachable, singular" + (" or in collision" if collisions else "")
                          + " in every working mode", proof=True, via_index=via_index)
    if excluded.all():
        return answer("infeasible", "no chart can hold every point (proven for each chart, see "
                      "exclusions), so no continuous motion exists without crossing a "
                      "singularity" + (" or a collision" if collisions else ""), proof=True)
    # candidate aspects: those of the charts still open that hold the start, the largest first
    # (on a certified map with exact counts, the one aspect of the chart that holds them all)
    open_charts = np.flatnonzero(~excluded)
    candidates = [k for k in np.argsort([-a.w_measure for a in aspects])
                  if aspects[k].chart in open_charts and hits[0, k]]
    proven_common = [k for k in candidates if np.all(hits[:, k] & sure[:, k])]
    last_reason = "the planner found no path in the time allowed"
    planner_time, route_waypoints = 0.0, 0
    for k in candidates:
        aspect = aspects[k]
        attempt = _plan_in_aspect(robot, aspect_map, aspect, points, settings)
        planner_time += attempt.planner_time_s
        route_waypoints = attempt.route_waypoints or route_waypoints
        if attempt.failure is not None:
            last_reason = attempt.failure
            continue
        return answer("solved", "planned and certified inside "
                      f"{_aspect_words(aspect.id, collisions)}",
                      proof=bool(attempt.verification.get("proof", True)), aspect=aspect.id,
                      working_mode=aspect.working_mode, det_sign=aspect.det_sign,
                      X=attempt.X, q=attempt.q, verification=attempt.verification,
                      planner_time_s=planner_time, route_waypoints=route_waypoints)
    if proven_common:
        where = _aspect_words(aspects[proven_common[0]].id, collisions)
        return answer("timeout", f"{last_reason}; the points are proven to lie in {where}, so a "
                      "motion exists", planner_time_s=planner_time,
                      route_waypoints=route_waypoints)
    open_labels = ", ".join(aspect_map.charts[c].label() for c in open_charts)
    return answer("not_found", f"no path found, and none is ruled out: chart(s) {open_labels} "
                  "may still hold every point (nothing proven either way)",
                  planner_time_s=planner_time, route_waypoints=route_waypoints)


def _aspect_words(aspect_id: int, collisions: bool) -> str:
    """``free aspect A1``, or ``aspect A19 (collisions ignored)``: an aspect of the charts
    without the collision condition is not free."""
    if collisions:
        return f"free aspect A{aspect_id}"
    return f"aspect A{aspect_id} (collisions ignored)"


def _exclusions(aspect_map, points, names, status, collisions) -> tuple[np.ndarray, list[dict]]:
    """Which charts are proven unable to hold every point, and why (one record per chart)."""
    charts = aspect_map.charts
    excluded = np.zeros(len(charts), dtype=bool)
    reasons = []
    for c, chart in enumerate(charts):
        record = {"chart": chart.label(), "working_mode": list(chart.working_mode),
                  "det_sign": chart.det_sign, "excluded": False, "reason": None}
        out = np.flatnonzero(status[:, c] == NEGATIVE)
        if out.size:
            record.update(excluded=True,
                          reason=f"the {names[out[0]]} pose {points[out[0]].tolist()} is proven "
                                 "outside this chart")
        elif aspect_map.w_tree.certified:
            # -1: proven out of the chart; -2: not determined (a wrapped pose near a face)
            outer = aspect_map.outer_component(points, c, collisions=collisions)
            known = np.flatnonzero(outer >= 0)
            if (outer == -1).any():
                a = int(np.flatnonzero(outer == -1)[0])
                record.update(excluded=True,
                              reason=f"the {names[a]} pose {points[a].tolist()} is proven "
                                     "outside this chart (the cells that hold it)")
            elif np.unique(outer[known]).size > 1:
                a, b = int(known[0]), int(known[outer[known] != outer[known[0]]][0])
                record.update(excluded=True,
                              reason=f"the {names[a]} and {names[b]} poses lie in different "
                                     "outer components of this chart (proven disconnected)")
        excluded[c] = record["excluded"]
        reasons.append(record)
    return excluded, reasons


@dataclass(frozen=True)
class _Attempt:
    """What planning inside one aspect gave: the certified path (X, q) and its verification,
    or the ``failure`` reason; the planner time it spent and the route waypoints its last
    routed leg used (0: none)."""

    failure: str | None
    planner_time_s: float
    route_waypoints: int = 0
    X: np.ndarray | None = None
    q: np.ndarray | None = None
    verification: dict | None = None


@dataclass(frozen=True)
class _Leg:
    """One certified leg (M, 2n) and its certificate, or both None; the planner time it spent
    and the route waypoints it used (0: it did not follow the route)."""

    path: np.ndarray | None
    certificate: object
    planner_time_s: float
    route_waypoints: int = 0


def _plan_in_aspect(robot, aspect_map, aspect, points, settings: PlanSettings) -> _Attempt:
    """Plan every leg inside one aspect and certify the whole path."""
    from moveplan.certify import certify_path

    chart = aspect_map.charts[aspect.chart]
    validity = AspectValidity(aspect_map, aspect)
    periodic = np.asarray(robot.joint_periodic, dtype=bool)
    legs_X, legs_q = [], []
    planner_time, route_waypoints = 0.0, 0
    end = None  # (X, q) where the previous leg ended: legs join exactly, angles continuous
    for leg in range(len(points) - 1):
        a = points[leg] if end is None else end[0]
        qa, ok_a = robot.inverse(a[None], chart.working_mode)
        qb, ok_b = robot.inverse(points[leg + 1][None], chart.working_mode)
        if not (ok_a[0] and ok_b[0]):
            return _Attempt("a point is not reachable in the aspect's working mode",
                            planner_time, route_waypoints)
        qa = qa[0] if end is None else unwrap_near(qa[0], end[1], periodic)
        found = _leg(robot, aspect_map, aspect, chart, validity, a, qa, points[leg + 1], qb[0],
                     settings)
        planner_time += found.planner_time_s
        route_waypoints = found.route_waypoints or route_waypoints
        path, cert = found.path, found.certificate
        if path is None:
            return _Attempt(f"no certified path found in aspect A{aspect.id} within "
                            f"{settings.attempts} attempts", planner_time, route_waypoints)
        legs_X.append(path[:, : robot.dof] if leg == 0 else path[1:, : robot.dof])
        legs_q.append(path[:, robot.dof :] if leg == 0 else path[1:, robot.dof :])
        end = (path[-1, : robot.dof], path[-1, robot.dof :])
    X = np.concatenate(legs_X)
    q = np.concatenate(legs_q)
    if len(legs_X) > 1:  # one leg: its certificate is the path's
        cert = certify_path(robot, X, charts=[(chart.working_mode, chart.det_sign)],
                            collisions=aspect.free)
    if not cert.feasible:
        return _Attempt("the assembled path failed certification", planner_time,
                        route_waypoints)
    residual = float(np.abs(robot.constraint(X, q)).max())
    verdict = cert.candidates[0]
    verification = {"certified": True, "proof": bool(getattr(cert, "proof", True)),
                    "max_abs_F": residual,
                    "min_abs_det_A": verdict.min_det,
                    "min_clearance": verdict.min_clearance,
                    "exact_state_checks": validity.exact_calls,
                    "state_checks": validity.calls}
    return _Attempt(None, planner_time, route_waypoints, X=X, q=q, verification=verification)


def _leg(robot, aspect_map, aspect, chart, validity, a, qa, b, qb, settings: PlanSettings
         ) -> _Leg:
    """A certified leg from (a, qa) to b: OMPL directly, then, if that fails, OMPL along the
    coarse route the aspect map gives (short legs between route waypoints)."""
    from moveplan.certify import certify_path
    from moveplan.planning.route import aspect_corridor

    periodic = np.asarray(robot.joint_periodic, dtype=bool)

    def certified(path):
        cert = certify_path(robot, path[:, : robot.dof], collisions=aspect.free,
                            charts=[(chart.working_mode, chart.det_sign)])
        if not cert.feasible:
            validity.exact_everywhere = True  # the map misjudged a leaf: stop trusting it
            return None
        return cert

    # The route through the map says how the motion winds around periodic coordinates, so
    # the goal is given in the representative (b + 2 pi k) that the motion actually reaches.
    corridor = aspect_corridor(aspect_map, aspect, a, b)
    route = None if corridor is None else corridor.points
    lane = None if corridor is None else corridor.leaves
    goal_X, goal_q = b, unwrap_near(qb, qa, periodic)
    if route is not None:
        along, ok = robot.inverse(route, chart.working_mode)
        if ok.all():
            along[:, periodic] = np.unwrap(along[:, periodic], axis=0)
            along = unwrap_near(along, qa, periodic)
            along += turn_shift(along[0], qa, periodic)
            goal_X, goal_q = route[-1], along[-1]
    planner_time = 0.0
    for _ in range(settings.attempts):
        path, elapsed = _solve_leg(robot, chart, validity, a, qa, goal_X, goal_q, settings,
                                   lane)
        planner_time += elapsed
        cert = None if path is None else certified(path)
        if cert is not None:
            return _Leg(path, cert, planner_time)
        if path is None:
            break  # out of time: the route will help more than another identical run
    if route is None:
        return _Leg(None, None, planner_time)
    waypoints = route[np.unique(np.linspace(0, len(route) - 1, min(len(route), 16))
                                .round().astype(int))]
    pieces = [np.concatenate([a, qa])[None]]
    for target in waypoints[1:]:
        here = pieces[-1][-1]
        q_target, ok = robot.inverse(target[None], chart.working_mode)
        if not ok[0]:
            return _Leg(None, None, planner_time)
        piece, elapsed = _solve_leg(robot, chart, validity, here[: robot.dof],
                                    here[robot.dof :], target,
                                    unwrap_near(q_target[0], here[robot.dof :], periodic),
                                    settings)
        planner_time += elapsed
        if piece is None:
            return _Leg(None, None, planner_time)
        pieces.append(piece[1:])
    path = np.concatenate(pieces)
    cert = certified(path)
    return _Leg(None if cert is None else path, cert, planner_time, len(waypoints))


def _solve_leg(robot, chart, validity, a, qa, b, qb, settings: PlanSettings, corridor=None):
    """One planner run between configurations (a, qa) and (b, qb); returns ((M, 2n), secs)."""
    problem = PlanningProblem(robot, chart.working_mode, validity, np.concatenate([a, qa]),
                              np.concatenate([b, qb]), space=settings.space,
                              planner=settings.planner, sampler=settings.sampler,
                              corridor=corridor)
    n = robot.dof
    exact, elapsed = problem.solve(settings.time)
    if not exact:
        return None, elapsed
    waypoints = problem.path_array()[:, :n]
    if settings.simplify:
        # shortcut in X with whole-segment batch checks: OMPL's own simplifier interpolates
        # through full constrained geodesics, thousands of projections per call
        waypoints = _shortcut(waypoints, validity)
    dense = _densify(waypoints, 0.01 * robot.length_scale)
    # closed-form joints for every vertex, continuous on periodic joints
    q, ok = robot.inverse(dense, chart.working_mode)
    if not ok.all():
        return None, elapsed
    return np.hstack([dense, unwrap_path(q, qa, robot.joint_periodic)]), elapsed


def _shortcut(waypoints: np.ndarray, validity) -> np.ndarray:
    """Greedy shortcutting: from each kept waypoint, jump to the farthest one in straight sight."""
    keep, i, last = [0], 0, len(waypoints) - 1
    while i < last:
        j = last
        while j > i + 1 and not validity.segment(waypoints[i], waypoints[j]):
            j -= 1
        keep.append(j)
        i = j
    return waypoints[keep]


def _densify(waypoints: np.ndarray, step: float) -> np.ndarray:
    """The polyline through ``waypoints`` with vertices at most ``step`` apart, (M, n)."""
    if len(waypoints) < 2:
        return waypoints.copy()
    lengths = np.linalg.norm(np.diff(waypoints, axis=0), axis=1)
    counts = np.maximum(np.ceil(lengths / step).astype(np.int64), 1)
    segment = np.repeat(np.arange(len(lengths)), counts)
    fraction = (np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)) / \
        counts[segment]
    points = waypoints[segment] + fraction[:, None] * (waypoints[segment + 1] - waypoints[segment])
    return np.vstack([points, waypoints[-1:]])
