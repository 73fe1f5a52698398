"""Robot descriptions (``"type": "parallel"``): what a user writes, and one clear line for
every mistake, from the library and from the command line."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from moveplan.cli import main
from moveplan.errors import RobotDefinitionError
from moveplan.robots import PRESETS, load_robot, robot_from_dict

FIVEBAR = {"type": "parallel", "platform": "point",
           "legs": [{"kind": "RR", "base": [0, 0], "proximal": 7, "distal": 7},
                    {"kind": "RR", "base": [8, 0], "proximal": 5, "distal": 5}],
           "base_body": "segment"}
RPR = load_robot("rpr3")
PLANAR = {"type": "parallel", "platform": "planar",
          "legs": [{"kind": "RP", "base": list(map(float, a)), "attach": list(map(float, b)),
                    "limits": [10, 32]} for a, b in zip(RPR.base_points, RPR.platform_points)],
          "base_body": "points"}
DELTA_LEG = {"kind": "RUS", "base": [0.2, 0, 0], "axis": [0, 1, 0], "zero": [1, 0, 0],
             "arm": 0.3, "rod": 0.8, "attach": [0.05, 0, 0]}


def edited(data: dict, path: str, value) -> dict:
    """A copy of ``data`` with the value at ``path`` (``legs.0.axis``) replaced (``...`` deletes
    it)."""
    out = copy.deepcopy(data)
    node = out
    keys = path.split(".")
    for key in keys[:-1]:
        node = node[int(key)] if isinstance(node, list) else node[key]
    last = int(keys[-1]) if isinstance(node, list) else keys[-1]
    if value is ...:
        del node[last]
    else:
        node[last] = value
    return out


def test_a_description_in_a_few_lines_is_the_five_bar():
    robot = load_robot(FIVEBAR)
    preset = load_robot("fivebar")
    X = np.array([[4.0, 6.0], [3.0, 5.0], [10.0, 4.0]])
    for mode in preset.working_modes():
        np.testing.assert_array_equal(robot.inverse(X, mode)[0], preset.inverse(X, mode)[0])
    assert robot.body_names() == preset.body_names()
    assert robot_from_dict(robot.to_json()).to_json() == robot.to_json()


def test_every_preset_is_listed_and_loads():
    for name in ("fivebar", "rpr3", "delta", "rrr3", "biglide", "prr3", "lineardelta"):
        assert name in PRESETS
        robot = load_robot(name)
        assert robot.dof in (2, 3)


BAD = {
    "a leg too few": (edited(FIVEBAR, "legs", FIVEBAR["legs"][:1]), "needs 2 legs"),
    "a leg too many": (edited(PLANAR, "legs", PLANAR["legs"] * 2), "needs 3 legs"),
    "unknown platform": (edited(FIVEBAR, "platform", "tripod"), "platform must be one of"),
    "unknown kind": (edited(FIVEBAR, "legs.0.kind", "RRR"), "kind must be one of"),
    # (found by the fuzz suite: a list where a name belongs was a TypeError, not one line)
    "a list as the platform": (edited(FIVEBAR, "platform", [1, 2]), "platform must be one of"),
    "a list as a leg's kind": (edited(FIVEBAR, "legs.0.kind", ["RR"]), "kind must be one of"),
    "unknown field": (edited(FIVEBAR, "legs.0.length", 3), "unknown key"),
    "unknown top-level field": (edited(FIVEBAR, "colour", "red"), "unknown key"),
    "missing field": (edited(FIVEBAR, "legs.1.distal", ...), "missing 'distal'"),
    "a spatial leg on a planar platform": (
        edited(PLANAR, "legs.0", DELTA_LEG), "takes planar legs"),
    "zero axis": (edited({"type": "parallel", "platform": "translation",
                          "legs": [DELTA_LEG] * 3}, "legs.0.axis", [0, 0, 0]),
                  "zero vector"),
    "non-unit axis": (edited({"type": "parallel", "platform": "translation",
                              "legs": [DELTA_LEG] * 3}, "legs.0.axis", [0, 2, 0]),
                      "unit vector"),
    "zero not perpendicular": (edited({"type": "parallel", "platform": "translation",
                                       "legs": [DELTA_LEG] * 3}, "legs.0.zero",
                                      [0.6, 0.8, 0]), "perpendicular"),
    "negative length": (edited(FIVEBAR, "legs.0.proximal", -7), "length > 0"),
    "NaN length": (edited(FIVEBAR, "legs.0.distal", float("nan")), "finite"),
    "text length": (edited(FIVEBAR, "legs.0.distal", "7"), "must be a number"),
    "missing slider limits": (
        {"type": "parallel", "platform": "point",
         "legs": [{"kind": "PR", "base": [0, 0], "axis": [1, 0], "distal": 1},
                  {"kind": "PR", "base": [0, 0], "axis": [1, 0], "distal": 1,
                   "limits": [0, 1]}]}, "missing 'limits'"),
    "limits crossed": (edited(PLANAR, "legs.0.limits", [32, 10]), "low < high"),
    "revolute limits beyond pi": (edited(FIVEBAR, "legs.0.limits", [-4, 1]), "[-pi, pi]"),
    "planar attach missing": (edited(PLANAR, "legs.1.attach", ...), "needs each leg's 'attach'"),
    "point platform attach": (edited(FIVEBAR, "legs.0.attach", [1, 0]), "ends at P"),
    "legs that cannot close": (edited(FIVEBAR, "legs.1.base", [100, 0]), "cannot close"),
    "a leg that reaches no pose": (
        {"type": "parallel", "platform": "point",
         "legs": [{"kind": "RR", "base": [0, 0], "proximal": 3, "distal": 1},
                  {"kind": "RP", "base": [0, 0], "limits": [0.1, 1]}]},
        "legs[0] (RR) reaches no pose"),
    "segment base of three legs": (edited(PLANAR, "base_body", "segment"), "two legs"),
    "unknown body kind": (edited(FIVEBAR, "platform_body", "disc"), "platform_body must be"),
    "layers of an unknown body": (edited(FIVEBAR, "layers", {"leg9.distal": 1}),
                                  "unknown body"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_descriptions_raise_one_clear_error(case):
    data, words = BAD[case]
    with pytest.raises(RobotDefinitionError) as info:
        robot_from_dict(json.loads(json.dumps(data, allow_nan=True)))
    message = str(info.value)
    assert words.lower() in message.lower(), message
    assert "\n" not in message


@pytest.mark.parametrize("case", ["unknown kind", "zero axis", "a leg that reaches no pose",
                                  "a leg too few"])
def test_bad_descriptions_exit_2_with_one_line(case, tmp_path, capsys):
    path = tmp_path / "robot.json"
    path.write_text(json.dumps(BAD[case][0]))
    assert main(["pose", str(path), "--X", "1,1"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert BAD[case][1].lower() in err.lower()
