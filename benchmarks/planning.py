"""Planning benchmark: aspect-aware plan() against a plain constrained-OMPL setup.

(a) aspect-aware: ``moveplan.planning.plan`` with a precomputed free-aspect map (closed-form
    projection, map-accelerated validity, batched edge checks, certification).
(b) plain: OMPL ProjectedStateSpace over (X, q) with OMPL's own Newton projection, a per-state
    Python validity function evaluated from scratch (no aspect map), OMPL's default motion
    validator, RRTConnect; same queries, same time limit.

Queries: pairs of points inside a common free aspect of the preset five-bar (chosen
programmatically, one pair per large aspect) plus two cross-aspect (infeasible) queries. The plain
setup has no way to prove infeasibility: on those it is run in the start's chart and ends at the
time limit.

Run: ``python benchmarks/planning.py [--runs 10] [--time 1.0]``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from moveplan.angles import unwrap_near
from moveplan.aspects import free_aspects
from moveplan.certify import certify_path
from moveplan.planning import plan, seed_ompl
from moveplan.planning.space import ConstrainedProblem, ompl_modules
from moveplan.planning.validity import ExactValidity
from moveplan.robots import load_robot


def _point(p) -> tuple[float, float]:
    return tuple(round(float(v), 3) for v in p)


def _name(a, b) -> str:
    return f"({a[0]:g},{a[1]:g})->({b[0]:g},{b[1]:g})"


def choose_queries(robot, amap, feasible: int = 8, infeasible: int = 2, seed: int = 3):
    """Feasible pairs: one per free aspect, largest aspects first, points >= 3 apart, and the
    largest common aspect is the one they were drawn from. Infeasible: no common aspect."""
    rng = np.random.default_rng(seed)
    xs = np.linspace(*robot.workspace_bounds[0], 61)
    ys = np.linspace(*robot.workspace_bounds[1], 61)
    grid = np.stack(np.meshgrid(xs, ys), -1).reshape(-1, 2)
    hits = amap.locate(grid)
    order = sorted(range(len(amap.aspects)), key=lambda k: -amap.aspects[k].w_measure)
    queries = []
    for k in order:
        inside = np.flatnonzero(hits[:, k])
        for _ in range(200):
            if len(inside) < 2:
                break
            i, j = rng.choice(inside, 2, replace=False)
            if np.linalg.norm(grid[i] - grid[j]) < 3.0:
                continue
            common = np.flatnonzero(hits[i] & hits[j])
            if max(common, key=lambda c: amap.aspects[c].w_measure) != k:
                continue
            queries.append((_point(grid[i]), _point(grid[j]), k))
            break
        if len(queries) == feasible:
            break
    bad = [((4.0, 6.0), (4.0, -6.0))]
    while len(bad) < infeasible:
        i, j = rng.choice(len(grid), 2, replace=False)
        if hits[i].any() and hits[j].any() and not (hits[i] & hits[j]).any():
            bad.append((_point(grid[i]), _point(grid[j])))
    return queries, bad


def plain_solve(robot, mode, det_sign, a, b, time_limit: float):
    """The plain setup: returns (solved, certified, planner seconds)."""
    ob, og, _ = ompl_modules()
    n = robot.dof
    mode = tuple(int(m) for m in mode)
    problem = ConstrainedProblem(robot, mode, "projected", closed_form=False)
    validity = ExactValidity(robot, mode, det_sign)

    def is_valid(state) -> bool:
        x = np.array([[state[i] for i in range(2 * n)]])
        return bool(validity.valid_configuration(x[:, :n], x[:, n:])[0])

    problem.si.setStateValidityChecker(is_valid)
    setup = og.SimpleSetup(problem.si)
    qa, ok_a = robot.inverse(np.asarray([a], float), mode)
    qb, ok_b = robot.inverse(np.asarray([b], float), mode)
    if not (ok_a[0] and ok_b[0]):
        return False, False, 0.0
    qb = unwrap_near(qb[0], qa[0], np.asarray(robot.joint_periodic, dtype=bool))
    start = problem.state(np.concatenate([a, qa[0]]))
    goal = problem.state(np.concatenate([b, qb]))
    setup.setStartAndGoalStates(start, goal)
    setup.setPlanner(og.RRTConnect(problem.si))
    setup.setup()
    t0 = time.perf_counter()
    status = setup.solve(ob.timedPlannerTerminationCondition(float(time_limit)))
    elapsed = time.perf_counter() - t0
    solved = bool(status) and setup.haveExactSolutionPath()
    certified = False
    if solved:
        path = og.PathGeometric(setup.getSolutionPath())
        path.interpolate()
        array = problem.to_numpy(path.getStates())
        certified = certify_path(robot, array[:, :n], charts=[(mode, det_sign)]).feasible
    return solved, certified, elapsed


def start_chart(robot, amap, a):
    """A chart holding the start (the plain setup's guess for an infeasible query)."""
    row = amap.locate([a])[0]
    aspect = amap.aspects[int(np.flatnonzero(row)[0])]
    return aspect.working_mode, aspect.det_sign


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=10)
    parser.add_argument("--time", type=float, default=1.0, help="planner time limit, s")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--plain-infeasible-runs", type=int, default=2,
                        help="plain runs on cross-aspect queries (each lasts the time limit)")
    args = parser.parse_args(argv)
    began = time.perf_counter()
    seed_ompl(args.seed)
    robot = load_robot("fivebar")
    t0 = time.perf_counter()
    amap = free_aspects(robot, depth=9, joint_space=False)
    map_s = time.perf_counter() - t0
    queries, bad = choose_queries(robot, amap)
    print(f"aspect map: {len(amap.aspects)} free aspects in {map_s * 1e3:.0f} ms "
          f"(precomputed, not counted below); {args.runs} runs per query, "
          f"time limit {args.time:g} s")
    rows = []
    all_aware, all_plain = [], []
    for a, b, k in queries:
        aspect = amap.aspects[k]
        aware_t, aware_p, aware_ok = [], [], 0
        plain_t, plain_ok, plain_cert = [], 0, 0
        for _ in range(args.runs):
            res = plan(robot, a, b, aspect_map=amap, time=args.time)
            aware_t.append(res.time_s)
            aware_p.append(res.planner_time_s)
            aware_ok += res.solved
            t1 = time.perf_counter()
            solved, certified, _ = plain_solve(robot, aspect.working_mode, aspect.det_sign,
                                               np.asarray(a), np.asarray(b), args.time)
            plain_t.append(time.perf_counter() - t1)
            plain_ok += solved
            plain_cert += certified
        rows.append((f"{_name(a, b)} A{aspect.id}", aware_t, aware_p, aware_ok, plain_t, plain_ok,
                     plain_cert, "solved"))
        all_aware += aware_t
        all_plain += plain_t
    for a, b in bad:
        aware_t, aware_p, aware_ok = [], [], 0
        plain_t, plain_ok, plain_cert = [], 0, 0
        mode, sign = start_chart(robot, amap, a)
        for _ in range(args.runs):
            res = plan(robot, a, b, aspect_map=amap, time=args.time)
            assert res.status == "infeasible", res.status
            aware_t.append(res.time_s)
            aware_p.append(res.planner_time_s)
            aware_ok += res.status == "infeasible"
            if len(plain_t) >= args.plain_infeasible_runs:
                continue  # the plain setup always runs to the time limit here
            t1 = time.perf_counter()
            solved, certified, _ = plain_solve(robot, mode, sign, np.asarray(a), np.asarray(b),
                                               args.time)
            plain_t.append(time.perf_counter() - t1)
            plain_ok += not solved  # the right answer is "no path"
            plain_cert += certified
        rows.append((f"{_name(a, b)} cross", aware_t, aware_p, aware_ok, plain_t, plain_ok,
                     plain_cert, "infeasible"))

    med = statistics.median
    head = (f"{'query':<36} {'expect':>10} {'aware ms':>9} {'planner ms':>10} {'plain ms':>9} "
            f"{'ratio':>7} {'aware ok':>8} {'plain ok':>8} {'plain cert':>10}")
    print(head)
    print("-" * len(head))
    for name, at, ap, aok, pt, pok, pc, expect in rows:
        ratio = med(pt) / med(at) if med(at) > 0 else float("inf")
        print(f"{name:<36} {expect:>10} {med(at) * 1e3:9.1f} {med(ap) * 1e3:10.1f} "
              f"{med(pt) * 1e3:9.1f} {ratio:7.1f} {aok:>5}/{len(at):<2} {pok:>5}/{len(pt):<2} "
              f"{pc:>7}/{len(pt):<2}")
    print("-" * len(head))
    overall = med(all_plain) / med(all_aware)
    print(f"{'feasible queries, all runs':<36} {'':>10} {med(all_aware) * 1e3:9.1f} {'':>10} "
          f"{med(all_plain) * 1e3:9.1f} {overall:7.1f}")
    infeasible_whole = max(max(r[1]) for r in rows if r[7] == "infeasible")
    infeasible_planner = max(max(r[2]) for r in rows if r[7] == "infeasible")
    print(f"targets: aspect-aware median < 100 ms: {med(all_aware) < 0.1} "
          f"({med(all_aware) * 1e3:.1f} ms); >= 3x faster than plain: {overall >= 3} "
          f"({overall:.1f}x); infeasible answered without a planner run: "
          f"{infeasible_planner == 0} (whole answer at most {infeasible_whole * 1e3:.1f} ms)")
    print(f"(plain 'ok' on cross-aspect queries = no path returned; its time there is the time "
          f"limit, it cannot prove infeasibility)  total {time.perf_counter() - began:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
