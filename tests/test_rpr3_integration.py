"""The 3-RPR through every layer: octree aspects, certification, planning, the command line."""

from __future__ import annotations

import json

import numpy as np
import pytest
from cli_run import run_in_process

from moveplan.aspects import free_aspects
from moveplan.certify import certify_path
from moveplan.planning import plan
from moveplan.robots import load_robot

# The published pair: same rho = (14.98, 15.38, 12.00), two assembly modes, both det A > 0.
START = np.array([14.674, -3.013, np.radians(122.2)])
GOAL = np.array([-5.496, -13.935, np.radians(-2.7)])
# Another assembly mode of the same rho, with det A < 0 (from the direct kinematics).
OTHER_SIGN = np.array([-8.7266, 12.1757, np.radians(-56.5495)])


@pytest.fixture(scope="module")
def robot():
    return load_robot("rpr3")


@pytest.fixture(scope="module")
def amap(robot):
    return free_aspects(robot, depth=6, joint_space=False)  # (its default depth)


@pytest.mark.slow
def test_octree_finds_one_aspect_per_det_sign(amap):
    # A generic 3-RPR has two aspects when collisions are ignored: one per sign of det A.
    signs = sorted(a.det_sign for a in amap.plain_aspects)
    assert signs == [-1, 1]
    assert amap.w_tree.n == 3 and amap.w_tree.periodic.tolist() == [False, False, True]
    total = sum(a.w_measure for a in amap.plain_aspects)
    _, inner, outer = amap.workspace_measure
    assert inner <= total <= outer  # the two aspects make up W (singular set has measure 0)


def test_published_pair_is_in_one_aspect(amap):
    hits = amap.locate(np.stack([START, GOAL]), collisions=False)
    assert hits.shape[1] == len(amap.plain_aspects)
    assert (hits[0] & hits[1]).sum() == 1


def test_non_singular_assembly_mode_change(robot, amap):
    result = plan(robot, START, GOAL, aspect_map=amap, seed=1, collisions=False)
    assert result.status == "solved", result.reason
    rho = robot.inverse(np.stack([START, GOAL]), robot.working_modes()[0])[0]
    # the joint values are the same at both ends (to the published rounding) ...
    np.testing.assert_allclose(result.q[0], rho[0], atol=1e-9)
    np.testing.assert_allclose(result.q[-1], rho[1], atol=1e-9)
    assert np.max(np.abs(rho[0] - rho[1])) < 0.01
    # ... while the platform ends in another assembly mode, far from where it started
    assert np.linalg.norm(result.X[-1, :2] - result.X[0, :2]) > 10
    # det A keeps its sign along the whole path, certified and checked densely
    cert = certify_path(robot, result.X, charts=[(result.working_mode, result.det_sign)],
                        collisions=False)
    assert cert.feasible
    dense, _ = robot.inverse(cert.X, robot.working_modes()[0])
    assert np.all(np.sign(robot.det_A(cert.X, dense)) == result.det_sign)
    assert np.abs(robot.constraint(result.X, result.q)).max() < 1e-6


def test_path_through_a_singularity_is_infeasible(robot):
    # a straight path between assembly modes of opposite det A signs must leave the chart
    cert = certify_path(robot, np.stack([START, OTHER_SIGN]), collisions=False)
    assert not cert.feasible
    chart = next(c for c in cert.candidates if c.det_sign == 1)
    assert chart.violation is not None and chart.violation.t > 0
    assert chart.violation.reason in ("parallel_singularity", "unreachable")
    # check the verdict against dense sampling: det A or a leg limit changes before t
    t = np.linspace(0, chart.violation.t, 2001)[:-1]
    poses = START + t[:, None] * (OTHER_SIGN - START)
    q, valid = robot.inverse(poses, robot.working_modes()[0])
    assert valid.all() and np.all(robot.det_A(poses, q) > 0)


def _cli(*args):
    return run_in_process(*args)


@pytest.mark.slow
def test_every_command_runs_on_rpr3(tmp_path):
    pose = _cli("pose", "rpr3", "--X", "14.674,-3.013,122.2deg", "--json", "-")
    assert pose.returncode == 0, pose.stderr
    assert len(json.loads(pose.stdout)["configurations"]) == 1
    aspects = _cli("aspects", "rpr3", "--depth", "5", "--quiet", "--json", "-")
    assert aspects.returncode == 0, aspects.stderr
    assert {"aspects", "plain_aspects", "workspace_measure"} <= set(json.loads(aspects.stdout))
    certify = _cli("certify", "rpr3", "--path", "-5.496,-13.935,-2.7deg -4.5,-13,0",
                   "--ignore-collisions", "--json", "-")
    assert certify.returncode == 0, certify.stderr
    assert json.loads(certify.stdout)["feasible"] is True
    planned = _cli("plan", "rpr3", "--start", "-5.496,-13.935,-2.7deg", "--goal",
                   "-4.5,-13,0", "--ignore-collisions", "--seed", "3", "--json", "-")
    assert planned.returncode == 0, planned.stderr
    assert json.loads(planned.stdout)["status"] == "solved"
    bench = _cli("bench", "rpr3", "--planners", "RRT", "--spaces", "projected", "--runs", "1",
                 "--time", "0.5", "--out", str(tmp_path / "bench"), "--json", "-")
    assert bench.returncode == 0, bench.stderr
    assert (tmp_path / "bench" / "benchmark.db").is_file()
    bad = _cli("pose", "rpr3", "--X", "1,2")
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1
