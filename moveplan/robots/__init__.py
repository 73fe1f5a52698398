"""Robot models, presets and robot files.

A robot is named by a preset (:data:`PRESETS`: the classes' presets ``"fivebar"``, ``"rpr3"``,
``"delta"`` and the shipped descriptions of ``moveplan/robots/presets/``; :func:`register_preset`
adds one) or by the path of a JSON robot file::

    {"type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 5, "L4": 5,
     "obstacles": [{"type": "circle", "center": [4.5, 0.0], "radius": 1.0}]}

Unknown keys, unknown types, malformed numbers and obstacles are errors
(:class:`moveplan.errors.RobotDefinitionError`). Planar robots take planar obstacles (circle,
polygon), spatial robots (the Delta) 3-D ones (box, sphere, cylinder, mesh:
:mod:`moveplan.robots.obstacles3d`).
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
import os
import re
import sys
from typing import Any

from moveplan.core.checks import short
from moveplan.core.files import read_json
from moveplan.errors import RobotDefinitionError
from moveplan.robots.base import SPATIAL_OBSTACLES, Body, Obstacle, ParallelManipulator
from moveplan.robots.delta import Delta
from moveplan.robots.designs import DesignBox, find_ranges
from moveplan.robots.fivebar import FiveBar
from moveplan.robots.parallel import ParallelRobot
from moveplan.robots.params import LENGTH_RANGE, length
from moveplan.robots.rpr3 import RPR3

__all__ = ["DESCRIPTIONS", "PRESETS", "ROBOT_TYPES", "Body", "Delta", "FiveBar", "Obstacle",
           "ParallelManipulator", "ParallelRobot", "RPR3", "fingerprint", "load_robot",
           "preset_name", "register_preset", "robot_from_dict"]


def _robot_types() -> dict[str, type[ParallelManipulator]]:
    """Every class whose robot files have a ``type`` of its own: the subclasses of
    ParallelRobot that name one (a new preset class registers by being defined)."""
    types: dict[str, type[ParallelManipulator]] = {}
    pending = [ParallelRobot]
    while pending:
        cls = pending.pop(0)
        if cls.type_name and cls.type_name not in types:
            types[cls.type_name] = cls
        pending.extend(cls.__subclasses__())
    return types


def _shipped_descriptions() -> dict[str, dict]:
    """The presets that are robot descriptions: ``moveplan/robots/presets/<name>.json``."""
    from importlib import resources

    out = {}
    folder = resources.files("moveplan.robots") / "presets"
    for entry in sorted(folder.iterdir(), key=lambda e: e.name):
        if entry.name.endswith(".json"):
            out[entry.name[:-5]] = json.loads(entry.read_text(encoding="utf-8"))
    return out


#: robot-file types (``fivebar``, ``rpr3``, ``delta``, ``parallel``) -> their class
ROBOT_TYPES = dict(sorted(_robot_types().items(), key=lambda item: (
    item[1] is ParallelRobot, item[1]().spatial if item[1] is not ParallelRobot else True,
    item[1]().dof if item[1] is not ParallelRobot else 9)))
#: the shipped descriptions, by preset name
DESCRIPTIONS = _shipped_descriptions()


def _preset_order(name: str) -> tuple:
    """The classes' presets first (the paper's five-bar, the 3-RPR, the Delta), then the
    shipped descriptions by platform (point, planar, translation, spatial) and name."""
    if name in DESCRIPTIONS:
        platforms = ("point", "planar", "translation", "spatial")
        platform = DESCRIPTIONS[name].get("platform")
        # (a registered preset of a class's type, a five-bar variant say, has no platform)
        return (1, platforms.index(platform) if platform in platforms else len(platforms), name)
    robot = ROBOT_TYPES[name].preset()
    return (0, (robot.spatial, robot.dof), name)


#: every preset name: the classes' presets and the shipped descriptions
PRESETS = tuple(sorted([name for name, cls in ROBOT_TYPES.items() if hasattr(cls, "preset")]
                       + list(DESCRIPTIONS), key=_preset_order))


def register_preset(name: str, description: dict) -> None:
    """Make the robot file ``description`` (its parsed JSON) the preset ``name``.

    The preset then is in :data:`PRESETS` (read it as ``moveplan.robots.PRESETS``, the name is
    rebound), :func:`load_robot` and :func:`preset_name` know it, and every help text and error
    message that lists the presets lists it. The description is validated now.

    Raises
    ------
    RobotDefinitionError
        A name that is not a lower-case word (letters, digits, ``_``, ``-``), a name already
        taken by a preset, or an invalid description.
    """
    global PRESETS
    if not isinstance(name, str) or not re.fullmatch(r"[a-z][a-z0-9_-]{0,39}", name):
        raise RobotDefinitionError(f"a preset name is a lower-case word (letters, digits, _ "
                                   f"and -, at most 40); got {short(name)}")
    if name in PRESETS:
        raise RobotDefinitionError(f"there is a preset {name!r} already; presets: "
                                   f"{', '.join(PRESETS)}")
    robot_from_dict(description)  # raises on a bad description, before anything changes
    DESCRIPTIONS[name] = json.loads(json.dumps(description))  # a copy the caller cannot edit
    PRESETS = tuple(sorted([*PRESETS, name], key=_preset_order))
    _preset_fingerprints.cache_clear()
    front = sys.modules.get("moveplan")
    if front is not None:  # the front door keeps what it resolved: let it resolve again
        vars(front).pop("PRESETS", None)


def _finite(value: Any) -> bool:
    """Whether ``value`` is a number (not a bool) that a float holds finitely."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return False
    try:
        return math.isfinite(float(value))
    except OverflowError:  # an integer too large for a float
        return False


def _number(value: Any, what: str) -> float:
    if not _finite(value):
        raise RobotDefinitionError(f"{what} must be a finite number; got {short(value)}")
    return float(value)


def _point(value: Any, what: str) -> tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise RobotDefinitionError(f"{what} must be a point [x, y]; got {short(value)}")
    point = (_number(value[0], f"{what}[0]"), _number(value[1], f"{what}[1]"))
    if max(abs(point[0]), abs(point[1])) > LENGTH_RANGE[1]:
        raise RobotDefinitionError(f"{what}: coordinates must be at most {LENGTH_RANGE[1]:g} in "
                                   f"size; got {short(value)}")
    return point


def parse_obstacle(data: Any, index: int, base_dir: str | None = None) -> Obstacle:
    """One obstacle from its JSON form: a circle {center, radius} or a polygon {points}, or a
    3-D one (box, sphere, cylinder, mesh; mesh files are read relative to ``base_dir``)."""
    where = f"obstacles[{index}]"
    if not isinstance(data, dict):
        raise RobotDefinitionError(f"{where} must be an object with a 'type'; got {data!r}")
    kind = data.get("type")
    name = data.get("name", f"obstacle{index + 1}")
    if not isinstance(name, str) or not name:
        raise RobotDefinitionError(f"{where}.name must be a non-empty string; got {name!r}")
    if kind in SPATIAL_OBSTACLES:
        from moveplan.robots.obstacles3d import parse_spatial_obstacle

        return parse_spatial_obstacle(data, index, name, base_dir)
    if kind == "circle":
        _only(data, {"type", "center", "radius", "name"}, where)
        if "center" not in data or "radius" not in data:
            raise RobotDefinitionError(f"{where}: a circle needs 'center' and 'radius'")
        radius = length(f"{where}.radius", _number(data["radius"], f"{where}.radius"))
        return Obstacle("circle", center=_point(data["center"], f"{where}.center"),
                        radius=radius, name=name)
    if kind == "polygon":
        _only(data, {"type", "points", "name"}, where)
        points = data.get("points")
        if not isinstance(points, (list, tuple)) or len(points) < 3:
            raise RobotDefinitionError(f"{where}: a polygon needs 'points', at least 3 [x, y]")
        vertices = tuple(_point(p, f"{where}.points[{k}]") for k, p in enumerate(points))
        from shapely.geometry import Polygon

        shape = Polygon(vertices)
        if not shape.is_valid or shape.area <= 0:
            raise RobotDefinitionError(
                f"{where}: the polygon must be simple (no self-intersection) with positive area"
            )
        return Obstacle("polygon", points=vertices, name=name)
    raise RobotDefinitionError(
        f"{where}.type must be 'circle' or 'polygon' (planar robots), or 'box', 'sphere', "
        f"'cylinder' or 'mesh' (spatial robots); got {kind!r}"
    )


def _only(data: dict, allowed: set[str], where: str) -> None:
    unknown = sorted(set(data) - allowed)
    if unknown:
        raise RobotDefinitionError(
            f"{where}: unknown key(s) {', '.join(map(repr, unknown))}; allowed: "
            f"{', '.join(sorted(allowed))}"
        )


def robot_from_dict(data: Any, base_dir: str | None = None) -> ParallelManipulator:
    """Build and validate a robot from the contents of a robot file (mesh files named in it are
    read relative to ``base_dir``)."""
    if not isinstance(data, dict):
        raise RobotDefinitionError(f"a robot file must hold a JSON object with a 'type' key "
                                   f"({', '.join(ROBOT_TYPES)}); got {type(data).__name__} "
                                   f"{short(data)}")
    if "type" not in data:
        raise RobotDefinitionError(f"robot file: the 'type' key is missing; give one of "
                                   f"{', '.join(ROBOT_TYPES)} (e.g. \"type\": \"fivebar\")")
    kind = data["type"]
    if not isinstance(kind, str) or kind not in ROBOT_TYPES:
        raise RobotDefinitionError(
            f"unknown robot type {short(kind)}; allowed: {', '.join(ROBOT_TYPES)}"
        )
    nominal, ranges = find_ranges(data)
    if ranges:  # a box of designs: the nominal one, which knows its box
        box = DesignBox(nominal, ranges, base_dir)
        robot = robot_from_dict(nominal, base_dir)
        box.check_buildable()
        robot.design_box = box
        return robot
    cls = ROBOT_TYPES[kind]
    if cls is ParallelRobot:
        return _description(data, base_dir)
    _only(data, set(cls.PARAMETERS) | {"type"}, "robot file")
    missing = [key for key in getattr(cls, "REQUIRED", ()) if key not in data]
    if missing:
        raise RobotDefinitionError(
            f"robot file: missing key(s) {', '.join(map(repr, missing))} for a {kind}"
        )
    params = {k: v for k, v in data.items() if k != "type"}
    obstacles = params.pop("obstacles", [])
    if not isinstance(obstacles, list):
        raise RobotDefinitionError(f"obstacles must be a list; got {obstacles!r}")
    params["obstacles"] = tuple(parse_obstacle(o, i, base_dir) for i, o in enumerate(obstacles))
    spatial = bool(getattr(cls, "spatial", False))
    for i, obstacle in enumerate(params["obstacles"]):
        if obstacle.spatial != spatial:
            allowed = "box, sphere, cylinder, mesh" if spatial else "circle, polygon"
            raise RobotDefinitionError(
                f"obstacles[{i}]: a {kind} is a {'spatial' if spatial else 'planar'} robot and "
                f"takes {'3-D' if spatial else 'planar'} obstacles ({allowed}); got "
                f"{obstacle.kind!r}")
    for key, value in params.items():
        if isinstance(value, bool) or (isinstance(value, (int, float)) and not _finite(value)):
            raise RobotDefinitionError(f"{key} must be a finite number; got {short(value)}")
    try:
        return cls(**params)
    except RobotDefinitionError:
        raise
    except (TypeError, ValueError, OverflowError) as error:  # a parameter of the wrong kind
        raise RobotDefinitionError(f"invalid {kind} parameters: {error}") from None


def _description(data: dict, base_dir: str | None) -> ParallelRobot:
    from moveplan.robots.description import parallel_from_dict

    kind = data.get("platform")
    obstacles = data.get("obstacles", [])
    if not isinstance(obstacles, list):
        raise RobotDefinitionError(f"obstacles must be a list; got {short(obstacles)}")
    parsed = tuple(parse_obstacle(o, i, base_dir) for i, o in enumerate(obstacles))
    spatial = kind in ("translation", "spatial")
    for i, obstacle in enumerate(parsed):
        if obstacle.spatial != spatial:
            allowed = "box, sphere, cylinder, mesh" if spatial else "circle, polygon"
            raise RobotDefinitionError(
                f"obstacles[{i}]: a robot with a {kind} platform takes "
                f"{'3-D' if spatial else 'planar'} obstacles ({allowed}); got {obstacle.kind!r}")
    return parallel_from_dict(data, parsed)


def load_robot(spec: str | os.PathLike | dict | ParallelManipulator) -> ParallelManipulator:
    """A robot from a preset name, a robot-file path, a parsed dict, or a robot (returned as is).

    A robot file that gives parameters as ranges loads as its nominal design, whose
    ``design_box`` is the box (:mod:`moveplan.robots.designs`); otherwise ``design_box`` is
    None.

    Raises
    ------
    RobotDefinitionError
        Unknown preset, unreadable or malformed file, invalid parameters.

    Examples
    --------
    >>> from moveplan.robots import load_robot
    >>> load_robot("fivebar").describe()
    'five-bar RR-RRR L0=8 L1=7 L2=7 L3=5 L4=5, 0 obstacle(s)'
    >>> robot = load_robot({"type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 5, "L4": 5,
    ...                     "obstacles": [{"type": "circle", "center": [4.5, 0], "radius": 1}]})
    >>> robot.dof, len(robot.obstacles)
    (2, 1)
    >>> load_robot("rpr3").pose_names
    ('x', 'y', 'phi')
    >>> ranged = load_robot({"type": "fivebar", "L0": 8, "L1": {"nominal": 7, "tol": 0.05},
    ...                      "L2": 7, "L3": 5, "L4": [4.9, 5.1]})
    >>> ranged.L1, ranged.L4, ranged.design_box.describe()  # the nominal design, and its box
    (7.0, 5.0, 'L1 in [6.95, 7.05], L4 in [4.9, 5.1]')
    >>> load_robot("sixbar")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    moveplan.errors.RobotDefinitionError: no robot 'sixbar': give a preset (fivebar, ...) or ...
    """
    if isinstance(spec, ParallelManipulator):
        return spec
    if isinstance(spec, dict):
        return robot_from_dict(spec)
    if not isinstance(spec, (str, os.PathLike)):
        raise RobotDefinitionError(
            f"a robot is a preset name ({', '.join(PRESETS)}), a robot file path, a dict or a "
            f"robot; got {type(spec).__name__} {spec!r}"[:300])
    text = os.fspath(spec)
    if not isinstance(text, str):  # a bytes path
        text = os.fsdecode(text)
    if text in DESCRIPTIONS:
        return robot_from_dict(DESCRIPTIONS[text])
    if text in PRESETS:
        return ROBOT_TYPES[text].preset()
    if not os.path.exists(text):
        raise RobotDefinitionError(
            f"no robot {text!r}: give a preset ({', '.join(PRESETS)}) or a robot file path"
        )
    data = read_json(text, "robot file", RobotDefinitionError)
    return robot_from_dict(data, base_dir=os.path.dirname(os.path.abspath(text)))


def _canonical(value: Any) -> Any:
    """Plain JSON values with every number a float (8 and 8.0 are one length; -0.0 is 0.0)."""
    if isinstance(value, dict):
        return {str(k): _canonical(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_canonical(v) for v in value]
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    try:
        return float(value) + 0.0
    except (TypeError, ValueError):
        return str(value)


def preset_name(robot: ParallelManipulator) -> str | None:
    """The preset ``robot`` is (the same robot file, to the fingerprint), or None."""
    return _preset_fingerprints().get(fingerprint(robot))


@functools.lru_cache(maxsize=1)
def _preset_fingerprints() -> dict[str, str]:
    return {fingerprint(load_robot(name)): name for name in PRESETS}


def fingerprint(robot: ParallelManipulator) -> str:
    """The sha256 (hex) of the robot's canonical description: its robot file
    (:meth:`~ParallelManipulator.to_json`; :meth:`~ParallelManipulator.identity`, which adds
    the box of designs for an interval robot) as JSON with sorted keys and every number a float
    written by ``repr``. Two robots have the same fingerprint exactly when they have the same
    type and parameters (obstacles included).

    Examples
    --------
    >>> from moveplan.robots import fingerprint, load_robot
    >>> fingerprint(load_robot("fivebar")) == fingerprint(load_robot({"type": "fivebar",
    ...     "L0": 8, "L1": 7, "L2": 7.0, "L3": 5, "L4": 5}))
    True
    >>> fingerprint(load_robot("fivebar")) == fingerprint(load_robot({"type": "fivebar",
    ...     "L0": 8, "L1": 7, "L2": 7.5, "L3": 5, "L4": 5}))
    False
    """
    text = json.dumps(_canonical(robot.identity()), sort_keys=True, separators=(",", ":"),
                      allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()
