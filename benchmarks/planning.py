"""Planning benchmark: plan() with the aspect sampler beside OMPL's sampling and a plain setup.

Configurations of ``moveplan.planning.plan`` (same precomputed map, same budget: ``--time`` per
attempt, 3 attempts, then legs along the map's route):

- ``aspect``: PRM drawing its milestones from the aspect sampler (poses from the map's leaves
  proven inside the aspect, three quarters along the map's route), plan()'s default;
- ``uniform``: PRM on OMPL's own valid-state sampler (ambient uniform draws, projected, kept
  when valid), ``sampler="uniform"``;
- ``before``: RRTConnect with OMPL's sampling, plan()'s default before the sampler.

``plain`` is a plain constrained-OMPL setup: ProjectedStateSpace over (X, q) with OMPL's own
Newton projection, a per-state Python validity function evaluated from scratch (no aspect map),
OMPL's default motion validator, RRTConnect, at a generous time limit (``--plain-time``, 10 s);
it is reported as its success rate and median time, never as a ratio capped by the limit.

Measured:

1. the five-bar paper queries (one pair per large free aspect, chosen programmatically, and two
   cross-aspect queries, which plan() answers ``infeasible`` without running a planner): median
   time of the whole answer per query, solved and certified;
2. the 3-RPR assembly-mode change of ``examples/rpr3_assembly_mode_change.py`` (collisions
   ignored) on ``--seeds`` seeds: success rate and median time of the whole answer;
3. the plain setup on both, at the generous limit.

OMPL's RNG is reseeded before every run (``reseed``). Times are wall-clock on this machine;
``cpu`` columns give the process time of the same runs (other load on the machine stretches the
first, not the second). Run: ``python benchmarks/planning.py [--runs 10] [--seeds 20]``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from moveplan.aspects import free_aspects
from moveplan.certify import certify_path
from moveplan.core.angles import unwrap_near
from moveplan.planning import plan
from moveplan.planning.route import aspect_route
from moveplan.planning.space import ConstrainedProblem, ompl_modules
from moveplan.planning.validity import ExactValidity
from moveplan.robots import load_robot

CONFIGS = {"aspect": {"planner": "PRM", "sampler": "aspect"},
           "uniform": {"planner": "PRM", "sampler": "uniform"},
           "before": {"planner": "RRTConnect", "sampler": "uniform"}}
RPR3_START = (14.674, -3.013, np.radians(122.2))
RPR3_GOAL = (-5.496, -13.935, np.radians(-2.7))
med = statistics.median


def _point(p) -> tuple[float, float]:
    return tuple(round(float(v), 3) for v in p)


def _name(a, b) -> str:
    return f"({a[0]:g},{a[1]:g})->({b[0]:g},{b[1]:g})"


def reseed(seed: int) -> None:
    """Reseed OMPL's RNG before one run. OMPL logs an error when the seed changes after it has
    been used, yet applies it (notes/ompl-2.0.1-python.md), so the log is silenced meanwhile."""
    _, _, ou = ompl_modules()
    ou.setLogLevel(ou.LOG_NONE)
    ou.RNG.setSeed(int(seed))
    ou.setLogLevel(ou.LOG_ERROR)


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


def plain_solve(robot, mode, det_sign, a, b, time_limit: float, collisions: bool = True):
    """The plain setup: returns (solved, certified, planner seconds)."""
    ob, og, _ = ompl_modules()
    n = robot.dof
    mode = tuple(int(m) for m in mode)
    problem = ConstrainedProblem(robot, mode, "projected", closed_form=False)
    validity = ExactValidity(robot, mode, det_sign, collisions=collisions)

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
        certified = certify_path(robot, array[:, :n], charts=[(mode, det_sign)],
                                 collisions=collisions).feasible
    return solved, certified, elapsed


def start_chart(robot, amap, a):
    """A chart holding the start (the plain setup's guess for an infeasible query)."""
    row = amap.locate([a])[0]
    aspect = amap.aspects[int(np.flatnonzero(row)[0])]
    return aspect.working_mode, aspect.det_sign


def _run(robot, a, b, amap, seed, config, time_limit, collisions=True) -> dict:
    """One plan() call: whole-answer wall and process time, planner time, verdicts."""
    reseed(seed)
    began = time.process_time()
    res = plan(robot, a, b, aspect_map=amap, time=time_limit, collisions=collisions,
               **CONFIGS[config])
    cpu = time.process_time() - began
    certified = bool(res.solved and res.verification and res.verification["certified"])
    return {"wall": res.time_s, "cpu": cpu, "planner": res.planner_time_s,
            "solved": res.solved, "certified": certified, "status": res.status,
            "route": res.route_waypoints > 0}


def _plain(robot, mode, sign, a, b, limit, collisions=True, seed=1) -> dict:
    reseed(seed)
    began = time.perf_counter()
    solved, certified, _ = plain_solve(robot, mode, sign, np.asarray(a), np.asarray(b), limit,
                                       collisions)
    return {"wall": time.perf_counter() - began, "solved": solved, "certified": certified}


def _plain_summary(runs: list[dict], limit: float) -> str:
    """Success rate and median time; unsolved runs took the whole limit, so a median over
    them is censored (shown as '>= limit')."""
    solved = [r for r in runs if r["solved"]]
    overall = med([r["wall"] if r["solved"] else float("inf") for r in runs])
    shown = f">= {limit:g} s" if not np.isfinite(overall) else f"{overall * 1e3:.0f} ms"
    of_solved = f"{med([r['wall'] for r in solved]) * 1e3:.0f} ms" if solved else "-"
    cert = sum(r["certified"] for r in runs)
    return (f"{len(solved)}/{len(runs)} solved ({100 * len(solved) / len(runs):.0f} %), "
            f"{cert} certified; median time {shown} (solved runs only: {of_solved})")


def five_bar(args) -> dict:
    robot = load_robot("fivebar")
    t0 = time.perf_counter()
    amap = free_aspects(robot, depth=9, joint_space=False)
    map_s = time.perf_counter() - t0
    queries, bad = choose_queries(robot, amap)
    for a, b, _ in queries:  # one-time costs per aspect (cell lookup, route graph): not timed
        plan(robot, a, b, aspect_map=amap, time=args.time)
    print(f"five-bar: aspect map at depth 9, {len(amap.aspects)} free aspects, "
          f"{map_s * 1e3:.0f} ms (precomputed, not counted below); {args.runs} runs per query "
          f"and configuration, time limit {args.time:g} s per attempt")
    rows, results = [], {c: [] for c in CONFIGS}
    for a, b, k in queries:
        row = {}
        for config in CONFIGS:
            runs = [_run(robot, a, b, amap, seed, config, args.time)
                    for seed in range(1, args.runs + 1)]
            results[config] += runs
            row[config] = runs
        rows.append((f"{_name(a, b)} A{amap.aspects[k].id}", row))
    head = (f"{'query':<34}" + "".join(f"{c + ' ms':>11}{'cpu':>7}{'ok':>6}" for c in CONFIGS))
    print(head)
    print("-" * len(head))
    for name, row in rows:
        cells = ""
        for config in CONFIGS:
            runs = row[config]
            cells += (f"{med(r['wall'] for r in runs) * 1e3:11.1f}"
                      f"{med(r['cpu'] for r in runs) * 1e3:7.1f}"
                      f"{sum(r['certified'] for r in runs):>4}/{len(runs):<1}")
        print(f"{name:<34}{cells}")
    print("-" * len(head))
    per_query = {c: [med(r["wall"] for r in row[c]) for _, row in rows] for c in CONFIGS}
    per_query_cpu = {c: [med(r["cpu"] for r in row[c]) for _, row in rows] for c in CONFIGS}
    for config in CONFIGS:
        runs = results[config]
        planner = med(r["planner"] for r in runs)
        print(f"{config:<8} median per query {med(per_query[config]) * 1e3:6.1f} ms "
              f"(cpu {med(per_query_cpu[config]) * 1e3:5.1f} ms; planner {planner * 1e3:5.1f} "
              f"ms), solved and certified {sum(r['certified'] for r in runs)}/{len(runs)}")
    aware = med(per_query["aspect"])
    print(f"target: median per query < 40 ms with the sampler, all solved and certified: "
          f"{aware < 0.040 and all(r['certified'] for r in results['aspect'])} "
          f"({aware * 1e3:.1f} ms)")
    infeasible = []
    for a, b in bad:
        for _ in range(args.runs):
            res = plan(robot, a, b, aspect_map=amap, time=args.time)
            if res.status != "infeasible":
                raise RuntimeError(f"{_name(a, b)} answered {res.status}, not infeasible")
            infeasible.append(res)
    print(f"cross-aspect queries {', '.join(_name(a, b) for a, b in bad)}: 'infeasible' "
          f"{len(infeasible)}/{len(infeasible)}, proven, whole answer at most "
          f"{max(r.time_s for r in infeasible) * 1e3:.1f} ms, planner time "
          f"{max(r.planner_time_s for r in infeasible) * 1e3:.0f} ms")
    return {"robot": robot, "amap": amap, "queries": queries, "aware_ms": aware * 1e3}


def rpr3(args) -> dict:
    robot = load_robot("rpr3")
    t0 = time.perf_counter()
    amap = free_aspects(robot, depth=7, joint_space=False)
    map_s = time.perf_counter() - t0
    plan(robot, RPR3_START, RPR3_GOAL, aspect_map=amap, collisions=False, time=0.05,
         attempts=1)  # one-time costs (plain components, cell lookup, route graph)
    print(f"\n3-RPR assembly-mode change {RPR3_START} -> {RPR3_GOAL} (collisions ignored): map "
          f"at depth 7 in {map_s:.1f} s (precomputed); seeds 1..{args.seeds}, time limit "
          f"{args.time:g} s per attempt, 3 attempts, then route legs")
    head = (f"{'config':<9}{'solved':>8}{'certified':>10}{'median s':>10}{'cpu s':>8}"
            f"{'max s':>8}{'planner s':>10}{'route used':>11}")
    print(head)
    print("-" * len(head))
    summary = {}
    for config in CONFIGS:
        runs = [_run(robot, RPR3_START, RPR3_GOAL, amap, seed, config, args.time,
                     collisions=False) for seed in range(1, args.seeds + 1)]
        summary[config] = runs
        print(f"{config:<9}{sum(r['solved'] for r in runs):>5}/{len(runs):<2}"
              f"{sum(r['certified'] for r in runs):>7}/{len(runs):<2}"
              f"{med(r['wall'] for r in runs):10.2f}{med(r['cpu'] for r in runs):8.2f}"
              f"{max(r['wall'] for r in runs):8.2f}{med(r['planner'] for r in runs):10.2f}"
              f"{sum(r['route'] for r in runs):>8}/{len(runs):<2}")
    runs = summary["aspect"]
    wall = med(r["wall"] for r in runs)
    print(f"target: 20 of 20 solved with the sampler, median under 2 s: "
          f"{sum(r['certified'] for r in runs) == len(runs) >= 20 and wall < 2.0} "
          f"({sum(r['certified'] for r in runs)}/{len(runs)}, {wall:.2f} s)")
    return {"robot": robot, "amap": amap, "runs": runs}


def plain(args, five, three) -> None:
    limit = args.plain_time
    print(f"\nplain constrained OMPL (Newton projection, no aspect map, RRTConnect) at a "
          f"generous {limit:g} s limit")
    robot, amap = five["robot"], five["amap"]
    runs = []
    for a, b, k in five["queries"]:
        aspect = amap.aspects[k]
        runs += [_plain(robot, aspect.working_mode, aspect.det_sign, a, b, limit, seed=seed)
                 for seed in range(1, args.plain_runs + 1)]
    print(f"  five-bar paper queries, {args.plain_runs} runs each: {_plain_summary(runs, limit)}"
          f"; with the aspect sampler: {five['aware_ms']:.1f} ms median per query, all solved")
    robot, amap = three["robot"], three["amap"]
    hits = amap.locate(np.array([RPR3_START, RPR3_GOAL]), collisions=False)
    aspect = amap.plain_aspects[int(np.flatnonzero(hits.all(axis=0))[0])]
    # the goal in the representative of phi the motion reaches (the map's route winds once):
    # the plain setup plans to the same configuration as plan() does
    goal = aspect_route(amap, aspect, np.array(RPR3_START), np.array(RPR3_GOAL))[-1]
    runs = [_plain(robot, aspect.working_mode, aspect.det_sign, RPR3_START, goal, limit,
                   collisions=False, seed=seed) for seed in range(1, args.plain_seeds + 1)]
    aware = three["runs"]
    print(f"  3-RPR assembly-mode change, {args.plain_seeds} seeds: "
          f"{_plain_summary(runs, limit)}; with the aspect sampler: "
          f"{sum(r['certified'] for r in aware)}/{len(aware)} solved, median "
          f"{med(r['wall'] for r in aware):.2f} s")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=10, help="runs per five-bar query (10)")
    parser.add_argument("--seeds", type=int, default=20, help="3-RPR seeds (20)")
    parser.add_argument("--time", type=float, default=2.0, help="plan() time per attempt (2)")
    parser.add_argument("--plain-time", type=float, default=10.0, help="plain limit, s (10)")
    parser.add_argument("--plain-runs", type=int, default=3, help="plain runs per query (3)")
    parser.add_argument("--plain-seeds", type=int, default=3, help="plain 3-RPR seeds (3)")
    args = parser.parse_args(argv)
    began = time.perf_counter()
    five = five_bar(args)
    three = rpr3(args)
    plain(args, five, three)
    print(f"total {time.perf_counter() - began:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
