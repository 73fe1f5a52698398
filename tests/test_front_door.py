"""The front door: ``import moveplan`` gives the verbs and their results, imported on first use;
a map stands for its robot."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import moveplan
from moveplan.errors import InputError, RobotDefinitionError


def test_import_moveplan_loads_no_layer_and_no_ompl():
    code = ("import sys, moveplan; "
            "print(sorted(m for m in sys.modules if m.startswith(('moveplan.', 'ompl'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "['moveplan.errors']"


def test_every_name_of_the_front_door_is_the_layers_own():
    from moveplan import aspects, certify, planning, robots

    for name in moveplan.__all__:
        assert getattr(moveplan, name) is not None
    assert moveplan.free_aspects is aspects.free_aspects
    assert moveplan.certify_path is certify.certify_path
    assert moveplan.plan is planning.plan
    assert moveplan.load_robot is robots.load_robot
    for cls in (moveplan.FiveBar, moveplan.RPR3, moveplan.Delta, moveplan.ParallelRobot):
        assert issubclass(cls, moveplan.ParallelManipulator)
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        moveplan.nothing  # noqa: B018


def test_a_map_stands_for_its_robot(amap):
    efg = np.array([[3.0, 5.0], [6.0, 5.0], [10.0, 4.0]])
    with_robot = moveplan.certify_path(amap.robot, efg, aspect_map=amap)
    alone = moveplan.certify_path(amap, efg)
    keyword = moveplan.certify_path(None, efg, aspect_map=amap)
    assert with_robot.to_json() == alone.to_json() == keyword.to_json()
    assert not alone.feasible
    with pytest.raises(InputError, match="give it once"):
        moveplan.certify_path(amap, efg, aspect_map=amap)
    with pytest.raises(RobotDefinitionError, match=r"preset|robot file"):
        moveplan.certify_path(None, efg)


def test_plan_takes_a_map_without_its_robot(amap):
    result = moveplan.plan(amap, [4.0, 6.0], [10.0, 4.0], seed=3, time=1.0)
    assert result.status == "solved"
    assert result.verification["certified"]
