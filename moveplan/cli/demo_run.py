"""``moveplan demo``: Chablat & Wenger's analysis of the five-bar, end to end.

It computes the free aspects of the paper's five-bar, draws the paper's figures, certifies the
trajectories AB, CD and EFG, plans one motion inside an aspect, and writes ``report.json`` and
``index.html`` into the output folder.
"""

from __future__ import annotations

import html
import time
from pathlib import Path

import numpy as np

from moveplan.core.files import atomic_write, is_stdout, write_json
from moveplan.core.fmt import interval, number, percent, vector
from moveplan.core.progress import stage
from moveplan.robots.base import format_mode

__all__ = ["TRAJECTORIES", "PLANNED_MOTION", "run_demo"]

# The paper's figures are lost; these points reproduce its three trajectories on the preset.
TRAJECTORIES = {
    # P crosses the base segment at (4, 0): every chart fails; the one chart that holds A,
    # (+,-) with det A < 0, fails by collision (the distal links and P meet the base).
    "AB": {"points": [[4.0, 0.5], [4.0, -0.5]], "labels": ["A", "B"]},
    # inside free W-aspects of (+,+) and of (+,-), det A > 0: feasible (certify picks the chart
    # with the larger det A margin, (+,+)).
    "CD": {"points": [[4.0, 6.0], [10.0, 4.0]], "labels": ["C", "D"]},
    # every point lies in W_F, but E is only in a (+,-) det A < 0 aspect and G only in det A > 0
    # aspects of (+,+) and (+,-): no chart holds the whole path, so it is infeasible.
    "EFG": {"points": [[3.0, 5.0], [6.0, 5.0], [10.0, 4.0]], "labels": ["E", "F", "G"]},
}
# The Gough-Stewart hexapod (preset gough): its nominal workspace (x, y in [-0.1, 0.1] m, z in
# [0.95, 1.15] m, roll, pitch, yaw in [-10, 10] deg), verified as one box, and a motion-cueing
# path of sinusoids inside it, certified. At six DOF no global map is built: boxes and paths are.
HEXAPOD_BOX = np.array([[-0.1, 0.1], [-0.1, 0.1], [0.95, 1.15], *[[-np.pi / 18, np.pi / 18]] * 3])


def cueing_path(vertices: int = 1000) -> np.ndarray:
    """A motion-cueing path of the hexapod: sinusoids of 0.08 m and 8 deg about (0, 0, 1.05),
    inside :data:`HEXAPOD_BOX`, ``vertices`` poses (x, y, z, roll, pitch, yaw)."""
    t = np.linspace(0.0, 1.0, vertices)
    deg = np.pi / 180
    return np.column_stack([
        0.08 * np.sin(6 * np.pi * t), 0.08 * np.sin(4 * np.pi * t + 1.0),
        1.05 + 0.08 * np.sin(10 * np.pi * t), 8 * deg * np.sin(8 * np.pi * t),
        8 * deg * np.sin(6 * np.pi * t + 0.5), 8 * deg * np.sin(4 * np.pi * t + 2)])


# in free aspect A1 ((+,-), det A > 0), a crescent around the base: the straight segment leaves
# the aspect, so the planner has to go around.
PLANNED_MOTION = {"start": [1.0, 6.0], "goal": [11.0, -2.0]}


def run_demo(out_dir="moveplan-demo", quick: bool = False, quiet: bool = False,
             json_path: str | None = None) -> dict:
    """Run the demo, write every file into ``out_dir`` and return the report.

    The files are one set (:func:`moveplan.core.files.output_set`): built beside ``out_dir``, then
    swapped in whole with their ``manifest.json``, so ``out_dir`` never mixes two runs' files;
    it must be new, empty or written by moveplan (InputError before any work otherwise).
    """
    import matplotlib

    matplotlib.use("Agg")
    from moveplan.core.files import check_output_set, output_set
    from moveplan.robots import fingerprint, load_robot

    started = time.perf_counter()
    check_output_set(out_dir)
    out = Path(out_dir)
    robot = load_robot("fivebar")
    with output_set(out_dir, command="demo", robot=robot.to_json(),
                    robot_sha256=fingerprint(robot)) as building:
        report, amap, certificates, result, written = _run(building, robot, quick, quiet,
                                                           started)
    if json_path:
        write_json(json_path, report)
    if not (json_path and is_stdout(json_path)):
        print(amap.summary())
        for name, cert in certificates.items():
            print(f"trajectory {name}: {cert.headline()}")
        print(f"planned motion {vector(PLANNED_MOTION['start'])} -> "
              f"{vector(PLANNED_MOTION['goal'])}: {result.status} ({result.reason}), "
              f"{len(result.X)} states, {number(1000 * result.time_s, 3)} ms")
        print(f"wrote {written} files to {out} "
              f"({number(time.perf_counter() - started, 3)} s); open {out / 'index.html'}")
    return report


def _run(out: Path, robot, quick: bool, quiet: bool, started: float):
    """The demo's work, every file written into ``out``: (report, map, certificates, plan
    result, number of files written)."""
    from moveplan import plot
    from moveplan.aspects import free_aspects
    from moveplan.certify import certify_path
    from moveplan.planning import plan
    from moveplan.planning.motion import DEFAULT_PLANNER
    from moveplan.plot import save_path_figure, save_plan_figure
    from moveplan.robots import fingerprint

    depth, q_depth = (8, 7) if quick else (10, 9)
    frames = 10 if quick else 40  # (the animation's frames: most of --quick's time otherwise)
    progress = not quiet
    with stage(progress, f"demo [1/5]: free aspects of the five-bar (depth {depth}, joint "
                         f"space {q_depth}) and their figures"):
        amap = free_aspects(robot, depth=depth, q_depth=q_depth, progress=progress)
        figures = [(p, _caption(p.name)) for p in plot.aspect_figures(amap, out)]

    trajectories, certificates = {}, {}
    with stage(progress, "demo [2/5]: trajectories AB, CD, EFG"):
        for name, spec in TRAJECTORIES.items():
            path = np.array(spec["points"])
            cert = certify_path(robot, path, aspect_map=amap)
            certificates[name] = cert
            trajectories[name] = {"points": spec["points"], "labels": spec["labels"],
                                  **cert.to_json(samples=False)}
            target = out / f"trajectory_{name}.png"
            save_path_figure(amap, path, cert, target, labels=spec["labels"],
                                  title=f"Trajectory {name}: "
                                        f"{'feasible' if cert.feasible else 'infeasible'}")
            figures.append((target, _trajectory_caption(name, cert)))

    with stage(progress, f"demo [3/5]: planning a motion inside an aspect (OMPL "
                         f"{DEFAULT_PLANNER}), its figure and animation"):
        result = plan(robot, PLANNED_MOTION["start"], PLANNED_MOTION["goal"], aspect_map=amap,
                      seed=1, time=2.0)
        planned = result.to_json()
        if result.solved:
            motion = out / "planned_motion.png"
            save_plan_figure(robot, result, motion, aspect_map=amap)
            gif = plot.save_animation(robot, result.X, result.q, out / "planned_motion.gif",
                                      frames=frames)
            figures.append((motion, f"A motion planned by OMPL inside free aspect "
                                    f"A{result.aspect} and certified: {len(result.X)} states."))
            figures.append((Path(gif), "The planned motion, animated."))

    with stage(progress, "demo [4/5]: the Gough-Stewart hexapod: its nominal workspace "
                         "verified, a motion-cueing path certified, their figures"):
        hexapod = _hexapod(out, figures)

    with stage(progress, "demo [5/5]: report.json and index.html"):
        sha256 = fingerprint(robot)
        report = {"command": "demo", "quick": quick, "robot_sha256": sha256,
                  "aspects": amap.to_json(), "trajectories": trajectories,
                  "planned_motion": planned, "hexapod": hexapod,
                  "figures": [p.name for p, _ in figures],
                  "elapsed_s": time.perf_counter() - started}
        write_json(out / "report.json", report)
        _write_index(out / "index.html", amap, trajectories, result, figures, sha256, hexapod)
    return report, amap, certificates, result, len(figures) + 3  # with the manifest


def _hexapod(out: Path, figures: list) -> dict:
    """The hexapod's part of the demo: :data:`HEXAPOD_BOX` verified, :func:`cueing_path`
    certified, three figures appended to ``figures``; returns the report's ``hexapod``."""
    from moveplan.certify import certify_path
    from moveplan.plot.hexapod import save_hexapod_figures
    from moveplan.robots import fingerprint, load_robot
    from moveplan.verification import verify

    robot = load_robot("gough")
    box = verify(robot, HEXAPOD_BOX)
    path = cueing_path()
    cert = certify_path(robot, path)
    figures += save_hexapod_figures(robot, HEXAPOD_BOX, box, path, cert, out)
    return {"robot": "gough", "robot_sha256": fingerprint(robot),
            "box": HEXAPOD_BOX.tolist(), "verification": box.to_json(),
            "path_vertices": len(path), "path": cert.to_json(samples=False)}


_CAPTIONS = {
    "joint_space": "The joint space Q (left) and the collision-free joint space Q_F (right): "
                   "Q_F is clearly smaller than Q.",
    "workspace": "The workspace W (left) and the collision-free workspace W_F (right): they are "
                 "nearly equal.",
    "working_modes": "The four working modes of the RR-RRR manipulator at one pose.",
}


def _caption(name: str) -> str:
    stem = name.rsplit(".", 1)[0]
    if stem in _CAPTIONS:
        return _CAPTIONS[stem]
    kind, _, mode = stem.partition("_aspects_")
    signs = format_mode([1 if c == "p" else -1 for c in mode])
    space = "W" if kind == "w" else "Q"
    return f"Free {space}-aspects of working mode {signs}, det A > 0, one colour per aspect."


def _trajectory_caption(name: str, cert) -> str:
    if cert.feasible:
        return (f"Trajectory {name} is feasible: free aspect A{cert.aspect} holds all of it, "
                "so the robot follows it without singularity or collision.")
    return (f"Trajectory {name} is infeasible: no free aspect holds all of it "
            f"(start in {_ids(cert.aspects_at_start)}, end in {_ids(cert.aspects_at_end)}).")


def _ids(ids) -> str:
    return ", ".join(f"A{i}" for i in ids) or "no aspect"


# index.html's figure sections: (heading, file stems in order, whether each is a wide figure);
# a working mode's W- and Q-aspects sit side by side so that they read together
_MODE_TAGS = ("pp", "pm", "mp", "mm")
_SECTIONS = (
    ("The workspace and the joint space", ("workspace", "joint_space"), True),
    ("The working modes", ("working_modes",), False),
    ("Free aspects, working mode by working mode (left: in W, right: in Q)",
     tuple(f"{space}_aspects_{tag}" for tag in _MODE_TAGS for space in ("w", "q")), False),
    ("The paper's trajectories AB, CD and EFG",
     ("trajectory_AB", "trajectory_CD", "trajectory_EFG"), True),
    ("A planned motion", ("planned_motion", "planned_motion_gif"), True),
    ("The Gough-Stewart hexapod (six DOF)", ("hexapod", "verified_slices", "cueing_path"),
     False),
)


def _figure_sections(figures) -> str:
    """The figures of ``figures`` ((path, caption) pairs) as index.html sections; a figure no
    section names goes to a last one, so none is lost."""
    by_stem = {p.stem if p.suffix != ".gif" else p.stem + "_gif": (p, c) for p, c in figures}
    placed: set[str] = set()
    parts = ["<h2>Figures</h2>"]
    for heading, stems, wide in (*_SECTIONS, ("Other figures", tuple(by_stem), False)):
        cards = []
        for stem in stems:
            if stem in placed or stem not in by_stem:
                continue
            placed.add(stem)
            p, caption = by_stem[stem]
            kind = ' class="wide"' if wide and p.suffix != ".gif" else ""
            cards.append(f'<figure{kind}><img src="{html.escape(p.name)}" '
                         f'alt="{html.escape(caption)}"><figcaption>{html.escape(caption)}'
                         f"</figcaption></figure>")
        if cards:
            parts.append(f"<h3>{html.escape(heading)}</h3>" + "".join(cards))
    return "\n".join(parts)


def _hexapod_html(hexapod: dict) -> str:
    box, cert = hexapod["verification"], hexapod["path"]
    chart = box.get("chart") or {}
    mode = chart.get("working_mode")
    where = (f" in chart {html.escape(format_mode(mode))} det "
             f"{'+' if chart.get('det_sign', 0) > 0 else '-'}") if mode is not None else ""
    verdict = "feasible" if cert["feasible"] else "infeasible"
    return (f"<h2>The Gough-Stewart hexapod</h2><p>At six degrees of freedom no global map is "
            f"built: moveplan proves boxes and paths. The nominal workspace (x, y in [-0.1, 0.1] "
            f"m, z in [0.95, 1.15] m, roll, pitch, yaw in [-10, 10] deg) is "
            f"<b>{html.escape(box['status'])}</b>{where} ({box['boxes']} boxes, "
            f"{number(box['time_s'], 2)} s): every pose reachable in one working mode within "
            f"the strokes and cones, det A of one sign, no leg touching another. A "
            f"{hexapod['path_vertices']:,}-vertex motion-cueing path is <b>{verdict}</b> "
            f"({'proven' if cert['proof'] else 'not proven'}).</p>")


def _write_index(path: Path, amap, trajectories, result, figures, sha256: str,
                 hexapod: dict | None = None) -> None:
    rows = "".join(
        f"<tr><td>A{a.id}</td><td>{html.escape(format_mode(a.working_mode))}</td>"
        f"<td>{'+' if a.det_sign > 0 else '-'}</td><td>{number(a.w_measure)}</td>"
        f"<td>{interval(*a.w_measure_bounds)}</td>"
        f"<td>{number(a.q_measure)}</td></tr>" for a in amap.aspects)
    verdicts = "".join(
        f"<tr><td>{name}</td><td>{'feasible' if v['feasible'] else 'infeasible'}</td>"
        f"<td>{'-' if v['aspect'] is None else 'A' + str(v['aspect'])}</td>"
        f"<td>{html.escape(_ids(v['aspects_at_start']))}</td>"
        f"<td>{html.escape(_ids(v['aspects_at_end']))}</td></tr>"
        for name, v in trajectories.items())
    w, wf = amap.workspace_measure[0], amap.free_workspace_measure[0]
    q, qf = amap.joint_space_measure[0], amap.free_joint_space_measure[0]
    cards = _figure_sections(figures)
    # the counts in the summary's words: how many, and what "certified" rests on
    counts = "".join(f"<p>{html.escape(line)}.</p>" for line in amap.headline().splitlines())
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="moveplan-robot-sha256" content="{sha256}">
<title>moveplan demo: free aspects of the five-bar</title>
<style>body{{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em}}
figure{{display:inline-block;width:570px;margin:0.4em;vertical-align:top}}
figure.wide{{width:940px}} figcaption{{margin-top:0.3em}} h3{{margin:1.2em 0 0.2em}}
img{{width:100%;border:1px solid #ccc}} table{{border-collapse:collapse;margin:1em 0}}
td,th{{border:1px solid #bbb;padding:0.2em 0.6em;text-align:right}}</style></head>
<body><h1>Free aspects of the RR-RRR five-bar</h1>
<p>Chablat &amp; Wenger's moveability analysis (L0=8, L1=L2=7, L3=L4=5), computed by moveplan.
A path is feasible exactly when one free aspect holds all of it.</p>
<h2>Measures</h2><p>Areas: W and W_F are estimates with their proven bounds [inner, outer];
Q and Q_F are corner-sampled estimates (nothing proven).</p>
<table><tr><th>W</th><th>W_F</th><th>Q</th><th>Q_F</th></tr>
<tr><td>{number(w)} {interval(*amap.workspace_measure[1:])}</td>
<td>{number(wf)} {interval(*amap.free_workspace_measure[1:])} ({percent(wf, w)})</td>
<td>{number(q)}</td><td>{number(qf)} ({percent(qf, q)})</td></tr></table>
<h2>Free aspects</h2>
{counts}
<table><tr><th>id</th><th>working mode</th><th>det A</th><th>W area (estimate)</th>
<th>proven bounds</th><th>Q area (sampled)</th></tr>{rows}</table>
<h2>Trajectories</h2><table><tr><th>path</th><th>verdict</th><th>aspect</th>
<th>start in</th><th>end in</th></tr>{verdicts}</table>
<p>Planned motion: {html.escape(result.status)}: {html.escape(result.reason)}.</p>
{_hexapod_html(hexapod) if hexapod else ""}
{cards}
</body></html>
"""
    with atomic_write(path) as handle:
        handle.write(page)
