"""Regenerate every figure the README shows, from the code that draws them.

Run from the project root as ``python docs/figures.py [--only NAME ...]``. Each part runs the
project's own command or example in a scratch folder and copies what the README shows into
docs/:

- ``demo``: ``moveplan demo`` -> trajectory_EFG.png, workspace.png, joint_space.png,
  planned_motion.png; and, when Debian's ``chromium`` is installed, screenshots of its
  index.html (headless) -> screenshots/index_top.png, screenshots/index_aspects.png,
  screenshots/index_trajectories.png;
- ``rpr3``: examples/rpr3_assembly_mode_change.py -> rpr3_assembly_mode_change.png;
- ``delta``: examples/delta_pick_and_place.py -> delta_pick_and_place.png, .gif and
  delta_aspects_3d.png (about two minutes: a certified octree);
- ``gough``: examples/gough_hexapod.py -> gough/hexapod.png, gough/verified_slices.png and
  gough/cueing_path.png (the hexapod's verified workspace and certified cueing path);
- ``bench``: the README's ``moveplan bench`` command -> bench/summary.md,
  bench/times_projected.png and the README's planner table (a few minutes);
- ``sweep``: examples/sweep_efg.py (the README's 441-design sweep, several minutes) ->
  sweep_efg.png (its atlas) and sweep_efg_design.png;
- ``atlas``: the README's ``moveplan sweep ... --certified`` (EFG over L1 x L3 at depth 5,
  about three minutes with 2 workers) -> sweep_efg_certified.png, and its ``moveplan aspects
  examples/fivebar_tol.json`` (the map of every design) -> fivebar_tol_free_workspace.png;
- ``legs``: ``moveplan aspects`` on each new preset of the leg library (biglide, prr3, rrr3,
  lineardelta; a few minutes, most of it the 3-RRR at depth 6) -> legs_<preset>.png (free
  W-aspects of some charts), and the README's table of the 3-RRR's 16 plain chart volumes:
  proven bounds beside a Monte Carlo estimate (the method of tests/test_rrr3.py).

Examples write only into the directory they are given; this script copies what the README
shows. benchmarks/scaling.py writes docs/scaling.png (measured data: ``python
benchmarks/scaling.py``).
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from benchmarks._readme import replace_between  # noqa: E402

DOCS = ROOT / "docs"
PARTS = ("demo", "rpr3", "delta", "gough", "bench", "sweep", "atlas", "legs")
#: the README's certified design atlas (issue 26): EFG over L1 x L3, boxes of designs
ATLAS = ["sweep", "fivebar", "--param", "L1=5:9", "--param", "L3=3:7", "--paths", "efg.txt",
         "--certified", "--depth", "5", "--jobs", "2", "--quiet", "--out", "atlas"]
# (name, window height in CSS pixels, vertical scroll in CSS pixels) of each screenshot: the
# page's top (tables), the free aspects of two working modes, the trajectories
SCREENSHOTS = (("index_top", 1500, 0), ("index_aspects", 1500, 2150),
               ("index_trajectories", 1500, 4000))
CHROMIUM_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update",
                  "--disable-sync")
BENCH = ["bench", "fivebar", "--planners", "RRTConnect,RRT,PRM,BITstar,KPIECE1",
         "--spaces", "projected,atlas,tangent", "--runs", "5", "--time", "0.5", "--jobs", "2"]


def _run(args: list[str], cwd: Path) -> None:
    print("$ " + " ".join(args), flush=True)
    subprocess.run(args, cwd=cwd, check=True)


def _copy(source: Path, target: Path) -> None:
    target.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(source, target)
    print(f"wrote {target.relative_to(ROOT)}")


def _screenshots(page: Path, scratch: Path) -> None:
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser is None:
        print("no chromium: index.html screenshots skipped")
        return
    for name, height, scroll in SCREENSHOTS:
        # a tiny page that shows index.html scrolled to ``scroll`` (chromium's --screenshot
        # takes the top of a page only)
        frame = scratch / f"{name}.html"
        frame.write_text(
            "<!DOCTYPE html><html><body style='margin:0;overflow:hidden'>"
            f"<iframe src='{page.as_uri()}' style='border:0;width:1280px;"
            f"height:{scroll + height}px;margin-top:-{scroll}px'></iframe></body></html>")
        shot = scratch / f"{name}.png"
        with tempfile.TemporaryDirectory() as profile:  # a fresh profile: no state, no sync
            subprocess.run([browser, *CHROMIUM_FLAGS, f"--user-data-dir={profile}",
                            "--hide-scrollbars", f"--window-size=1280,{height}",
                            f"--screenshot={shot}", frame.as_uri()], check=True,
                           capture_output=True, timeout=120)
        _copy(shot, DOCS / "screenshots" / f"{name}.png")


def demo(scratch: Path) -> None:
    _run([sys.executable, "-m", "moveplan", "demo", "--quiet", "--out", "out"], scratch)
    for name in ("trajectory_EFG", "workspace", "joint_space", "planned_motion"):
        _copy(scratch / "out" / f"{name}.png", DOCS / f"{name}.png")
    _screenshots(scratch / "out" / "index.html", scratch)


def rpr3(scratch: Path) -> None:
    _run([sys.executable, str(ROOT / "examples" / "rpr3_assembly_mode_change.py"), "out"],
         scratch)
    _copy(scratch / "out" / "assembly_mode_change.png", DOCS / "rpr3_assembly_mode_change.png")


def delta(scratch: Path) -> None:
    _run([sys.executable, str(ROOT / "examples" / "delta_pick_and_place.py"), "out"], scratch)
    for name in ("delta_pick_and_place.png", "delta_pick_and_place.gif", "delta_aspects_3d.png"):
        _copy(scratch / "out" / name, DOCS / name)


def gough(scratch: Path) -> None:
    _run([sys.executable, str(ROOT / "examples" / "gough_hexapod.py"), "out"], scratch)
    for name in ("hexapod.png", "verified_slices.png", "cueing_path.png"):
        _copy(scratch / "out" / name, DOCS / "gough" / name)


def sweep(scratch: Path) -> None:
    _run([sys.executable, str(ROOT / "examples" / "sweep_efg.py"), "out"], scratch)
    _copy(scratch / "out" / "atlas.png", DOCS / "sweep_efg.png")
    _copy(scratch / "out" / "efg_nearest_design.png", DOCS / "sweep_efg_design.png")


def atlas(scratch: Path) -> None:
    (scratch / "efg.txt").write_text("EFG: 3,5 6,5 10,4\n")
    _run([sys.executable, "-m", "moveplan", *ATLAS], scratch)
    _copy(scratch / "atlas" / "certified.png", DOCS / "sweep_efg_certified.png")
    _run([sys.executable, "-m", "moveplan", "aspects", str(ROOT / "examples" / "fivebar_tol.json"),
          "--quiet", "--out", "tol"], scratch)
    _copy(scratch / "tol" / "free_workspace_every_design.png",
          DOCS / "fivebar_tol_free_workspace.png")


BENCH_COLUMNS = ("problem", "planner", "success_rate", "median_time_s", "p90_time_s",
                 "verify_solved", "invalid_caught", "verify_median_length_X")
BENCH_START, BENCH_END = "<!-- bench-table:start -->", "<!-- bench-table:end -->"


def bench_table(summary: str, space: str = "projected") -> str:
    """The README's planner table: the ``space`` rows of summary.md, in BENCH_COLUMNS."""
    rows = [[cell.strip() for cell in line.strip().strip("|").split("|")]
            for line in summary.splitlines() if line.startswith("| ")]
    head, body = rows[0], [row for row in rows[1:] if not set(row[0]) <= set("-")]
    keep = [head.index(column) for column in BENCH_COLUMNS]
    lines = ["| " + " | ".join(BENCH_COLUMNS) + " |", "|" + "---|" * len(BENCH_COLUMNS)]
    lines += ["| " + " | ".join(row[k] for k in keep) + " |"
              for row in body if row[head.index("space")] == space]
    return "\n".join(lines)


def bench(scratch: Path) -> None:
    _run([sys.executable, "-m", "moveplan", *BENCH, "--out", "out"], scratch)
    for name in ("summary.md", "times_projected.png"):
        _copy(scratch / "out" / name, DOCS / "bench" / name)
    readme = ROOT / "README.md"
    table = bench_table((DOCS / "bench" / "summary.md").read_text()) + "\n\n" + bench_load()
    readme.write_text(replace_between(readme.read_text(), BENCH_START, BENCH_END, table))
    print("wrote the planner table in README.md")


def bench_load() -> str:
    """The sentence under the planner table: the load the runs shared the machine with (the
    planners stop on a time limit, so a loaded machine solves less within it)."""
    import os

    load = os.getloadavg()[0]
    return (f"Measured under a load average of {load:.1f} (1 minute, when the run ended; "
            f"{os.cpu_count()} CPUs, the run's own 2 workers count in it): each planner run "
            "stops at its time limit, so on a busier machine fewer runs solve within it.")


#: the leg library's presets in the README: the ``moveplan aspects`` options, the charts drawn
#: ((working mode, det sign); None: every chart that holds a free aspect) and the pose
#: coordinate projected away (the linear Delta is seen from the side: x, z)
#: one chart of each kind up to a three-legged robot's symmetry (its other twelve charts are
#: the images of these by its turns of 120 degrees, which permute the legs, and its mirror)
SYMMETRY_CHARTS = [((1, 1, 1), 1), ((1, 1, -1), 1), ((1, -1, -1), 1), ((-1, -1, -1), 1)]
LEG_FIGURES = {
    "biglide": (["--depth", "9"], None, 2),
    "prr3": (["--depth", "6", "--q-depth", "4"], SYMMETRY_CHARTS, 2),
    "rrr3": (["--depth", "6", "--q-depth", "4"], SYMMETRY_CHARTS, 2),
    # the two large aspects (platform below / above the carriages) and one of each class of
    # the small ones (one carriage on the other side of its rod from the other two)
    "lineardelta": (["--depth", "5", "--q-depth", "4"],
                    [((1, 1, 1), -1), ((-1, -1, -1), 1), ((1, -1, -1), 1), ((-1, 1, 1), -1)],
                    1),
}
RRR3_START, RRR3_END = "<!-- rrr3-volumes:start -->", "<!-- rrr3-volumes:end -->"
RRR3_SAMPLES = 400_000


def _leg_figure(amap, name: str, charts, axis: int, depth: int) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from moveplan import plot
    from moveplan.plot.files import _save
    from moveplan.plot.paths import _base_geometry, _expand_limits

    if charts is None:
        charts = list(dict.fromkeys((tuple(a.working_mode), a.det_sign)
                                    for a in sorted(amap.aspects, key=lambda a: -a.det_sign)))
    import numpy as np

    _, base_joints = _base_geometry(amap.robot)
    # the sliders' rails (base + [low, high] axis, in the coordinates shown): where the
    # actuated joints run
    shown = [i for i in range(amap.robot.dof) if i != axis][:2]
    rails = [(np.array(leg["base"]) + np.outer(leg["limits"], leg["axis"]))[:, shown]
             for leg in amap.robot.to_json().get("legs", ()) if leg["kind"] in ("PR", "PUS")]
    columns = min(2, len(charts))
    rows = -(-len(charts) // columns)
    fig, axes = plt.subplots(rows, columns, figsize=(6.4 * columns, 4.6 * rows + 0.5),
                             squeeze=False)
    for ax, (mode, det_sign) in zip(axes.flat, charts):
        plot.plot_w_aspects(amap, mode, det_sign, ax=ax, axis=axis, show_legend=False)
        for k, rail in enumerate(rails):
            ax.plot(rail[:, 0], rail[:, 1], color="0.35", lw=4, alpha=0.7, solid_capstyle="butt",
                    zorder=4, label="slider rails (joint limits)" if k == 0 else None)
        _expand_limits(ax, np.concatenate([base_joints, *rails]))  # every joint in view
        if not any(amap.robot.pose_angles[i] for i in shown):  # two lengths: one scale
            ax.set_aspect("equal", adjustable="box")
        plot.legend(ax)  # right of the axes: it hides no cell
    view = "" if amap.robot.dof == 2 else (
        f"; projected along {amap.robot.pose_names[axis]}")
    fig.suptitle(f"{amap.robot.describe().split(',')[0]}: free W-aspects at depth {depth}"
                 f"{view}\n(dark: cells proven inside the aspect, light: undecided cells; grey: "
                 "the rest of W)", fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.5 / fig.get_figheight()))
    target = DOCS / f"legs_{name}.png"
    _save(fig, target, 90, amap.robot)  # atomic, labelled with the robot's fingerprint
    plt.close(fig)
    print(f"wrote {target.relative_to(ROOT)}")
    return target


def rrr3_volumes(amap, samples: int = RRR3_SAMPLES, seed: int = 12) -> str:
    """The README's table: each plain chart's volume of the 3-RRR, proven bounds of ``amap``
    beside a Monte Carlo estimate with the independent inverse kinematics of
    tests/test_rrr3.py (law of cosines and atan2 in plain numpy)."""
    import math

    import numpy as np

    sys.path.insert(0, str(ROOT / "tests"))
    from test_rrr3 import chart_fractions

    box = amap.robot.workspace_bounds
    X = np.random.default_rng(seed).uniform(box[:, 0], box[:, 1], size=(samples, 3))
    volume = float(np.prod(box[:, 1] - box[:, 0]))
    fractions = chart_fractions(X)
    layout = amap.layout
    rows = ["| chart | Monte Carlo volume (m² rad) | proven bounds at depth "
            f"{amap.settings['depth']} | inside |", "|---|---|---|---|"]

    def row(label: str, inside, channel: int) -> str:
        p = float(inside.mean())
        sigma = volume * math.sqrt(max(p * (1 - p), 1.0 / samples) / samples)
        _, inner, outer = amap.w_tree.measure(channel)
        ok = inner - 5 * sigma <= p * volume <= outer + 5 * sigma
        return (f"| {label} | {p * volume:.4f} ± {sigma:.4f} | [{inner:.4f}, {outer:.4f}] | "
                f"{'yes' if ok else '**no**'} |")

    for c, chart in enumerate(layout.charts):
        rows.append(row(chart.label(), fractions[(chart.working_mode, chart.det_sign)],
                        layout.chart_channel(c, collisions=False)))
    rows.append(row("W (any chart)", np.logical_or.reduce(list(fractions.values())),
                    layout.workspace))
    return "\n".join(rows) + (
        f"\n\nMonte Carlo: {samples:,} poses uniform in the workspace box, ± one standard "
        "error; *inside*: the estimate lies in the proven bounds within 5 standard errors.")


def legs(scratch: Path, names=tuple(LEG_FIGURES)) -> None:
    from moveplan.aspects import AspectMap

    for name in names:
        options, charts, axis = LEG_FIGURES[name]
        _run([sys.executable, "-m", "moveplan", "aspects", name, *options, "--quiet",
              "--out", f"out/{name}"], scratch)
        amap = AspectMap.load(scratch / "out" / name / "aspects.npz")
        _leg_figure(amap, name, charts, axis, amap.settings["depth"])
        if name == "rrr3":
            readme = ROOT / "README.md"
            readme.write_text(replace_between(readme.read_text(), RRR3_START, RRR3_END,
                                              rrr3_volumes(amap)))
            print("wrote the 3-RRR's volume table in README.md")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="+", choices=PARTS, default=list(PARTS),
                        help="the parts to regenerate (default: all)")
    args = parser.parse_args(argv)
    for part in args.only:
        with tempfile.TemporaryDirectory() as scratch:
            globals()[part](Path(scratch))
    return 0


if __name__ == "__main__":
    sys.exit(main())
