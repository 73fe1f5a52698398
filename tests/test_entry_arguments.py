"""The public entry points take what load_robot takes, and check their arguments' types up front
(issue 27.9).

``free_aspects("fivebar")``, ``certify_path("fivebar", path)``, ``plan("fivebar", ...)`` and a map
path given as ``aspect_map`` raised AttributeError. Every entry point (free_aspects,
certify_path, plan, configurations_at, benchmark, sweep) now takes a robot, a preset name, a
robot-file path or a robot-file dict for the robot, an AspectMap or a map file path for
``aspect_map``, and raises a MoveplanError saying what an argument takes for anything else,
before any work.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from moveplan.aspects import AspectMap, free_aspects
from moveplan.certify import certify_path
from moveplan.errors import FileFormatError, InputError, MoveplanError, RobotDefinitionError
from moveplan.geometry.pose import configurations_at
from moveplan.planning import plan
from moveplan.robots import FiveBar, fingerprint, load_robot

FIVEBAR = {"type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 5, "L4": 5}
CD = [[4.0, 6.0], [10.0, 4.0]]


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """A coarse five-bar map (W only), its file, and the robot as a file."""
    folder = tmp_path_factory.mktemp("entry")
    amap = free_aspects(load_robot("fivebar"), depth=6, joint_space=False)
    amap.save(folder / "aspects.npz")
    robot_file = folder / "fivebar.json"
    robot_file.write_text(json.dumps(FIVEBAR))
    return amap, folder / "aspects.npz", robot_file


def _robots(small):
    """The four spellings of the paper's five-bar."""
    _, _, robot_file = small
    return ["fivebar", FIVEBAR, str(robot_file), robot_file, load_robot("fivebar")]


def test_free_aspects_takes_what_load_robot_takes(small):
    reference = fingerprint(load_robot("fivebar"))
    for spec in _robots(small):
        amap = free_aspects(spec, depth=4, joint_space=False)
        assert isinstance(amap, AspectMap) and fingerprint(amap.robot) == reference


def test_certify_path_takes_what_load_robot_takes_and_a_map_file(small):
    amap, map_file, _ = small
    for spec in _robots(small):
        cert = certify_path(spec, CD)
        assert cert.feasible and cert.proof and cert.working_mode == (1, 1)
    named = certify_path("fivebar", CD, aspect_map=amap).aspect
    assert named is not None
    for given in (map_file, str(map_file), str(map_file).encode()):
        assert certify_path("fivebar", CD, aspect_map=given).aspect == named


def test_plan_takes_what_load_robot_takes_and_a_map_file(small):
    amap, map_file, _ = small
    for spec in _robots(small):  # no planner runs: (4, -6) is in no free aspect of (4, 6)'s
        result = plan(spec, (4, 6), (4, -6), aspect_map=map_file)
        assert result.status == "infeasible" and result.proof
        assert fingerprint(result.aspect_map.robot) == fingerprint(amap.robot)
    solved = plan("fivebar", (4, 6), (10, 4), aspect_map=str(map_file), seed=1, time=1.0)
    assert solved.status == "solved" and solved.verification["certified"]


def test_configurations_at_takes_what_load_robot_takes(small):
    for spec in _robots(small):
        configs = configurations_at(spec, (4.0, 6.0))
        assert sorted(c.working_mode for c in configs) == [(-1, -1), (-1, 1), (1, -1), (1, 1)]


def test_a_map_file_of_another_robot_is_refused(small):
    _, map_file, _ = small
    other = FiveBar(L0=7.0)
    for call in (lambda: certify_path(other, CD, aspect_map=map_file),
                 lambda: plan(other, (4, 6), (10, 4), aspect_map=map_file)):
        with pytest.raises(InputError, match="computed for another robot"):
            call()


def test_a_map_path_that_is_no_map_is_a_file_format_error(tmp_path):
    for content in (None, b"not a zip"):
        path = tmp_path / "missing.npz"
        if content is not None:
            path.write_bytes(content)
        with pytest.raises(FileFormatError, match=str(path)):
            certify_path("fivebar", CD, aspect_map=path)


JUNK = [3, 2.5, True, [], {}, np.array([1.0, 2.0]), object(), math.nan]


@pytest.mark.parametrize("junk", [*JUNK, None, "sixbar", b"fivebar"])
@pytest.mark.parametrize("call", ["free_aspects", "certify_path", "plan", "configurations_at",
                                  "benchmark", "sweep"])
def test_a_robot_that_is_none_says_what_a_robot_is(call, junk, tmp_path):
    from moveplan.planning.bench import benchmark
    from moveplan.sweep import sweep

    calls = {"free_aspects": lambda: free_aspects(junk, depth=4, joint_space=False),
             "certify_path": lambda: certify_path(junk, CD),
             "plan": lambda: plan(junk, (4, 6), (10, 4)),
             "configurations_at": lambda: configurations_at(junk, (4, 6)),
             "benchmark": lambda: benchmark(junk, out_dir=tmp_path / "bench"),
             "sweep": lambda: sweep(junk, ["L1=6:7:2"], out_dir=tmp_path / "sweep")}
    with pytest.raises(RobotDefinitionError, match=r"preset|robot file") as caught:
        calls[call]()
    assert "\n" not in str(caught.value)
    assert not (tmp_path / "bench").exists() and not (tmp_path / "sweep").exists()


@pytest.mark.parametrize("junk", [*JUNK, "no-such-file"])
def test_an_aspect_map_that_is_none_says_what_it_takes(junk, small):
    for call in (lambda: certify_path("fivebar", CD, aspect_map=junk),
                 lambda: plan("fivebar", (4, 6), (10, 4), aspect_map=junk)):
        with pytest.raises(MoveplanError) as caught:
            call()
        message = str(caught.value)
        if isinstance(junk, str):
            assert isinstance(caught.value, FileFormatError) and "no-such-file" in message
        else:
            assert message.startswith("aspect_map must be an AspectMap or the path of a map "
                                      "file"), message
            assert type(junk).__name__ in message


def _keyword_cases():
    """(entry point, keyword, junk value, what the message says), each refused up front."""
    from moveplan.planning.bench import benchmark
    from moveplan.sweep import sweep

    fast = {"depth": 3, "min_depth": 2, "joint_space": False}
    entries = {
        "free_aspects": (lambda **k: free_aspects("fivebar", **{**fast, **k}),
                         {"joint_space": "must be True or False", "progress": "True or False",
                          "method": "method must be one of"}),
        "certify_path": (lambda **k: certify_path("fivebar", CD, **k),
                         {"collisions": "must be True or False",
                          "charts": "charts must be a sequence of"}),
        "plan": (lambda **k: plan("fivebar", (4, 6), (10, 4), **k),
                 {"collisions": "True or False", "simplify": "True or False",
                  "progress": "True or False", "space": "unknown state space",
                  "sampler": "unknown sampler"}),
        "benchmark": (lambda **k: benchmark("fivebar", **{"out_dir": "out", **k}),
                      {"planners": "planners must be names|unknown planner",
                       "spaces": "spaces must be names|unknown space",
                       "out_dir": "out_dir must be a file path",
                       "progress": "True or False"}),
        "sweep": (lambda **k: sweep("fivebar", ["L1=6:7:2"], **{**fast, "out_dir": "out", **k}),
                  {"parameters": "parameters must be NAME=LO:HI:COUNT",
                   "design": "design must be one of", "samples": "samples must be a whole",
                   "jobs": "jobs must be a whole number >= 1",
                   "out_dir": "out_dir must be a file path",
                   "paths": "paths must be None, a paths file",
                   "scheduler": "scheduler must be a dask scheduler address",
                   "flush_rows": "flush_rows must be", "flush_seconds": "flush_seconds must be",
                   "on_record": "on_record must be None or a function",
                   "joint_space": "True or False", "progress": "True or False",
                   "depth": "depth must be a whole"}),
    }
    for name, (call, keywords) in entries.items():
        for keyword, message in keywords.items():
            for junk in (3.5, [1.0], np.array([1, 2]), object()):
                if keyword in ("charts", "planners", "spaces") and isinstance(junk, list):
                    continue  # a list is their type; a list of a number is refused elsewhere
                if keyword == "flush_seconds" and isinstance(junk, float):
                    junk = -1.0  # (3.5 s is a flush interval)
                yield pytest.param(call, keyword, junk, message,
                                   id=f"{name}-{keyword}-{type(junk).__name__}")


@pytest.mark.parametrize("call, keyword, junk, message", list(_keyword_cases()))
def test_a_keyword_of_the_wrong_type_says_what_it_takes(call, keyword, junk, message, tmp_path,
                                                        monkeypatch):
    monkeypatch.chdir(tmp_path)  # (benchmark and sweep write to ./out: nothing may be made)
    if keyword == "parameters":
        from moveplan.sweep import sweep

        with pytest.raises(InputError, match=message):
            sweep("fivebar", junk, out_dir="out")
    else:
        with pytest.raises(MoveplanError, match=message) as caught:
            call(**{keyword: junk})
        assert "\n" not in str(caught.value)
    assert list(tmp_path.iterdir()) == []  # refused before any work


def test_one_parameter_text_is_one_parameter(tmp_path):
    """sweep("fivebar", "L1=6:7:2") read the text letter by letter ("--param 'L'")."""
    from moveplan.sweep import sweep

    result = sweep("fivebar", "L1=6:7:2", depth=3, min_depth=2, joint_space=False,
                   out_dir=tmp_path / "sweep")
    assert result.design.names == ["L1"] and result.table.num_rows == 2
