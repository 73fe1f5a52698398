"""The leg library's presets from the command line, in process (``moveplan.cli.main``).

Every robot list a help text or an error message prints comes from the registry: a preset
registered here shows up in ``moveplan pose --help`` and in the unknown-robot error. Then the
whole pipeline runs on every new preset: ``pose`` (every preset, the Gough-Stewart included),
and ``aspects``, ``certify`` and ``plan`` on the biglide, the 3-PRR, the 3-RRR and the linear
Delta. The answers are checked against an independent model written here in plain numpy from
the robot files alone (the distance legs |C_i(X) - B_i(q_i)| = d_i(q_i) of docs/design.md),
not with the library's kinematics.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np
import pytest

import moveplan.robots as robots
from moveplan.aspects import free_aspects
from moveplan.cli import main
from moveplan.robots import DESCRIPTIONS, load_robot, preset_name, register_preset

#: the issue's two-leg example: a five-bar written as two RR legs on a point platform
TWO_LEGS = {"type": "parallel", "platform": "point",
            "legs": [{"kind": "RR", "base": [0, 0], "proximal": 7, "distal": 7,
                      "attach": [0, 0]},
                     {"kind": "RR", "base": [8, 0], "proximal": 5, "distal": 5,
                      "attach": [0, 0]}],
            "link_radius": 0.0, "obstacles": []}


# ----------------------------------------------------------------- an independent model
def _rotation(platform: str, X: np.ndarray) -> np.ndarray:
    """R(X) per pose: (N, 2, 2) for a planar platform, (N, 3, 3) for the others."""
    n = len(X)
    if platform == "point":
        return np.broadcast_to(np.eye(2), (n, 2, 2))
    if platform == "translation":
        return np.broadcast_to(np.eye(3), (n, 3, 3))
    if platform == "planar":
        c, s = np.cos(X[:, 2]), np.sin(X[:, 2])
        return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)

    def turn(angle, i, j):  # a rotation in the (i, j) plane
        R = np.tile(np.eye(3), (n, 1, 1))
        c, s = np.cos(angle), np.sin(angle)
        R[:, i, i], R[:, i, j], R[:, j, i], R[:, j, j] = c, -s, s, c
        return R
    # R = Rz(yaw) Ry(pitch) Rx(roll); Ry turns z into x: its (z, x) plane
    return turn(X[:, 5], 0, 1) @ turn(X[:, 4], 2, 0) @ turn(X[:, 3], 1, 2)


def _platform_points(description: dict, X: np.ndarray) -> np.ndarray:
    """C_i(X) = p + R attach_i: (N, legs, dim)."""
    dim = 2 if description["platform"] in ("point", "planar") else 3
    R = _rotation(description["platform"], X)
    attach = np.array([leg.get("attach", [0.0] * dim) for leg in description["legs"]], float)
    return X[:, None, :dim] + np.einsum("nij,lj->nli", R, attach)


def _leg_closure(leg: dict, C: np.ndarray, q: np.ndarray) -> np.ndarray:
    """|C - B(q)| - d(q) for one leg: C (N, dim), q (N,)."""
    base = np.array(leg["base"], float)
    kind = leg["kind"]
    if kind == "RR":
        B = base + leg["proximal"] * np.stack([np.cos(q), np.sin(q)], -1)
        return np.linalg.norm(C - B, axis=1) - leg["distal"]
    if kind in ("PR", "PUS"):
        B = base + q[:, None] * np.array(leg["axis"], float)
        return np.linalg.norm(C - B, axis=1) - leg["distal" if kind == "PR" else "rod"]
    if kind in ("RP", "UPS"):
        return np.linalg.norm(C - base, axis=1) - q
    raise AssertionError(f"no independent model of a {kind} leg")


def _leg_reaches(leg: dict, C: np.ndarray) -> np.ndarray:
    """Whether some actuated value inside the leg's limits closes it at C (N, dim)."""
    base = np.array(leg["base"], float)
    kind, limits = leg["kind"], leg.get("limits", [-math.inf, math.inf])
    if kind == "RR":  # unlimited joints in the presets: the annulus of the two links
        r = np.linalg.norm(C - base, axis=1)
        return (r > abs(leg["proximal"] - leg["distal"])) & (r < leg["proximal"] + leg["distal"])
    if kind in ("PR", "PUS"):
        axis = np.array(leg["axis"], float)
        along = (C - base) @ axis
        off = np.linalg.norm(C - base - along[:, None] * axis, axis=1)
        d = leg["distal" if kind == "PR" else "rod"]
        with np.errstate(invalid="ignore"):
            half = np.sqrt(d * d - off * off)
        roots = np.stack([along + half, along - half])
        return (off < d) & np.any((roots > limits[0]) & (roots < limits[1]), axis=0)
    if kind in ("RP", "UPS"):
        r = np.linalg.norm(C - base, axis=1)
        return (r > limits[0]) & (r < limits[1])
    raise AssertionError(f"no independent model of a {kind} leg")


def closure_residuals(description: dict, X, q) -> np.ndarray:
    """|C_i(X) - B_i(q_i)| - d_i(q_i) for every leg: (N, legs)."""
    X, q = np.atleast_2d(np.asarray(X, float)), np.atleast_2d(np.asarray(q, float))
    C = _platform_points(description, X)
    return np.stack([_leg_closure(leg, C[:, i], q[:, i])
                     for i, leg in enumerate(description["legs"])], axis=1)


def reachable(description: dict, X: np.ndarray) -> np.ndarray:
    """Whether every leg closes at X in some working mode (the workspace W, (N,) bool)."""
    C = _platform_points(description, X)
    return np.logical_and.reduce([_leg_reaches(leg, C[:, i])
                                  for i, leg in enumerate(description["legs"])])


def _run(argv: list[str], capsys) -> tuple[int, str, str]:
    status = main(argv)
    out, err = capsys.readouterr()
    return status, out, err


def _answer(argv: list[str], tmp_path, capsys) -> dict:
    path = tmp_path / f"{argv[0]}.json"
    status, _, err = _run([*argv, "--json", str(path)], capsys)
    assert status == 0, err
    return json.loads(path.read_text())


# ----------------------------------------------------------------------------- the registry
@pytest.fixture
def registry(monkeypatch):
    """The registry, restored after the test (register_preset rebinds PRESETS)."""
    monkeypatch.setattr(robots, "DESCRIPTIONS", dict(robots.DESCRIPTIONS))
    monkeypatch.setattr(robots, "PRESETS", robots.PRESETS)
    yield robots
    robots._preset_fingerprints.cache_clear()


def test_a_registered_preset_shows_in_help_and_errors(registry, tmp_path, capsys):
    assert "twolegs" not in registry.PRESETS
    register_preset("twolegs", TWO_LEGS)
    # among the descriptions by platform: after the other point-platform preset
    assert registry.PRESETS.index("twolegs") == registry.PRESETS.index("biglide") + 1
    for command in ("pose", "aspects", "certify", "plan", "sweep"):
        with pytest.raises(SystemExit) as done:
            main([command, "--help"])
        assert done.value.code == 0
        text = " ".join(capsys.readouterr().out.split())
        robot_help = text.split("positional arguments:")[1].split("options:")[0]
        assert "twolegs" in robot_help and "rrr3" in robot_help, (command, robot_help)
    with pytest.raises(SystemExit):
        main(["pose", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    # the pose forms: the new point-platform preset is written x,y, beside the five-bar
    assert "x,y (fivebar, biglide, twolegs)" in text, text
    assert "x,y,z,roll,pitch,yaw (gough)" in text

    status, out, err = _run(["pose", "sixbar", "--X", "4,6"], capsys)
    assert status == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("moveplan: error: no robot 'sixbar'")
    assert "twolegs" in err and "lineardelta" in err

    answer = _answer(["pose", "twolegs", "--X", "4,6"], tmp_path, capsys)
    assert len(answer["configurations"]) == 4  # the five-bar's four working modes reach (4, 6)
    assert preset_name(load_robot(TWO_LEGS)) == "twolegs"
    assert json.loads(json.dumps(registry.DESCRIPTIONS["twolegs"])) == TWO_LEGS


def test_register_preset_refuses_taken_names_and_bad_descriptions(registry):
    before = (registry.PRESETS, dict(registry.DESCRIPTIONS))
    for name, description, says in (
            ("rrr3", TWO_LEGS, "already"),
            ("Two Legs", TWO_LEGS, "lower-case word"),
            (7, TWO_LEGS, "lower-case word"),
            ("oneleg", {**TWO_LEGS, "legs": TWO_LEGS["legs"][:1]}, "leg"),
            ("badkind", {**TWO_LEGS, "legs": [{**TWO_LEGS["legs"][0], "kind": "RX"},
                                               TWO_LEGS["legs"][1]]}, "RX")):
        with pytest.raises(robots.RobotDefinitionError, match=says):
            register_preset(name, description)
    assert (registry.PRESETS, registry.DESCRIPTIONS) == before


def test_an_aspect_depth_a_map_cannot_have_is_refused_with_the_description(tmp_path, capsys):
    """A description's aspect_depth is the map's default depth: one free_aspects takes (at
    most 14), or the robot file is refused when loaded, not at the map."""
    path = tmp_path / "deep.json"
    path.write_text(json.dumps({**TWO_LEGS, "aspect_depth": 15}))
    status, _, err = _run(["pose", str(path), "--X", "4,6"], capsys)
    assert status == 2 and "aspect_depth must be a whole number in [1, 14]" in err
    assert load_robot({**TWO_LEGS, "aspect_depth": 14}).aspect_depth == 14


def test_the_preset_lists_are_generated_not_written():
    """No help text of the command line names fewer presets than the registry holds, and the
    default depths it writes out are the map's."""
    from moveplan.aspects.compute import default_depth
    from moveplan.cli import build_parser
    from moveplan.cli.common import DEFAULT_DEPTHS, depth_help

    assert DEFAULT_DEPTHS == {dof: default_depth(dof) for dof in DEFAULT_DEPTHS}
    own = {name: load_robot(name).aspect_depth for name in robots.PRESETS}
    assert depth_help().endswith(", ".join(
        f"{depth} for {', '.join(n for n in own if own[n] == depth)}"
        for depth in dict.fromkeys(d for d in own.values() if d is not None)))

    parser = build_parser()
    (commands,) = [a for a in parser._actions if hasattr(a, "choices") and a.choices]
    for name, sub in commands.choices.items():
        for action in sub._actions:
            if action.dest == "robot":
                assert all(preset in action.help for preset in robots.PRESETS), name
            if action.metavar == "POSE" and action.dest in ("X", "start"):
                assert all(preset in action.help for preset in robots.PRESETS), name


# ------------------------------------------------------------------------------ the pipeline
#: per preset: a pose inside its workspace, a path between two poses of one free aspect and the
#: map's depth, shallow so that the suite stays fast
PIPELINE = {
    "biglide": dict(pose="0,0.5", path=("0,0.5", "0.2,0.4"), depth=5),
    "prr3": dict(pose="0,0,0", path=("0,0.02,0", "0.03,0.05,0.1"), depth=5),
    "rrr3": dict(pose="0,0,0", path=("0,0,0", "0.1,0.05,0.1"), depth=6),
    "lineardelta": dict(pose="0,0,-0.3", path=("0,0,-0.3", "0.05,0.02,-0.25"), depth=4),
}
#: the 3-RRR's charts hold no cell proven inside before depth 6 (about 60 s of CPU): its map,
#: and so its aspects and plan, run with MOVEPLAN_LONG=1 only; its pose and certify always run
LONG = os.environ.get("MOVEPLAN_LONG") == "1"
MAPPED = [pytest.param(name, marks=pytest.mark.skipif(
    name == "rrr3" and not LONG, reason="the 3-RRR's depth-6 map takes a minute: "
    "MOVEPLAN_LONG=1")) for name in PIPELINE]
FAR = {"biglide": "3,3", "prr3": "3,3,0", "rrr3": "3,3,0", "lineardelta": "0,0,3",
       "gough": "3,3,3,0,0,0"}


def _modes_reaching(description: dict, X: np.ndarray) -> int:
    """How many working modes close every leg at X (independent: two roots per RR, PR and
    PUS leg inside the limits, one per UPS)."""
    C = _platform_points(description, X[None])
    total = 1
    for i, leg in enumerate(description["legs"]):
        base, limits = np.array(leg["base"], float), leg.get("limits", [-math.inf, math.inf])
        if leg["kind"] == "UPS":
            total *= int(_leg_reaches(leg, C[:, i])[0])
        elif leg["kind"] == "RR":
            total *= 2 * int(_leg_reaches(leg, C[:, i])[0])
        else:
            axis = np.array(leg["axis"], float)
            along = float((C[0, i] - base) @ axis)
            off2 = float(np.sum((C[0, i] - base - along * axis) ** 2))
            d = leg["distal" if leg["kind"] == "PR" else "rod"]
            half = math.sqrt(max(d * d - off2, 0.0)) if off2 < d * d else math.nan
            total *= sum(limits[0] < along + s * half < limits[1] for s in (1, -1))
    return total


@pytest.mark.parametrize("name", [*PIPELINE, "gough"])
def test_pose_gives_every_configuration_that_closes_the_legs(name, tmp_path, capsys):
    description = DESCRIPTIONS[name]
    robot = load_robot(name)
    pose = PIPELINE[name]["pose"] if name in PIPELINE else "0,0,1,0.1,-0.05,0.2"
    answer = _answer(["pose", name, "--X", pose], tmp_path, capsys)
    X = np.array([float(v) for v in pose.split(",")])
    configs = answer["configurations"]
    assert len(configs) == _modes_reaching(description, X) > 0
    assert len({tuple(c["working_mode"]) for c in configs}) == len(configs)
    for c in configs:
        assert len(c["q"]) == robot.dof == len(description["legs"])
        assert len(c["working_mode"]) == robot.dof and set(c["working_mode"]) <= {-1, 1}
        np.testing.assert_allclose(c["X"], X, rtol=0, atol=0)
        # every leg closes (lengths of order 1 m: 1e-9 m is rounding, not a near miss)
        np.testing.assert_allclose(closure_residuals(description, X, c["q"]), 0, atol=1e-9)
        assert c["det_sign"] == np.sign(c["det_A"]) != 0
    status, out, _ = _run(["pose", name, "--X", pose], capsys)
    # the configuration rows (indented by two; margins and assembly modes by four)
    rows = [line for line in out.splitlines()[3:] if line.startswith("  (")]
    header = out.splitlines()[2]
    assert status == 0 and len(rows) == len(configs)
    for row, c in zip(rows, configs):  # the columns stay apart, even for six legs
        mode = "(" + ",".join("+" if m > 0 else "-" for m in c["working_mode"]) + ")"
        assert row.split()[0] == mode, row
        assert row.index("(", len(mode) + 2) >= header.index("q = ("), (header, row)
    status, out, _ = _run(["pose", name, "--X", FAR[name]], capsys)
    assert status == 0 and "0 configuration(s)" in out  # outside the workspace: none
    status, _, err = _run(["pose", name, "--X", "1,2,3,4,5,6,7"], capsys)
    assert status == 2 and err.count("\n") == 1 and err.startswith("moveplan: error:")


_MAPS: dict[str, tuple[dict, object]] = {}


@pytest.fixture(scope="module")
def maps(tmp_path_factory):
    """name -> (the JSON answer, the aspects.npz) of ``moveplan aspects --out``, built on first
    use at the preset's shallow depth."""
    folder = tmp_path_factory.mktemp("maps")

    def build(name: str) -> tuple[dict, object]:
        if name not in _MAPS:
            depths = dict(depth=PIPELINE[name]["depth"], min_depth=3, q_depth=3)
            answer_path = folder / f"{name}.json"
            argv = ["aspects", name, "--depth", str(depths["depth"]), "--min-depth", "3",
                    "--q-depth", "3", "--quiet", "--json", str(answer_path)]
            npz = folder / name / "aspects.npz"
            if name == "biglide":  # --out once: its figures cost 7x the 3-DOF maps
                argv += ["--out", str(folder / name)]
            assert main(argv) == 0, name
            answer = json.loads(answer_path.read_text())
            if name == "biglide":
                assert {Path(f).name for f in answer["files"]} >= {
                    "aspects.npz", "aspects.geojson", "manifest.json", "workspace.png"}
                assert all(Path(f).exists() for f in answer["files"])
            else:  # the same map through the API, for certify and plan
                npz.parent.mkdir()
                free_aspects(load_robot(name), progress=False, **depths).save(npz)
            _MAPS[name] = (answer, npz)
        return _MAPS[name]
    yield build
    _MAPS.clear()


@pytest.mark.slow
@pytest.mark.parametrize("name", MAPPED)
def test_aspects_bound_the_workspace_a_monte_carlo_estimates(name, maps):
    answer, npz = maps(name)
    assert npz.exists() and answer["certified"]
    assert answer["robot_sha256"] == robots.fingerprint(load_robot(name))
    robot = load_robot(name)
    assert answer["working_modes"] == robot.working_modes().tolist()
    box = robot.workspace_bounds
    rng = np.random.default_rng(7)
    count = 200_000
    X = rng.uniform(box[:, 0], box[:, 1], size=(count, robot.dof))
    p = float(reachable(DESCRIPTIONS[name], X).mean())
    volume = float(np.prod(box[:, 1] - box[:, 0]))
    sigma = volume * math.sqrt(max(p * (1 - p), 1.0 / count) / count)
    lo, hi = answer["measure_bounds"]["workspace"]["bounds"]
    # proven bounds against a binomial estimate: 5 sigma of sampling error either side
    assert lo - 5 * sigma <= p * volume <= hi + 5 * sigma, (p * volume, lo, hi)
    free = answer["measure_bounds"]["free_workspace"]["bounds"]
    assert 0 <= free[0] <= lo + 1e-12 and free[1] <= hi + 1e-12
    counts = answer["free_aspect_count"]
    assert counts["proven"] and counts["count_range"][0] >= 1
    assert len(answer["aspects"]) >= counts["count_range"][0]
    # the aspects of one chart are disjoint parts of W_F (those of different charts overlap)
    charts: dict[tuple, float] = {}
    for aspect in answer["aspects"]:
        key = (tuple(aspect["working_mode"]), aspect["det_sign"])
        charts[key] = charts.get(key, 0.0) + aspect["w_measure_bounds"][0]
    assert max(charts.values()) <= free[1] + 1e-12


def _leg_root(leg: dict, C: np.ndarray, sign: int) -> tuple[np.ndarray, np.ndarray]:
    """q of one leg in working mode ``sign`` at C (N, dim), and where it exists: sliders
    q = t + s sqrt(d^2 - h^2) (then B_ii = 2 s sqrt(...)); an RR leg the law of cosines,
    theta = atan2(w) + s alpha (tests/test_rrr3.py checks that this s is sign B_ii)."""
    base = np.array(leg["base"], float)
    w = C - base
    with np.errstate(invalid="ignore"):
        if leg["kind"] == "RR":
            l, d = leg["proximal"], leg["distal"]
            r = np.linalg.norm(w, axis=1)
            alpha = np.arccos(np.clip((l * l + r * r - d * d) / (2 * l * r), -1, 1))
            q = np.arctan2(w[:, 1], w[:, 0]) + sign * alpha
            return q, (r > abs(l - d)) & (r < l + d)
        axis = np.array(leg["axis"], float)
        along = w @ axis
        off2 = np.sum((w - along[:, None] * axis) ** 2, axis=1)
        d = leg["distal" if leg["kind"] == "PR" else "rod"]
        q = along + sign * np.sqrt(d * d - off2)
        lo, hi = leg["limits"]
        return q, (off2 < d * d) & (q > lo) & (q < hi)


def chart_masks(description: dict, X: np.ndarray) -> dict[tuple, np.ndarray]:
    """(working mode, sign det A) -> which poses X (N, n) lie in that plain chart, with A's
    rows written here: 2 (C_i - B_i) for a point or translating platform, 2 (v_i,
    (R attach_i) x v_i) for a planar one."""
    legs, platform = description["legs"], description["platform"]
    C = _platform_points(description, X)
    out = {}
    for mode in np.array(np.meshgrid(*[[1, -1]] * len(legs), indexing="ij")).reshape(
            len(legs), -1).T:
        rows, ok = [], np.ones(len(X), bool)
        for i, (leg, s) in enumerate(zip(legs, mode)):
            q, valid = _leg_root(leg, C[:, i], int(s))
            ok &= valid
            base = np.array(leg["base"], float)
            if leg["kind"] == "RR":
                B = base + leg["proximal"] * np.stack([np.cos(q), np.sin(q)], -1)
            else:
                B = base + q[:, None] * np.array(leg["axis"], float)
            v = C[:, i] - B
            if platform == "planar":
                arm = C[:, i] - X[:, :2]  # R attach_i
                v = np.column_stack([v, arm[:, 0] * v[:, 1] - arm[:, 1] * v[:, 0]])
            rows.append(2 * v)
        with np.errstate(invalid="ignore"):
            det = np.linalg.det(np.nan_to_num(np.stack(rows, axis=1)))
        for sign in (1, -1):
            out[(tuple(int(m) for m in mode), sign)] = ok & (np.sign(det) == sign)
    return out


@pytest.mark.slow
@pytest.mark.parametrize("name", [n for n in MAPPED if n.values[0] != "rrr3"])
def test_plain_chart_volumes_lie_in_their_proven_bounds(name, maps):
    """Each plain chart's volume, estimated by Monte Carlo with the model above, inside the
    bounds the map proves (the 3-RRR's own test, tests/test_rrr3.py, does the same)."""
    from moveplan.aspects import AspectMap

    _, npz = maps(name)
    amap = AspectMap.load(npz)
    box = amap.robot.workspace_bounds
    count = 200_000
    X = np.random.default_rng(5).uniform(box[:, 0], box[:, 1], size=(count, amap.robot.dof))
    volume = float(np.prod(box[:, 1] - box[:, 0]))
    masks = chart_masks(DESCRIPTIONS[name], X)
    layout = amap.layout
    for c, chart in enumerate(layout.charts):
        p = float(masks[(chart.working_mode, chart.det_sign)].mean())
        sigma = volume * math.sqrt(max(p * (1 - p), 1.0 / count) / count)
        _, inner, outer = amap.w_tree.measure(layout.chart_channel(c, collisions=False))
        assert inner - 5 * sigma <= p * volume <= outer + 5 * sigma, (chart.label(), p * volume,
                                                                     inner, outer)


def _certified(name: str, tmp_path, capsys, extra=()) -> dict:
    start, goal = PIPELINE[name]["path"]
    cert = _answer(["certify", name, "--path", f"{start} {goal}", "--trajectory", *extra],
                   tmp_path, capsys)
    assert cert["feasible"] is True and cert["proof"] is True
    assert cert["margins"]["min_abs_det_A"] > 0 and cert["margins"]["min_clearance"] >= 0
    X, q = np.array(cert["trajectory"]["X"]), np.array(cert["trajectory"]["q"])
    assert len(X) >= 2
    np.testing.assert_allclose(X[[0, -1]], [[float(v) for v in p.split(",")]
                                            for p in (start, goal)], atol=1e-12)
    # every sample closes every leg, in the one working mode the certificate names
    np.testing.assert_allclose(closure_residuals(DESCRIPTIONS[name], X, q), 0, atol=1e-9)
    modes = load_robot(name).working_mode_of(X, q)
    assert np.all(modes == np.asarray(cert["working_mode"]))
    return cert


@pytest.mark.parametrize("name", sorted(PIPELINE))
def test_certify_a_path_without_a_map(name, tmp_path, capsys):
    cert = _certified(name, tmp_path, capsys)
    assert cert["aspect"] is None  # (no map: no aspect to name)


@pytest.mark.parametrize("name", MAPPED)
def test_certify_and_plan_a_path_inside_one_free_aspect(name, maps, tmp_path, capsys):
    description = DESCRIPTIONS[name]
    _, npz = maps(name)
    start, goal = PIPELINE[name]["path"]
    cert = _certified(name, tmp_path, capsys, ["--aspects", str(npz)])
    assert cert["aspect"] is not None and cert["aspect"] in cert["aspects_at_start"]
    assert cert["aspect"] in cert["aspects_at_end"]

    plan = _answer(["plan", name, "--start", start, "--goal", goal, "--aspects", str(npz),
                    "--seed", "1", "--time", "2", "--quiet"], tmp_path, capsys)
    assert plan["status"] == "solved", plan["reason"]
    assert plan["verification"]["certified"] and plan["verification"]["proof"]
    assert all(plan["aspect"] in c["aspects"] for c in plan["point_aspects"])  # start and goal
    X = np.array([s["X"] for s in plan["path"]])
    q = np.array([s["q"] for s in plan["path"]])
    np.testing.assert_allclose(X[0], [float(v) for v in start.split(",")], atol=1e-12)
    np.testing.assert_allclose(X[-1], [float(v) for v in goal.split(",")], atol=1e-12)
    np.testing.assert_allclose(closure_residuals(description, X, q), 0, atol=1e-7)
    # one working mode along the motion: no leg changes its assembly on the way
    robot = load_robot(name)
    modes = robot.working_mode_of(X, q)
    assert np.all(modes == np.asarray(plan["working_mode"])), modes
