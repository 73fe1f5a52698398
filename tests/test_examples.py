"""The README's examples: they succeed, and say so with their exit status when they cannot."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _example(name: str):
    spec = importlib.util.spec_from_file_location(name, ROOT / "examples" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def assembly_mode_change():
    return _example("rpr3_assembly_mode_change")


@pytest.mark.slow
def test_the_assembly_mode_change_is_planned_certified_and_drawn(assembly_mode_change,
                                                                  tmp_path, capsys):
    assert assembly_mode_change.main(str(tmp_path)) == 0
    out = capsys.readouterr().out
    assert "certified: True" in out and "solved" in out
    assert (tmp_path / "assembly_mode_change.png").stat().st_size > 0
    # the published start pose collides (issue 27, item 11): the example says collisions are
    # ignored, how many states collide and which bodies meet at the start
    assert "collisions ignored (the classical analysis): " in out
    assert "states collide, the start pose among them (platform/base1)" in out


def test_the_assembly_mode_change_exits_1_when_no_seed_gives_a_path(assembly_mode_change,
                                                                     tmp_path, monkeypatch,
                                                                     capsys):
    from moveplan.planning import PlanResult

    tried = []

    def times_out(robot, start, goal, seed=None, **options):
        tried.append(seed)
        return PlanResult(status="timeout", reason="the planner found no path in time")

    monkeypatch.setattr(assembly_mode_change, "free_aspects", lambda *a, **k: None)
    monkeypatch.setattr(assembly_mode_change, "plan", times_out)
    assert assembly_mode_change.main(str(tmp_path / "out")) == 1
    assert tried == list(assembly_mode_change.SEEDS)
    assert "no certified path" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_the_published_start_pose_collides(assembly_mode_change):
    """Why the example must say that it ignores collisions."""
    import numpy as np

    from moveplan.geometry.collision import CollisionChecker
    from moveplan.robots import load_robot

    robot = load_robot("rpr3")
    start = np.array([assembly_mode_change.START])
    q, _ = robot.inverse(start, robot.working_modes()[0])
    assert not CollisionChecker(robot).collision_free(start, q)[0]


def _tree_digest(folder: Path) -> dict[str, tuple[int, int]]:
    return {str(p.relative_to(folder)): (p.stat().st_size, p.stat().st_mtime_ns)
            for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.mark.slow
def test_the_sweep_example_writes_only_where_it_is_told(tmp_path, capsys):
    """examples/sweep_efg.py OUT --side N used to overwrite the tracked docs/ figures (issue
    27, item 10): it writes into OUT and nowhere else."""
    pytest.importorskip("pyarrow")
    docs = _tree_digest(ROOT / "docs")
    examples = _tree_digest(ROOT / "examples")
    module = _example("sweep_efg")
    module.main([str(tmp_path / "out"), "--side", "2", "--jobs", "1"])
    assert _tree_digest(ROOT / "docs") == docs
    assert _tree_digest(ROOT / "examples") == examples
    written = {p.name for p in (tmp_path / "out").iterdir()}
    assert {"atlas.png", "results.parquet", "results.csv", "sweep.json"} <= written
    assert "docs" not in capsys.readouterr().out
