"""Tests of the planning layer: plan() inside free aspects, with independent path checks."""

from __future__ import annotations

import itertools
import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from cli_run import run_in_process

from moveplan.aspects import free_aspects
from moveplan.certify import certify_path
from moveplan.errors import InputError, MoveplanError, PlanningError
from moveplan.geometry.collision import CollisionChecker
from moveplan.planning import plan, planner_names
from moveplan.planning.motion import DEFAULT_PLANNER
from moveplan.robots.base import Obstacle
from moveplan.robots.fivebar import FiveBar

ROOT = Path(__file__).resolve().parents[1]

# An obstacle that leg 2's distal link hits on the straight motion (5.5, 9) -> (12, 4) in the
# aspect that holds both, while a detour exists (found by a search, checked again below).
OBSTACLE = Obstacle("circle", center=(10.0, 6.0), radius=0.5)
DETOUR_START, DETOUR_GOAL = (5.5, 9.0), (12.0, 4.0)


@pytest.fixture(scope="module")
def obstacle_robot():
    return FiveBar(obstacles=(OBSTACLE,))


@pytest.fixture(scope="module")
def obstacle_map(obstacle_robot):
    return free_aspects(obstacle_robot, depth=9, joint_space=False)


# ------------------------------------------------------------------------- independent checks
def _shapely_free(robot, X: np.ndarray, q: np.ndarray) -> bool:
    """Collision check of the five-bar at each vertex with shapely (segments, point P)."""
    from shapely.geometry import LineString, Point

    obstacles = [Point(o.center).buffer(o.radius, quad_segs=64) for o in robot.obstacles]
    a1, a2 = robot.base_points
    for x, qq in zip(X, q):
        b1 = a1 + robot.L1 * np.array([math.cos(qq[0]), math.sin(qq[0])])
        b2 = a2 + robot.L3 * np.array([math.cos(qq[1]), math.sin(qq[1])])
        bodies = {
            "base": LineString([a1, a2]),
            "p1": LineString([a1, b1]),
            "d1": LineString([b1, x]),
            "p2": LineString([a2, b2]),
            "d2": LineString([b2, x]),
            "P": Point(x),
        }
        # pairs that share no joint
        pairs = [("base", "d1"), ("base", "d2"), ("base", "P"), ("p1", "p2"), ("p1", "d2"),
                 ("p2", "d1"), ("p1", "P"), ("p2", "P")]
        for u, v in pairs:
            if bodies[u].intersects(bodies[v]):
                return False
        for shape in bodies.values():
            for obstacle in obstacles:
                if shape.intersects(obstacle):
                    return False
    return True


def _densify(robot, X: np.ndarray, mode, per_edge: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """Poses on every edge (straight in X) and their joints in ``mode``."""
    w = np.linspace(0.0, 1.0, per_edge, endpoint=False)[:, None]
    dense = np.concatenate([a + w * (b - a) for a, b in itertools.pairwise(X)] + [X[-1:]])
    q, ok = robot.inverse(dense, mode)
    assert ok.all(), "a densified pose is unreachable in the working mode"
    return dense, q


def check_path(robot, res, start=None, goal=None) -> None:
    """Every property a solved path must have, checked without the planner's own code."""
    assert res.status == "solved"
    X, q = np.asarray(res.X), np.asarray(res.q)
    assert X.ndim == 2 and X.shape == q.shape and X.shape[1] == robot.dof and len(X) >= 2
    assert np.all(np.isfinite(X)) and np.all(np.isfinite(q))
    if start is not None:
        np.testing.assert_allclose(X[0], start, atol=1e-9)
    if goal is not None:
        np.testing.assert_allclose(X[-1], goal, atol=1e-9)
    # loop closure at every vertex
    assert np.abs(robot.constraint(X, q)).max() < 1e-6
    # one working mode: the sign of diag B
    _, B = robot.jacobians(X, q)
    mode = np.asarray(res.working_mode)
    assert np.all(np.sign(B) == mode[None])
    # one sign of det A
    assert res.det_sign in (-1, 1)
    assert np.all(np.sign(robot.det_A(X, q)) == res.det_sign)
    # continuity: small steps in X and in q (no jump of 2 pi on a periodic joint)
    assert np.linalg.norm(np.diff(X, axis=0), axis=1).max() < 1.0
    assert np.abs(np.diff(q, axis=0)).max() < 0.5
    # the joints are the closed-form ones of the working mode (up to 2 pi)
    q_ref, ok = robot.inverse(X, mode)
    assert ok.all()
    gap = np.angle(np.exp(1j * (q - q_ref)))
    assert np.abs(gap).max() < 1e-6
    # collision-free on a densified path, and with shapely at the vertices
    dense_X, dense_q = _densify(robot, X, mode)
    assert CollisionChecker(robot).check(dense_X, dense_q).collision_free.all()
    assert np.all(np.sign(robot.det_A(dense_X, dense_q)) == res.det_sign)
    assert _shapely_free(robot, X, q)


# ------------------------------------------------------------------------------------ solved
def test_solved_inside_one_aspect(robot, amap):
    res = plan(robot, (3, 5), (6, 5), aspect_map=amap, seed=1)
    assert res.solved, res.reason
    check_path(robot, res, (3, 5), (6, 5))
    aspect = next(a for a in amap.aspects if a.id == res.aspect)
    assert aspect.working_mode == tuple(res.working_mode)
    assert aspect.det_sign == res.det_sign
    assert res.aspect in res.point_aspects[0]["aspects"]
    assert res.aspect in res.point_aspects[-1]["aspects"]
    assert res.verification["certified"]
    assert res.time_s >= res.planner_time_s > 0


def test_without_precomputed_map(robot):
    res = plan(robot, (3, 5), (6, 5), seed=1)
    assert res.solved, res.reason
    check_path(robot, res, (3, 5), (6, 5))


def test_detour_around_obstacle(obstacle_robot, obstacle_map):
    robot = obstacle_robot
    ids = obstacle_map.aspect_ids([DETOUR_START, DETOUR_GOAL])
    assert set(ids[0]) & set(ids[1]), "start and goal must share a free aspect"
    res = plan(robot, DETOUR_START, DETOUR_GOAL, aspect_map=obstacle_map, seed=1, time=2.0)
    assert res.solved, res.reason
    check_path(robot, res, DETOUR_START, DETOUR_GOAL)
    straight = np.array([DETOUR_START, DETOUR_GOAL])
    cert = certify_path(robot, straight, charts=[(tuple(res.working_mode), res.det_sign)])
    assert not cert.feasible
    assert cert.candidates[0].violation.reason == "collision"
    assert "obstacle" in cert.candidates[0].violation.detail
    # without the obstacle the straight segment is fine in that chart: the obstacle blocks it
    assert certify_path(FiveBar(), straight,
                        charts=[(tuple(res.working_mode), res.det_sign)]).feasible
    # the straight segment really collides (independent check)
    dense_X, dense_q = _densify(robot, straight, res.working_mode, per_edge=400)
    assert not CollisionChecker(robot).check(dense_X, dense_q).collision_free.all()
    # so the path is not the straight segment: it is longer
    assert res.path_length() > np.linalg.norm(straight[1] - straight[0]) + 1e-6


# ------------------------------------------------------------------------- infeasible/invalid
def test_cross_aspect_query_is_infeasible(robot, amap):
    res = plan(robot, (4, 6), (4, -6), aspect_map=amap, seed=1)
    assert res.status == "infeasible"
    assert res.planner_time_s == 0
    assert len(res.X) == 0 and len(res.q) == 0
    assert res.aspect is None and res.working_mode is None
    cert = res.point_aspects
    assert [c["point"] for c in cert] == ["start", "goal"]
    assert cert[0]["aspects"] == amap.aspect_ids([(4, 6)])[0] and cert[0]["aspects"]
    assert cert[1]["aspects"] == amap.aspect_ids([(4, -6)])[0] and cert[1]["aspects"]
    assert not set(cert[0]["aspects"]) & set(cert[1]["aspects"])
    doc = res.to_json()
    assert doc["status"] == "infeasible" and doc["path"] == []


def test_infeasible_via_point(robot, amap):
    res = plan(robot, (3, 5), (6, 5), via=[(4, -6)], aspect_map=amap, seed=1)
    assert res.status == "infeasible"
    assert res.planner_time_s == 0
    assert [c["point"] for c in res.point_aspects] == ["start", "via 1", "goal"]


@pytest.mark.parametrize("bad", [(4, 0), (30, 0)])
def test_invalid_start_and_goal(robot, amap, bad):
    assert amap.aspect_ids([bad]) == [[]]
    res = plan(robot, bad, (6, 5), aspect_map=amap, seed=1)
    assert res.status == "invalid_start"
    assert res.planner_time_s == 0 and len(res.X) == 0
    res = plan(robot, (6, 5), bad, aspect_map=amap, seed=1)
    assert res.status == "invalid_goal"
    assert res.planner_time_s == 0 and len(res.X) == 0


def test_obstacle_pose_is_invalid(obstacle_robot, obstacle_map):
    res = plan(obstacle_robot, (10.0, 6.0), DETOUR_GOAL, aspect_map=obstacle_map, seed=1)
    assert res.status == "invalid_start"


# ---------------------------------------------------------------------------------- via points
def test_via_point(robot, amap):
    start, via, goal = (3, 5), (4.5, 3), (6, 5)
    ids = amap.aspect_ids([start, via, goal])
    assert set(ids[0]) & set(ids[1]) & set(ids[2])
    res = plan(robot, start, goal, via=[via], aspect_map=amap, seed=1)
    assert res.solved, res.reason
    check_path(robot, res, start, goal)
    assert np.linalg.norm(res.X - np.asarray(via, float), axis=1).min() < 1e-9
    assert [c["point"] for c in res.point_aspects] == ["start", "via 1", "goal"]


# ----------------------------------------------------------------------------- reproducibility
_SCRIPT = """
import json, sys
from moveplan.robots import load_robot
from moveplan.aspects import free_aspects
from moveplan.planning import plan
r = load_robot("fivebar")
amap = free_aspects(r, depth=9, joint_space=False)
res = plan(r, (3, 5), (6, 5), aspect_map=amap, seed=7)
sys.stdout.write(json.dumps({"status": res.status, "X": res.X.tolist(), "q": res.q.tolist()})
                 + "\\n")
sys.stdout.flush()
"""


@pytest.mark.slow
def test_same_seed_same_path_in_fresh_processes():
    outputs = []
    for _ in range(2):
        done = subprocess.run([sys.executable, "-c", _SCRIPT], capture_output=True, text=True,
                              cwd=ROOT, timeout=60)
        assert done.returncode == 0, done.stderr
        lines = [ln for ln in done.stdout.splitlines() if ln.startswith("{")]
        assert len(lines) == 1
        outputs.append(lines[0])
    assert outputs[0] == outputs[1]
    doc = json.loads(outputs[0])
    assert doc["status"] == "solved" and len(doc["X"]) >= 2


# -------------------------------------------------------------------------------------- errors
def test_unknown_planner(robot, amap):
    with pytest.raises(PlanningError) as info:
        plan(robot, (3, 5), (6, 5), aspect_map=amap, planner="NoSuchPlanner")
    assert isinstance(info.value, MoveplanError)
    for name in ("RRT", "RRTConnect", "PRM"):
        assert name in str(info.value)
    with pytest.raises(PlanningError):
        plan(robot, (3, 5), (6, 5), aspect_map=amap, planner="Planner")
    with pytest.raises(PlanningError):
        plan(robot, (3, 5), (6, 5), aspect_map=amap, planner=None)


def test_planner_names():
    names = planner_names()
    assert {"RRT", "RRTConnect", "PRM"} <= set(names)
    assert "Planner" not in names


def test_unknown_space(robot, amap):
    with pytest.raises(PlanningError) as info:
        plan(robot, (3, 5), (6, 5), aspect_map=amap, space="euclid")
    assert "projected" in str(info.value)


@pytest.mark.parametrize("time", [0, -1, float("nan"), float("inf"), "1", True])
def test_bad_time(robot, amap, time):
    with pytest.raises(InputError):
        plan(robot, (3, 5), (6, 5), aspect_map=amap, time=time)


@pytest.mark.parametrize("start, goal", [
    ((float("nan"), 5), (6, 5)),
    ((3, 5), (6, float("inf"))),
    ((3, 5, 1), (6, 5)),
    ((3,), (6, 5)),
    ((3, 5), ()),
    (((3, 5), (4, 5)), (6, 5)),
])
def test_bad_pose(robot, amap, start, goal):
    with pytest.raises(InputError):
        plan(robot, start, goal, aspect_map=amap)


def test_bad_via(robot, amap):
    with pytest.raises(InputError):
        plan(robot, (3, 5), (6, 5), via=[(float("nan"), 1)], aspect_map=amap)
    with pytest.raises(InputError):
        plan(robot, (3, 5), (6, 5), via=[(1, 2, 3)], aspect_map=amap)


@pytest.mark.parametrize("seed", [0, -3, 1.5, "1", True])
def test_bad_seed(robot, amap, seed):
    with pytest.raises(InputError):
        plan(robot, (3, 5), (6, 5), aspect_map=amap, seed=seed)


# ------------------------------------------------------------------------------------ planners
@pytest.mark.parametrize("planner", ["RRT", "RRTConnect", "PRM"])
def test_planners(robot, amap, planner):
    # (a planner stops once solved: 2 s is room for a loaded machine, not the usual time)
    res = plan(robot, (3, 5), (6, 5), aspect_map=amap, planner=planner, time=2.0, seed=1)
    assert res.solved, res.reason
    assert res.planner == planner
    check_path(robot, res, (3, 5), (6, 5))


@pytest.mark.parametrize("space", ["atlas", "tangent"])
def test_other_spaces(robot, amap, space):
    res = plan(robot, (3, 5), (6, 5), aspect_map=amap, space=space, time=0.5, attempts=1,
               seed=1)
    assert res.status in ("solved", "timeout"), res.reason
    assert res.space == space
    if res.solved:
        check_path(robot, res, (3, 5), (6, 5))
    else:
        assert len(res.X) == 0


# ---------------------------------------------------------------------------------------- JSON
def test_json(robot, amap):
    res = plan(robot, (3, 5), (6, 5), aspect_map=amap, seed=1)
    doc = json.loads(json.dumps(res.to_json()))
    for key in ("status", "reason", "aspect", "working_mode", "det_sign", "path", "planner",
                "time_s"):
        assert key in doc
    assert doc["status"] == "solved"
    assert doc["planner"] == DEFAULT_PLANNER and doc["sampler"] == "aspect"
    assert doc["working_mode"] == list(res.working_mode)
    assert len(doc["path"]) == len(res.X)
    for vertex, x, q in zip(doc["path"], res.X, res.q):
        assert set(vertex) >= {"X", "q"}
        assert vertex["X"] == x.tolist() and vertex["q"] == q.tolist()


# ----------------------------------------------------------------------------------------- CLI
def _run_cli(*args):
    """``moveplan ARGS`` in this process (tests/cli_run.py: the same exit status and output)."""
    return run_in_process(*args, cwd=ROOT)


@pytest.fixture(scope="module")
def cli_has_plan():
    """A broken ``moveplan --help`` is a failure, never a reason to skip the CLI tests (in a
    fresh process: the console entry point as a user runs it)."""
    done = subprocess.run([sys.executable, "-m", "moveplan", "--help"], capture_output=True,
                          text=True, cwd=ROOT, timeout=60)
    assert done.returncode == 0 and done.stderr == "", done.stderr
    assert re.search(r"^\s+plan\b", done.stdout, re.MULTILINE), done.stdout


def _json_out(done):
    return json.loads(done.stdout[done.stdout.index("{"):done.stdout.rindex("}") + 1])


def test_cli_solved(cli_has_plan, tmp_path):
    figure = tmp_path / "plan.png"
    done = _run_cli("plan", "fivebar", "--start", "3,5", "--goal", "6,5", "--seed", "1",
                    "--json", "-", "--plot", str(figure))
    assert done.returncode == 0, done.stderr
    doc = _json_out(done)
    assert doc["status"] == "solved"
    assert len(doc["path"]) >= 2
    assert doc["plot"] == str(figure) and figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_infeasible(cli_has_plan):
    done = _run_cli("plan", "fivebar", "--start", "4,6", "--goal", "4,-6", "--json", "-")
    assert done.returncode == 0, done.stderr
    assert _json_out(done)["status"] == "infeasible"


@pytest.mark.parametrize("args", [
    ("--start", "3,nan", "--goal", "6,5"),
    ("--start", "3,5", "--goal", "6,5", "--planner", "NoSuchPlanner"),
    ("--start", "3,5", "--goal", "6,5", "--time", "-1"),
    ("--start", "3,5,7", "--goal", "6,5"),
])
@pytest.mark.slow
def test_cli_bad_input(cli_has_plan, args):
    done = _run_cli("plan", "fivebar", *args, "--json", "-")
    assert done.returncode == 2
    lines = done.stderr.splitlines()
    assert len(lines) == 1, done.stderr
    assert "Traceback" not in done.stderr


# ------------------------------------------------------------------------ map misjudgments
def test_validity_evaluates_undecided_cells_and_never_trusts_a_wrong_leaf():
    """With this obstacle the corner-sampled tree once put a colliding pose inside a free
    aspect; the certified map does not, and the planner's validity evaluates every pose of an
    undecided cell exactly (and, when told, every pose)."""
    from moveplan.planning.validity import AspectValidity, ExactValidity

    robot = FiveBar(obstacles=(Obstacle("circle", center=(12.0, 3.0), radius=0.5),))
    amap = free_aspects(robot, depth=9, min_depth=4, joint_space=False)  # coarse on purpose
    X = np.array([[11.92, -2.4]])
    chart = next(c for c, ch in enumerate(amap.charts)
                 if ch.working_mode == (-1, 1) and ch.det_sign == -1)
    aspect = next(a for a in amap.aspects if a.chart == chart)
    exact = ExactValidity(robot, aspect.working_mode, aspect.det_sign)
    assert not exact.valid(X)[0]  # in collision (leg 2 distal / obstacle)
    assert not amap.locate(X)[0, amap.aspects.index(aspect)]
    validity = AspectValidity(amap, aspect)
    assert not validity.valid(X)[0]
    validity.exact_everywhere = True
    assert not validity.valid(X)[0]


@pytest.mark.parametrize("limit", [1e300, 1e7, 10**400, float("nan")])
def test_time_limits_beyond_ompl_s_timer_are_refused(limit):
    """OMPL's timed termination condition overflows on huge limits and stops at once: plan()
    answered 'timeout' for time=1e300 without planning. Limits above MAX_TIME are an error
    whose message stays one short line."""
    from moveplan.errors import InputError
    from moveplan.planning.problem import MAX_TIME
    from moveplan.robots import load_robot

    with pytest.raises(InputError, match=r"time must be a number of seconds in \(0, ") as info:
        plan(load_robot("fivebar"), (4, 6), (10, 4), time=limit)
    assert len(str(info.value)) < 120 and MAX_TIME == 1e6


# ------------------------------------------------- issue 27.11: a via point's own status
def test_a_via_point_out_of_every_chart_is_invalid_via(robot, amap):
    """It was 'infeasible' where a bad start is 'invalid_start'."""
    assert amap.aspect_ids([(4, 0)]) == [[]]  # on the base: in no chart
    res = plan(robot, (3, 5), (6, 5), via=[(4.5, 3), (4, 0)], aspect_map=amap, seed=1)
    assert (res.status, res.via_index, res.proof) == ("invalid_via", 1, True)
    assert "via 2 (via[1])" in res.reason and res.planner_time_s == 0 and len(res.X) == 0
    document = res.to_json()
    assert document["status"] == "invalid_via" and document["via_index"] == 1
    # the ends come first; another status has via_index null
    res = plan(robot, (4, 0), (6, 5), via=[(4, 0)], aspect_map=amap, seed=1)
    assert res.status == "invalid_start" and res.to_json()["via_index"] is None
    assert plan(robot, (3, 5), (6, 5), via=[(4, -6)], aspect_map=amap).via_index is None


def test_invalid_via_on_the_command_line(robot, amap, tmp_path, capsys):
    from moveplan.cli import main

    path = tmp_path / "map.npz"
    amap.save(path)
    out = tmp_path / "answer.json"
    assert main(["plan", "fivebar", "--start", "3,5", "--goal", "6,5", "--via", "4,0",
                 "--aspects", str(path), "--json", str(out)]) == 0
    document = json.loads(out.read_text())
    assert (document["status"], document["via_index"], document["proof"]) == (
        "invalid_via", 0, True)
    assert capsys.readouterr().out.startswith("invalid_via: the via 1 (via[0]) pose")
