"""The certified design atlas (issue 26, item 4): boxes of designs over swept parameters, each
proven feasible or infeasible for every design in it, or undecided. Checked against point
designs certified one by one, against the plain-numpy five-bar of test_tolerance (written apart
from the library), and against the verdicts of a grid of designs."""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest
from cli_run import run_in_process
from test_tolerance import EFG, dense, independent_margin

from moveplan.certify import certify_path
from moveplan.errors import InputError
from moveplan.robots import load_robot
from moveplan.sweep.certified import certified_atlas

#: the left of the README's EFG atlas: feasible for short L3, infeasible for long ones
PARAMETERS = ["L1=5:6", "L3=4:6.5"]
CHARTS = [(m, s) for m in itertools.product((1, -1), repeat=2) for s in (1, -1)]


def design(L1, L3):
    return (8.0, float(L1), 7.0, float(L3), 5.0)


@pytest.fixture(scope="module")
def atlas():
    return certified_atlas("fivebar", PARAMETERS, {"EFG": EFG}, depth=3, min_depth=1)


@pytest.mark.slow
def test_every_decided_box_holds_for_its_corners_and_inner_designs(atlas):
    """Each box proven feasible (up to 8 of each verdict, drawn at random): at its corners and
    a random design in it plain numpy finds a chart with a positive margin on 2001 poses per
    segment of EFG, and the random design certified as a point design is feasible; each box
    proven infeasible: plain numpy finds every chart left, at the same designs."""
    table = atlas.leaves()
    verdicts = table["EFG"]
    assert {"feasible", "infeasible"} <= set(verdicts)
    rng = np.random.default_rng(4)
    poses = dense(EFG)
    rows = np.concatenate([rng.permutation(np.flatnonzero(verdicts == v))[:8]
                           for v in ("feasible", "infeasible")])
    for row in rows:
        lo = np.array([table["L1_lo"][row], table["L3_lo"][row]])
        hi = np.array([table["L1_hi"][row], table["L3_hi"][row]])
        designs = [np.where(bits, hi, lo) for bits in itertools.product((0, 1), repeat=2)]
        designs.append(lo + (hi - lo) * rng.random(2))
        for values in designs:
            lengths = design(*values)
            margins = [independent_margin(lengths, poses, m, s) for m, s in CHARTS]
            if verdicts[row] == "feasible":
                assert max(margins) > 0, (values, margins)
            else:
                assert max(margins) <= 0, (values, margins)
        cert = certify_path(load_robot(dict(zip(("L0", "L1", "L2", "L3", "L4"), lengths),
                                            type="fivebar")), EFG)
        assert cert.proof and cert.feasible == (verdicts[row] == "feasible"), values


@pytest.mark.slow
def test_a_grid_of_designs_agrees_with_the_boxes_that_hold_them(atlas):
    """A 5 x 11 grid over the box (its points on the leaves' faces and corners too), each
    certified as a point design: a proven verdict is never contradicted by the box (or boxes)
    holding the design; a box's verdict is the design's."""
    decided = 0
    for L1, L3 in itertools.product(np.linspace(5, 6, 5), np.linspace(4, 6.5, 11)):
        found = atlas.verdict_at((L1, L3))["EFG"]
        robot = load_robot({"type": "fivebar", "L0": 8, "L1": L1, "L2": 7, "L3": L3, "L4": 5})
        cert = certify_path(robot, EFG)
        if found != "undecided":
            decided += 1
            assert cert.proof and found == ("feasible" if cert.feasible else "infeasible"), (
                L1, L3, found)
    assert decided >= 10


@pytest.mark.slow
def test_area_bounds_are_the_measures_of_the_boxes(atlas):
    table = atlas.leaves()
    area = (table["L1_hi"] - table["L1_lo"]) * (table["L3_hi"] - table["L3_lo"])
    a = atlas.area("EFG")
    assert a["total"] == pytest.approx(2.5)
    assert area.sum() == pytest.approx(2.5, rel=1e-12)
    assert a["inner"] == pytest.approx(area[table["EFG"] == "feasible"].sum(), rel=1e-12)
    assert a["infeasible_inner"] == pytest.approx(area[table["EFG"] == "infeasible"].sum(),
                                                  rel=1e-12)
    assert a["inner"] <= a["outer"] <= a["total"]
    assert "proven bounds" in atlas.summary()


@pytest.mark.slow
def test_a_design_on_a_face_is_held_by_every_box_that_touches_it(atlas):
    """A design on the face between two boxes gets what either proves (both were proven on
    the closed box), never the verdict of a box that does not hold it."""
    table = atlas.leaves()
    rows = np.flatnonzero(table["EFG"] == "feasible")
    row = rows[0]
    corner = (table["L1_lo"][row], table["L3_lo"][row])
    assert atlas.verdict_at(corner)["EFG"] == "feasible"
    with pytest.raises(InputError, match="outside"):
        atlas.verdict_at((4.0, 6.0))


def test_bad_arguments_are_one_line(tmp_path):
    with pytest.raises(InputError, match="NAME=LO:HI ranges"):
        certified_atlas("fivebar", ["L1=5:7:5"], {"EFG": EFG})
    with pytest.raises(InputError, match="no path"):
        certified_atlas("fivebar", ["L1=5:7"], {})
    with pytest.raises(InputError, match="at least one range"):
        certified_atlas("fivebar", ["L1=6"], {"EFG": EFG})
    with pytest.raises(InputError, match="without ranges"):
        certified_atlas({"type": "fivebar", "L0": 8, "L1": [6.9, 7.1], "L2": 7, "L3": 5,
                         "L4": 5}, ["L3=5:6"], {"EFG": EFG})
    with pytest.raises(InputError, match="takes no range on base"):  # not "unbuildable"
        certified_atlas("rpr3", ["base[1][0]=14:16"], {"P": [[10, 8, 0], [11, 8, 0]]},
                        depth=1, min_depth=0)
    with pytest.raises(InputError, match="min_depth"):
        certified_atlas("fivebar", ["L1=5:7"], {"EFG": EFG}, depth=2, min_depth=3)
    paths = tmp_path / "efg.txt"
    paths.write_text("EFG: 3,5 6,5 10,4\n")
    for extra in (["--design", "sobol", "--samples", "4"], ["--no-joint-space"]):
        run = run_in_process("sweep", "fivebar", "--param", "L1=5:7", "--paths", str(paths),
                             "--certified", "--out", str(tmp_path / "x"), *extra)
        assert run.returncode == 2 and len(run.stderr.strip().splitlines()) == 1, run.stderr
    run = run_in_process("sweep", "fivebar", "--param", "L1=5:7", "--certified", "--out",
                         str(tmp_path / "x"))
    assert run.returncode == 2 and "--paths" in run.stderr


def _certified_command(tmp_path, *params: str, depth: int, min_depth: int):
    """``moveplan sweep fivebar --certified`` of EFG over ``params`` into tmp_path/atlas:
    (the run, the output directory)."""
    paths = tmp_path / "efg.txt"
    paths.write_text("EFG: 3,5 6,5 10,4\n")
    out = tmp_path / "atlas"
    arguments = [a for p in params for a in ("--param", p)]
    run = run_in_process("sweep", "fivebar", *arguments, "--paths", str(paths), "--certified",
                         "--depth", str(depth), "--min-depth", str(min_depth), "--out",
                         str(out), "--quiet")
    return run, out


@pytest.mark.slow
def test_the_command_writes_the_boxes(tmp_path):
    run, out = _certified_command(tmp_path, "L1=5:7", "L3=6:7", depth=2, min_depth=1)
    assert run.returncode == 0, run.stderr
    assert run.stdout.startswith("certified design atlas over L1 in [5, 7], L3 in [6, 7]")
    document = json.loads((out / "certified.json").read_text())
    bounds = document["paths"]["EFG"]
    assert bounds["inner"] <= bounds["outer"] <= bounds["total"] == pytest.approx(2.0)
    rows = (out / "certified.csv").read_text().splitlines()
    assert rows[0] == '"L1_lo","L1_hi","L3_lo","L3_hi","level","EFG"'
    assert len(rows) - 1 == document["boxes"]
    assert (out / "certified.png").stat().st_size > 0 and (out / "certified.parquet").exists()


def test_a_small_atlas_from_end_to_end(tmp_path):
    """One parameter, L1 in [5, 6] with L3 = 4: EFG is feasible for every design (the lower
    left of the README's atlas), decided on the coarsest cells; what is saved says so, and a
    design on the box's lower end is held."""
    atlas = certified_atlas("fivebar", ["L1=5:6", "L3=4"], {"EFG": EFG}, depth=1,
                            min_depth=0)
    assert atlas.names == ["L1"] and atlas.fixed["L3"] == 4.0
    a = atlas.area("EFG")
    assert a["inner"] == pytest.approx(1.0) == a["outer"] and a["gap"] == 0
    assert atlas.verdict_at([5.0]) == {"EFG": "feasible"}
    robot = load_robot({"type": "fivebar", "L0": 8, "L1": 5.5, "L2": 7, "L3": 4, "L4": 5})
    assert certify_path(robot, EFG).feasible
    files = atlas.save(tmp_path / "atlas", {"L1": 7.0})
    document = json.loads(files["json"].read_text())
    assert document["paths"]["EFG"]["inner"] == pytest.approx(1.0)
    assert files["csv"].read_text().splitlines()[0] == '"L1_lo","L1_hi","level","EFG"'
    assert files["figure"].stat().st_size > 0
    assert "feasible for every design on a measure in [1, 1]" in atlas.summary()


def test_a_two_parameter_box_proven_infeasible_is_drawn_as_one_box(tmp_path):
    """L1 in [5, 5.5] and L3 in [6.1, 6.5] (the upper left of the README's atlas): EFG is
    infeasible for every design there, on the coarsest cell; the figure's axes are the two
    parameters, and a design outside the box is refused."""
    atlas = certified_atlas("fivebar", ["L1=5:5.5", "L3=6.1:6.5"], {"EFG": EFG}, depth=1,
                            min_depth=0)
    area = atlas.area("EFG")
    assert area["inner"] == 0 == area["outer"]
    assert area["infeasible_inner"] == pytest.approx(0.5 * 0.4)
    assert atlas.verdict_at((5.2, 6.5)) == {"EFG": "infeasible"}
    with pytest.raises(InputError, match=r"design \[4.0, 6.2\] lies outside the atlas's box"):
        atlas.verdict_at((4.0, 6.2))
    robot = load_robot({"type": "fivebar", "L0": 8, "L1": 5.2, "L2": 7, "L3": 6.3, "L4": 5})
    assert not certify_path(robot, EFG).feasible
    files = atlas.save(tmp_path / "atlas", {"L0": 8.0})
    assert files["figure"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_command_writes_a_small_atlas(tmp_path):
    """`moveplan sweep --certified` on the small atlas above: its summary on stdout, its files
    where --out says, the JSON's bounds those of the Python call."""
    run, out = _certified_command(tmp_path, "L1=5:6", "L3=4", depth=1, min_depth=0)
    assert run.returncode == 0, run.stderr
    assert "feasible for every design on a measure in [1, 1]" in run.stdout
    assert run.stdout.rstrip().endswith(f"to {out}")
    document = json.loads((out / "certified.json").read_text())
    assert document["paths"]["EFG"]["inner"] == pytest.approx(1.0)
    assert {p.name for p in out.iterdir()} >= {"certified.json", "certified.csv",
                                                 "certified.parquet", "certified.png"}
