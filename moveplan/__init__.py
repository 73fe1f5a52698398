"""moveplan: moveability, free aspects and motion planning for fully-parallel manipulators.

Following Chablat & Wenger, a path is feasible exactly when one free aspect (a connected region
free of singularity and collision, in one working mode) contains all of it.

The front door::

    import moveplan

    robot = moveplan.load_robot("fivebar")          # a preset, a robot file or a dict
    amap = moveplan.free_aspects(robot)             # an AspectMap, proven cell by cell
    cert = moveplan.certify_path(amap, [[3, 5], [6, 5], [10, 4]])   # the map knows its robot
    result = moveplan.plan(amap, [4, 6], [10, 4])   # OMPL, imported on first use
    box = moveplan.verify("gough", [[-0.1, 0.1]] * 2 + [[0.95, 1.15]] + [[-0.17, 0.17]] * 3)

Every name below is imported on first use, so ``import moveplan`` stays light.
"""

from __future__ import annotations

import importlib

from moveplan.errors import MoveplanError

__version__ = "0.1.0"

#: public name -> the module that defines it
_EXPORTS = {
    # robots
    "load_robot": "moveplan.robots",
    "ParallelManipulator": "moveplan.robots",
    "ParallelRobot": "moveplan.robots",
    "FiveBar": "moveplan.robots",
    "RPR3": "moveplan.robots",
    "Delta": "moveplan.robots",
    "PRESETS": "moveplan.robots",
    # the verbs
    "free_aspects": "moveplan.aspects",
    "certify_path": "moveplan.certify",
    "verify": "moveplan.verification",
    "largest_box": "moveplan.verification",
    "plan": "moveplan.planning",
    # their results
    "AspectMap": "moveplan.aspects",
    "Certificate": "moveplan.certify",
    "PlanResult": "moveplan.planning",
    "Verification": "moveplan.verification",
}

__all__ = ["AspectMap", "Certificate", "Delta", "FiveBar", "MoveplanError", "PRESETS",
           "ParallelManipulator", "ParallelRobot", "PlanResult", "RPR3", "Verification",
           "__version__", "certify_path", "free_aspects", "largest_box", "load_robot", "plan",
           "verify"]


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'moveplan' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))
