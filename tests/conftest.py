"""Shared test configuration."""

from __future__ import annotations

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
