"""moveplan verify: boxes of poses proven in one chart, refuted, or undecided; checked against
plain numpy (inverse kinematics, A from the robot's float Jacobians, det by LAPACK) on dense
samples of each box, written apart from the interval code."""

from __future__ import annotations

import json

import numpy as np
import pytest
from cli_run import run_in_process

from moveplan.core import arith
from moveplan.errors import InputError
from moveplan.robots import load_robot
from moveplan.robots.platforms import regular_sign
from moveplan.verification import largest_box, verify

DEG = np.pi / 180
NOMINAL = [[-0.1, 0.1], [-0.1, 0.1], [0.95, 1.15], [-10 * DEG, 10 * DEG],
           [-10 * DEG, 10 * DEG], [-10 * DEG, 10 * DEG]]


def wide_gough() -> dict:
    """The preset with strokes wide enough and no cones: yaw = 90 deg (Fichter's singularity)
    is reached."""
    with open("moveplan/robots/presets/gough.json") as handle:
        data = json.load(handle)
    for leg in data["legs"]:
        leg["limits"] = [0.5, 3.0]
        leg.pop("cone_deg")
    return data


def float_check(robot, X: np.ndarray, mode) -> tuple[np.ndarray, np.ndarray]:
    """(reached within the limits, det A) at poses X, by the robot's float kinematics."""
    q, valid = robot.inverse(X, np.asarray(mode))
    A, _ = robot.jacobians(X, np.where(np.isnan(q), 1.0, q))
    return valid, np.linalg.det(A)


def samples(box, count: int, seed: int = 0) -> np.ndarray:
    box = np.asarray(box, dtype=float)
    rng = np.random.default_rng(seed)
    corners = box[:, 0] + (box[:, 1] - box[:, 0]) * rng.integers(0, 2, (count // 4, len(box)))
    inner = box[:, 0] + (box[:, 1] - box[:, 0]) * rng.random((count, len(box)))
    return np.concatenate([corners, inner])


# ------------------------------------------------------------------ the regularity test
@pytest.mark.parametrize("half", [0.002, 0.02, 0.05, 0.1])
def test_regularity_test_never_claims_a_sign_that_a_sample_contradicts(half):
    """Random boxes about random poses, and boxes across yaw = 90 deg: wherever det A's sign is
    proven, LAPACK's det at 200 samples of the box has that sign and at least the proven
    magnitude (relative slack 1e-9)."""
    robot = load_robot(wide_gough())
    rng = np.random.default_rng(1)
    centres = np.column_stack([rng.uniform(-0.1, 0.1, 12), rng.uniform(-0.1, 0.1, 12),
                               rng.uniform(0.9, 1.3, 12), rng.uniform(-0.3, 0.3, 12),
                               rng.uniform(-0.3, 0.3, 12), rng.uniform(-1.7, 1.7, 12)])
    centres[:3, 5] = np.pi / 2  # across Fichter's singularity
    widths = half * np.array([1, 1, 1, 2, 2, 2])
    lower, upper = centres - widths, centres + widths
    from moveplan.geometry.charts import ChartFunctions

    functions = ChartFunctions(robot, collisions=False)
    mode = robot.working_modes()[0]
    proven = {False: 0, True: 0}
    for centred in (False, True):
        coords = arith.box(lower, upper)
        if centred:
            coords = arith.Dual.variables(coords)
        det = robot.chart_terms(coords, tuple(mode)).det
        det = det.value if isinstance(det, arith.Dual) else det
        for b in range(len(centres)):
            lo, hi = float(det.lo[b]), float(det.hi[b])
            if not (lo > 0 or hi < 0):
                continue
            proven[centred] += 1
            X = samples(np.stack([lower[b], upper[b]], axis=1), 160, seed=b)
            valid, values = float_check(robot, X, mode)
            assert valid.all()
            if lo > 0:
                assert (values >= lo * (1 - 1e-9)).all()
            else:
                assert (values <= hi * (1 - 1e-9)).all()
    assert functions.n_functions > 0
    if half <= 0.02:  # the centred form decides 8 of the 9 small boxes away from yaw = 90 deg
        assert proven[True] >= 8
    # the boxes across the singularity are never proven
    coords = arith.Dual.variables(arith.box(lower[:3], upper[:3]))
    det = robot.chart_terms(coords, tuple(mode)).det.value
    assert not ((det.lo > 0) | (det.hi < 0)).any()


def test_regular_sign_on_floats_is_the_determinant():
    rng = np.random.default_rng(2)
    M = rng.normal(size=(6, 6))
    assert regular_sign([[float(v) for v in row] for row in M]) == pytest.approx(
        np.linalg.det(M), rel=1e-12)


# ------------------------------------------------------------------------------ verify
def test_gough_nominal_workspace_is_proven_and_dense_samples_agree():
    result = verify("gough", NOMINAL)
    assert result.status == "proven"
    assert result.chart == ((-1,) * 6, -1)
    assert result.undecided_fraction == 0.0 and result.counterexample is None
    robot = load_robot("gough")
    X = samples(NOMINAL, 4000)
    valid, det = float_check(robot, X, (-1,) * 6)
    assert valid.all() and (det < 0).all()
    from moveplan.geometry.collision import CollisionChecker

    q, _ = robot.inverse(X, np.array((-1,) * 6))
    assert CollisionChecker(robot).check(X, q).collision_free.all()
    document = result.to_json()
    for key in ("status", "chart", "counterexample", "undecided_fraction", "boxes", "time_s"):
        assert key in document


def test_a_box_past_a_stroke_is_violated_at_a_pose_that_is_out():
    robot = load_robot("gough")
    box = [[-0.01, 0.01], [-0.01, 0.01], [0.99, 1.01], [-0.01, 0.01], [-0.01, 0.01],
           [60 * DEG, 85 * DEG]]
    result = verify(robot, box)
    assert result.status == "violated"
    c = result.counterexample
    assert c.reason == "unreachable"
    assert all(lo <= x <= hi for x, (lo, hi) in zip(c.X, box))
    valid, _ = float_check(robot, c.X[None], (-1,) * 6)
    assert not valid[0]


def test_fichter_singularity_two_poses_of_opposite_det_sign():
    robot = load_robot(wide_gough())
    box = [[-0.01, 0.01], [-0.01, 0.01], [0.99, 1.01], [-0.01, 0.01], [-0.01, 0.01],
           [85 * DEG, 95 * DEG]]
    result = verify(robot, box)
    assert result.status == "violated"
    c = result.counterexample
    assert c.reason == "parallel_singularity" and c.X2 is not None
    for X in (c.X, c.X2):
        assert all(lo <= x <= hi for x, (lo, hi) in zip(X, box))
    _, det = float_check(robot, np.stack([c.X, c.X2]), (-1,) * 6)
    assert det[0] < 0 < det[1]


@pytest.mark.parametrize("robot, box, status", [
    ("fivebar", [[4.0, 5.0], [5.5, 6.5]], "proven"),
    ("fivebar", [[3.0, 10.0], [4.0, 6.5]], "violated"),  # P crosses the base's reach
    ("rpr3", [[10.0, 12.0], [10.0, 12.0], [-0.1, 0.1]], "proven"),
])
def test_planar_robots(robot, box, status):
    result = verify(robot, box)
    assert result.status == status
    if status == "proven":
        robot = load_robot(robot)
        mode, sign = result.chart
        valid, det = float_check(robot, samples(box, 2000), mode)
        assert valid.all() and (np.sign(det) == sign).all()


def test_a_tiny_budget_leaves_the_box_undecided():
    result = verify("gough", NOMINAL, max_boxes=3)
    assert result.status == "undecided"
    assert 0 < result.undecided_fraction <= 1
    assert result.proven_fraction + result.undecided_fraction == pytest.approx(1.0)


@pytest.mark.parametrize("box, words", [
    ([[0, 1], [0, 1]], r"6 \[low, high\] pairs"),
    ([[0.1, -0.1], *NOMINAL[1:]], "LO > HI"),
    ([*NOMINAL[:4], [-100 * DEG, 0], NOMINAL[5]], "out of range"),
    ([*NOMINAL[:5], [-4.0, 0.0]], "out of range"),
    ([[np.nan, 1], *NOMINAL[1:]], "finite"),
    ({"x": [-0.1, 0.1], "y": [-0.1, 0.1], "z": [1.0, 1.1]},
     r"give every coordinate of this 6-DOF robot \(x, y, z, roll, pitch, yaw\); missing "
     r"roll, pitch, yaw"),
    ({"x": [0, 1], "q1": [0, 1]}, "unknown coordinate"),
])
def test_bad_boxes(box, words):
    with pytest.raises(InputError, match=words):
        verify("gough", box)


# ------------------------------------------------------------------------------ around
def test_largest_box_is_proven_and_the_refuted_scale_has_its_counterexample():
    robot = load_robot("gough")
    unit = np.array([0.1, 0.1, 0.1, 10 * DEG, 10 * DEG, 10 * DEG])
    home = np.array([0, 0, 1.0, 0, 0, 0])
    result = largest_box(robot, home, unit=unit, iterations=4)
    a = result.around
    assert result.status == "proven" and 0 < a["scale"] <= 1
    box = np.stack([home - a["scale"] * unit, home + a["scale"] * unit], axis=1)
    np.testing.assert_allclose(result.box, box)
    valid, det = float_check(robot, samples(box, 2000), (-1,) * 6)
    assert valid.all() and (det < 0).all()
    if a["scale_refuted"] is not None:
        assert a["scale_refuted"] > a["scale"]


# ------------------------------------------------------------------------- command line
def run_cli(*args):
    """``moveplan ARGS`` in this process (tests/cli_run.py: the same exit status and output)."""
    return run_in_process(*args)


def test_cli_json_document():
    out = run_cli("verify", "fivebar", "--box", "x=4:5", "--box", "y=5.5:6.5", "--json", "-")
    assert out.returncode == 0, out.stderr
    document = json.loads(out.stdout)
    assert document["command"] == "verify" and document["status"] == "proven"
    assert document["chart"]["det_sign"] in (1, -1)
    assert document["box"] == {"x": [4.0, 5.0], "y": [5.5, 6.5]}


@pytest.mark.parametrize("args, words", [
    (["--box", "x=4:5"], "missing y"),
    (["--box", "x=5:4", "--box", "y=5:6"], "LO > HI"),
    (["--box", "x=4:5", "--box", "q=5:6"], "not a coordinate"),
    (["--box", "x=4deg:5", "--box", "y=5:6"], "is a length"),
    (["--box", "x=4", "--box", "y=5:6"], "not a range"),
    (["--box", "x=4:5", "--box", "x=4:5"], "given twice"),
])
@pytest.mark.slow
def test_cli_bad_boxes_are_one_line_and_exit_2(args, words):
    out = run_cli("verify", "fivebar", *args)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("moveplan: error: ") and words in lines[0]


def test_cli_pitch_out_of_range():
    out = run_cli("verify", "gough", "--box", "x=-0.1:0.1", "--box", "y=-0.1:0.1", "--box",
                  "z=0.95:1.15", "--box", "roll=0:1", "--box", "pitch=-100deg:0",
                  "--box", "yaw=0:1")
    assert out.returncode == 2 and "out of range" in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_front_door():
    import moveplan
    import moveplan.verification  # the folder's name is not the verb's

    assert callable(moveplan.verify) and moveplan.verify is moveplan.verification.verify
    assert moveplan.Verification is moveplan.verification.Verification


@pytest.mark.parametrize("top, status", [
    (np.pi / 2, "undecided"),  # the face on Fichter's singularity, within rounding of det = 0
    (np.nextafter(np.pi / 2, 0), "undecided"),
    (np.pi / 2 - 1e-12, "proven"),
    (np.pi / 2 - 1e-3, "proven"),
])
@pytest.mark.slow
def test_a_face_on_the_singularity_is_never_proven(top, status):
    """yaw in [80 deg, top] at home: det A < 0 below 90 deg and 0 at 90 deg (LAPACK: -8e-15 at
    the float nearest pi / 2). A box whose face lies within rounding of det A = 0 stays
    undecided, a thin undecided sliver at the face; 1e-12 below it the box is proven."""
    box = [[0, 0], [0, 0], [1, 1], [0, 0], [0, 0], [80 * DEG, top]]
    result = verify(wide_gough(), box, max_boxes=20000)
    assert result.status == status
    if status == "undecided":
        assert result.undecided_fraction < 1e-6


@pytest.mark.slow
def test_a_face_on_the_stroke_limit_is_never_proven():
    """z up to where leg 1 is exactly 1.6 m long at level orientation (plain numpy)."""
    beta, angle = -15 * DEG, -45 * DEG
    a = np.array([np.cos(beta), np.sin(beta)])
    b = 0.5 * np.array([np.cos(angle), np.sin(angle)])
    z = float(np.sqrt(1.6**2 - (b - a) @ (b - a)))
    for top, status in ((z, "undecided"), (z - 1e-9, "proven")):
        box = [[0, 0], [0, 0], [1.0, top], [0, 0], [0, 0], [0, 0]]
        assert verify("gough", box, max_boxes=20000).status == status


@pytest.mark.parametrize(("args", "message"), [
    (["--box", "x=3:4", "--box", "x=4:5"], "--box: x is given twice"),
    (["--box", "z=3:4"], "'z' is not a coordinate of this robot"),
    (["--box", "x=3"], "is not a range LO:HI"),
    (["--around", "4,6", "--unit", "x=-0.1"], "a half-width must be >= 0"),
    (["--box", "x=3:4", "--box", "y=5:6", "--unit", "x=0.1"], "--unit goes with --around")])
def test_verify_command_refuses_bad_boxes_in_one_line(args, message):
    result = run_in_process("verify", "fivebar", *args)
    assert result.returncode == 2 and result.stdout == ""
    assert result.stderr.startswith("moveplan: error: ") and message in result.stderr
    assert result.stderr.count("\n") == 1


def test_a_unit_box_proven_whole_says_so():
    """Around (4, 6) the box X +- (0.1, 0.1) is proven whole: the summary says that scale 1 is
    the largest tried (it printed 'not proven at None' through an internal error before)."""
    result = run_in_process("verify", "fivebar", "--around", "4,6", "--unit", "x=0.1",
                            "--unit", "y=0.1")
    assert result.returncode == 0, result.stderr
    assert "largest proven scale 1, the largest tried (X +- unit is proven whole)" in (
        result.stdout)
