"""Six degrees of freedom on the command line and through certify_path: 6-D path files (angles
in radians or deg), Fichter's singularity located on a yaw sweep, bad input as one line and
exit 2, and the aspects command pointing elsewhere."""

from __future__ import annotations

import json

import numpy as np
import pytest
from cli_run import run_in_process

from moveplan.certify import certify_path
from moveplan.robots import load_robot

DEG = np.pi / 180


def wide_gough() -> dict:
    with open("moveplan/robots/presets/gough.json") as handle:
        data = json.load(handle)
    for leg in data["legs"]:
        leg["limits"] = [0.5, 3.0]
        leg.pop("cone_deg")
    return data


def run_cli(*args, stdin: str | None = None):
    """``moveplan ARGS`` in this process (tests/cli_run.py: the same exit status and output)."""
    return run_in_process(*args, input=stdin)


def one_line_error(out, words: str) -> None:
    assert out.returncode == 2, out.stdout
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("moveplan: error: "), out.stderr
    assert words in lines[0], lines[0]


def test_fichter_singularity_located_on_a_yaw_sweep():
    """At the home height the platform turned by 90 deg about z is singular (Fichter 1986):
    with strokes wide enough to get there, the sweep is infeasible exactly there, located to
    1e-9 of the path's length; LAPACK's det A changes sign across it."""
    robot = load_robot(wide_gough())
    path = np.array([[0, 0, 1.0, 0, 0, 0], [0, 0, 1.0, 0, 0, 120 * DEG]])
    cert = certify_path(robot, path)
    assert not cert.feasible and cert.proof
    v = next(c.violation for c in cert.candidates if c.det_sign == -1)
    assert v.reason == "parallel_singularity" and not v.contact
    assert abs(v.X[5] - 90 * DEG) <= 1e-9 * 120 * DEG * 1.01
    q, _ = robot.inverse(np.array([[0, 0, 1, 0, 0, 89.9 * DEG], [0, 0, 1, 0, 0, 90.1 * DEG]]),
                         robot.working_modes()[0])
    A, _ = robot.jacobians(np.array([[0, 0, 1, 0, 0, 89.9 * DEG], [0, 0, 1, 0, 0, 90.1 * DEG]]),
                           q)
    det = np.linalg.det(A)
    assert det[0] < 0 < det[1]


def test_the_preset_meets_a_stroke_before_fichter():
    """With the preset's strokes (0.9 to 1.6 m) three legs reach 1.6 m near yaw = 78 deg at the
    home height, before the singularity."""
    cert = certify_path("gough", np.array([[0, 0, 1.0, 0, 0, 0], [0, 0, 1.0, 0, 0, 90 * DEG]]))
    v = next(c.violation for c in cert.candidates if c.det_sign == -1)
    assert not cert.feasible and v.reason == "unreachable" and 70 * DEG < v.X[5] < 85 * DEG


def test_cli_path_file_in_degrees(tmp_path):
    path = tmp_path / "cue.csv"
    t = np.linspace(0, 1, 50)
    rows = [f"{0.05 * np.sin(6 * a):.6f},{0.05 * np.cos(4 * a):.6f},"
            f"{1.05 + 0.05 * np.sin(3 * a):.6f},{5 * np.sin(5 * a):.6f}deg,"
            f"{5 * np.sin(2 * a):.6f}deg,{8 * np.sin(3 * a):.6f}deg"
            for a in t]
    path.write_text("x,y,z,roll,pitch,yaw\n" + "\n".join(rows) + "\n")
    out = run_cli("certify", "gough", "--path-file", str(path), "--json", "-")
    assert out.returncode == 0, out.stderr
    document = json.loads(out.stdout)
    assert document["feasible"] and document["proof"] and document["det_sign"] == -1
    np.testing.assert_allclose(document["path"][-1][5], 8 * np.sin(3) * DEG, atol=1e-8)


@pytest.mark.parametrize("args, stdin, words", [
    (["certify", "gough", "--path-file", "-"], "0,0,1,0,0\n0,0,1,0,0\n", "5 fields"),
    (["certify", "gough", "--path", "0,0,1,0,0,0 0,0,1,0,100deg,0"], None,
     "pitch = 100 deg is out of range"),
    (["certify", "gough", "--path", "0,0,1,0,0,0 0,0,1,0,0,400deg"], None,
     "yaw = 400 deg is out of range"),
    (["certify", "gough", "--path", "0,0,1deg,0,0,0"], None, "z is a length"),
    (["pose", "gough", "--X", "0,0,1,0,0"], None, "6 numbers"),
    (["verify", "gough", "--around", "0,0,3,0,0,0"], None, "lies in no chart"),
    (["verify", "gough", "--box", "x=0:1", "--box", "y=0:1"], None, "missing z"),
])
@pytest.mark.slow
def test_bad_input_is_one_line_and_exit_2(args, stdin, words):
    one_line_error(run_cli(*args, stdin=stdin), words)


def test_aspects_says_what_to_use_instead():
    out = run_cli("aspects", "gough")
    one_line_error(out, "moveplan verify")
    for command in ("certify", "plan"):
        assert f"moveplan {command}" in out.stderr


# ----------------------------------------------------------------------------- planning
def test_plan_in_the_nominal_workspace_is_certified():
    from moveplan.planning import plan

    goal = [0.05, -0.05, 1.1, 5 * DEG, -5 * DEG, 8 * DEG]
    result = plan("gough", [0, 0, 1.0, 0, 0, 0], goal, seed=1)
    assert result.status == "solved" and result.proof
    assert result.verification["certified"] and result.verification["max_abs_F"] < 1e-9
    assert result.det_sign == -1 and result.working_mode == (-1,) * 6
    np.testing.assert_allclose(result.X[-1], goal)


def test_plan_across_fichter_is_infeasible_proven_without_a_planner():
    from moveplan.planning import plan

    result = plan(wide_gough(), [0, 0, 1.0, 0, 0, 0], [0, 0, 1.0, 0, 0, 100 * DEG], seed=1)
    assert result.status == "infeasible" and result.proof
    assert result.planner_time_s == 0.0
    assert all(record["excluded"] for record in result.exclusions)


def test_plan_to_an_unreachable_goal_is_invalid_goal():
    from moveplan.planning import plan

    result = plan("gough", [0, 0, 1.0, 0, 0, 0], [0, 0, 3.0, 0, 0, 0], seed=1)
    assert result.status == "invalid_goal" and result.proof


def test_ompl_plans_in_the_twelve_dimensional_space():
    """Where the straight polyline is not taken, OMPL plans in (X, q) with the chart's float
    checks; the path it returns certifies."""
    from moveplan.planning.chart import _plan_chart
    from moveplan.planning.problem import seed_ompl
    from moveplan.planning.validity import ExactValidity

    robot = load_robot("gough")
    mode = (-1,) * 6
    seed_ompl(3)
    points = np.array([[0, 0, 1.0, 0, 0, 0], [0.05, 0.05, 1.1, 5 * DEG, 5 * DEG, 5 * DEG]])
    path, spent = _plan_chart(robot, mode, ExactValidity(robot, mode, -1), points, "KPIECE1",
                              "projected", 10.0, 2, True)
    assert path is not None and spent > 0
    np.testing.assert_allclose(path[[0, -1]], points)
    assert certify_path(robot, path, charts=[(mode, -1)]).feasible


def test_cli_plan_says_no_map():
    out = run_cli("plan", "gough", "--start", "0,0,1,0,0,0", "--goal",
                  "0.05,0.05,1.1,5deg,5deg,5deg", "--seed", "1", "--json", "-")
    assert out.returncode == 0, out.stderr
    document = json.loads(out.stdout)
    assert document["status"] == "solved" and document["aspect_map"]["source"] == "none"


def test_pose_reports_margins_and_found_assembly_modes():
    """At home: the stroke margin and the cone margin against plain numpy from the issue's
    geometry, and the home pose among the assembly modes found for its leg lengths."""
    out = run_cli("pose", "gough", "--X", "0,0,1,0,0,0", "--json", "-")
    assert out.returncode == 0, out.stderr
    document = json.loads(out.stdout)
    (config,) = document["configurations"]
    beta = np.radians([-15, 15, 105, 135, 225, 255])
    pi = np.radians([-45, 45, 75, 165, 195, 285])
    a = np.column_stack([np.cos(beta), np.sin(beta), np.zeros(6)])
    C = np.column_stack([0.5 * np.cos(pi), 0.5 * np.sin(pi), np.ones(6)])
    legs = C - a
    q = np.linalg.norm(legs, axis=1)
    np.testing.assert_allclose(config["q"], q, rtol=1e-12)
    assert config["stroke_margin"] == pytest.approx(min(q.min() - 0.9, 1.6 - q.max()), rel=1e-9)
    angle = np.degrees(np.arccos(legs[:, 2] / q))  # both ends: the platform is level at home
    assert config["cone_margin_deg"] == pytest.approx(60 - angle.max(), rel=1e-9)
    modes = document["assembly_modes"]
    assert not modes["proven_complete"] and modes["max_abs_F"] < 1e-10
    assert min(np.abs(np.array(X) - [0, 0, 1, 0, 0, 0]).max() for X in modes["found"]) < 1e-9


def test_box_slice_statuses_agree_with_float_samples():
    """The figure's slice cells: the nominal workspace's are all proven; over a slice reaching
    z = 2 m (beyond the strokes) the cells proven out have no sample reached in floats, the
    cells proven in every sample reached."""
    from moveplan.plot.hexapod import box_slice_statuses

    robot = load_robot("gough")
    box = np.array([[-0.1, 0.1], [-0.1, 0.1], [0.95, 2.0], [-0.1, 0.1], [-0.1, 0.1],
                    [-0.1, 0.1]])
    status = box_slice_statuses(robot, box, (0, 2), np.zeros(6), cells=12)
    assert (status == 1).any() and (status == -1).any()
    edges = np.linspace(0.95, 2.0, 13)
    rng = np.random.default_rng(0)
    for j in range(12):
        X = np.zeros((50, 6))
        X[:, 0] = rng.uniform(-0.1, 0.1, 50)
        X[:, 2] = rng.uniform(edges[j], edges[j + 1], 50)
        _, valid = robot.inverse(X, robot.working_modes()[0])
        column = status[:, j]
        if (column == 1).all():
            assert valid.all()
        if (column == -1).all():
            assert not valid.any()


def test_plan_through_a_via_pose():
    from moveplan.planning import plan

    via = [0.05, 0.0, 1.05, 0, 5 * DEG, 0]
    result = plan("gough", [0, 0, 1.0, 0, 0, 0], [0, 0.05, 1.1, 0, 0, 5 * DEG], via=[via],
                  seed=1)
    assert result.status == "solved" and result.verification["certified"]
    assert np.abs(result.X - via).max(axis=1).min() < 1e-12  # the via pose is a vertex
