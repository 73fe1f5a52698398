"""Robot files (docs/design.md section 5): good files load, every bad one is a RobotDefinitionError
on the API and exit status 2 with one line on stderr on the command line."""

from __future__ import annotations

import json
import subprocess

import pytest
from cli_run import run_in_process

from moveplan.errors import InputError, MoveplanError, RobotDefinitionError
from moveplan.robots import PRESETS, ROBOT_TYPES, FiveBar, load_robot, robot_from_dict

DESIGN_EXAMPLE = {
    "type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 5, "L4": 5,
    "link_radius": 0.0, "platform_radius": 0.0,
    "joint_limits": [[-3.14159, 3.14159], [-3.14159, 3.14159]],
    "obstacles": [{"type": "circle", "center": [4.5, 0.0], "radius": 1.0},
                  {"type": "polygon", "points": [[10, 2], [12, 2], [12, 4]]}],
}
MINIMAL = {"type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 5, "L4": 5}


def with_(**changes) -> dict:
    data = dict(MINIMAL)
    for key, value in changes.items():
        if value is ...:
            data.pop(key)
        else:
            data[key] = value
    return data


def obstacle(item) -> dict:
    return with_(obstacles=[item])


# (robot file contents, a word the message must contain)
BAD_FILES = {
    "unknown type": (with_(type="sixbar"), "type"),
    "no type": (with_(type=...), "type"),
    "not an object": ([8, 7, 7, 5, 5], "object"),
    "unknown key": (with_(L5=3), "L5"),
    "misspelt key": (with_(link_radus=0.1), "link_radus"),
    "missing length": (with_(L2=...), "L2"),
    "negative length": (with_(L1=-1), "L1"),
    "zero length": (with_(L0=0), "L0"),
    "text length": (with_(L1="abc"), "L1"),
    "numeric text length": (with_(L1="7"), "L1"),
    "null length": (with_(L3=None), "L3"),
    "boolean length": (with_(L4=True), "L4"),
    "list length": (with_(L1=[7]), "L1"),
    "cannot close": (with_(L0=100), "cannot close"),
    "inner annulus": (with_(L1=1, L2=30), "cannot close"),
    "negative radius": (with_(link_radius=-0.5), "link_radius"),
    "text radius": (with_(platform_radius="big"), "platform_radius"),
    "limits shape": (with_(joint_limits=[[0, 1]]), "joint_limits"),
    "limits order": (with_(joint_limits=[[1, 0], [0, 1]]), "joint_limits"),
    "limits range": (with_(joint_limits=[[0, 4], [0, 1]]), "joint_limits"),
    "limits text": (with_(joint_limits="none"), "joint_limits"),
    "obstacles not a list": (with_(obstacles={"type": "circle"}), "obstacles"),
    "obstacle not an object": (obstacle(5), "obstacles[0]"),
    "obstacle bad type": (obstacle({"type": "square", "center": [1, 1], "radius": 1}),
                          "type"),
    "obstacle no type": (obstacle({"center": [1, 1], "radius": 1}), "type"),
    "circle missing radius": (obstacle({"type": "circle", "center": [1, 1]}), "radius"),
    "circle missing center": (obstacle({"type": "circle", "radius": 1}), "center"),
    "circle negative radius": (obstacle({"type": "circle", "center": [1, 1], "radius": -1}),
                               "radius"),
    "circle zero radius": (obstacle({"type": "circle", "center": [1, 1], "radius": 0}),
                           "radius"),
    "circle text radius": (obstacle({"type": "circle", "center": [1, 1], "radius": "1"}),
                           "radius"),
    "circle short center": (obstacle({"type": "circle", "center": [1], "radius": 1}),
                            "center"),
    "circle text center": (obstacle({"type": "circle", "center": [1, "a"], "radius": 1}),
                           "center"),
    "circle unknown key": (obstacle({"type": "circle", "center": [1, 1], "radius": 1,
                                     "colour": "red"}), "colour"),
    "self-intersecting polygon": (
        obstacle({"type": "polygon", "points": [[0, 0], [2, 2], [2, 0], [0, 2]]}), "polygon"),
    "two-point polygon": (obstacle({"type": "polygon", "points": [[0, 0], [2, 2]]}),
                          "polygon"),
    "flat polygon": (obstacle({"type": "polygon", "points": [[0, 0], [1, 1], [2, 2]]}),
                     "polygon"),
    "polygon bad point": (obstacle({"type": "polygon", "points": [[0, 0], [2, 0], [1]]}),
                          "points"),
    "polygon unknown key": (obstacle({"type": "polygon", "points": [[0, 0], [2, 0], [1, 1]],
                                      "radius": 1}), "radius"),
    "empty obstacle name": (obstacle({"type": "circle", "center": [1, 1], "radius": 1,
                                      "name": ""}), "name"),
    "layers unknown body": (with_(layers={"arm": 0.0}), "arm"),
}

# Not representable in JSON, so only through the API.
BAD_DICTS = {
    "NaN length": with_(L1=float("nan")),
    "infinite length": with_(L0=float("inf")),
    "NaN radius": with_(link_radius=float("nan")),
    "NaN limit": with_(joint_limits=[[0.0, float("nan")], [0.0, 1.0]]),
    "NaN obstacle radius": obstacle({"type": "circle", "center": [1, 1],
                                     "radius": float("nan")}),
    "infinite obstacle center": obstacle({"type": "circle", "center": [float("inf"), 1],
                                          "radius": 1}),
}


# The command line is checked on one case of each kind of mistake (each run starts Python,
# ~0.25 s); the API is checked on all of them.
CLI_CASES = ["unknown type", "unknown key", "missing length", "negative length", "text length",
             "cannot close", "limits shape", "obstacle bad type", "circle missing radius",
             "circle negative radius", "self-intersecting polygon", "two-point polygon",
             "layers unknown body", "not an object"]


def run_cli(*args: str, cwd=None) -> subprocess.CompletedProcess:
    return run_in_process(*args, cwd=cwd)


def run_many(arg_lists) -> list[subprocess.CompletedProcess]:
    """Run several command lines, one after the other, in this process."""
    return [run_cli(*args) for args in arg_lists]


def assert_bad_input(result: subprocess.CompletedProcess) -> str:
    """Exit status 2, exactly one line on stderr, no traceback, nothing on stdout."""
    assert result.returncode == 2, (result.returncode, result.stderr)
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].strip(), result.stderr
    assert "Traceback" not in result.stderr
    assert result.stdout == ""
    return lines[0]


def test_error_hierarchy():
    for error in (RobotDefinitionError, InputError):
        assert issubclass(error, MoveplanError) and issubclass(error, ValueError)


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_bad_robot_definitions_raise(case):
    data, word = BAD_FILES[case]
    with pytest.raises(RobotDefinitionError) as info:
        robot_from_dict(json.loads(json.dumps(data)))
    assert word.lower() in str(info.value).lower(), str(info.value)
    if isinstance(data, dict):
        with pytest.raises(MoveplanError):
            load_robot(data)


@pytest.mark.parametrize("case", sorted(BAD_DICTS))
def test_non_finite_numbers_raise(case):
    with pytest.raises(RobotDefinitionError):
        robot_from_dict(BAD_DICTS[case])


@pytest.fixture(scope="module")
def cli_runs(tmp_path_factory):
    """case -> (word, completed process) for the CLI_CASES and the unreadable robots."""
    root = tmp_path_factory.mktemp("robots")
    specs = {}
    for case in CLI_CASES:
        data, word = BAD_FILES[case]
        path = root / f"{case.replace(' ', '_')}.json"
        path.write_text(json.dumps(data))
        specs[case] = (str(path), word)
    for case, (spec, word) in unreadable_files(root).items():
        specs[case] = (str(spec), word)
    runs = run_many([("pose", spec, "--X", "4,6") for spec, _ in specs.values()])
    return {case: (word, run) for (case, (_, word)), run in zip(specs.items(), runs)}


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_bad_robot_files_raise(case, tmp_path):
    data, word = BAD_FILES[case]
    path = tmp_path / "robot.json"
    path.write_text(json.dumps(data))
    with pytest.raises(RobotDefinitionError) as info:
        load_robot(path)
    assert word.lower() in str(info.value).lower()


@pytest.mark.parametrize("case", CLI_CASES)
def test_bad_robot_files_exit_2_with_one_line(case, cli_runs):
    word, run = cli_runs[case]
    line = assert_bad_input(run)
    assert line.startswith("moveplan: error:") and word.lower() in line.lower(), line


UNREADABLE = ["not JSON", "empty", "not UTF-8", "missing", "a directory", "unknown preset"]


def unreadable_files(root) -> dict:
    not_json = root / "not.json"
    not_json.write_text("{'type': 'fivebar'")
    empty = root / "empty.json"
    empty.write_text("")
    binary = root / "binary.json"
    binary.write_bytes(b"\xff\xfe\x00\x81")
    folder = root / "folder"
    folder.mkdir(exist_ok=True)
    return {"not JSON": (not_json, "JSON"), "empty": (empty, "JSON"),
            "not UTF-8": (binary, "read"), "missing": (root / "nope.json", "nope.json"),
            "a directory": (folder, "read"), "unknown preset": ("sixbar", "preset")}


@pytest.mark.parametrize("case", UNREADABLE)
def test_unreadable_robots(case, tmp_path, cli_runs):
    spec, word = unreadable_files(tmp_path)[case]
    with pytest.raises(RobotDefinitionError) as info:
        load_robot(spec)
    assert word.lower() in str(info.value).lower()
    word, run = cli_runs[case]
    line = assert_bad_input(run)
    assert line.startswith("moveplan: error:") and word.lower() in line.lower(), line


def test_the_design_example_loads(tmp_path):
    path = tmp_path / "robot.json"
    path.write_text(json.dumps(DESIGN_EXAMPLE))
    robot = load_robot(path)
    assert isinstance(robot, FiveBar)
    assert [o.kind for o in robot.obstacles] == ["circle", "polygon"]
    assert robot.obstacles[0].center == (4.5, 0.0) and robot.obstacles[0].radius == 1.0
    # 3.14159 is a printed pi: taken as pi (robots.params.ANGLE_ROUNDING = 1e-4), so the limits
    # span the full circle on both joints, which is no limit: the joints stay periodic
    assert robot.joint_limits is None and robot.joint_periodic == (True, True)
    assert load_robot(str(path)).to_json() == robot.to_json()


def test_optional_keys_default():
    robot = robot_from_dict(MINIMAL)
    assert robot.link_radius == 0 and robot.platform_radius == 0
    assert robot.joint_limits is None and robot.obstacles == ()
    assert robot.to_json() == FiveBar.preset().to_json()
    named = robot_from_dict(obstacle({"type": "circle", "center": [1, 1], "radius": 1,
                                      "name": "pillar"}))
    assert named.obstacles[0].name == "pillar"


def test_presets_and_pass_through():
    assert "fivebar" in PRESETS
    robot = load_robot("fivebar")
    assert load_robot(robot) is robot
    assert load_robot(MINIMAL).to_json() == robot.to_json()


# ------------------------------------------------------------ issue 27.11: BOM, keys, type
def test_a_robot_file_with_a_byte_order_mark_loads(tmp_path, capsys):
    """Path files accepted a UTF-8 byte-order mark and robot files refused it ("not valid
    JSON"): both take it now (Windows editors write one)."""
    from moveplan.cli import main

    path = tmp_path / "robot.json"
    path.write_bytes(b"\xef\xbb\xbf" + json.dumps(MINIMAL).encode())
    assert load_robot(path).to_json() == load_robot(MINIMAL).to_json()
    assert main(["pose", str(path), "--X", "4,6"]) == 0
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("text, key", [
    ('{"type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 5, "L4": 5, "L1": 9}', "L1"),
    ('{"type": "fivebar", "type": "rpr3"}', "type"),
    ('{"type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 5, "L4": 5, "obstacles": '
     '[{"type": "circle", "center": [4, 0], "radius": 1, "radius": 2}]}', "radius"),
])
def test_a_key_given_twice_is_refused_and_named(tmp_path, text, key, capsys):
    """json keeps the last of two equal keys: L1 = 9 silently won over L1 = 7."""
    from moveplan.cli import main

    path = tmp_path / "robot.json"
    path.write_text(text)
    with pytest.raises(RobotDefinitionError, match=f"gives the key '{key}' twice") as info:
        load_robot(path)
    assert str(path) in str(info.value)
    assert main(["pose", str(path), "--X", "4,6"]) == 2
    err = capsys.readouterr().err
    assert err.splitlines() == [f"moveplan: error: {info.value}"]


def test_a_problem_file_with_a_key_given_twice_is_refused(tmp_path):
    """read_json serves every JSON input (problem sets too)."""
    from moveplan.errors import FileFormatError
    from moveplan.planning.bench.problems import load_problems

    path = tmp_path / "problems.json"
    path.write_text('[{"name": "a", "start": [4, 6], "goal": [10, 4], "goal": [5, 6]}]')
    with pytest.raises(FileFormatError, match="gives the key 'goal' twice"):
        load_problems(path)


@pytest.mark.parametrize("data", [{"L0": 8}, {}])
def test_a_missing_type_is_said_missing_with_the_allowed_types(data, tmp_path):
    """It said "unknown robot type None"."""
    for spec in (data, tmp_path / "robot.json"):
        (tmp_path / "robot.json").write_text(json.dumps(data))
        with pytest.raises(RobotDefinitionError) as info:
            load_robot(spec)
        message = str(info.value)
        assert "'type' key is missing" in message and "None" not in message
        assert all(kind in message for kind in ROBOT_TYPES), message


def test_a_robot_file_that_is_not_an_object_says_what_it_holds(tmp_path):
    path = tmp_path / "robot.json"
    path.write_text("[1, 2]")
    with pytest.raises(RobotDefinitionError, match=r"JSON object with a 'type' key .*got list"):
        load_robot(path)
