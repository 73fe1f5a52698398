"""Scaling of the aspect map with the depth: leaves, evaluations, time and memory per build.

Run as ``python benchmarks/scaling.py`` (about 10 to 20 minutes on the 2-core machine); it
writes benchmarks/SCALING.md (these tables, with the machine and the date),
benchmarks/scaling.json (the raw measurements) and docs/scaling.png, and prints the tables.
``--replot`` rewrites the tables and the figure from scaling.json without measuring.

For the five-bar (depths 5 to 9, min_depth 4) and the 3-RPR (depths 4 to 8, min_depth 3), both
methods (certified, sampled), every build runs alone in a fresh interpreter, so its peak
resident memory (ru_maxrss) is its own: first the workspace tree alone
(``joint_space=False``: the tree, its components and, certified, the proven links), then the
whole map (W and the corner-sampled joint-space trees). A build runs once, or three times
when it takes under 2 s (one-off costs of about 0.1 s would dominate it; the best time is kept,
the memory is the first build's). tracemalloc is not used: it doubles the CPU time of a build
here, so its peak would come from a different run.

The tables give, per build: leaves and evaluations (cells classified for a certified tree,
lattice points for a sampled one) beside a uniform grid of the same finest cell (2^(nD) cells,
(2^D + 1)^n lattice points), CPU and wall time (CPU is the figure to trust on a shared machine),
peak memory, and the width of the W measure bounds (outer - inner) as % of the estimate; the
growth exponent of the counts per level, fitted by least squares on log2 over the upper three
depths, against the boundary law 2^((n-1) D); and, for the certified trees, the projection
(``moveplan.regions.Estimate``) the build made after its second level against what it cost.

A whole map is skipped, and the table says so, when its projection says it would take more
than ``--budget`` seconds (default 300) of wall time or more than 80 % of the memory available
when it would start: time = the workspace tree's wall time at this depth x the whole / W ratio
one level up; memory = the whole map's peak one level up x its growth over the level before.
Every build runs under an address-space cap (80 % of the available memory at the start, plus
0.5 GB for the interpreter) so that an overrun stops that build instead of the machine.
"""

from __future__ import annotations

import argparse
import datetime
import itertools
import json
import math
import os
import platform
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

ROBOTS = {"fivebar": ("five-bar", range(5, 10), 4), "rpr3": ("3-RPR", range(4, 9), 3)}
METHODS = ("certified", "sampled")
FIT_DEPTHS = 3  # the growth exponent is fitted over the upper three depths
QUICK_S, QUICK_REPEAT = 2.0, 3  # a build under 2 s runs 3 times, the best time kept
VM_SLACK = 512 * 2**20  # address space of the interpreter and its libraries beyond its data


# ------------------------------------------------------------------------------------- child
def available_memory() -> int | None:
    from moveplan.aspects.compute import available_memory as available

    return available()


def measure(name: str, depth: int, min_depth: int, method: str, whole: bool) -> dict:
    """One build in this (fresh) process; returns what it cost."""
    from moveplan.aspects import compute, free_aspects
    from moveplan.errors import InputError
    from moveplan.regions import RegionTree
    from moveplan.robots import load_robot

    limit, cap = available_memory(), None
    if limit is not None:
        cap = int(0.8 * limit) + VM_SLACK
        resource.setrlimit(resource.RLIMIT_AS, (cap, cap))
    robot = load_robot(name)
    baseline = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    estimates, tree = [], {"started": 0.0, "seconds": 0.0}

    # record every projection the build makes, then let free_aspects' own check run
    budget = compute._budget

    def recording_budget(depth, bar):
        check = budget(depth, bar)

        def record(estimate):
            estimates.append({"level": estimate.level, "leaves": estimate.leaves,
                              "seconds": estimate.seconds, "bytes": estimate.bytes,
                              "elapsed": time.perf_counter() - tree["started"]})
            check(estimate)

        return record

    certify = RegionTree.certify.__func__

    def timed_certify(cls, *args, **kwargs):
        tree["started"] = time.perf_counter()
        try:
            return certify(cls, *args, **kwargs)
        finally:
            tree["seconds"] = time.perf_counter() - tree["started"]

    compute._budget = recording_budget
    RegionTree.certify = classmethod(timed_certify)
    result = {"robot": name, "depth": depth, "min_depth": min_depth, "method": method,
              "whole": whole, "dof": robot.dof, "baseline_bytes": baseline}
    cpu, wall, first, amap = [], [], None, None
    while not wall or (min(wall) < QUICK_S and len(wall) < QUICK_REPEAT):
        amap = None  # the previous build is not part of this one's memory
        c0, w0 = time.process_time(), time.perf_counter()
        try:
            amap = free_aspects(robot, depth=depth, min_depth=min_depth, joint_space=whole,
                                method=method)
        except InputError as error:  # free_aspects' budget check stopped it
            return {**result, "stopped": str(error), "estimates": estimates}
        except MemoryError:
            return {**result, "stopped": "out of memory under the address-space cap of "
                    f"{cap / 2**30:.1f} GB", "estimates": estimates}
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - w0)
        # the projection is compared with the build that made it
        first = first or (list(estimates), tree["seconds"],
                          resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024)
    estimates, tree_seconds, peak = first
    builds, cpu, wall = len(cpu), min(cpu), min(wall)
    estimate, inner, outer = amap.workspace_measure
    return {**result, "cpu": cpu, "wall": wall,
            "peak_bytes": peak, "builds": builds,
            "w_leaves": amap.w_tree.n_leaves, "w_evaluations": amap.w_tree.evaluations,
            "q_leaves": sum(t.n_leaves for t in amap.q_trees),
            "q_evaluations": sum(t.evaluations for t in amap.q_trees),
            "w_measure": [estimate, inner, outer],
            "w_width_pct": 100 * (outer - inner) / estimate,
            "tree_seconds": tree_seconds if method == "certified" else None,
            "estimates": estimates}


# ------------------------------------------------------------------------------------ parent
def child(name: str, depth: int, min_depth: int, method: str, whole: bool) -> dict:
    run = subprocess.run([sys.executable, __file__, "--child", name, str(depth), str(min_depth),
                          method, "whole" if whole else "w"], capture_output=True, text=True,
                         cwd=ROOT)
    if run.returncode != 0:
        raise SystemExit(f"scaling: the build {name} depth {depth} {method} "
                         f"{'whole map' if whole else 'W'} failed (exit {run.returncode}):\n"
                         f"{run.stderr.strip()}")
    return json.loads(run.stdout.strip().splitlines()[-1])


def whole_projection(records: dict, name: str, depth: int, method: str):
    """(wall s, CPU s, bytes) the whole map at ``depth`` should take, from the records keyed
    (robot, depth, method, whole); None without the two levels above it."""
    w, up = records.get((name, depth, method, False)), records.get((name, depth - 1, method, True))
    w_up, up2 = (records.get((name, depth - 1, method, False)),
                 records.get((name, depth - 2, method, True)))
    if not all(r is not None and "wall" in r for r in (w, up, w_up, up2)):
        return None
    return (w["wall"] * up["wall"] / w_up["wall"], w["cpu"] * up["cpu"] / w_up["cpu"],
            up["peak_bytes"] * up["peak_bytes"] / up2["peak_bytes"])


def run_all(robots, budget: float, max_depth: int | None) -> list[dict]:
    records: dict = {}
    for name in robots:
        _, depths, min_depth = ROBOTS[name]
        for depth in depths:
            if max_depth is not None and depth > max_depth:
                continue
            for whole in (False, True):
                for method in METHODS:
                    key = (name, depth, method, whole)
                    projection = whole_projection(records, name, depth, method) if whole else None
                    free = available_memory()
                    if projection and (projection[0] > budget
                                       or (free is not None and projection[2] > 0.8 * free)):
                        records[key] = {"robot": name, "depth": depth, "min_depth": min_depth,
                                        "method": method, "whole": True,
                                        "skipped": {"wall": projection[0],
                                                    "cpu": projection[1],
                                                    "bytes": projection[2],
                                                    "budget": budget, "available": free}}
                        print(f"{name} depth {depth} {method} whole map: skipped (projected "
                              f"{projection[0]:.0f} s, {projection[2] / 2**30:.1f} GB)",
                              file=sys.stderr, flush=True)
                        continue
                    began = time.perf_counter()
                    records[key] = child(name, depth, min_depth, method, whole)
                    print(f"{name} depth {depth} {method} {'whole map' if whole else 'W'}: "
                          f"{time.perf_counter() - began:.1f} s", file=sys.stderr, flush=True)
    return list(records.values())


# ---------------------------------------------------------------------------------- analysis
def grid_counts(depth: int, n: int) -> tuple[int, int]:
    """(cells, lattice points) of the uniform grid whose cell is the finest cell of ``depth``."""
    return 2 ** (n * depth), (2**depth + 1) ** n


def fit_exponent(depths, counts) -> tuple[list[float], float | None]:
    """log2 ratio per level, and the least-squares slope of log2(count) over the upper depths."""
    pairs = [(d, c) for d, c in zip(depths, counts) if c]
    ratios = [math.log2(c1 / c0) for (d0, c0), (d1, c1) in itertools.pairwise(pairs)
              if d1 == d0 + 1]
    upper = pairs[-FIT_DEPTHS:]
    if len(upper) < 2:
        return ratios, None
    xs, ys = [d for d, _ in upper], [math.log2(c) for _, c in upper]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    slope = (sum((x - mx) * (y - my) for x, y in zip(xs, ys))
             / sum((x - mx) ** 2 for x in xs))
    return ratios, slope


def series(records, name, method, whole, field):
    rows = sorted((r for r in records if r["robot"] == name and r["method"] == method
                   and r["whole"] == whole and field in r), key=lambda r: r["depth"])
    return [r["depth"] for r in rows], [r[field] for r in rows]


# ------------------------------------------------------------------------------------ tables
def _table(head, rows) -> list[str]:
    widths = [max(len(str(x)) for x in column) for column in zip(head, *rows)]
    line = lambda cells: "| " + " | ".join(str(c).rjust(w) for c, w in zip(cells, widths)) + " |"  # noqa: E731
    return [line(head), "|" + "|".join("-" * (w + 1) + ":" for w in widths) + "|",
            *map(line, rows)]


def _mib(value) -> str:
    return f"{value / 2**20:,.0f}"


def tables(records) -> list[str]:
    by_key = {(r["robot"], r["depth"], r["method"], r["whole"]): r for r in records}
    out = []
    head = ("robot", "D", "method", "leaves", "evaluations", "grid", "grid / evals", "CPU s",
            "wall s", "peak MiB", "W bounds %")
    rows, notes = [], []
    for r in sorted((r for r in records if not r["whole"]),
                    key=lambda r: (list(ROBOTS).index(r["robot"]), r["depth"],
                                   METHODS.index(r["method"]))):
        label = (ROBOTS[r["robot"]][0], r["depth"], r["method"])
        cells, points = grid_counts(r["depth"], r["dof"])
        grid = cells if r["method"] == "certified" else points
        if "stopped" in r:
            notes.append(f"- {label[0]} depth {label[1]} {label[2]}: stopped: {r['stopped']}")
            rows.append((*label, f"stopped ({len(notes)})", "", f"{grid:,}", *[""] * 6))
            continue
        rows.append((*label, f"{r['w_leaves']:,}", f"{r['w_evaluations']:,}", f"{grid:,}",
                     f"{grid / r['w_evaluations']:.1f}x", f"{r['cpu']:.2f}", f"{r['wall']:.2f}",
                     _mib(r["peak_bytes"]), f"{r['w_width_pct']:.2f}"))
    out += ["### Workspace tree alone", "",
            "grid: 2^(nD) cells beside a certified tree (cells classified), (2^D + 1)^n lattice "
            "points beside a sampled one (points evaluated). W bounds: (outer - inner) / "
            "estimate of the W measure (proven for certified trees, corner samples for sampled "
            "ones).", "", *_table(head, rows), "", *notes, *([""] if notes else [])]
    head = ("robot", "D", "method", "W leaves", "Q leaves", "Q evaluations", "Q grid pts",
            "CPU s", "wall s", "Q / W CPU", "peak MiB")
    rows, notes = [], []
    for r in sorted((r for r in records if r["whole"]),
                    key=lambda r: (list(ROBOTS).index(r["robot"]), r["depth"],
                                   METHODS.index(r["method"]))):
        label = (ROBOTS[r["robot"]][0], r["depth"], r["method"])
        if "skipped" in r:
            s = r["skipped"]
            notes.append(f"- {label[0]} depth {label[1]} {label[2]}: skipped, projected "
                         f"{s['wall']:.0f} s wall ({_skipped_cpu(records, r):.0f} s CPU) and "
                         f"{s['bytes'] / 2**30:.1f} GB peak (budget "
                         f"{s['budget']:.0f} s and 80 % of the "
                         f"{(s['available'] or 0) / 2**30:.1f} GB available then)")
            rows.append((*label, f"skipped ({len(notes)})", *[""] * 7))
            continue
        if "stopped" in r:
            notes.append(f"- {label[0]} depth {label[1]} {label[2]}: stopped: {r['stopped']}")
            rows.append((*label, f"stopped ({len(notes)})", *[""] * 7))
            continue
        w = by_key.get((r["robot"], r["depth"], r["method"], False), {})
        ratio = f"{(r['cpu'] - w['cpu']) / w['cpu']:.1f}" if "cpu" in w else ""
        rows.append((*label, f"{r['w_leaves']:,}", f"{r['q_leaves']:,}",
                     f"{r['q_evaluations']:,}", f"{grid_counts(r['depth'], r['dof'])[1]:,}",
                     f"{r['cpu']:.2f}", f"{r['wall']:.2f}", ratio, _mib(r["peak_bytes"])))
    out += ["### Whole map (W and the joint-space trees Q, free and plain)", "",
            "Q evaluations: lattice points of all the joint-space trees (one tree per slice of "
            "the aspects); Q grid pts: one uniform lattice; Q / W CPU: (whole - W alone) / W "
            "alone.", "", *_table(head, rows), "", *notes, *([""] if notes else [])]

    head = ("robot", "method", "quantity", "log2 ratio per level", "fit over D", "exponent",
            "n-1")
    rows = []
    for name, (label, _, _) in ROBOTS.items():
        for method in METHODS:
            for whole, field, what in ((False, "w_leaves", "W leaves"),
                                       (False, "w_evaluations", "W evaluations"),
                                       (True, "q_leaves", "Q leaves"),
                                       (True, "q_evaluations", "Q evaluations"),
                                       (False, "cpu", "W CPU time"),
                                       (True, "cpu", "whole CPU time")):
                depths, values = series(records, name, method, whole, field)
                if not depths:
                    continue
                n = next(r["dof"] for r in records if r["robot"] == name)
                ratios, slope = fit_exponent(depths, values)
                upper = depths[-FIT_DEPTHS:]
                rows.append((label, method, what, " ".join(f"{x:.2f}" for x in ratios),
                             f"{upper[0]}-{upper[-1]}",
                             "" if slope is None else f"{slope:.2f}", n - 1))
    out += ["### Growth per level: measured exponent per level vs n-1", "",
            "A count growing as 2^(e D) has exponent e. The boundary of an n-D region grows as "
            "2^((n-1) D); a uniform grid as 2^(n D). Fit: least squares on log2 over the upper "
            f"{FIT_DEPTHS} depths.", "", *_table(head, rows), ""]

    head = ("robot", "D", "at level", "projected leaves", "leaves", "ratio",
            "projected tree s", "tree s", "ratio", "W alone s", "projected MiB",
            "peak - start MiB", "s ratio of each projection, level by level")
    rows = []
    for r in sorted((r for r in records if not r["whole"] and r["method"] == "certified"
                     and r.get("estimates") and "wall" in r),
                    key=lambda r: (list(ROBOTS).index(r["robot"]), r["depth"])):
        first = r["estimates"][0]
        seconds, grown = first["elapsed"] + first["seconds"], r["peak_bytes"] - r["baseline_bytes"]
        later = " ".join(f"{(e['elapsed'] + e['seconds']) / r['tree_seconds']:.2f}"
                         for e in r["estimates"])
        rows.append((ROBOTS[r["robot"]][0], r["depth"], first["level"], f"{first['leaves']:,}",
                     f"{r['w_leaves']:,}", f"{first['leaves'] / r['w_leaves']:.2f}",
                     f"{seconds:.2f}", f"{r['tree_seconds']:.2f}",
                     f"{seconds / r['tree_seconds']:.2f}", f"{r['wall']:.2f}",
                     _mib(first["bytes"]), _mib(grown),
                     later))
    out += ["### The certified build's projection after its second level vs what it cost", "",
            "Projected tree s = wall time so far + Estimate.seconds, against the wall time of "
            "the tree build (RegionTree.certify) that made it; W alone s: the whole "
            "workspace-tree build (tree, components, proven links; best time). Projected MiB = "
            "Estimate.bytes against the peak resident memory of the W build above what the "
            "process held before it. The projection covers the workspace tree only, not the "
            "joint-space trees. The last column: projected / actual tree s of the projections "
            "made after each level from the second (the one before the last level knows the leaves "
            "exactly).", "",
            *_table(head, rows), ""]
    return out


def machine() -> str:
    load = os.getloadavg() if hasattr(os, "getloadavg") else ("?",) * 3
    return (f"{platform.platform()}, {platform.processor() or platform.machine()}, "
            f"os.cpu_count() = {os.cpu_count()}, Python {platform.python_version()}; load "
            f"average at the end {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")


# ------------------------------------------------------------------------------------ figure
def _skipped_cpu(records, skipped) -> float:
    """The projected CPU time of a skipped whole map (older records kept only its wall time)."""
    if "cpu" in skipped["skipped"]:
        return skipped["skipped"]["cpu"]
    keyed = {(r["robot"], r["depth"], r["method"], r["whole"]): r for r in records}
    return whole_projection(keyed, skipped["robot"], skipped["depth"], skipped["method"])[1]


STYLE = {"fivebar": "tab:blue", "rpr3": "tab:red"}
LINE = {"certified": "-", "sampled": "--"}


def figure(records, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    from moveplan.core.files import atomic_write

    fig, axes = plt.subplots(2, 2, figsize=(12, 9.5))
    for ax, name in zip(axes[0], ROBOTS):
        label, depths, _ = ROBOTS[name]
        n = next(r["dof"] for r in records if r["robot"] == name)
        d = list(depths)
        ax.plot(d, [grid_counts(x, n)[0] for x in d], ":", color="0.45", lw=2,
                label=f"uniform grid: 2^({n}D) cells (~ (2^D + 1)^{n} points)")
        for method in METHODS:
            for field, marker, what in (("w_leaves", "o", "W leaves"),
                                        ("w_evaluations", "s", "W evaluations")):
                xs, ys = series(records, name, method, False, field)
                ax.plot(xs, ys, LINE[method], marker=marker, color=STYLE[name],
                        mfc="white" if field == "w_leaves" else STYLE[name],
                        label=f"{what}, {method}")
        xs, ys = series(records, name, "sampled", True, "q_evaluations")
        ax.plot(xs, ys, "-", marker="^", color="tab:green",
                label="Q evaluations (joint-space trees, sampled map)")
        xs, ys = series(records, name, "certified", False, "w_leaves")
        if xs:
            ref = [ys[-1] * 2.0 ** ((n - 1) * (x - xs[-1])) for x in d]
            ax.plot(d, ref, "-.", color="black", lw=1,
                    label=f"boundary law 2^({n - 1}D), through the last point")
        ax.set_yscale("log")
        ax.set_xticks(d)
        ax.set_xlabel("depth D (finest cell = box side / 2^D)")
        ax.set_ylabel("count")
        ax.set_title(f"{label} (n = {n}): tree size vs depth")
        ax.grid(True, which="major", alpha=0.3)
        ax.legend(fontsize=8, loc="upper left")
    for ax, field, scale, unit in ((axes[1, 0], "cpu", 1.0, "CPU time (s)"),
                                   (axes[1, 1], "peak_bytes", 2.0**-20,
                                    "peak resident memory (MiB)")):
        for name in ROBOTS:
            for method in METHODS:
                for whole, marker in ((False, "o"), (True, "s")):
                    xs, ys = series(records, name, method, whole, field)
                    ax.plot(xs, [y * scale for y in ys], LINE[method], marker=marker,
                            color=STYLE[name], mfc="white" if not whole else STYLE[name])
                    skipped = [r for r in records if r["robot"] == name and r["method"] == method
                               and r["whole"] == whole and "skipped" in r]
                    for r in skipped:
                        value = (_skipped_cpu(records, r) if field == "cpu"
                                 else r["skipped"]["bytes"] * scale)
                        ax.plot([r["depth"]], [value], marker="x", ms=9, color=STYLE[name],
                                ls="none")
        ax.set_yscale("log")
        ax.set_xticks(range(4, 10))
        ax.set_xlabel("depth D")
        ax.set_ylabel(unit)
        ax.grid(True, which="major", alpha=0.3)
    axes[1, 0].set_title("CPU time per build (each build in a fresh process)")
    axes[1, 1].set_title("peak memory per build (ru_maxrss)")
    axes[1, 1].axhline(2048, color="0.4", ls=":", lw=1)
    axes[1, 1].text(4.0, 2048 / 1.08, "target: the 3-RPR at depth 8 under 2 GB", fontsize=8,
                    color="0.3", ha="left", va="top")
    handles = ([Line2D([], [], color=STYLE[n], lw=2, label=ROBOTS[n][0]) for n in ROBOTS]
               + [Line2D([], [], color="black", ls=LINE[m], label=m) for m in METHODS]
               + [Line2D([], [], color="black", marker="o", mfc="white", ls="none",
                         label="workspace tree alone"),
                  Line2D([], [], color="black", marker="s", ls="none", label="whole map (W + Q)"),
                  Line2D([], [], color="black", marker="x", ls="none",
                         label="whole map skipped: projection")])
    axes[1, 0].legend(handles=handles, fontsize=8, loc="upper left")
    fig.tight_layout()
    with atomic_write(path, "wb") as handle:
        fig.savefig(handle, format="png", dpi=100)
    os.chmod(path, 0o644)
    plt.close(fig)


# -------------------------------------------------------------------------------------- main
def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--child", nargs=5, metavar=("ROBOT", "DEPTH", "MIN_DEPTH", "METHOD",
                                                     "SCOPE"), help=argparse.SUPPRESS)
    parser.add_argument("--robots", nargs="+", choices=list(ROBOTS), default=list(ROBOTS))
    parser.add_argument("--max-depth", type=int, help="measure only up to this depth")
    parser.add_argument("--budget", type=float, default=300.0,
                        help="skip a whole map projected to take longer (wall s)")
    parser.add_argument("--replot", action="store_true",
                        help="rewrite the tables and the figure from scaling.json")
    parser.add_argument("--out", type=Path, default=None,
                        help="write SCALING.md, scaling.json and scaling.png here instead")
    args = parser.parse_args(argv)
    if args.child:
        name, depth, min_depth, method, scope = args.child
        print(json.dumps(measure(name, int(depth), int(min_depth), method, scope == "whole")))
        return 0

    from moveplan.core.files import atomic_write, read_json, write_json

    markdown = (args.out or ROOT / "benchmarks") / "SCALING.md"
    raw = (args.out or ROOT / "benchmarks") / "scaling.json"
    png = (args.out or ROOT / "docs") / "scaling.png"
    if args.replot:
        document = read_json(raw, "scaling measurements")
        records, header = document["records"], document["header"]
    else:
        began = time.perf_counter()
        records = run_all(args.robots, args.budget, args.max_depth)
        header = (f"Measured {datetime.date.today().isoformat()} in "
                  f"{(time.perf_counter() - began) / 60:.1f} min on {machine()}.")
        write_json(raw, {"header": header, "records": records})
    lines = tables(records)
    print(header, *lines, sep="\n")
    with atomic_write(markdown) as handle:
        handle.write("# Scaling of the aspect map with the depth\n\nWritten by "
                     "`python benchmarks/scaling.py` (figure: docs/scaling.png). "
                     + header + "\n\n" + "\n".join(lines))
    figure(records, png)
    print(f"\nwrote {markdown.relative_to(ROOT) if not args.out else markdown}, "
          f"{png.relative_to(ROOT) if not args.out else png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
