"""Design sweeps: parameter addresses, designs, one-design rows, storage, resume, executors,
atlases and the command."""

from __future__ import annotations

import argparse
import json
import math

import numpy as np
import pytest

pytest.importorskip("pyarrow")

from moveplan.aspects import free_aspects
from moveplan.certify import certify_path
from moveplan.cli import build_parser
from moveplan.cli import sweep as sweep_command
from moveplan.errors import InputError, MoveplanError
from moveplan.robots import load_robot
from moveplan.sweep import (
    SweepResult,
    atlas_figures,
    design_record,
    evaluate_design,
    get_value,
    make_design,
    numeric_addresses,
    pareto_front,
    parse_range,
    read_paths,
    set_values,
    sweep,
)
from moveplan.sweep.storage import SweepStore

EFG = [[3.0, 5.0], [6.0, 5.0], [10.0, 4.0]]
CD = [[4.0, 6.0], [10.0, 4.0]]
FAST = {"depth": 5, "joint_space": False}  # a few ms per design
ISSUE_COLUMNS = ["free_aspects", "plain_aspects", "W", "W_F", "Q", "Q_F",
                 "largest_free_aspect"]


def _rows(table) -> list[dict]:
    """The rows of a sweep table without the timing column (the one that may differ)."""
    return [{k: v for k, v in row.items() if k != "seconds"} for row in table.to_pylist()]


# ------------------------------------------------------------------------------ addresses
def _fivebar_with_obstacle() -> dict:
    data = load_robot("fivebar").to_json()
    data["obstacles"] = [{"type": "circle", "center": [4.5, -3.0], "radius": 1.0}]
    return data


@pytest.mark.parametrize("robot, address, expected", [
    ("fivebar", "L1", 7.0),
    ("fivebar", "link_radius", 0.0),
    ("rpr3", "base[1][0]", 15.91),
    ("rpr3", "platform[1][0]", 17.04),
    ("obstacle", "obstacles[0].radius", 1.0),
    ("obstacle", "obstacles[0].center[1]", -3.0),
])
def test_addresses_read_and_write(robot, address, expected):
    data = _fivebar_with_obstacle() if robot == "obstacle" else load_robot(robot).to_json()
    assert get_value(data, address) == pytest.approx(expected, abs=1e-12)
    changed = set_values(data, {address: 0.25})
    assert get_value(changed, address) == 0.25
    assert get_value(data, address) == pytest.approx(expected, abs=1e-12)  # a copy
    assert address in numeric_addresses(data)
    load_robot(set_values(data, {address: expected}))  # still a valid robot file


def test_numeric_addresses_skip_strings_and_nulls():
    addresses = numeric_addresses(_fivebar_with_obstacle())
    assert addresses[:5] == ["L0", "L1", "L2", "L3", "L4"]
    assert "obstacles[0].center[0]" in addresses
    assert not any("type" in a or "joint_limits" in a for a in addresses)  # joint_limits: null


@pytest.mark.parametrize("address, message", [
    ("L9", "has no key 'L9'"),
    ("L1[", "is not an address"),
    ("1L", "is not an address"),
    ("obstacles", "is list, not a number"),
    ("obstacles[0].radius", "obstacles has no entry"),
    ("joint_limits[0][0]", "joint_limits is not a list"),
    ("L1.x", "L1 is not an object"),
])
def test_invalid_addresses_say_what_is_allowed(address, message):
    data = load_robot("fivebar").to_json()
    with pytest.raises(MoveplanError, match="the numeric parameters of this fivebar are L0, L1"
                       if "address" not in message else "e.g. L1") as info:
        get_value(data, address)
    assert message in str(info.value)


def test_sweep_rejects_an_unknown_parameter_before_computing(tmp_path):
    with pytest.raises(InputError, match=r"cannot sweep 'L9'.*L0, L1, L2, L3, L4"):
        sweep("fivebar", ["L9=1:2:2"], out_dir=tmp_path, **FAST)
    assert not (tmp_path / "parts").exists()


@pytest.mark.parametrize("text, message", [
    ("L1", "write NAME=LO:HI:COUNT"),
    ("L1=5:4:3", "need LO < HI"),
    ("L1=5:9:1", "COUNT must be >= 2"),
    ("L1=5:9:x", "COUNT must be a whole number"),
    ("L1=a:9:3", "'a' is not a number"),
    ("L1=1:2:3:4", "the range must be"),
])
def test_invalid_ranges(text, message):
    with pytest.raises(InputError, match=message):
        parse_range(text)


def test_range_forms():
    assert parse_range("L1=5:9:21").count == 21
    assert parse_range("obstacles[0].center[1]=-2:2").count is None
    fixed = parse_range("joint_limits[0][0]=-90deg")
    assert fixed.fixed and fixed.low == pytest.approx(-math.pi / 2, abs=1e-15)


# -------------------------------------------------------------------------------- designs
def test_grid_design_is_every_combination_row_major():
    design = make_design(["L1=5:9:21", "L3=3:7:3", "L2=6"])
    assert len(design) == 63 and design.shape == (21, 3, 1)
    assert design.varying == ["L1", "L3"]
    assert design.values[:4].tolist() == [[5.0, 3.0, 6.0], [5.0, 5.0, 6.0], [5.0, 7.0, 6.0],
                                          [5.2, 3.0, 6.0]]  # 5.2 exactly, not 5.2000000001
    assert sorted(set(design.values[:, 0])) == [float(f"{v:.12g}") for v in
                                                np.linspace(5, 9, 21)]


@pytest.mark.parametrize("kind", ["sobol", "lhs"])
def test_random_designs_fill_the_box_reproducibly(kind):
    design = make_design(["L1=5:9", "L3=3:7", "L2=6"], kind, samples=16, seed=3)
    assert design.values.shape == (16, 3) and design.shape is None
    assert np.all((design.values[:, 0] >= 5) & (design.values[:, 0] <= 9))
    assert np.all((design.values[:, 1] >= 3) & (design.values[:, 1] <= 7))
    assert np.all(design.values[:, 2] == 6)
    # stratified: each of 16 equal slices of every interval holds exactly one point (Sobol'
    # with n = 2^4 has this balance too)
    for column, low in ((0, 5), (1, 3)):
        strata = np.floor((design.values[:, column] - low) / 4 * 16).astype(int)
        assert sorted(strata) == list(range(16))
    again = make_design(["L1=5:9", "L3=3:7", "L2=6"], kind, samples=16, seed=3)
    other = make_design(["L1=5:9", "L3=3:7", "L2=6"], kind, samples=16, seed=4)
    assert np.array_equal(design.values, again.values)
    assert not np.array_equal(design.values, other.values)


@pytest.mark.parametrize("args, message", [
    ((["L1=5:9"], "grid"), "a grid needs NAME=LO:HI:COUNT"),
    ((["L1=5:9:3"], "sobol", 8), "COUNT is for --design grid"),
    ((["L1=5:9"], "lhs"), "needs --samples N"),
    ((["L1=5:9:3"], "grid", 8), "--samples is for random designs"),
    ((["L1=5:9:3", "L1=1:2:2"], "grid"), "given more than once: L1"),
    ((["L1=5:9:3"], "halton"), "unknown design 'halton'; allowed: grid, sobol, lhs"),
])
def test_invalid_designs_are_refused(args, message):
    with pytest.raises(InputError, match=message):
        make_design(*args)


# ---------------------------------------------------------------------------------- paths
def test_paths_files_json_and_text(tmp_path):
    json_file = tmp_path / "paths.json"
    json_file.write_text(json.dumps({"paths": {"EFG": EFG, "CD": CD}}), encoding="utf-8")
    text_file = tmp_path / "paths.txt"
    text_file.write_text("# the paper's paths\nEFG: 3,5 6,5 10,4\nCD: 4,6 10,4  # feasible\n",
                         encoding="utf-8")
    for source in (json_file, text_file, {"EFG": EFG, "CD": CD}):
        paths = read_paths(source, load_robot("fivebar"))
        assert list(paths) == ["EFG", "CD"]
        assert paths["EFG"].tolist() == EFG and paths["CD"].tolist() == CD


@pytest.mark.parametrize("content, message", [
    ('{"E F": [[1, 2]]}', "must be an identifier"),
    ('{"EFG": [[1, 2, 3]]}', "points of 2 coordinates"),
    ("EFG 3,5 6,5", "write NAME: x,y x,y"),
    ("", "holds no path"),
])
def test_invalid_paths_files(tmp_path, content, message):
    path = tmp_path / "paths"
    path.write_text(content, encoding="utf-8")
    with pytest.raises(InputError, match=message):
        read_paths(path, load_robot("fivebar"))


def test_path_names_must_not_clash_with_columns(tmp_path):
    with pytest.raises(InputError, match=r"path name.*W.*clash"):
        sweep("fivebar", ["L1=6:8:2"], paths={"W": EFG}, out_dir=tmp_path, **FAST)


# ------------------------------------------------------------------------------ one design
def test_design_record_matches_the_aspect_map_and_certificates():
    robot = load_robot("fivebar")
    amap = free_aspects(robot, depth=7, joint_space=True)
    certs = {"EFG": certify_path(robot, np.array(EFG), aspect_map=amap),
             "CD": certify_path(robot, np.array(CD), aspect_map=amap)}
    record = design_record(amap, certs)
    assert record["free_aspects"] == len(amap.aspects) == 10  # the paper's count
    assert record["plain_aspects"] == len(amap.plain_aspects)
    assert (record["W"], record["W_inner"], record["W_outer"]) == amap.workspace_measure
    assert record["Q_F"] == amap.free_joint_space_measure[0]
    assert record["largest_free_aspect"] == max(a.w_measure for a in amap.aspects)
    assert record["W_inner"] <= record["W"] <= record["W_outer"]
    assert record["EFG"] is False and record["EFG_charts"] == ""  # the paper's point
    assert record["CD"] is True and record["CD_aspect"] == certs["CD"].aspect
    chosen = certs["CD"].candidates[certs["CD"].chart_index]
    assert record["CD_min_det"] == chosen.min_det > 0
    assert record["CD_min_clearance"] == chosen.min_clearance > 0
    assert record["EFG_min_det"] is None and record["EFG_min_clearance"] is None
    assert record["CD_charts"] == "; ".join(
        f"({','.join('+' if m > 0 else '-' for m in c.working_mode)}) "
        f"det{'+' if c.det_sign > 0 else '-'}" for c in certs["CD"].candidates if c.feasible)
    # the certified map's proven counts and the certificates' proofs fill their columns
    document = amap.to_json()
    lows = sum(entry["count_range"][0] for entry in document["aspect_counts"])
    highs = sum(entry["count_range"][1] for entry in document["aspect_counts"])
    assert (record["free_aspects_lo"], record["free_aspects_hi"]) == (lows, highs)
    assert record["certified"] is document["certified"]
    assert record["CD_proof"] is True and record["EFG_proof"] is True


def test_design_record_reports_certified_count_ranges_when_the_map_has_them(monkeypatch):
    amap = free_aspects(load_robot("fivebar"), depth=5, joint_space=False)
    plain_json = amap.to_json

    def certified_json():
        document = plain_json()
        for entry in document["aspect_counts"]:
            entry["count_range"] = [entry["free_aspects"], entry["free_aspects"] + 1]
        return {**document, "certified": False}

    monkeypatch.setattr(type(amap), "to_json", lambda self: certified_json())  # (maps are frozen)
    record = design_record(amap, {}, joint_space=False)
    charts = len(amap.charts)
    assert (record["free_aspects_lo"], record["free_aspects_hi"]) == (
        len(amap.aspects), len(amap.aspects) + charts)
    assert record["certified"] is False and record["Q"] is None


def test_invalid_and_failing_designs_become_rows():
    robot = load_robot("fivebar").to_json()
    task = {"key": "k", "robot": {**robot, "L0": 40.0}, "settings": FAST, "paths": {}}
    row = evaluate_design(task)
    assert row["error_kind"] == "invalid_design" and "cannot close" in row["error"]
    assert "free_aspects" not in row and row["seconds"] >= 0  # results null in the table
    broken = evaluate_design({**task, "robot": robot, "settings": {**FAST, "bogus": 1}})
    assert broken["error_kind"] == "internal" and broken["error"].startswith("TypeError")


# ---------------------------------------------------------------------------------- sweeps
@pytest.fixture(scope="module")
def small_sweep(tmp_path_factory):
    """L0 x L1 on a 3 x 2 grid; L0 = 40 cannot close; EFG and CD certified in each."""
    out = tmp_path_factory.mktemp("sweep")
    return sweep("fivebar", ["L0=8:40:3", "L1=6:8:2"], paths={"EFG": EFG, "CD": CD},
                 out_dir=out, depth=5)


def test_sweep_table_columns_and_rows(small_sweep):
    table = small_sweep.table
    assert table.column_names[:12] == ["L0", "L1", *ISSUE_COLUMNS, "EFG", "CD", "seconds"]
    assert table.column_names[12:14] == ["error", "robot"]
    rows = table.to_pylist()
    assert [(r["L0"], r["L1"]) for r in rows] == [(8, 6), (8, 8), (24, 6), (24, 8), (40, 6),
                                                  (40, 8)]
    invalid = [r for r in rows if r["L0"] == 40]
    assert all("cannot close" in r["error"] and r["free_aspects"] is None for r in invalid)
    valid = rows[0]
    assert valid["error"] is None and json.loads(valid["robot"])["L1"] == 6.0
    amap = free_aspects(load_robot(json.loads(valid["robot"])), depth=5)
    assert valid["free_aspects"] == len(amap.aspects)
    assert valid["W"] == amap.workspace_measure[0] and valid["Q"] == amap.joint_space_measure[0]
    assert valid["design"] == 0 and rows[-1]["design"] == 5
    # the preset's row is kept for the atlases
    assert small_sweep.preset["L0"] == 8 and small_sweep.preset["free_aspects"] >= 1


def test_sweep_files_are_the_table(small_sweep):
    import pyarrow.csv as pcsv
    import pyarrow.parquet as pq

    files = small_sweep.files
    assert _rows(pq.read_table(files["table"])) == _rows(small_sweep.table)
    csv = pcsv.read_csv(files["csv"])
    assert csv.column_names == small_sweep.table.column_names
    assert csv.column("W").to_pylist()[:2] == small_sweep.table.column("W").to_pylist()[:2]
    loaded = SweepResult.load(small_sweep.out_dir)
    assert _rows(loaded.table) == _rows(small_sweep.table)
    assert loaded.design.shape == (3, 2) and loaded.preset["L1"] == 7.0


def test_rerun_skips_every_design(small_sweep):
    seen = []
    again = sweep("fivebar", ["L0=8:40:3", "L1=6:8:2"], paths={"EFG": EFG, "CD": CD},
                  out_dir=small_sweep.out_dir, depth=5, on_record=seen.append)
    assert seen == [] and again.computed == 0 and again.reused == 6
    assert _rows(again.table) == _rows(small_sweep.table)


@pytest.mark.slow  # (every line also run by the fast tests)
def test_other_settings_are_other_designs(tmp_path):
    first = sweep("fivebar", ["L1=6:8:2"], out_dir=tmp_path, **FAST)
    second = sweep("fivebar", ["L1=6:8:2"], out_dir=tmp_path, depth=6, joint_space=False)
    assert first.computed == 2 and second.computed == 2 and second.reused == 0
    assert set(first.table.column("key").to_pylist()).isdisjoint(
        second.table.column("key").to_pylist())


@pytest.mark.slow
def test_interrupted_sweep_keeps_whole_rows_and_resumes(tmp_path):
    params = ["L1=6:8:3", "L3=4:6:2"]  # 6 designs; the preset (7, 5) is not one of them

    arrived = []

    def interrupt(record):
        arrived.append(record)
        if len(arrived) == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        sweep("fivebar", params, out_dir=tmp_path / "run", flush_rows=2, on_record=interrupt,
              **FAST)
    store = SweepStore(tmp_path / "run")
    stored = store.read_parts()
    assert stored.num_rows == 4  # the preset and the 3 rows computed before the interrupt
    assert all(row["W"] is not None and row["error"] is None for row in stored.to_pylist())
    assert not store.table_path.exists()  # no table from a run that did not finish
    assert [p.name for p in store.parts.iterdir() if not p.name.startswith("part-")] == []
    # a part file cut off by a crash stays a temporary (dot) name, and is never read
    (store.parts / ".part-99.parquet.tmp").write_bytes(b"PAR1 half a file")
    seen = []
    resumed = sweep("fivebar", params, out_dir=tmp_path / "run", on_record=seen.append, **FAST)
    assert len(seen) == 3 and resumed.reused == 3 and resumed.computed == 3
    whole = sweep("fivebar", params, out_dir=tmp_path / "whole", **FAST)
    assert _rows(resumed.table) == _rows(whole.table)


def test_internal_errors_are_retried():
    store_rows = [{"key": "a", "error": "x", "error_kind": "internal"},
                  {"key": "b", "error": "y", "error_kind": "invalid_design"},
                  {"key": "c", "error": None, "error_kind": None}]
    import tempfile

    with tempfile.TemporaryDirectory() as directory:
        store = SweepStore(directory)
        store.append(store_rows, [])
        assert store.done_keys() == {"b", "c"}


@pytest.mark.slow
def test_local_processes_and_a_dask_cluster_give_identical_tables(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    params = ["L1=6:8:2", "L3=4:6:2"]
    paths = {"EFG": EFG}
    inline = sweep("fivebar", params, paths=paths, out_dir=tmp_path / "inline", **FAST)
    spawned = sweep("fivebar", params, paths=paths, out_dir=tmp_path / "jobs", jobs=2, **FAST)
    with distributed.LocalCluster(n_workers=1, processes=False, threads_per_worker=2,
                                  dashboard_address=None) as cluster:
        dask = sweep("fivebar", params, paths=paths, out_dir=tmp_path / "dask",
                     scheduler=cluster.scheduler_address, **FAST)
    assert spawned.workers == 2 and dask.workers == 2
    assert _rows(inline.table) == _rows(spawned.table) == _rows(dask.table)


def test_jobs_and_a_scheduler_together_are_refused_before_any_work(tmp_path):
    with pytest.raises(InputError, match=r"give jobs \(local processes\) or a scheduler "
                                         r"\(dask\), not both"):
        sweep("fivebar", ["L1=6:8:2"], out_dir=tmp_path / "x", jobs=2,
              scheduler="tcp://nowhere:1", **FAST)
    assert not (tmp_path / "x").exists()


# ---------------------------------------------------------------------------------- atlases
def _is_png(path) -> bool:
    return path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 10_000


def test_atlases_of_two_parameters(small_sweep, tmp_path):
    files = atlas_figures(small_sweep, tmp_path)
    assert [f.name for f in files] == ["atlas.png", "pareto.png", "pareto.csv"]
    assert _is_png(files[0]) and _is_png(files[1])
    front = files[2].read_text(encoding="utf-8").splitlines()
    assert front[0].startswith('"L0","L1","free_aspects"') and len(front) >= 2


def test_atlases_of_one_and_three_parameters(tmp_path):
    one = sweep("fivebar", ["L1=6:8:3"], paths={"CD": CD}, out_dir=tmp_path / "one", **FAST)
    assert [f.name for f in atlas_figures(one)] == ["atlas.png"]
    three = sweep("fivebar", ["L1=6:8", "L3=4:6", "L2=6:8"], design="lhs", samples=4,
                  out_dir=tmp_path / "three", **FAST)
    files = atlas_figures(three, pareto_against="min:L1")
    assert [f.name for f in files] == ["pareto.png", "pareto.csv"] and _is_png(files[0])
    with pytest.raises(InputError, match=r"--pareto-against 'Z'.*W_F"):
        atlas_figures(three, pareto_against="Z")


def test_pareto_front_against_brute_force():
    rng = np.random.default_rng(5)
    x, y = rng.random(200), rng.random(200)
    x[7] = np.nan
    for maximize in ((True, True), (False, True)):
        sx = x if maximize[0] else -x
        expected = [i for i in range(200) if np.isfinite(x[i]) and not any(
            (sx[j] >= sx[i] and y[j] >= y[i]) and (sx[j] > sx[i] or y[j] > y[i])
            for j in range(200) if np.isfinite(x[j]))]
        front = pareto_front(x, y, maximize)
        assert sorted(front.tolist()) == expected
        assert np.all(np.diff(x[front]) > 0)


# ---------------------------------------------------------------------------------- command
def _args(argv: list[str]) -> argparse.Namespace:
    """``moveplan sweep ARGV`` as the command line parses it (its --json included)."""
    return build_parser().parse_args(["sweep", *argv])


@pytest.mark.slow
def test_command_prints_a_summary_and_writes_json(tmp_path, capsys):
    paths = tmp_path / "paths.txt"
    paths.write_text("EFG: 3,5 6,5 10,4\n", encoding="utf-8")
    report = tmp_path / "sweep.json"
    args = _args(["fivebar", "--param", "L1=6:8:2", "--param", "L3=4:6:2",
                  "--paths", str(paths), "--depth", "5", "--no-joint-space",
                  "--out", str(tmp_path / "out"), "--quiet",
                  "--json", str(report)])
    sweep_command.run(args)
    out = capsys.readouterr().out
    assert "4 designs (grid over L1=6:8:2, L3=4:6:2); 4 computed" in out
    assert "path EFG: feasible in" in out and "atlas.png" in out
    document = json.loads(report.read_text(encoding="utf-8"))
    assert document["command"] == "sweep" and document["designs"] == 4
    assert document["settings"] == {"depth": 5, "min_depth": 5, "q_depth": 5,
                                    "joint_space": False}
    assert {k for k in document["files"]} == {"table", "csv", "manifest"}
    assert all(p.endswith(("atlas.png", "pareto.png", "pareto.csv")) for p in document["atlas"])
    assert document["path_feasible"]["EFG"] == sum(
        bool(v) for v in SweepResult.load(tmp_path / "out").table.column("EFG").to_pylist())


def test_command_checks_the_pareto_column_before_computing(tmp_path):
    args = _args(["fivebar", "--param", "L1=6:8:2", "--param", "L3=4:6:2",
                  "--pareto-against", "min:L9", "--out", str(tmp_path)])
    with pytest.raises(InputError, match="min:L9"):
        sweep_command.run(args)
    assert not (tmp_path / "parts").exists()


def test_command_json_to_stdout_only(tmp_path, capsys):
    args = _args(["fivebar", "--param", "L1=6:8:2", "--depth", "5",
                  "--no-joint-space", "--no-atlas", "--out", str(tmp_path),
                  "--json", "-"])
    sweep_command.run(args)
    document = json.loads(capsys.readouterr().out)
    assert document["atlas"] == [] and document["computed"] == 2


# ------------------------------------------------------------------- --out mistakes, damage
SMALL = ["sweep", "fivebar", "--param", "L1=6:8:2", "--depth", "4", "--no-joint-space",
         "--no-atlas", "--quiet"]


def _one_line(capsys) -> str:
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "Traceback" not in err and "internal" not in err, err
    return err


@pytest.fixture
def no_design(monkeypatch):
    """Fail the test if any design (the preset's first) is computed."""
    def computed(*_, **__):
        raise AssertionError("a design was computed before the directory was checked")

    monkeypatch.setattr("moveplan.sweep.run.evaluate_design", computed)


@pytest.mark.parametrize("case, message", [
    ("file", "exists and is not a directory"),
    ("/dev/null", "exists and is not a directory"),
    ("/proc/self", "cannot write into"),
    ("parts is a file", "parts' exists and is not a directory"),
    ("file inside a file", "not a directory"),
])
def test_out_mistakes_are_one_line_and_exit_2_before_any_work(tmp_path, capsys, no_design,
                                                               case, message):
    from moveplan.cli import main

    (tmp_path / "file").write_text("x")
    (tmp_path / "with_parts").mkdir()
    (tmp_path / "with_parts" / "parts").write_text("x")
    out = {"file": str(tmp_path / "file"), "parts is a file": str(tmp_path / "with_parts"),
           "file inside a file": str(tmp_path / "file" / "out")}.get(case, case)
    assert main([*SMALL, "--out", out]) == 2
    assert message in _one_line(capsys)


def test_the_library_names_the_path_too(tmp_path, no_design):
    (tmp_path / "parts").write_text("x")
    with pytest.raises(InputError, match="parts' exists and is not a directory"):
        sweep("fivebar", ["L1=6:8:2"], out_dir=tmp_path, **FAST)
    with pytest.raises(InputError, match="exists and is not a directory"):
        sweep("fivebar", ["L1=6:8:2"], out_dir=tmp_path / "parts", **FAST)


def test_a_read_only_sweep_directory_is_one_line(tmp_path, capsys, no_design):
    import os

    from moveplan.cli import main

    if os.geteuid() == 0:
        pytest.skip("root writes into read-only directories (/proc/self is tested instead)")
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    try:
        assert main([*SMALL, "--out", str(locked)]) == 2
        assert "cannot write into" in _one_line(capsys)
    finally:
        locked.chmod(0o755)


@pytest.mark.parametrize("damage", ["garbage", "cut short", "another table"])
def test_a_damaged_part_is_set_aside_said_on_stderr_and_redone(tmp_path, capsys, damage):
    import pyarrow as pa
    import pyarrow.parquet as pq

    from moveplan.cli import main

    out = tmp_path / "out"
    assert main([*SMALL, "--out", str(out)]) == 0
    capsys.readouterr()
    store = SweepStore(out)
    (part,) = store.part_files()
    whole = _rows(store.read_results())
    if damage == "garbage":
        part.write_bytes(b"not parquet at all")
    elif damage == "cut short":
        part.write_bytes(part.read_bytes()[: part.stat().st_size // 2])
    else:
        pq.write_table(pa.table({"x": [1, 2]}), part)
    assert main([*SMALL, "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert captured.err.startswith("moveplan: note: part file ")
    assert "damaged" in captured.err and "computed again" in captured.err
    assert len(captured.err.splitlines()) == 1
    assert "2 computed, 0 already done" in captured.out  # (and the preset, not a design)
    assert main([*SMALL, "--out", str(out)]) == 0  # a damaged part never blocks a resume
    captured = capsys.readouterr()
    assert captured.err == "" and "0 computed, 2 already done" in captured.out
    assert _rows(store.read_results()) == whole
    assert (store.parts / f"damaged-{part.name}").exists()


def test_two_processes_and_a_dask_client_give_the_inline_table(tmp_path):
    """The pools of sweep.execute on two designs: two local processes, and a dask client
    handed in (the caller's, which the sweep leaves open), give the inline run's rows."""
    distributed = pytest.importorskip("dask.distributed")
    params = ["L1=6:8:2"]
    inline = sweep("fivebar", params, paths={"EFG": EFG}, out_dir=tmp_path / "inline", **FAST)
    spawned = sweep("fivebar", params, paths={"EFG": EFG}, out_dir=tmp_path / "jobs", jobs=2,
                    **FAST)
    with distributed.Client(processes=False, n_workers=1, threads_per_worker=2,
                            dashboard_address=None) as client:
        dask = sweep("fivebar", params, paths={"EFG": EFG}, out_dir=tmp_path / "dask",
                     scheduler=client, **FAST)
        assert client.status == "running"
    assert spawned.workers == 2 and dask.workers == 2
    assert _rows(inline.table) == _rows(spawned.table) == _rows(dask.table)
    assert "path EFG: feasible in 0 of 2 valid designs (preset: infeasible)" in (
        inline.summary())
