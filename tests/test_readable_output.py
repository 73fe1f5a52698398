"""What a reader sees (issue 13): numbers with significant digits, working modes as (+,-), words
that agree with themselves, nothing unasked on stderr.

A robot in metres (the Delta) must not print ``0.0000``; a feasible verdict names the chart that
holds the path and says why the others fail; an aspect with collisions ignored is not "free".
"""

from __future__ import annotations

import re
import subprocess
import sys

import numpy as np
import pytest

from moveplan.cli import main
from moveplan.core.fmt import interval, number, percent, vector

FIXED_DECIMALS = re.compile(r"\d\.\d*0000\b")  # 0.0000, 1.5000, ...


@pytest.mark.parametrize("value, text", [
    (0.0, "0"), (-0.0, "0"), (0.8, "0.8"), (-0.8, "-0.8"), (250.7788, "250.8"),
    (0.000123456, "0.0001235"), (2.5e-7, "2.5e-07"), (123456.7, "123457"),
    (float("nan"), "nan"), (float("inf"), "inf"), (np.float32(1.5), "1.5"),
])
def test_number_keeps_significant_digits(value, text):
    assert number(value) == text


def test_vectors_intervals_and_percentages():
    assert vector(np.array([0.0, 0.0, -0.8])) == "(0, 0, -0.8)"
    assert interval(0.0, 3.515625) == "[0, 3.516]"
    assert percent(1.128, 1.132) == "99.65 %"
    assert percent(1.0, 0.0) == "-"


def test_pose_of_the_delta_prints_no_fixed_decimals(capsys):
    assert main(["pose", "delta", "--X", "0,0,-0.8"]) == 0
    out = capsys.readouterr().out
    assert "pose X = (0, 0, -0.8)" in out
    assert "0.0000" not in out and not FIXED_DECIMALS.search(out), out
    assert "(-,-,-)" in out


@pytest.mark.slow
def test_aspect_summary_of_the_delta_prints_no_fixed_decimals():
    from moveplan.aspects import free_aspects
    from moveplan.robots import load_robot

    text = free_aspects(load_robot("delta"), depth=3, joint_space=False).summary()
    assert "0.0000" not in text and not FIXED_DECIMALS.search(text), text
    assert "(-,-,-) det-" in text


def test_a_feasible_verdict_names_its_chart_and_why_the_others_fail(robot, amap):
    from moveplan.certify import certify_path

    cert = certify_path(robot, np.array([[4.0, 6.0], [10.0, 4.0]]), aspect_map=amap)
    line = cert.headline()
    assert line.startswith(f"FEASIBLE in aspect A{cert.aspect} of chart (+,+) det+"), line
    assert "the other charts fail: " in line and "collision in " in line
    assert "parallel singularity in " in line
    assert "violations" not in line  # "FEASIBLE ... (chart violations: ...)" contradicted itself
    summary = cert.summary().splitlines()
    assert summary[0] == line and summary[2].startswith("  (+,+) det+: feasible")  # chosen first
    assert "0.0000" not in cert.summary()


def test_an_infeasible_verdict_says_no_chart_holds_the_path(robot, amap):
    from moveplan.certify import certify_path

    cert = certify_path(robot, np.array([[4.0, 0.5], [4.0, -0.5]]), aspect_map=amap)
    assert cert.headline().startswith("INFEASIBLE: no chart holds the whole path; ")


def test_plan_ignoring_collisions_does_not_call_its_aspect_free(robot, amap):
    from moveplan.planning import plan

    result = plan(robot, (4, 6), (10, 4), aspect_map=amap, seed=1, collisions=False)
    assert result.solved, result.reason
    text = result.summary()
    assert "free" not in text, text
    assert f"aspect A{result.aspect} (collisions ignored)" in result.reason
    assert "X = (4, 6)" in text
    assert result.to_json()["collisions"] is False


@pytest.mark.slow
def test_bench_summary_explains_the_verify_columns(tmp_path):
    from moveplan.planning.bench import benchmark

    problems = [{"name": "lower_reach", "start": [2.0, -7.0], "goal": [12.0, -6.0]}]
    result = benchmark("fivebar", problems=problems, planners=("RRTConnect",),
                       spaces=("projected",), runs=1, time=0.3, out_dir=tmp_path)
    text = " ".join(result.summary().split())
    assert "verify_solved of verify_runs counts separate re-runs" in text
    assert "can differ from success_rate" in text
    assert "can differ from success_rate" in " ".join(result.summary_md.read_text().split())


@pytest.mark.slow
@pytest.mark.parametrize("space", ["projected", "atlas", "tangent"])
def test_a_successful_plan_prints_nothing_on_stderr(space):
    """``moveplan plan`` in every state space: the answer on stdout, nothing on stderr (no
    OMPL log line, no progress bar when stderr is not a terminal)."""
    done = subprocess.run([sys.executable, "-m", "moveplan", "plan", "fivebar", "--start", "4,6",
                           "--goal", "10,4", "--seed", "1", "--space", space],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("solved:")
    assert done.stderr == ""
