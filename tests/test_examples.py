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


def test_the_assembly_mode_change_is_planned_certified_and_drawn(assembly_mode_change,
                                                                  tmp_path, capsys):
    assert assembly_mode_change.main(str(tmp_path)) == 0
    out = capsys.readouterr().out
    assert "certified: True" in out and "solved" in out
    assert (tmp_path / "assembly_mode_change.png").stat().st_size > 0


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
