"""Benchmark problem sets: loading, validating, and the robot and aspect of one problem.

A preset's shipped set is ``moveplan/planning/problems/<preset>.json`` (package data). Any other
robot, or a preset without one, gets a generated set: pairs of poses far apart inside its
largest free aspects (:func:`generated_problems`), the same for the same robot.
"""

from __future__ import annotations

import json
import os
import re
from importlib import resources

import numpy as np

from moveplan.core.checks import check_whole
from moveplan.core.files import read_json
from moveplan.errors import FileFormatError, InputError

_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
_PROBLEM_KEYS = {"name", "start", "goal", "obstacles", "aspect"}


def load_problems(source=None, robot=None) -> list[dict]:
    """Benchmark problems from ``source``: None (the shipped set), a JSON file path, or a list.

    A file holds ``{"problems": [...]}`` or a bare list; each problem is
    ``{"name", "start", "goal", "obstacles"?, "aspect"?}`` (``aspect``: the id of the free
    aspect to plan in; default the largest one holding start and goal).
    """
    where = "problem set"
    if source is None:
        shipped = shipped_set(robot)
        if shipped is None:
            data, where = generated_problems(robot), "generated problem set"
        else:
            data, where = json.loads(shipped.read_text("utf-8")), "default problem set"
    elif isinstance(source, (str, os.PathLike)):
        where = f"problem file {os.fspath(source)!r}"
        data = read_json(source, "problem file", FileFormatError)
    else:
        data = source
    if isinstance(data, dict):
        data = data.get("problems")
    if not isinstance(data, (list, tuple)) or not data:
        raise FileFormatError(f"{where}: expected a non-empty list of problems (or an object "
                              "with a 'problems' list)")
    dof = None if robot is None else robot.dof
    problems, names = [], set()
    for index, item in enumerate(data):
        problem = _check_problem(item, f"{where}: problems[{index}]", dof)
        if problem["name"] in names:
            raise FileFormatError(f"{where}: duplicate problem name {problem['name']!r}")
        names.add(problem["name"])
        problems.append(problem)
    return problems


def shipped_set(robot):
    """The shipped problem file of ``robot``'s preset (None: no preset, or none shipped);
    ``robot`` None is the paper's five-bar."""
    from moveplan.robots import preset_name

    name = "fivebar" if robot is None else preset_name(robot)
    if name is None:
        return None
    shipped = resources.files("moveplan.planning").joinpath("problems", f"{name}.json")
    return shipped if shipped.is_file() else None


#: problems of a generated set
GENERATED = 3


def generated_problems(robot, count: int = GENERATED, seed: int = 1) -> list[dict]:
    """``count`` problems in the largest free aspects of ``robot``'s map (its default depth):
    for each, two poses at the centres of INSIDE cells of that aspect, the farthest apart of a
    seeded sample. InputError when the map holds no free aspect."""
    from moveplan.aspects import free_aspects

    amap = free_aspects(robot, joint_space=False)
    if not amap.aspects:
        raise InputError("no default problem set: this robot's map at its default depth holds "
                         "no free aspect (give one with --problems FILE, or map it deeper)")
    rng = np.random.default_rng(seed)
    boxes = amap.w_tree.leaf_boxes()
    centres = boxes.mean(axis=2)
    out = []
    aspects = sorted(amap.aspects, key=lambda a: -a.w_measure)
    for k in range(count):
        aspect = aspects[k % len(aspects)]
        comps = amap.components(amap.chart_channel(aspect))
        leaves = np.flatnonzero(comps.labels == aspect.component)
        pick = centres[rng.choice(leaves, size=min(64, leaves.size), replace=False)]
        gap = np.linalg.norm((pick[:, None] - pick[None]) / (
            robot.workspace_bounds[:, 1] - robot.workspace_bounds[:, 0]), axis=2)
        i, j = np.unravel_index(int(np.argmax(gap)), gap.shape)
        out.append({"name": f"generated_{k + 1}_A{aspect.id}", "start": pick[i].tolist(),
                    "goal": pick[j].tolist(), "aspect": aspect.id})
    return out


def _check_problem(item, where: str, dof: int | None) -> dict:
    from moveplan.robots import parse_obstacle

    if not isinstance(item, dict):
        raise FileFormatError(f"{where} must be an object with name, start and goal")
    unknown = sorted(set(item) - _PROBLEM_KEYS)
    if unknown:
        raise FileFormatError(f"{where}: unknown key(s) {', '.join(map(repr, unknown))}; "
                              f"allowed: {', '.join(sorted(_PROBLEM_KEYS))}")
    name = item.get("name")
    if not isinstance(name, str) or not _NAME.match(name):
        raise FileFormatError(f"{where}.name must be letters, digits, '_', '-' or '.' (it names "
                              f"files); got {name!r}")
    problem = {"name": name}
    for key in ("start", "goal"):
        value = item.get(key)
        ok = isinstance(value, (list, tuple)) and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and np.isfinite(v)
            for v in value)
        if not ok or (dof is not None and len(value) != dof) or not value:
            size = f"{dof} " if dof is not None else ""
            raise FileFormatError(f"{where}.{key} must be a list of {size}finite numbers; "
                                  f"got {value!r}")
        problem[key] = [float(v) for v in value]
    obstacles = item.get("obstacles", [])
    if not isinstance(obstacles, list):
        raise FileFormatError(f"{where}.obstacles must be a list; got {obstacles!r}")
    for k, obstacle in enumerate(obstacles):
        parse_obstacle(obstacle, k)  # raises RobotDefinitionError (a MoveplanError)
    problem["obstacles"] = obstacles
    aspect = item.get("aspect")
    if aspect is not None:
        check_whole(aspect, f"{where}.aspect", bounds="(the id of a free aspect)",
                    error=FileFormatError)
    problem["aspect"] = aspect
    return problem


def problem_robot(robot_json: dict, problem: dict):
    from moveplan.robots import robot_from_dict

    data = dict(robot_json)
    data["obstacles"] = list(robot_json.get("obstacles", [])) + list(problem["obstacles"])
    return robot_from_dict(data)


def choose_aspect(robot, problem: dict):
    """The aspect map of the problem's robot and the aspect to plan in (checked here, once)."""
    from moveplan.aspects import free_aspects

    amap = free_aspects(robot, joint_space=False)  # the default depth for its dimension
    hits = amap.locate(np.array([problem["start"], problem["goal"]]))
    common = [amap.aspects[k] for k in np.flatnonzero(hits.all(axis=0))]
    if problem["aspect"] is not None:
        chosen = [a for a in common if a.id == problem["aspect"]]
        if not chosen:
            raise InputError(f"problem {problem['name']!r}: start and goal are not both in free "
                             f"aspect A{problem['aspect']}; common aspects: "
                             f"{[a.id for a in common] or 'none'}")
        return amap, chosen[0]
    if not common:
        raise InputError(f"problem {problem['name']!r}: no free aspect holds both start and "
                         "goal, so no motion exists; a benchmark problem must be solvable")
    return amap, max(common, key=lambda a: a.w_measure)
