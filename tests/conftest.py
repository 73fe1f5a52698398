"""Shared test configuration."""

from __future__ import annotations

import os
import sys

import matplotlib
import pytest

matplotlib.use("Agg")


# The paper's five-bar and its workspace aspect map, shared by the certification and planning
# tests (modules that need another robot or resolution define their own `robot` / `amap`).
@pytest.fixture(scope="session")
def robot():
    from moveplan.robots import load_robot

    return load_robot("fivebar")


@pytest.fixture(scope="session")
def amap(robot):
    from moveplan.aspects import free_aspects

    return free_aspects(robot, depth=9, joint_space=False)

_STATUS: list[int] = [0]


def pytest_sessionfinish(session, exitstatus):
    _STATUS[0] = int(exitstatus)


def pytest_unconfigure(config):
    # OMPL's nanobind bindings print "leaked instances" reports at interpreter shutdown: noise
    # that would bury pytest's closing line. Once the summary is printed, leave without it.
    if "ompl" in sys.modules:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(_STATUS[0])
