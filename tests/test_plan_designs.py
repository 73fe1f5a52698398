"""plan for every design of a box of designs (issue 26, item 2): a solved path is feasible
at every design (certified one by one, and in the plain-numpy five-bar of test_tolerance), a
motion ruled out is ruled out at every design, and a motion only the grown bodies rule out is
not called ruled out."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pytest
from cli_run import run_in_process
from test_tolerance import dense, fivebar, independent_margin

from moveplan.certify import certify_path
from moveplan.errors import InputError
from moveplan.planning import plan
from moveplan.planning.tolerance import plan_designs
from moveplan.robots import fingerprint, load_robot

ROBOT_FILE = str(Path(__file__).parent.parent / "examples" / "fivebar_tol.json")
LENGTHS = ("L1", "L2", "L3", "L4")


def corner_designs(data: dict, count: int = 4, seed: int = 5):
    box = load_robot(data).design_box
    rng = np.random.default_rng(seed)
    for values in itertools.chain(box.corners(), box.sample(count, rng)):
        yield box.design(values), values


@pytest.mark.slow
def test_a_solved_plan_is_feasible_for_every_design():
    """The returned path, certified at every corner and random design of the box, is
    feasible in the chart the plan names; plain numpy agrees on 2001 poses per segment."""
    data = fivebar(0.05)
    answer = plan_designs(data, (4, 6), (10, 4), seed=1, time=1.0)
    assert answer.status == "solved" and answer.proof and answer.bodies == "outer"
    result = answer.result
    chart = (result.working_mode, result.det_sign)
    poses = dense(result.X, 201)
    for robot, values in corner_designs(data):
        cert = certify_path(robot, result.X, charts=[chart])
        assert cert.feasible and cert.proof, values
        lengths = (8.0, *(getattr(robot, k) for k in LENGTHS))
        assert independent_margin(lengths, poses, *chart) > 0, values
    document = answer.to_json()
    assert document["status"] == "solved" and document["for_every_design"]["bodies"] == "outer"


@pytest.mark.slow
def test_a_motion_ruled_out_is_ruled_out_at_every_design():
    """(4, 6) to (4, -6) crosses the base line: infeasible for every design, and the plans of
    the box's two extreme designs (every length low, every length high) say infeasible too."""
    data = fivebar(0.05)
    answer = plan_designs(data, (4, 6), (4, -6))
    assert answer.status == "infeasible" and answer.proof
    box = load_robot(data).design_box
    for values in (box.lower, box.upper):
        assert plan(box.design(values), (4, 6), (4, -6)).status == "infeasible", values


@pytest.mark.slow
def test_what_only_the_grown_bodies_rule_out_is_not_ruled_out():
    """An obstacle whose radius is 0.1 to 2: the goal is in collision for the largest one and
    free for the smallest, so no verdict for every design exists either way; plan_designs
    answers not_found, unproven, and says why."""
    data = {"type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 5, "L4": 5,
            "obstacles": [{"type": "circle", "center": [7, 7], "radius": [0.1, 2.0]}]}
    answer = plan_designs(data, (4, 6), (10, 4), seed=1, time=0.5)
    assert answer.status == "not_found" and not answer.proof
    assert answer.result.status == "invalid_goal" and "grown" in answer.note
    box = load_robot(data).design_box
    assert plan(box.design([2.0]), (4, 6), (10, 4)).status == "invalid_goal"
    assert plan(box.design([0.1]), (4, 6), (10, 4), seed=1).status == "solved"


def test_interval_robots_never_share_a_fingerprint_with_their_nominal():
    """A map or answer of every design must never pass for the nominal design's (nor the
    outer bodies' for the inner ones'): three robots, three fingerprints."""
    nominal = load_robot(ROBOT_FILE)
    box = nominal.design_box
    prints = {fingerprint(nominal), fingerprint(box.interval_robot("outer")),
              fingerprint(box.interval_robot("inner"))}
    assert len(prints) == 3
    assert fingerprint(nominal) == fingerprint(load_robot("fivebar"))


def test_bad_arguments_are_one_line():
    with pytest.raises(InputError, match="gives no ranges"):
        plan_designs("fivebar", (4, 6), (10, 4))
    with pytest.raises(InputError, match="aspect map"):
        plan_designs(fivebar(0.05), (4, 6), (10, 4), aspect_map="maps/aspects.npz")


def test_plan_command_under_tolerance(tmp_path):
    run = run_in_process("plan", ROBOT_FILE, "--start", "4,6", "--goal", "10,4", "--seed", "1",
                         "--json", str(tmp_path / "plan.json"))
    assert run.returncode == 0, run.stderr
    assert run.stdout.startswith("SOLVED FOR EVERY DESIGN (L1 in [6.95, 7.05]")
    assert "nominal design only" not in run.stderr
    document = json.loads((tmp_path / "plan.json").read_text())
    assert document["status"] == "solved" and document["for_every_design"]["designs"]
    refused = run_in_process("plan", ROBOT_FILE, "--start", "4,6", "--goal", "10,4",
                             "--aspects", str(tmp_path / "none.npz"))
    assert refused.returncode == 2 and "box of designs" in refused.stderr
    assert len(refused.stderr.strip().splitlines()) == 1
