"""Planner benchmarking: OMPL logs, the Planner Arena database, the summary, local and dask runs."""

from __future__ import annotations

import csv
import json
import shutil
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("ompl")  # before moveplan.planning, which needs it

from moveplan.errors import MoveplanError
from moveplan.planning.bench import benchmark, load_problems
from moveplan.planning.bench.report import SUMMARY_COLUMNS

PLANNERS = ("RRTConnect", "RRT")
TINY = {"planners": PLANNERS, "spaces": ("projected",), "runs": 2, "time": 0.5}


def _problems(tmp_path: Path, names=("lower_reach",)) -> Path:
    """A user problem file holding some of the shipped problems."""
    chosen = [p for p in load_problems() if p["name"] in names]
    for p in chosen:
        p.pop("aspect")
    path = tmp_path / "problems.json"
    path.write_text(json.dumps({"problems": chosen}), encoding="utf-8")
    return path


def _statistics_script() -> str:
    script = shutil.which("ompl_benchmark_statistics") or str(
        Path(sys.prefix) / "bin" / "ompl_benchmark_statistics")
    if not Path(script).exists():
        pytest.skip("ompl_benchmark_statistics is not installed")
    return script


def _tables(db: Path) -> set[str]:
    with sqlite3.connect(db) as connection:
        return {row[0] for row in connection.execute(
            "SELECT name FROM sqlite_master WHERE type = 'table'")}


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("bench")
    result = benchmark("fivebar", problems=_problems(tmp), out_dir=tmp / "out", jobs=1, **TINY)
    return result


@pytest.mark.slow
def test_default_problem_set_is_solvable():
    from moveplan.planning.bench.problems import choose_aspect, problem_robot
    from moveplan.robots import FiveBar

    problems = load_problems(robot=FiveBar.preset())
    assert 3 <= len(problems) <= 4
    assert any(p["obstacles"] for p in problems)
    aspects = set()
    for problem in problems:
        robot = problem_robot(FiveBar.preset().to_json(), problem)
        _, aspect = choose_aspect(robot, problem)
        aspects.add(aspect.id)
    assert len(aspects) >= 2  # the problems lie in different free aspects


def test_tiny_benchmark_files(tiny):
    out = tiny.out_dir
    log = out / "lower_reach_projected.log"
    assert tiny.logs == [log] and log.exists()
    assert {p.name for p in out.iterdir()} == {
        "lower_reach_projected.log", "lower_reach_projected.console", "benchmark.db",
        "summary.md", "summary.csv", "times_projected.png", "manifest.json"}
    assert sorted(tiny.files) == sorted(out.iterdir())
    assert {"experiments", "plannerConfigs", "runs"} <= _tables(tiny.database)
    with sqlite3.connect(tiny.database) as connection:
        assert connection.execute("SELECT COUNT(*) FROM runs").fetchone()[0] == 4
        names = {row[0] for row in connection.execute("SELECT name FROM plannerConfigs")}
    assert names == {"geometric_RRTConnect", "geometric_RRT"}
    rows = list(csv.DictReader(tiny.summary_csv.open(encoding="utf-8")))
    assert [r["planner"] for r in rows] == list(PLANNERS)
    assert tuple(rows[0]) == SUMMARY_COLUMNS
    assert all(r["runs"] == "2" and r["verify_runs"] == "2" for r in rows)
    text = tiny.summary_md.read_text(encoding="utf-8")
    assert "| lower_reach | projected | RRTConnect |" in text
    assert tiny.cells[0]["seed"] == 1
    summary = tiny.summary()
    assert summary.startswith(tiny.table()) and f"wrote {len(tiny.files)} files" in summary


@pytest.mark.slow
def test_the_benchmarks_files_are_one_set_that_names_its_robot(tiny, tmp_path):
    """The files are written as one set with a manifest (the robot, its fingerprint, each
    file's SHA-256); summary.md, the figures and the JSON name the robot by its fingerprint;
    a second benchmark into the same directory replaces the whole set."""
    import hashlib

    from PIL import Image

    from moveplan.robots import fingerprint, load_robot

    sha256 = fingerprint(load_robot("fivebar"))
    manifest = json.loads((tiny.out_dir / "manifest.json").read_text(encoding="utf-8"))
    assert manifest["command"] == "bench" and manifest["robot_sha256"] == sha256
    for entry in manifest["files"]:
        data = (tiny.out_dir / entry["name"]).read_bytes()
        assert hashlib.sha256(data).hexdigest() == entry["sha256"]
    assert sha256 in tiny.summary_md.read_text(encoding="utf-8")
    with Image.open(tiny.plots[0]) as image:
        assert image.text["Robot sha256"] == sha256
    assert tiny.to_json()["robot_sha256"] == sha256
    out = tmp_path / "again"
    shutil.copytree(tiny.out_dir, out)
    again = benchmark("fivebar", problems=_problems(tmp_path, ("mid_arc",)), out_dir=out,
                      jobs=1, **{**TINY, "planners": ("RRT",), "runs": 1})
    assert {p.name for p in out.iterdir()} == {p.name for p in again.files}
    assert not (out / "lower_reach_projected.log").exists()


def test_a_directory_of_someone_elses_files_is_refused_before_any_cell(tmp_path,
                                                                       monkeypatch):
    from moveplan.errors import InputError

    out = tmp_path / "results"
    out.mkdir()
    (out / "thesis.tex").write_text("mine")
    monkeypatch.setattr("moveplan.planning.bench.run_local",
                        lambda *a, **k: pytest.fail("a cell ran"))
    with pytest.raises(InputError, match="did not write"):
        benchmark("fivebar", problems=_problems(tmp_path), out_dir=out, jobs=1, **TINY)
    assert [p.name for p in out.iterdir()] == ["thesis.tex"]


@pytest.mark.slow
def test_the_cli_keeps_ompls_messages_off_stderr(tmp_path):
    """A successful ``moveplan bench`` prints nothing on stderr (no terminal: no progress bar
    either); OMPL's own messages ("Constraint Jacobian deviates ...", from its space checks in
    the atlas space) go to each cell's ``.console`` file beside its log, and the worker's exit
    with BIT*'s objects alive (about 60 lines of nanobind's leak report) says nothing."""
    out = tmp_path / "out"
    done = subprocess.run(
        [sys.executable, "-m", "moveplan", "bench", "fivebar", "--problems",
         str(_problems(tmp_path)), "--planners", "RRTConnect,BITstar", "--spaces", "atlas",
         "--runs", "1", "--time", "0.3", "--out", str(out)],
        capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stderr == ""
    assert "| lower_reach | atlas | RRTConnect |" in done.stdout
    assert "| lower_reach | atlas | BITstar |" in done.stdout
    console = (out / "lower_reach_atlas.console").read_text(encoding="utf-8")
    assert "Constraint Jacobian" in console


def test_bench_help_names_each_robots_default_problems(capsys):
    from moveplan.cli import main

    with pytest.raises(SystemExit):  # argparse exits after --help
        main(["bench", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for kind, names in (("fivebar", "upper_sweep, lower_reach"), ("rpr3", "left_lift"),
                        ("delta", "sideways, dive, corner")):
        assert f"{kind}: {names}" in text


def test_log_is_accepted_by_ompl_tools(tiny, tmp_path):
    from ompl import tools as ot

    db = tmp_path / "statistics.db"
    done = subprocess.run([_statistics_script(), "-d", str(db), str(tiny.logs[0])],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert {"experiments", "plannerConfigs", "runs"} <= _tables(db)
    again = tmp_path / "again.db"
    ot.readBenchmarkLog(str(again), [str(tiny.logs[0])], False)
    with sqlite3.connect(again) as connection:
        assert connection.execute("SELECT COUNT(*) FROM runs").fetchone()[0] == 4


@pytest.mark.slow
def test_two_jobs_give_the_same_files(tiny, tmp_path):
    two = benchmark("fivebar", problems=_problems(tmp_path), out_dir=tmp_path / "two", jobs=2,
                    **TINY)
    assert sorted(p.name for p in two.files) == sorted(p.name for p in tiny.files)
    assert [(r["problem"], r["space"], r["planner"], r["runs"]) for r in two.rows] == [
        (r["problem"], r["space"], r["planner"], r["runs"]) for r in tiny.rows]


@pytest.mark.parametrize("option", [{"planners": ("RRT", "NoSuchPlanner")},
                                    {"spaces": "projected,curved"}, {"runs": 0},
                                    {"time": -1.0}, {"jobs": 0}])
def test_bad_options_raise(option, tmp_path):
    arguments = {**TINY, **option}
    with pytest.raises(MoveplanError, match=r"allowed|positive|seconds in"):
        benchmark("fivebar", out_dir=tmp_path, **arguments)


@pytest.mark.parametrize("content, match", [
    ("not json", "not valid JSON"),
    ('{"problems": []}', "non-empty list"),
    ('[{"name": "a", "start": [1, 2]}]', "goal"),
    ('[{"name": "a b", "start": [2, -7], "goal": [12, -6]}]', "name"),
    ('[{"name": "a", "start": [2, -7], "goal": [12, -6], "colour": 1}]', "unknown key"),
    ('[{"name": "a", "start": [2, -7, 0], "goal": [12, -6]}]', "2 finite numbers"),
    ('[{"name": "a", "start": [2, -7], "goal": [12, 6]}]', "no free aspect"),
])
def test_bad_problem_file_raises(content, match, tmp_path):
    path = tmp_path / "bad.json"
    path.write_text(content, encoding="utf-8")
    with pytest.raises(MoveplanError, match=match):
        benchmark("fivebar", problems=path, out_dir=tmp_path / "out", **TINY)


def test_cli_rejects_bad_names(capsys):
    from moveplan.cli import main

    assert main(["bench", "fivebar", "--planners", "RRT,Bogus"]) == 2
    assert "Bogus" in capsys.readouterr().err
    assert main(["bench", "fivebar", "--spaces", "flat"]) == 2
    assert "allowed: projected, atlas, tangent" in capsys.readouterr().err


@pytest.mark.slow
def test_cli_bench_json(tmp_path, capsys):
    from moveplan.cli import main

    report = tmp_path / "bench.json"
    # BITstar logs itself as "kBITstar": the summary must still find its runs
    status = main(["bench", "fivebar", "--problems", str(_problems(tmp_path)), "--planners",
                   "BITstar", "--spaces", "projected", "--runs", "1", "--time", "0.3",
                   "--out", str(tmp_path / "out"), "--json", str(report)])
    assert status == 0
    assert "| lower_reach | projected | BITstar | 1 |" in capsys.readouterr().out
    document = json.loads(report.read_text(encoding="utf-8"))
    assert document["command"] == "bench"
    assert [(r["planner"], r["runs"]) for r in document["summary"]] == [("BITstar", 1)]
    assert all(Path(p).exists() for p in document["files"])


@pytest.mark.slow
def test_dask_scheduler(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=1, processes=False, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        result = benchmark("fivebar", problems=_problems(tmp_path), out_dir=tmp_path / "dask",
                           scheduler=cluster.scheduler_address, **TINY)
    assert {"experiments", "plannerConfigs", "runs"} <= _tables(result.database)
    assert [r["planner"] for r in result.rows] == list(PLANNERS)


def test_dask_scheduler_that_does_not_answer(tmp_path, capsys, monkeypatch):
    pytest.importorskip("dask.distributed")
    from moveplan.cli import main
    from moveplan.planning.bench import worker

    monkeypatch.setattr(worker, "SCHEDULER_TIMEOUT", 1.0)
    began = time.perf_counter()
    assert main(["bench", "fivebar", "--problems", str(_problems(tmp_path)), "--planners", "RRT",
                 "--spaces", "projected", "--out", str(tmp_path / "out"), "--scheduler",
                 "tcp://127.0.0.1:1"]) == 2
    assert time.perf_counter() - began < 30
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "cannot reach the dask scheduler" in err
    assert not (tmp_path / "out").exists()  # refused before any cell ran
    with pytest.raises(MoveplanError, match="scheduler"):
        benchmark("fivebar", out_dir=tmp_path / "out", scheduler="no-port-here", **TINY)


@pytest.mark.slow
def test_more_cells_than_workers_reuse_one_worker(tmp_path):
    """One worker (moveplan.core.processes.WorkerPool, which needs nothing newer than Python 3.10's
    multiprocessing) runs every cell, each reseeded, and gives what a worker running that cell
    alone gives (RRTConnect solves these well within the time limit, so runs are seeded
    alike; it stops at its first solution, so a time limit of 5 s only matters on a loaded
    machine, where 0.5 s was seen to end a run unsolved)."""
    options = {**TINY, "planners": ("RRTConnect",), "runs": 1, "time": 5.0}
    both = benchmark("fivebar", problems=_problems(tmp_path, ("lower_reach", "mid_arc")),
                     out_dir=tmp_path / "both", jobs=1, **options)
    alone = benchmark("fivebar", problems=_problems(tmp_path, ("mid_arc",)),
                      out_dir=tmp_path / "alone", jobs=1, **options)
    assert [c["problem"] for c in both.cells] == ["lower_reach", "mid_arc"]
    assert both.cells[1]["verification"][0]["length"] == alone.cells[0]["verification"][0][
        "length"]
