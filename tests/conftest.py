"""Shared test configuration."""

from __future__ import annotations

import atexit
import os
import shutil
import tempfile

import matplotlib
import pytest

matplotlib.use("Agg")

# `moveplan plan` keeps aspect maps in a cache directory: the tests (and the commands they run
# in subprocesses, which inherit the environment) use a scratch one, never the user's
_CACHE = tempfile.mkdtemp(prefix="moveplan-test-cache-")
os.environ["MOVEPLAN_CACHE_DIR"] = _CACHE
atexit.register(shutil.rmtree, _CACHE, ignore_errors=True)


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
