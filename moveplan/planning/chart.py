"""Plan without an aspect map, in the chart of the start: how :func:`moveplan.planning.plan`
answers above three degrees of freedom, where no global map is built.

Every given pose is checked in every chart as a zero-width box (the exact check, proven):
a pose proven outside every chart is ``invalid_start`` / ``invalid_goal`` / ``invalid_via``; a
chart that misses one given pose is ruled out (start and goal with det A of opposite signs rule
out every chart: ``infeasible``). No map proves two poses apart inside a chart, so otherwise the
answer is ``solved`` (a path certified by :func:`moveplan.certify.certify_path` in the chart) or
``not_found``, never ``timeout``. OMPL plans in the constrained (X, q) space of the chart (12-D
ambient at six DOF), each state valid when the chart's watched functions are > 0 at its pose
in floating point (:class:`~moveplan.planning.validity.ExactValidity`), with OMPL's uniform
sampler (the aspect sampler draws from a map's leaves). The straight polyline through the given
poses is certified first: when it holds, it is the answer and no planner runs. Every returned
path is certified before it is returned.
"""

from __future__ import annotations

import itertools
import time as _time

import numpy as np

from moveplan.core.arith import NEGATIVE, POSITIVE
from moveplan.geometry.charts import ChartFunctions
from moveplan.robots.base import chart_label

__all__ = ["plan_without_map"]


def _statuses(functions: ChartFunctions, points: np.ndarray, collisions: bool):
    """Per point and chart (mode index, det sign): POSITIVE, NEGATIVE or UNKNOWN (proven), and
    the first function proven <= 0 (or -1)."""
    charts = [(m, sign) for sign in (1, -1) for m in range(len(functions.modes))]
    status = np.zeros((len(points), len(charts)), dtype=np.int8)
    failing = np.full((len(points), len(charts)), -1, dtype=np.int64)
    for m in range(len(functions.modes)):
        values, _ = functions.box_statuses(points, points, m)
        for c, (mode, sign) in enumerate(charts):
            if mode != m:
                continue
            idx = functions.chart_functions(sign, collisions)
            status[:, c] = values[:, idx].min(axis=1)
            for p in range(len(points)):
                bad = idx[values[p, idx] == NEGATIVE]
                failing[p, c] = bad[0] if bad.size else -1
    return charts, status, failing


def _why(functions: ChartFunctions, f: int) -> str:
    r, s = functions.n_reach, functions.n_serial
    if f < r:
        return "unreachable in this working mode (a leg's reach, stroke or cone)"
    if f < r + s:
        return "a serial singularity"
    if f < functions.first_collision:
        return "det A has the other sign there (or vanishes)"
    pair = functions.pairs[functions.pair_of_term[f - functions.first_collision]]
    return f"in collision ({pair[0]} / {pair[1]})"


def plan_without_map(robot, points: np.ndarray, names: list[str], planner: str, space: str,
                     time_limit: float, attempts: int, simplify: bool, collisions: bool,
                     fields: dict, started: float):
    """The PlanResult of the map-less plan described above, built once its answer is known;
    ``fields`` are the result's fields known before (planner, seed, ...)."""
    from moveplan.certify import certify_path
    from moveplan.planning.motion import PlanResult
    from moveplan.planning.validity import ExactValidity

    functions = ChartFunctions(robot, collisions=collisions)
    modes = functions.modes
    charts, status, failing = _statuses(functions, points, collisions)
    labels = [chart_label(modes[m], sign) for m, sign in charts]
    point_aspects = [{"point": name, "X": p.tolist(), "aspects": [],
                      "charts": [labels[c] for c in np.flatnonzero(row == POSITIVE)]}
                     for name, p, row in zip(names, points, status)]
    records, excluded = [], np.zeros(len(charts), dtype=bool)
    for c, (m, sign) in enumerate(charts):
        record = {"chart": labels[c], "working_mode": list(modes[m]), "det_sign": sign,
                  "excluded": False, "reason": None}
        out = np.flatnonzero(status[:, c] == NEGATIVE)
        if out.size:
            p = int(out[0])
            record.update(excluded=True, reason=f"the {names[p]} pose {points[p].tolist()} is "
                                                f"proven outside this chart: "
                                                f"{_why(functions, int(failing[p, c]))}")
            excluded[c] = True
        records.append(record)
    planner_time = 0.0

    def answer(status: str, reason: str, **outcome) -> PlanResult:
        return PlanResult(status=status, reason=reason, sampler="uniform",
                          point_aspects=point_aspects, exclusions=records,
                          planner_time_s=planner_time,
                          time_s=_time.perf_counter() - started, **fields, **outcome)

    order = [(0, "invalid_start"), (len(points) - 1, "invalid_goal")]
    order += [(index, "invalid_via") for index in range(1, len(points) - 1)]
    for index, outcome in order:
        if np.all(status[index] == NEGATIVE):
            where = names[index]
            extra = {}
            if outcome == "invalid_via":
                extra["via_index"] = index - 1
                where += f" (via[{index - 1}])"
            return answer(outcome, f"the {where} pose is proven outside every chart: it is "
                          "unreachable, singular" + (" or in collision" if collisions else "")
                          + " in every working mode", proof=True, **extra)
    if excluded.all():
        return answer("infeasible", "no chart holds every point (proven for each chart, see "
                      "exclusions: e.g. det A of opposite signs at two of them), so no "
                      "continuous motion exists without crossing a singularity"
                      + (" or a collision" if collisions else ""), proof=True)
    # the charts still open, those that hold the start (proven) first
    candidates = sorted(np.flatnonzero(~excluded),
                        key=lambda c: -int((status[:, c] == POSITIVE).sum()))
    for c in candidates:
        m, sign = charts[c]
        mode = modes[m]
        validity = ExactValidity(robot, mode, sign, collisions=collisions, functions=functions)
        # the straight polyline through the given poses first (one certification, no planner)
        from moveplan.planning.motion import _densify

        path = _densify(points, 0.01 * robot.length_scale)
        cert = certify_path(robot, path, charts=[(mode, sign)], collisions=collisions)
        how = (f"the straight polyline through the given poses is certified in chart "
               f"{labels[c]}; no planner was needed")
        if not cert.feasible:
            path, elapsed = _plan_chart(robot, mode, validity, points, planner, space,
                                        time_limit, attempts, simplify)
            planner_time += elapsed
            if path is None:
                continue
            cert = certify_path(robot, path, charts=[(mode, sign)], collisions=collisions)
            how = f"planned with {planner} and certified in chart {labels[c]}"
            if not cert.feasible:
                continue
        X = path
        q, _ = robot.inverse(X, np.asarray(mode))
        verdict = cert.candidates[0]
        verification = {"certified": True, "proof": bool(cert.proof),
                        "max_abs_F": float(np.abs(robot.constraint(X, q)).max()),
                        "min_abs_det_A": verdict.min_det, "min_clearance": verdict.min_clearance,
                        "exact_state_checks": validity.calls, "state_checks": validity.calls}
        return answer("solved", f"{how} (no aspect map at {robot.dof} DOF)",
                      proof=bool(cert.proof), X=X, q=q, verification=verification,
                      working_mode=tuple(mode), det_sign=int(sign))
    open_labels = ", ".join(labels[c] for c in candidates)
    return answer("not_found", f"no certified path found, and none is ruled out: chart(s) "
                  f"{open_labels} may still hold every point (without a map nothing proves "
                  "them apart)")


def _plan_chart(robot, mode, validity, points, planner, space, time_limit, attempts, simplify
                ) -> tuple[np.ndarray | None, float]:
    """OMPL legs between consecutive points in one chart, joined: (M, n) poses, or None; and
    the seconds the planner spent."""
    from moveplan.planning.motion import _densify, _shortcut
    from moveplan.planning.problem import PlanningProblem

    n = robot.dof
    legs, spent = [], 0.0
    for a, b in itertools.pairwise(points):
        q, ok = robot.inverse(np.stack([a, b]), np.asarray(mode))
        if not ok.all():
            return None, spent
        found = None
        for _ in range(attempts):
            problem = PlanningProblem(robot, mode, validity, np.concatenate([a, q[0]]),
                                      np.concatenate([b, q[1]]), space=space, planner=planner,
                                      sampler="uniform")
            exact, elapsed = problem.solve(time_limit)
            spent += elapsed
            if exact:
                found = problem.path_array()[:, :n]
                break
        if found is None:
            return None, spent
        if simplify:
            found = _shortcut(found, validity)
        legs.append(found if not legs else found[1:])
    return _densify(np.concatenate(legs), 0.01 * robot.length_scale), spent
