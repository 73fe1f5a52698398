"""verify for every design of a box of designs (issue 26, item 2): each verdict held against
point designs verified one by one and against the plain-numpy five-bar of test_tolerance
(written apart from the library), and boxes of poses that touch a design's limit."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pytest
from cli_run import run_in_process
from test_tolerance import fivebar, independent_margin

from moveplan.errors import InputError
from moveplan.robots import load_robot
from moveplan.verification import largest_box_designs, verify, verify_designs

ROBOT_FILE = str(Path(__file__).parent.parent / "examples" / "fivebar_tol.json")
#: a box of poses inside chart (+,+) det+ of the paper's five-bar (the verify docstring's)
INSIDE = np.array([[4.0, 5.0], [5.5, 6.5]])
#: a box whose corner (2, 3.5) puts leg 2's distal link through the base in every chart
THROUGH_BASE = np.array([[2.0, 6.0], [3.5, 6.5]])
LENGTHS = ("L1", "L2", "L3", "L4")


def grid(box: np.ndarray, count: int = 41) -> np.ndarray:
    axes = [np.linspace(lo, hi, count) for lo, hi in box]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(box))


def designs_of(data: dict, count: int = 12, seed: int = 3):
    """The corners of the file's box of designs and ``count`` random designs, as lengths
    (L0, L1, L2, L3, L4)."""
    box = load_robot(data).design_box
    rng = np.random.default_rng(seed)
    for values in itertools.chain(box.corners(), box.sample(count, rng)):
        named = dict(zip(box.names, values))
        yield tuple([float(data["L0"])] + [named.get(k, data.get(k)) for k in LENGTHS])


def test_proven_for_every_design_holds_at_every_design_and_pose():
    """A box proven for every design: at corner and random designs, every pose of a dense grid
    of the box has a positive margin in the chart it names (plain numpy)."""
    data = fivebar(0.05)
    answer = verify_designs(data, INSIDE)
    assert answer.status == "proven" and answer.proof
    mode, sign = answer.every_design.chart
    poses = grid(INSIDE)
    for lengths in designs_of(data):
        assert independent_margin(lengths, poses, mode, sign) > 0, lengths
    assert answer.to_json()["chart"] == {"working_mode": list(mode), "det_sign": sign}
    assert answer.to_json()["for_every_design"] is True


@pytest.mark.slow
def test_violated_for_every_design_fails_at_every_design():
    """A box refuted for every design: at corner and random designs no chart holds it (each
    point design verified as an ordinary robot, and the counterexample fails in plain numpy
    in every chart)."""
    data = fivebar(0.05)
    answer = verify_designs(data, THROUGH_BASE)
    assert answer.status == "violated" and answer.proof
    checks = answer.every_design_inner.candidates
    assert {(c.working_mode, c.det_sign) for c in checks} == {
        (mode, sign) for mode in itertools.product((1, -1), repeat=2) for sign in (1, -1)}
    for lengths in designs_of(data, count=6):
        robot = load_robot(dict(zip(("L0", *LENGTHS), lengths), type="fivebar"))
        assert verify(robot, THROUGH_BASE).status == "violated"
        for check in checks:  # each chart's counterexample fails it at this design
            c = check.counterexample
            bad = c.X if c.X2 is None else c.X2
            assert independent_margin(lengths, bad[None], check.working_mode,
                                      check.det_sign) <= 0


def test_a_box_on_the_reach_of_some_designs_depends():
    """Poses about 13.8 from the first base joint: leg 1 reaches them when L1 + L2 > 13.8 and
    not below. With L1 in [6.5, 7.5] the answer depends on the design, and each witness
    says so again when verified as a point design."""
    data = {"type": "fivebar", "L0": 8, "L1": {"nominal": 7, "tol": 0.5}, "L2": 7, "L3": 5,
            "L4": 5}
    box = np.array([[9.8, 9.85], [9.5, 9.55]])
    answer = verify_designs(data, box, samples=0)
    assert answer.status == "depends" and answer.proof
    sides = {w.proven for w in answer.witnesses}
    assert sides == {True, False}
    for w in answer.witnesses:
        robot = load_robot({**data, "L1": w.design["L1"]})
        assert verify(robot, box).status == w.verification.status
        reach = w.design["L1"] + 7.0
        far = np.linalg.norm(grid(box), axis=1).max()
        assert (far < reach) == w.proven


@pytest.mark.slow
@pytest.mark.parametrize("gap, proven", [(-1e-12, False), (0.0, False), (1e-6, True)])
def test_a_box_touching_the_shortest_design_s_reach(gap, proven):
    """The box's far corner at distance (L1_low + L2)(1 - gap) from the first base joint: on
    the shortest design's reach, or 1e-12 of it beyond (where that design cannot go: a proof
    would be false), the box is never proven for every design; a clear gap is."""
    data = {"type": "fivebar", "L0": 8, "L1": [7.0, 7.05], "L2": 7, "L3": 5, "L4": 5}
    reach = 14.0 - gap * 14.0
    direction = np.array([0.8, 0.6])  # (leg 2 reaches it too)
    corner = reach * direction
    box = np.array([[corner[0] - 0.05, corner[0]], [corner[1] - 0.05, corner[1]]])
    answer = verify_designs(data, box, samples=0, boxes=2, max_boxes=2000)
    assert (answer.status == "proven") == proven, answer.headline()
    if not proven:
        assert answer.status in ("depends", "undecided")


def test_a_box_of_one_design_answers_as_that_design():
    """tol = 0 on every length: the answer is the point robot's."""
    for box in (INSIDE, THROUGH_BASE):
        answer = verify_designs(fivebar(0.0), box, samples=0, boxes=1)
        assert answer.status == verify("fivebar", box).status


@pytest.mark.slow
def test_the_largest_box_for_every_design_is_proven_at_every_design():
    """--around with ranges: the scale is proven on the interval robot, so every corner design
    proves the box; it is no larger than the nominal design's, and a scale tried above is never
    called refuted."""
    data = fivebar(0.05)
    grown = largest_box_designs(data, [4.0, 6.0], max_boxes=2000)
    nominal = largest_box("fivebar", [4.0, 6.0], unit=grown.around["unit"], max_boxes=2000)
    assert grown.status == "proven" and grown.around["scale_refuted"] is None
    assert grown.around["scale"] <= nominal.around["scale"]
    for lengths in designs_of(data, count=4):
        robot = load_robot(dict(zip(("L0", *LENGTHS), lengths), type="fivebar"))
        assert verify(robot, grown.box).status == "proven"
    assert grown.headline().startswith("PROVEN FOR EVERY DESIGN")


def largest_box(robot, X, **options):
    from moveplan.verification import largest_box as grow

    return grow(robot, X, **options)


def test_bad_arguments_are_one_line():
    with pytest.raises(InputError, match="gives no ranges"):
        verify_designs("fivebar", INSIDE)
    with pytest.raises(InputError, match="samples"):
        verify_designs(fivebar(0.05), INSIDE, samples=-1)
    with pytest.raises(InputError, match="LO > HI"):
        verify_designs(fivebar(0.05), [[5.0, 4.0], [5.5, 6.5]])


def test_verify_command_under_tolerance():
    """``moveplan verify FILE`` with ranges answers for every design, on screen and in JSON,
    without the nominal-only note; --samples is checked."""
    run = run_in_process("verify", ROBOT_FILE, "--box", "x=4:5", "--box", "y=5.5:6.5")
    assert run.returncode == 0, run.stderr
    assert run.stdout.startswith("PROVEN FOR EVERY DESIGN (L1 in [6.95, 7.05]")
    assert "nominal design only" not in run.stderr
    answer = json.loads(run_in_process("verify", ROBOT_FILE, "--box", "x=2:6", "--box",
                                       "y=3.5:6.5", "--json", "-").stdout)
    assert answer["status"] == "violated" and answer["for_every_design"]
    assert [d["name"] for d in answer["designs"]] == list(LENGTHS)
    bad = run_in_process("verify", ROBOT_FILE, "--box", "x=4:5", "--box", "y=5.5:6.5",
                         "--samples", "x")
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1


def test_a_pose_refuted_only_by_the_grown_bodies_is_not_called_proven_outside():
    """An obstacle of radius 0.5 to 3 about (4, 8): with the grown bodies X = (4, 5) lies in
    no chart, but the design of radius 0.5 proves it in one; largest_box_designs says it is
    not proven for every design, never 'proven' outside."""
    data = {"type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 5, "L4": 5,
            "obstacles": [{"type": "circle", "center": [4.0, 8.0], "radius": [0.5, 3.0]}]}
    box = load_robot(data).design_box
    assert verify(box.design([0.5]), [[4.0, 4.0], [5.0, 5.0]]).status == "proven"
    with pytest.raises(InputError, match="not proven in one chart for every design") as error:
        largest_box_designs(data, [4.0, 5.0], iterations=2)
    assert "proven:" not in str(error.value)
