"""The aspect-map cache of ``moveplan plan`` (issue 27, item 14): maps are kept on disk keyed
by the robot's fingerprint and the map settings, written atomically, recomputed when damaged,
skipped with --no-cache."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from moveplan.aspects import cache
from moveplan.aspects.cache import cache_dir, cached_aspect_map, map_settings
from moveplan.cli import main
from moveplan.robots import load_robot


def test_the_cache_directory_follows_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("MOVEPLAN_CACHE_DIR", str(tmp_path / "mine"))
    assert cache_dir() == tmp_path / "mine"
    monkeypatch.delenv("MOVEPLAN_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache_dir() == tmp_path / "xdg" / "moveplan"
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert cache_dir() == tmp_path / "home" / ".cache" / "moveplan"


def test_the_settings_are_plans_default_map():
    assert map_settings(load_robot("fivebar")) == {
        "method": "certified", "depth": 9, "min_depth": 6, "q_depth": 9, "joint_space": False}
    assert map_settings(load_robot("delta"))["depth"] == load_robot("delta").aspect_depth


def _same_map(a, b) -> None:
    for pool in ("aspects", "plain_aspects"):  # as JSON text: NaN (no Q measure) equals NaN
        assert json.dumps([x.to_json() for x in getattr(a, pool)]) == \
            json.dumps([x.to_json() for x in getattr(b, pool)])
    for key, value in a.w_tree.to_arrays().items():
        assert np.array_equal(value, b.w_tree.to_arrays()[key]), key


@pytest.fixture
def shallow(monkeypatch):
    """The cache's default map made shallow (depth 5): the same entries, computed in 0.1 s."""
    settings = cache.map_settings

    def shallow_settings(robot, joint_space=False):
        return {**settings(robot, joint_space), "depth": 5, "min_depth": 3, "q_depth": 5}

    monkeypatch.setattr(cache, "map_settings", shallow_settings)


def test_a_map_is_computed_once_then_read(tmp_path, shallow):
    robot = load_robot("fivebar")
    first = cached_aspect_map(robot, directory=tmp_path)
    assert first.source == "computed" and first.path.parent == tmp_path
    assert first.path.is_file() and not [p for p in tmp_path.iterdir() if p != first.path]
    again = cached_aspect_map(robot, directory=tmp_path)
    assert again.source == "cache" and again.path == first.path
    _same_map(first.amap, again.amap)
    # another parameter is another robot: another entry
    other = cached_aspect_map(load_robot({**robot.to_json(), "L1": 7.5}), directory=tmp_path)
    assert other.source == "computed" and other.path != first.path
    assert len(list(tmp_path.glob("*.npz"))) == 2


def test_a_damaged_entry_is_recomputed_and_replaced(tmp_path, shallow):
    robot = load_robot("fivebar")
    entry = cached_aspect_map(robot, directory=tmp_path)
    good = entry.path.read_bytes()
    for damage in (b"", b"not a zip file", good[: len(good) // 2]):
        entry.path.write_bytes(damage)
        again = cached_aspect_map(robot, directory=tmp_path)
        assert again.source == "computed" and again.path == entry.path
        _same_map(entry.amap, again.amap)
        assert cached_aspect_map(robot, directory=tmp_path).source == "cache"


def test_an_entry_of_another_robot_or_other_settings_is_not_used(tmp_path, shallow):
    robot = load_robot("fivebar")
    entry = cached_aspect_map(robot, directory=tmp_path)
    from moveplan.aspects import free_aspects

    # a file under this entry's name that holds another robot's map, or a shallower one
    for wrong in (free_aspects(load_robot({**robot.to_json(), "L0": 8.5}), depth=5,
                               min_depth=3, joint_space=False),
                  free_aspects(robot, depth=4, min_depth=3, joint_space=False)):
        wrong.save(entry.path)
        again = cached_aspect_map(robot, directory=tmp_path)
        assert again.source == "computed"
        _same_map(entry.amap, again.amap)


def test_entries_of_older_code_are_removed(tmp_path, monkeypatch, shallow):
    robot = load_robot("fivebar")
    monkeypatch.setattr(cache, "_code_digest", lambda: "0" * 64)
    old = cached_aspect_map(robot, directory=tmp_path)
    monkeypatch.setattr(cache, "_code_digest", lambda: "1" * 64)
    new = cached_aspect_map(robot, directory=tmp_path)
    assert new.source == "computed" and new.path != old.path
    assert not old.path.exists() and new.path.exists()


def test_an_unwritable_cache_still_gives_the_map(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("a file where the cache directory should be")
    entry = cached_aspect_map(load_robot("fivebar"), directory=blocker / "moveplan")
    assert entry.source == "computed, not cached" and "cannot write the cache" in entry.note
    assert len(entry.amap.aspects) == 10


# ------------------------------------------------------------------------------ the command
PLAN = ["plan", "fivebar", "--start", "4,6", "--goal", "10,4", "--seed", "1", "--quiet"]


def _plan(capsys, *extra) -> dict:
    assert main([*PLAN, *extra, "--json", "-"]) == 0
    return json.loads(capsys.readouterr().out)


def test_plan_caches_its_map_and_says_so(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("MOVEPLAN_CACHE_DIR", str(tmp_path))
    answer = tmp_path / "first.json"
    assert main([*PLAN, "--json", str(answer)]) == 0  # (the words, and the answer in a file)
    assert "aspect map: built and cached for the next call (" in capsys.readouterr().out
    first = json.loads(answer.read_text())
    assert first["status"] == "solved"
    assert first["aspect_map"]["source"] == "computed"
    path = Path(first["aspect_map"]["path"])
    assert path.parent == tmp_path and path.is_file()
    second = _plan(capsys)
    assert second["aspect_map"] == {"source": "cache", "path": str(path), "note": None}
    assert second["status"] == "solved" and second["path"] == first["path"]
    assert main(PLAN) == 0
    assert f"aspect map: read from the cache ({path})" in capsys.readouterr().out


@pytest.mark.slow
def test_no_cache_and_a_given_map_leave_the_cache_alone(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("MOVEPLAN_CACHE_DIR", str(tmp_path / "cache"))
    done = _plan(capsys, "--no-cache")
    assert done["status"] == "solved"
    assert done["aspect_map"]["source"] == "computed, not cached (--no-cache)"
    from moveplan.aspects import free_aspects

    saved = tmp_path / "map.npz"
    free_aspects(load_robot("fivebar"), depth=8, joint_space=False).save(saved)
    given = _plan(capsys, "--aspects", str(saved))
    assert given["aspect_map"] == {"source": "file", "path": str(saved), "note": None}
    assert not (tmp_path / "cache").exists()


@pytest.mark.parametrize("bad, message", [
    (["--planner", "NoSuchPlanner"], "NoSuchPlanner"),
    (["--time", "0"], "time must be"),
    (["--sampler", "uniform", "--seed", "0"], "seed must be"),
])
def test_bad_options_fail_before_a_map_is_built(tmp_path, monkeypatch, capsys, bad, message):
    monkeypatch.setenv("MOVEPLAN_CACHE_DIR", str(tmp_path))

    def no_map(*args, **kwargs):
        raise AssertionError("a map was built before the options were checked")

    monkeypatch.setattr("moveplan.aspects.compute.free_aspects", no_map)
    assert main(["plan", "fivebar", "--start", "4,6", "--goal", "10,4", *bad]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and message in err
    assert not list(tmp_path.iterdir())


def test_help_says_where_the_cache_is(capsys):
    with pytest.raises(SystemExit):
        main(["plan", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "--no-cache" in text and "~/.cache/moveplan" in text
    assert "$MOVEPLAN_CACHE_DIR" in text and "moveplan aspects ROBOT --out DIR" in text
