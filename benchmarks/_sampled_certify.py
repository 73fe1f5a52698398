"""The sample-based certify_path that moveplan.certify replaced, frozen as the baseline of
benchmarks/certify.py (not part of the library; no proofs: it follows the path through
samples and a curvature bound measured on them). Delete it when the comparison is no longer
wanted.

Its original docstring follows.

Certify whether a manipulator can follow a Cartesian path continuously.

A path is feasible exactly when one chart R_{s,sigma} (working mode s, sign sigma of det A, no
collision) holds all of it; then q(t) = q_s(X(t)). :func:`certify_path` decides this for every
chart at once by following the path itself, not only its vertices.

What is guaranteed
------------------
Along the path, parametrised by arc length, each chart is watched through continuous functions
that must stay positive: the reachability margin of every leg, min_j s_j B_jj (serial
singularity), sigma det A (parallel singularity) and the clearance of every checked body pair and
body-obstacle pair (collision). The path is first sampled with steps no longer than
``max_step``, plus every vertex where it turns by more than ``turn``; an interval [a, b] is
accepted for a function g when

    min(g(a), g(b)) > safety * M2 * (b - a)^2 / 8,

where M2 is the largest second divided difference of g measured on the samples around the
interval. For any g whose second derivative on [a, b] stays below ``safety * M2``, this proves
g > 0 on [a, b] (g lies above its chord minus M2 h^2 / 8). Intervals that fail are bisected
until they pass or are shorter than ``tolerance`` (relative to the path length); such an
unresolved interval on which g falls below ``tolerance`` times its scale along the path is a
contact (a tangential touch) and is reported as a violation. The first violation of a chart is
then located by bisection to the same tolerance. Touching counts as colliding (bodies are closed
sets); crossing a singularity or merely touching it both end the chart.

Vertices where a smooth, densely sampled path turns by less than ``turn`` are not evaluated one
by one: the kink they put in g (a jump of its slope) shows in the second differences of the
samples around it, and with ``safety`` >= 2 the bound above still covers the dip it can cause.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from moveplan.errors import InputError
from moveplan.geometry.collision import CollisionChecker
from moveplan.robots.base import ParallelManipulator, as_batch, format_mode

__all__ = ["Certificate", "ChartVerdict", "REASONS", "Violation", "certify_path"]

_SPLIT = 32  # brackets are split in this many parts per round when locating an event
#: the reasons a Violation can give, in the order they are checked
REASONS = ("unreachable", "serial_singularity", "parallel_singularity", "collision")


@dataclass(frozen=True)
class Violation:
    """The first place a path leaves a chart.

    ``t`` is the normalised arc length in [0, 1]; ``s`` the arc length; ``X`` the pose just past
    the event (within the certification tolerance).
    """

    t: float
    s: float
    X: np.ndarray
    reason: str
    detail: str
    bodies: tuple[tuple[str, str], ...] = ()

    def to_json(self) -> dict:
        return {"t": self.t, "s": self.s, "X": self.X.tolist(), "reason": self.reason,
                "detail": self.detail, "bodies": [list(b) for b in self.bodies]}


@dataclass(frozen=True)
class ChartVerdict:
    """Whether one chart holds the whole path, with its margins along the path."""

    working_mode: tuple[int, ...]
    det_sign: int
    feasible: bool
    violation: Violation | None
    min_det: float
    min_clearance: float

    def to_json(self) -> dict:
        return {"working_mode": list(self.working_mode), "det_sign": self.det_sign,
                "feasible": self.feasible,
                "violation": None if self.violation is None else self.violation.to_json(),
                "min_abs_det_A": self.min_det, "min_clearance": self.min_clearance}

    def describe(self) -> str:
        head = f"{format_mode(self.working_mode)} det{'+' if self.det_sign > 0 else '-'}"
        if self.feasible:
            return f"{head}: feasible (min |det A| {self.min_det:.4g}, " \
                   f"min clearance {self.min_clearance:.4g})"
        v = self.violation
        return f"{head}: {v.reason} at t={v.t:.4f} X={np.round(v.X, 4).tolist()} ({v.detail})"


@dataclass
class Certificate:
    """The verdict of :func:`certify_path`.

    Attributes
    ----------
    feasible:
        One chart holds the whole path.
    candidates:
        One verdict per chart.
    chart_index:
        Index in ``candidates`` of the chosen feasible chart (largest det A margin), or None.
    aspect:
        Id of the free aspect that holds the path, when an aspect map was given.
    t, X, q:
        Samples along the path: normalised arc length (M,), poses (M, n) and, for the chosen
        chart, the joint trajectory (M, n) (None when infeasible).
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

    @property
    def working_mode(self) -> tuple[int, ...] | None:
        return None if self.chart_index is None else self.candidates[self.chart_index].working_mode

    @property
    def det_sign(self) -> int | None:
        return None if self.chart_index is None else self.candidates[self.chart_index].det_sign

    def to_json(self, samples: bool = True) -> dict:
        chosen = None if self.chart_index is None else self.candidates[self.chart_index]
        doc = {"feasible": self.feasible, "aspect": self.aspect,
               "working_mode": None if chosen is None else list(chosen.working_mode),
               "det_sign": None if chosen is None else chosen.det_sign,
               "path_length": self.path_length,
               "margins": None if chosen is None else {"min_abs_det_A": chosen.min_det,
                                                       "min_clearance": chosen.min_clearance},
               "candidates": [c.to_json() for c in self.candidates],
               "aspects_at_start": self.aspects_at_start, "aspects_at_end": self.aspects_at_end}
        if samples and self.q is not None:
            doc["trajectory"] = {"t": self.t.tolist(), "X": self.X.tolist(),
                                 "q": self.q.tolist()}
        return doc


class _Evaluator:
    """Evaluates every chart's watched functions at a batch of poses."""

    def __init__(self, robot: ParallelManipulator, charts, collisions: bool = True) -> None:
        self.robot = robot
        self.charts = charts
        self.collisions = collisions
        self.checker = CollisionChecker(robot)
        self.pairs = self.checker.pairs if collisions else ()
        self.n_functions = 3 + len(self.pairs)

    def quick(self, X: np.ndarray) -> np.ndarray:
        """(C, M) bool: the pose is outside the chart (no distances computed)."""
        outside = np.ones((len(self.charts), len(X)), dtype=bool)
        for mode in {c[0] for c in self.charts}:  # one batch per working mode
            mode_array = np.asarray(mode)
            q, valid = self.robot.inverse(X, mode_array)
            rows = np.flatnonzero(valid)
            if not len(rows):
                continue
            A, B = self.robot.jacobians(X[rows], q[rows])
            det = np.linalg.det(A)  # the same determinant as the full evaluation
            ok = (B * mode_array).min(axis=1) > 0
            if self.collisions:
                ok &= self.checker.collision_free(X[rows], q[rows])
            for c, (chart_mode, sign) in enumerate(self.charts):
                if chart_mode == mode:
                    outside[c, rows] = ~(ok & (sign * det > 0))
        return outside

    def __call__(self, X: np.ndarray, alive: np.ndarray | None = None
                 ) -> tuple[np.ndarray, np.ndarray]:
        """Values (C, F, M) (NaN where undefined) and joints (C, M, n).

        ``alive`` (C, M) restricts the work to the entries that matter; others stay NaN.
        """
        robot, charts = self.robot, self.charts
        n_points = len(X)
        values = np.full((len(charts), self.n_functions, n_points), np.nan)
        joints = np.full((len(charts), n_points, robot.dof), np.nan)
        for mode in {c[0] for c in charts}:  # one batch per working mode
            members = [c for c, chart in enumerate(charts) if chart[0] == mode]
            needed = (np.ones(n_points, dtype=bool) if alive is None
                      else alive[members].any(axis=0))
            points = np.flatnonzero(needed)
            if not len(points):
                continue
            mode_array = np.asarray(mode)
            Xm = X[points]
            reach = _reach_margin(robot, Xm, mode_array)
            q, valid = robot.inverse(Xm, mode_array)
            reach = np.where(valid, reach, np.minimum(reach, 0.0))
            rows = np.flatnonzero(valid)
            serial = np.full(len(points), np.nan)
            det = np.full(len(points), np.nan)
            clearance = np.full((len(points), len(self.pairs)), np.nan)
            if len(rows):
                A, B = robot.jacobians(Xm[rows], q[rows])
                serial[rows] = (B * mode_array).min(axis=1)
                det[rows] = np.linalg.det(A)
                if self.collisions:
                    clearance[rows] = self.checker.check(Xm[rows], q[rows]).clearance
            for c in members:
                sign = charts[c][1]
                values[c, 0, points], values[c, 1, points] = reach, serial
                values[c, 2, points] = sign * det
                values[c, 3:, points] = clearance
                joints[c, points] = q
        return values, joints


def _violated(values: np.ndarray, collision_tol: float) -> np.ndarray:
    """(C, M) bool: the sample is outside the chart (NaN counts as outside)."""
    ok = (values[:, 0] > 0) & (values[:, 1] > 0) & (values[:, 2] > 0)
    if values.shape[1] > 3:
        ok &= np.all(values[:, 3:] > collision_tol, axis=1)
    return ~ok


def _curvature(t: np.ndarray, g: np.ndarray) -> np.ndarray:
    """|g''| estimates at every sample from second divided differences, (..., M)."""
    M = g.shape[-1]
    out = np.zeros_like(g)
    if M < 3:
        return out
    h0 = t[1:-1] - t[:-2]
    h1 = t[2:] - t[1:-1]
    with np.errstate(invalid="ignore", divide="ignore"):
        d2 = 2.0 * ((g[..., 2:] - g[..., 1:-1]) / h1 - (g[..., 1:-1] - g[..., :-2]) / h0) / (
            h0 + h1)
    d2 = np.abs(np.nan_to_num(d2, nan=0.0, posinf=0.0, neginf=0.0))
    out[..., 1:-1] = d2
    out[..., 0] = d2[..., 0]
    out[..., -1] = d2[..., -1]
    return out


def _initial_samples(path: np.ndarray, arc: np.ndarray, max_step: float,
                     turn: float) -> np.ndarray:
    """Arc lengths to evaluate first: an even grid of steps <= max_step, the ends, and every
    vertex where the path turns by more than ``turn`` radians (or repeats a point)."""
    if len(arc) == 1 or arc[-1] <= 0:
        return arc[:1].copy()
    count = max(int(np.ceil(arc[-1] / max_step)), 1)
    grid = np.linspace(0.0, arc[-1], count + 1)
    steps = np.diff(path, axis=0)
    lengths = np.linalg.norm(steps, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = steps / lengths[:, None]
    cosine = np.einsum("ij,ij->i", unit[:-1], unit[1:])
    corners = np.flatnonzero(~(cosine > np.cos(turn))) + 1  # NaN (repeated point) counts
    return np.unique(np.concatenate([grid, arc[corners]]))


def _polyline(path: np.ndarray):
    steps = np.linalg.norm(np.diff(path, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(steps)])

    def pose_at(s: np.ndarray) -> np.ndarray:
        s = np.clip(s, 0.0, arc[-1])
        k = np.clip(np.searchsorted(arc, s, side="right") - 1, 0, max(len(path) - 2, 0))
        if len(path) == 1:
            return np.repeat(path, len(s), axis=0)
        span = arc[k + 1] - arc[k]
        with np.errstate(invalid="ignore", divide="ignore"):
            w = np.where(span > 0, (s - arc[k]) / span, 0.0)
        return path[k] + w[:, None] * (path[k + 1] - path[k])

    return arc, pose_at


def certify_path(robot: ParallelManipulator, path, *, aspect_map=None, max_step: float | None
                 = None, tolerance: float = 1e-9, safety: float = 4.0,
                 charts=None, collisions: bool = True, turn: float = 0.05,
                 max_rounds: int = 60) -> Certificate:
    """Decide, for every chart, whether the whole polyline ``path`` stays in it.

    Parameters
    ----------
    robot:
        The manipulator.
    path:
        (N, n) array of poses, a polyline followed vertex to vertex (N >= 1).
    aspect_map:
        Optional :class:`moveplan.aspects.AspectMap`, to name the aspect that holds the path.
    max_step:
        Longest step between samples (default: 1/200 of the workspace box diagonal).
    tolerance:
        Relative tolerance on the location of events (fraction of the path length) and of
        contacts (fraction of each function's scale along the path).
    safety:
        Factor on the measured curvature bound (see the module docstring).
    charts:
        Restrict to these (working_mode, det_sign) pairs (default: every chart).
    turn:
        Vertices where the path turns by more than this angle (radians) are always sampled;
        the others (a densely sampled smooth curve) are followed through the curvature bound
        like any other point of the path.
    collisions:
        Watch collisions too (default). ``False`` certifies against singularities and
        reachability only, the classical aspects of a robot whose bodies never meet.

    Returns
    -------
    Certificate
    """
    poses, _ = as_batch(path, robot.dof, "path")
    if len(poses) == 0:
        raise InputError("the path is empty: give at least one pose")
    if charts is None:
        charts = [(tuple(int(m) for m in mode), sign)
                  for sign in (1, -1) for mode in robot.working_modes()]
    else:
        charts = [(tuple(int(m) for m in robot.check_working_mode(mode)), int(sign))
                  for mode, sign in charts]
        if any(sign not in (1, -1) for _, sign in charts):
            raise InputError("det_sign must be +1 or -1")
    if not (0 < tolerance < 1e-2) or not (safety >= 1):
        raise InputError("tolerance must lie in (0, 0.01) and safety be >= 1")
    bounds = robot.workspace_bounds
    if max_step is None:
        max_step = float(np.linalg.norm(bounds[:, 1] - bounds[:, 0])) / 200
    if not (max_step > 0 and np.isfinite(max_step)):
        raise InputError(f"max_step must be a positive length; got {max_step!r}")

    evaluate = _Evaluator(robot, charts, collisions)
    arc, pose_at = _polyline(poses)
    length = float(arc[-1])
    s = _initial_samples(poses, arc, max_step, turn)
    X = pose_at(s)
    # charts that do not hold the start are decided there: only the others are followed
    holds_start = ~evaluate.quick(X[:1])[:, 0]
    values, joints = evaluate(X, alive=np.repeat(holds_start[:, None], len(X), axis=1))
    collision_tol = evaluate.checker.tolerance
    s_tol = tolerance * max(length, robot.length_scale * 1e-6)
    scale = np.max(np.nan_to_num(np.abs(values), nan=0.0, posinf=0.0), axis=2, keepdims=True)
    scale = np.where(np.isfinite(scale) & (scale > 0), scale, 1.0)

    touch = np.full(len(charts), np.inf)  # arc length of an unresolved contact, per chart
    touch_function = np.zeros(len(charts), dtype=int)  # which watched function touches zero
    for _ in range(max_rounds):
        bad = _violated(values, collision_tol)
        first_bad = np.where(bad.any(axis=1), bad.argmax(axis=1), len(s))
        h = np.diff(s)
        if not len(h):
            break
        live = np.flatnonzero(first_bad > 1)  # charts with at least one interval to check
        unsure = np.zeros((len(charts), len(h)), dtype=bool)
        if live.size:
            v = values[live]
            curvature = _curvature(s, v)
            bound = safety * np.maximum(curvature[..., :-1], curvature[..., 1:]) * h**2 / 8
            low = np.minimum(v[..., :-1], v[..., 1:])
            unsure_f = ~(low > bound)  # (live, F, M-1)
            unsure_f &= (np.arange(len(h))[None] + 1 < first_bad[live, None])[:, None]
            unsure[live] = unsure_f.any(axis=1)
            short = h < s_tol
            near_zero = unsure_f & short[None, None] & (low / scale[live] < tolerance)
            contact = near_zero.any(axis=1)
            for k in np.flatnonzero(contact.any(axis=1)):
                c, interval = live[k], int(np.argmax(contact[k]))
                if s[interval] < touch[c]:
                    touch[c] = s[interval]
                    touch_function[c] = int(np.argmax(near_zero[k, :, interval]))
            unsure &= ~short[None]
        refine = unsure.any(axis=0)
        if not refine.any():
            break
        new_s = 0.5 * (s[:-1] + s[1:])[refine]
        new_values, new_joints = evaluate(pose_at(new_s),
                                          alive=new_s[None] < s[np.minimum(first_bad, len(s) - 1)
                                                                ][:, None] + s_tol)
        s_all = np.concatenate([s, new_s])
        order = np.argsort(s_all, kind="stable")
        s = s_all[order]
        values = np.concatenate([values, new_values], axis=2)[..., order]
        joints = np.concatenate([joints, new_joints], axis=1)[:, order]

    bad = _violated(values, collision_tol)
    first = np.where(bad.any(axis=1), bad.argmax(axis=1), len(s))
    has_touch = np.isfinite(touch) & ((first == len(s)) | (touch < s[np.minimum(first,
                                                                                  len(s) - 1)]))
    lo = np.where(first > 0, s[np.maximum(first - 1, 0)], -np.inf)
    hi = s[np.minimum(first, len(s) - 1)]
    bisect = np.flatnonzero((first < len(s)) & ~has_touch & (first > 0))
    fractions = np.linspace(0, 1, _SPLIT + 1)[1:-1]
    while bisect.size and np.max(hi[bisect] - lo[bisect]) > s_tol:
        # split every bracket in _SPLIT parts at once: few rounds of one batch each
        probes = lo[bisect, None] + fractions[None] * (hi[bisect] - lo[bisect])[:, None]
        probe_values, _ = evaluate(pose_at(probes.ravel()))
        outside = _violated(probe_values, collision_tol)[bisect].reshape(
            len(bisect), len(bisect), -1)[np.arange(len(bisect)), np.arange(len(bisect))]
        first_out = np.where(outside.any(axis=1), outside.argmax(axis=1), len(fractions))
        new_hi = np.where(first_out < len(fractions),
                          probes[np.arange(len(bisect)), np.minimum(first_out,
                                                                   len(fractions) - 1)],
                          hi[bisect])
        new_lo = np.where(first_out > 0, probes[np.arange(len(bisect)),
                                                np.maximum(first_out - 1, 0)], lo[bisect])
        hi[bisect], lo[bisect] = new_hi, new_lo
    event_s = np.where(has_touch, np.where(np.isfinite(touch), touch, 0.0), hi)
    events = np.flatnonzero((first < len(s)) | has_touch)
    described = _describe(evaluate, events, event_s[events], pose_at, length, collision_tol,
                          np.where(has_touch, touch_function, -1)[events])
    verdicts = []
    for c, (mode, sign) in enumerate(charts):
        event = described.get(c)
        ok_rows = ~bad[c]
        det_values = values[c, 2][ok_rows]
        clearance = values[c, 3:][:, ok_rows]
        verdicts.append(ChartVerdict(
            working_mode=mode, det_sign=sign, feasible=event is None, violation=event,
            min_det=float(det_values.min()) if det_values.size else float("nan"),
            min_clearance=float(clearance.min()) if clearance.size else float("inf")))

    feasible = [c for c, v in enumerate(verdicts) if v.feasible]
    chosen = max(feasible, key=lambda c: verdicts[c].min_det / scale[c, 2, 0]) if feasible else None
    t = s / length if length > 0 else np.zeros_like(s)
    cert = Certificate(feasible=chosen is not None, candidates=verdicts, chart_index=chosen,
                       aspect=None, t=t, X=pose_at(s),
                       q=None if chosen is None else joints[chosen], path_length=length)
    if aspect_map is not None:
        _name_aspect(cert, aspect_map, poses, charts, collisions=collisions)
    return cert


def _describe(evaluate, charts: np.ndarray, s_event: np.ndarray, pose_at, length: float,
              collision_tol: float, contact: np.ndarray) -> dict[int, Violation]:
    """Name the reason of each chart's first violation, at arc lengths ``s_event``.

    ``contact`` holds, per event, the index of the watched function that touches zero without
    a sign change (-1: a real crossing, decided from the values past the event)."""
    if not len(charts):
        return {}
    X = pose_at(s_event)
    values, _ = evaluate(X)
    pairs = evaluate.pairs
    out = {}
    for k, c in enumerate(charts):  # a loop over at most 2^n charts
        v = values[c, :, k]
        t = float(s_event[k] / length) if length > 0 else 0.0
        at_start = s_event[k] <= 0
        clear = v[3:]
        touching = int(contact[k])
        if touching == 0 or (touching < 0 and not v[0] > 0):
            reason = "unreachable"
            detail = "a leg cannot reach the pose in this working mode, or a joint limit is hit"
        elif touching == 1 or (touching < 0 and not v[1] > 0):
            reason, detail = "serial_singularity", "a diagonal term of B vanishes"
        elif touching == 2 or (touching < 0 and not v[2] > 0):
            reason = "parallel_singularity"
            detail = ("det A has the other sign at the start" if at_start and v[2] < 0
                      else "det A vanishes")
        else:
            hit = [pairs[i] for i in range(len(pairs)) if not clear[i] > collision_tol]
            if touching >= 3:
                hit = sorted(set(hit) | {pairs[touching - 3]})
            names = "; ".join(f"{a} / {b}" for a, b in hit)
            out[int(c)] = Violation(t, float(s_event[k]), X[k], "collision", names, tuple(hit))
            continue
        if touching >= 0:
            detail += " (the path touches it)"
        if at_start:
            detail = "the path starts outside this chart: " + detail
        out[int(c)] = Violation(t, float(s_event[k]), X[k], reason, detail)
    return out


def _name_aspect(cert: Certificate, aspect_map, poses: np.ndarray, charts,
                 collisions: bool) -> None:
    aspects = aspect_map.aspects if collisions else aspect_map.plain_aspects
    ends = aspect_map.locate(poses[[0, -1]], collisions=collisions)
    cert.aspects_at_start, cert.aspects_at_end = (
        [aspects[k].id for k in np.flatnonzero(row)] for row in ends)
    if cert.chart_index is None:
        return
    mode, sign = charts[cert.chart_index]
    hits = aspect_map.locate(cert.X, collisions=collisions)
    votes = hits.sum(axis=0)
    for k in np.argsort(-votes):
        aspect = aspects[k]
        if votes[k] and aspect.working_mode == mode and aspect.det_sign == sign:
            cert.aspect = aspect.id
            return


def _reach_margin(robot, X: np.ndarray, mode) -> np.ndarray:
    """The least reach function of the chart terms at X (N,): > 0 where the mode reaches X,
    continuous (the robots' reach_margin, which this baseline used, is gone)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        terms = robot.chart_terms(tuple(X[:, k] for k in range(X.shape[1])), mode)
        return np.min(np.stack([np.broadcast_to(t, (len(X),)) for t in terms.reach]), axis=0)
