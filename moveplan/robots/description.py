"""Robot descriptions: a robot file of ``"type": "parallel"`` -> a :class:`ParallelRobot`.

::

    {"type": "parallel", "platform": "point",
     "legs": [{"kind": "RR", "base": [0, 0], "proximal": 7, "distal": 7},
              {"kind": "RR", "base": [8, 0], "proximal": 5, "distal": 5}],
     "link_radius": 0.0, "obstacles": []}

Top-level fields: ``platform`` (``point``, ``planar``, ``translation``, ``spatial``), ``legs``
(one per degree of freedom: 2, 3, 3, 6), and optionally ``link_radius`` (every link's capsule
radius unless a leg gives its own ``radius``), ``platform_radius``, ``base_body`` (``"none"``,
``"points"``, ``"segment"``, or ``{"kind": "plate", "radius", "thickness", "center"}``),
``platform_body`` (``"point"``, ``"polygon"``, a plate, ``"none"``; default: the point, the
polygon of the attach points, none), ``obstacles``, ``layers`` and ``thickness`` (planar
robots), ``unit``, ``aspect_depth``, ``name``.

Every leg: ``kind``, ``base`` (the actuated joint's fixed point), ``attach`` (the platform
point in the platform's frame; [0, 0] and optional for a point platform), optional ``limits``
[low, high] on the actuated joint (radians within [-pi, pi] for revolute joints; required for
sliders and length legs) and ``radius`` (a number, or an object per link); and per kind:

======  =============================================================
RR      ``proximal``, ``distal``
RP      ``limits`` (leg lengths, 0 <= low < high)
PR      ``axis`` (unit), ``distal``, ``limits``
RUS     ``axis`` (unit), ``zero`` (unit, perpendicular to the axis), ``arm``, ``rod``
PUS     ``axis`` (unit), ``rod``, ``limits``
UPS     ``limits`` (leg lengths)
======  =============================================================

Every mistake is a :class:`~moveplan.errors.RobotDefinitionError` naming the field and what is
allowed.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from moveplan.core.checks import check_whole, short
from moveplan.errors import RobotDefinitionError
from moveplan.robots.legs import LEG_KINDS
from moveplan.robots.parallel import ParallelRobot, Plate
from moveplan.robots.params import ANGLE_ROUNDING, LENGTH_RANGE, MIN_LIMIT_WIDTH, length
from moveplan.robots.platforms import PLATFORM_KINDS

__all__ = ["KEYS", "LEG_KEYS", "parallel_from_dict"]

#: the fields of a description
KEYS = frozenset({"type", "platform", "legs", "link_radius", "platform_radius", "base_body",
                  "platform_body", "obstacles", "layers", "thickness", "unit", "aspect_depth",
                  "name"})
_COMMON = ("kind", "base", "attach", "limits", "radius")
_SPATIAL_COMMON = ("cone_deg",)
#: the fields of each leg kind: (required, optional)
LEG_KEYS = {
    "RR": (("proximal", "distal"), ()),
    "RP": (("limits",), ()),
    "PR": (("axis", "distal", "limits"), ()),
    "RUS": (("axis", "zero", "arm", "rod"), ()),
    "PUS": (("axis", "rod", "limits"), ()),
    "UPS": (("limits",), ()),
}
_UNIT_TOLERANCE = 1e-6  # |norm - 1| of a given unit vector (it is then normalized exactly)


def _number(value: Any, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise RobotDefinitionError(f"{what} must be a number; got {short(value)}")
    try:
        number = float(value)
    except OverflowError:
        number = math.inf
    if not math.isfinite(number):
        raise RobotDefinitionError(f"{what} must be a finite number; got {short(value)}")
    return number


def _point(value: Any, dim: int, what: str) -> tuple[float, ...]:
    form = "[x, y]" if dim == 2 else "[x, y, z]"
    if not isinstance(value, (list, tuple)) or len(value) != dim:
        raise RobotDefinitionError(f"{what} must be a point {form}; got {short(value)}")
    point = tuple(_number(v, f"{what}[{k}]") for k, v in enumerate(value))
    if max(abs(c) for c in point) > LENGTH_RANGE[1]:
        raise RobotDefinitionError(f"{what}: coordinates must be at most {LENGTH_RANGE[1]:g} in "
                                   f"size; got {short(value)}")
    return point


def _unit(value: Any, dim: int, what: str) -> tuple[float, ...]:
    vector = np.array(_point(value, dim, what))
    norm = float(np.linalg.norm(vector))
    if norm == 0:
        raise RobotDefinitionError(f"{what} must be a unit vector; got the zero vector")
    if abs(norm - 1.0) > _UNIT_TOLERANCE:
        raise RobotDefinitionError(f"{what} must be a unit vector (length 1 within "
                                   f"{_UNIT_TOLERANCE:g}); got {short(value)} of length "
                                   f"{norm:.6g}")
    return tuple(float(c) for c in vector / norm)


def _only(data: dict, allowed, where: str) -> None:
    unknown = sorted(set(data) - set(allowed))
    if unknown:
        raise RobotDefinitionError(f"{where}: unknown key(s) {', '.join(map(repr, unknown))}; "
                                   f"allowed: {', '.join(sorted(allowed))}")


def _limits(value: Any, revolute: bool, what: str) -> tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise RobotDefinitionError(f"{what} must be [low, high]; got {short(value)}")
    low, high = (_number(v, f"{what}[{k}]") for k, v in enumerate(value))
    if revolute:
        if max(abs(low), abs(high)) > math.pi + ANGLE_ROUNDING:
            raise RobotDefinitionError(f"{what} of a revolute joint must lie in [-pi, pi] "
                                       f"(radians); got {short(value)}")
        low, high = (math.copysign(math.pi, v) if abs(abs(v) - math.pi) <= ANGLE_ROUNDING
                     else v for v in (low, high))
    if not low < high or high - low < MIN_LIMIT_WIDTH:
        raise RobotDefinitionError(f"{what} needs low < high (at least {MIN_LIMIT_WIDTH:g} "
                                   f"apart); got {short(value)}")
    if not revolute and max(abs(low), abs(high)) > LENGTH_RANGE[1]:
        raise RobotDefinitionError(f"{what}: at most {LENGTH_RANGE[1]:g} in size; got "
                                   f"{short(value)}")
    return low, high


def _radius(value: Any, names: tuple[str, ...], what: str):
    if isinstance(value, dict):
        _only(value, names, what)
        return {name: length(f"{what}.{name}", _number(value.get(name, 0.0),
                                                       f"{what}.{name}"), allow_zero=True)
                for name in names}
    return length(what, _number(value, what), allow_zero=True)


def _leg(data: Any, index: int, platform, link_radius: float):
    where = f"legs[{index}]"
    if not isinstance(data, dict):
        raise RobotDefinitionError(f"{where} must be an object with a 'kind'; got "
                                   f"{short(data)}")
    kind = data.get("kind")
    if not isinstance(kind, str) or kind not in LEG_KINDS:
        raise RobotDefinitionError(f"{where}.kind must be one of {', '.join(LEG_KINDS)}; got "
                                   f"{short(kind)}")
    cls = LEG_KINDS[kind]
    required, optional = LEG_KEYS[kind]
    common = set(_COMMON) | (set(_SPATIAL_COMMON) if cls.dim == 3 else set())
    _only(data, common | set(required) | set(optional), f"{where} ({kind})")
    missing = [k for k in ("base", *required) if k not in data]
    if missing:
        raise RobotDefinitionError(f"{where}: a {kind} leg needs "
                                   f"{', '.join(map(repr, ('base', *required)))}; missing "
                                   f"{', '.join(map(repr, missing))}")
    dim = platform.dim
    if cls.dim != dim:
        raise RobotDefinitionError(
            f"{where}: a {kind} leg is {'spatial' if cls.dim == 3 else 'planar'}; a "
            f"{platform.kind} platform takes {'spatial' if dim == 3 else 'planar'} legs "
            f"({', '.join(k for k, c in LEG_KINDS.items() if c.dim == dim)})")
    base = _point(data["base"], dim, f"{where}.base")
    if "attach" in data:
        attach = _point(data["attach"], dim, f"{where}.attach")
        if platform.kind == "point" and any(attach):
            raise RobotDefinitionError(f"{where}.attach: every leg of a point platform ends "
                                       f"at P (attach [0, 0]); got {short(data['attach'])}")
    else:
        if platform.kind not in ("point",):
            raise RobotDefinitionError(f"{where}: a {platform.kind} platform needs each leg's "
                                       "'attach' (its platform point, platform frame)")
        attach = (0.0,) * dim
    limits = None
    if "limits" in data and data["limits"] is not None:
        limits = _limits(data["limits"], cls.revolute, f"{where}.limits")
        if cls.fixed_point and limits[0] < 0:
            raise RobotDefinitionError(f"{where}.limits: leg lengths need 0 <= low < high; "
                                       f"got {short(data['limits'])}")
    elif kind in ("RP", "PR", "PUS", "UPS"):
        raise RobotDefinitionError(f"{where}: a {kind} leg needs 'limits' [low, high] "
                                   "(prismatic joints are always limited)")
    radius = _radius(data.get("radius", link_radius), cls.link_names, f"{where}.radius")
    cones = _cones(data["cone_deg"], f"{where}.cone_deg") if "cone_deg" in data else None

    def size(key):
        return length(f"{where}.{key}", _number(data[key], f"{where}.{key}"))

    if kind == "RR":
        leg = cls(base, size("proximal"), size("distal"), limits, radius)
    elif kind == "RP":
        leg = cls(base, limits, radius)
    elif kind == "UPS":
        leg = cls(base, limits, radius, cones)
    elif kind == "PR":
        leg = cls(base, _unit(data["axis"], dim, f"{where}.axis"), size("distal"), limits,
                  radius)
    elif kind == "PUS":
        leg = cls(base, _unit(data["axis"], dim, f"{where}.axis"), size("rod"), limits, radius,
                  cones)
    else:  # RUS
        axis = np.array(_unit(data["axis"], dim, f"{where}.axis"))
        zero = np.array(_unit(data["zero"], dim, f"{where}.zero"))
        if abs(float(axis @ zero)) > _UNIT_TOLERANCE:
            raise RobotDefinitionError(
                f"{where}.zero must be perpendicular to the axis (zero . axis = 0 within "
                f"{_UNIT_TOLERANCE:g}); got zero . axis = {float(axis @ zero):.6g}")
        zero = zero - (axis @ zero) * axis
        zero /= np.linalg.norm(zero)
        leg = cls(base, tuple(axis), tuple(zero), size("arm"), size("rod"), limits, radius,
                  cones)
    return leg, attach


def _cones(value: Any, what: str) -> tuple:
    """(base, platform) cone half-angles in radians from degrees: one number for both ends,
    or {"base": deg, "platform": deg} (either may be left out: that end is unlimited)."""
    def angle(v, name):
        degrees = _number(v, name)
        if not 0 < degrees <= 180:
            raise RobotDefinitionError(f"{name} must be an angle in (0, 180] degrees; got "
                                       f"{short(v)}")
        return math.radians(degrees)

    if isinstance(value, dict):
        _only(value, {"base", "platform"}, what)
        return tuple(angle(value[k], f"{what}.{k}") if k in value else None
                     for k in ("base", "platform"))
    both = angle(value, what)
    return (both, both)


def _body(value: Any, allowed: tuple[str, ...], what: str, spatial: bool):
    if isinstance(value, str):
        if value not in allowed:
            raise RobotDefinitionError(f"{what} must be one of "
                                       f"{', '.join(map(repr, allowed))}"
                                       f"{' or a plate' if spatial else ''}; got {value!r}")
        return value
    if spatial and isinstance(value, dict):
        _only(value, {"kind", "radius", "thickness", "center"}, what)
        if value.get("kind") != "plate":
            raise RobotDefinitionError(f"{what}.kind must be 'plate'; got "
                                       f"{short(value.get('kind'))}")
        for key in ("radius", "thickness"):
            if key not in value:
                raise RobotDefinitionError(f"{what}: a plate needs 'radius' and 'thickness'")
        radius = length(f"{what}.radius", _number(value["radius"], f"{what}.radius"))
        thickness = length(f"{what}.thickness", _number(value["thickness"],
                                                        f"{what}.thickness"))
        if not radius > 0.5 * thickness:
            raise RobotDefinitionError(f"{what}: the radius must exceed half the thickness; "
                                       f"got {radius:g} and {thickness:g}")
        center = _point(value.get("center", [0.0, 0.0, 0.0]), 3, f"{what}.center")
        return Plate(radius, thickness, center)
    raise RobotDefinitionError(f"{what} must be one of {', '.join(map(repr, allowed))}"
                               f"{' or a plate object' if spatial else ''}; got {short(value)}")


def parallel_from_dict(data: dict, obstacles: tuple = ()) -> ParallelRobot:
    """A :class:`ParallelRobot` from a description (``data``: the robot file's object, its
    ``obstacles`` already parsed)."""
    _only(data, KEYS, "robot file")
    kind = data.get("platform")
    if not isinstance(kind, str) or kind not in PLATFORM_KINDS:
        raise RobotDefinitionError(f"platform must be one of {', '.join(PLATFORM_KINDS)}; got "
                                   f"{short(kind)}")
    platform = PLATFORM_KINDS[kind]()
    legs_data = data.get("legs")
    if not isinstance(legs_data, list):
        raise RobotDefinitionError(f"legs must be a list of {platform.dof} legs (one per "
                                   f"degree of freedom of a {kind} platform); got "
                                   f"{short(legs_data)}")
    if len(legs_data) != platform.dof:
        raise RobotDefinitionError(f"a {kind} platform has {platform.dof} degrees of freedom "
                                   f"and needs {platform.dof} legs; got {len(legs_data)}")
    link_radius = length("link_radius", _number(data.get("link_radius", 0.0), "link_radius"),
                         allow_zero=True)
    built = [_leg(leg, i, platform, link_radius) for i, leg in enumerate(legs_data)]
    spatial = platform.dim == 3
    base_kinds = ("none", "points") if spatial else ("none", "points", "segment")
    base_body = _body(data.get("base_body", "none"), base_kinds, "base_body", spatial)
    if base_body == "segment" and len(built) != 2:
        raise RobotDefinitionError("base_body 'segment' joins the base joints of two legs; "
                                   f"this robot has {len(built)}")
    default = {"point": "point", "planar": "polygon"}.get(kind, "none")
    platform_kinds = {"point": ("point", "none"), "planar": ("polygon", "none")}.get(
        kind, ("none",))
    platform_body = _body(data.get("platform_body", default), platform_kinds, "platform_body",
                          spatial)
    layers = data.get("layers")
    if layers is not None and (spatial or not isinstance(layers, dict)):
        raise RobotDefinitionError("layers must map body names to heights (planar robots)")
    layers = {str(k): _number(v, f"layers[{k!r}]") for k, v in (layers or {}).items()}
    thickness = length("thickness", _number(data.get("thickness", 0.0), "thickness"),
                       allow_zero=True)
    unit = data.get("unit", "length")
    if not isinstance(unit, str) or not unit:
        raise RobotDefinitionError(f"unit must be a name such as 'm' or 'mm'; got {unit!r}")
    depth = data.get("aspect_depth")
    if depth is not None:  # (free_aspects' deepest level is 14)
        check_whole(depth, "aspect_depth", 1, 14, error=RobotDefinitionError)
    name = data.get("name", "")
    if not isinstance(name, str):
        raise RobotDefinitionError(f"name must be a string; got {short(name)}")
    robot = ParallelRobot(
        platform, [leg for leg, _ in built], [attach for _, attach in built],
        base_body=base_body, platform_body=platform_body,
        platform_radius=length("platform_radius", _number(data.get("platform_radius", 0.0),
                                                          "platform_radius"), allow_zero=True),
        obstacles=obstacles, layers=layers, thickness=thickness, length_unit=unit,
        aspect_depth=depth, name=name)
    names = set(robot.body_names())
    unknown = sorted(set(layers) - names)
    if unknown:
        raise RobotDefinitionError(f"layers: unknown body {unknown[0]!r}; allowed: "
                                   f"{', '.join(sorted(names))}")
    robot.check_reach()
    return robot
