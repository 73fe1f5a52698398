"""Benchmark results: the Planner Arena database, the summary table (csv, md) and the plots."""

from __future__ import annotations

import contextlib
import csv
import io
from pathlib import Path

import numpy as np

from moveplan.core.files import atomic_path, atomic_write, savefig_labels
from moveplan.core.fmt import number
from moveplan.planning.space import ompl_modules

#: what the verify_* columns count, and why they can differ from success_rate
VERIFY_NOTE = ("success_rate is the share of OMPL's benchmarked runs that found an exact "
               "solution; verify_solved of verify_runs counts separate re-runs with the same "
               "settings (OMPL's benchmark keeps no paths), whose paths are then certified by "
               "certify_path, and invalid_caught the solved ones that failed certification. "
               "They are other runs, so verify_solved / verify_runs can differ from "
               "success_rate: a planner near its time limit solves some runs and not others.")

SUMMARY_COLUMNS = ("problem", "space", "planner", "runs", "success_rate", "median_time_s",
                   "p90_time_s", "median_length", "verify_runs", "verify_solved",
                   "invalid_caught", "verify_median_length_X")


def build_database(path: Path, logs: list[Path]) -> Path:
    from ompl import tools as ot

    ompl_modules()
    # readBenchmarkLog creates the database itself (and would append to an existing one)
    with atomic_path(path, suffix=".db", exists=False) as temporary:
        with contextlib.redirect_stdout(io.StringIO()):  # it prints one line per log
            ot.readBenchmarkLog(temporary, [str(p) for p in logs], False)
    return path


def runs_from_database(path: Path) -> dict:
    """{(experiment name, planner name): [(solved, time, length)]} from the Planner Arena db."""
    import sqlite3

    with sqlite3.connect(path) as db:
        columns = {row[1] for row in db.execute("PRAGMA table_info(runs)")}
        # the log's "simplified solution length" (Request simplifies), else the raw length
        length = next((c for c in ("simplified_solution_length", "solution_length")
                       if c in columns), "NULL")
        query = (f"SELECT e.name, p.name, r.solved, r.time, {length} FROM runs r "
                 "JOIN experiments e ON r.experimentid = e.id "
                 "JOIN plannerConfigs p ON r.plannerid = p.id")
        out: dict = {}
        for experiment, planner, solved, seconds, path_length in db.execute(query):
            planner = planner.split("_", 1)[1] if planner.startswith("geometric_") else planner
            out.setdefault((experiment, planner), []).append((solved, seconds, path_length))
    return out


def summary_rows(cells: list[dict], planners, runs_db: dict) -> list[dict]:
    rows = []
    for cell in cells:
        for planner in planners:
            runs = runs_db.get((cell["cell"], cell["ompl_names"][planner]), [])
            solved = np.array([bool(r[0]) for r in runs], dtype=bool)
            times = np.array([r[1] for r in runs if r[1] is not None], dtype=float)
            lengths = np.array([r[2] for r, ok in zip(runs, solved) if ok and r[2] is not None],
                               dtype=float)
            checks = [v for v in cell["verification"] if v["planner"] == planner]
            solved_lengths = [v["length"] for v in checks if v["solved"]]
            rows.append({
                "problem": cell["problem"], "space": cell["space"], "planner": planner,
                "runs": len(runs),
                "success_rate": float(solved.mean()) if len(runs) else None,
                "median_time_s": float(np.median(times)) if len(times) else None,
                "p90_time_s": float(np.percentile(times, 90)) if len(times) else None,
                "median_length": float(np.median(lengths)) if len(lengths) else None,
                "verify_runs": len(checks),
                "verify_solved": sum(v["solved"] for v in checks),
                "invalid_caught": sum(v["solved"] and not v["certified"] for v in checks),
                "verify_median_length_X": float(np.median(solved_lengths))
                if len(solved_lengths) else None,
            })
    return rows


def _cell_text(value) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return number(value, 3)
    return str(value)


def markdown_table(rows: list[dict]) -> str:
    """The summary rows as a Markdown table (times in seconds)."""
    lines = ["| " + " | ".join(SUMMARY_COLUMNS) + " |",
             "|" + "|".join("---" for _ in SUMMARY_COLUMNS) + "|"]
    lines += ["| " + " | ".join(_cell_text(row[c]) for c in SUMMARY_COLUMNS) + " |"
              for row in rows]
    return "\n".join(lines) + "\n"


def write_summary(out: Path, rows: list[dict], robot=None,
                  robot_sha256: str | None = None) -> tuple[Path, Path]:
    """``summary.md`` (which robot, what the columns mean, the table) and ``summary.csv``
    (the table only: its columns are the contract) in ``out``."""
    md, table = out / "summary.md", out / "summary.csv"
    with atomic_write(md) as handle:
        handle.write("# Planner benchmark\n\n")
        if robot is not None:
            handle.write(f"Robot: {robot.type_name}, fingerprint (SHA-256 of its robot file) "
                         f"{robot_sha256}.\n\n")
        handle.write("Times in seconds over all runs (median, 90th "
                     "percentile), read from benchmark.db; median_length is OMPL's simplified "
                     "solution length in the (X, q) state space over solved runs. "
                     f"{VERIFY_NOTE} verify_median_length_X is the median Cartesian length of "
                     "the solved re-runs' paths (certified or not).\n\n")
        handle.write(markdown_table(rows))
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=SUMMARY_COLUMNS, lineterminator="\n")
    writer.writeheader()
    writer.writerows({k: ("" if v is None else v) for k, v in row.items()} for row in rows)
    with atomic_write(table) as handle:
        handle.write(buffer.getvalue())
    return md, table


def plot_times(out: Path, spaces, cells: list[dict], planners, runs_db: dict,
               robot=None) -> list[Path]:
    """One figure per state space, ``times_<space>.png``: box plots of the solve times of every
    planner, one panel per problem, on one shared log time axis so that problems compare;
    each box is topped by its solved/runs count (the times of failed runs are the limit);
    labelled with ``robot``'s fingerprint when one is given."""
    from matplotlib.figure import Figure

    from moveplan.robots import fingerprint

    labels = {} if robot is None else savefig_labels("png", fingerprint(robot))
    paths = []
    for space in spaces:
        row = [cell for cell in cells if cell["space"] == space]
        if not row:
            continue
        fig = Figure(figsize=(2.6 * len(row) + 1.4, 4.2), layout="constrained")
        axes = fig.subplots(1, len(row), squeeze=False, sharey=True)[0]
        for ax, cell in zip(axes, row):
            runs = [runs_db.get((cell["cell"], cell["ompl_names"][p]), []) for p in planners]
            data = [[r[1] for r in rs if r[1] is not None] for rs in runs]
            ax.boxplot([d if d else [np.nan] for d in data], widths=0.55,
                       medianprops={"color": "C1", "lw": 2}, flierprops={"ms": 3})
            ax.set_xticks(range(1, len(planners) + 1), list(planners))
            ax.set_title(cell["problem"].replace("_", " "), fontsize=10)
            ax.tick_params(axis="x", labelrotation=35, labelsize=8)
            for tick in ax.get_xticklabels():
                tick.set_horizontalalignment("right")
                tick.set_rotation_mode("anchor")
            ax.set_yscale("log")
            ax.grid(axis="y", which="major", color="0.9", lw=0.8)
            for k, rs in enumerate(runs):
                solved = sum(bool(r[0]) for r in rs)
                ax.annotate(f"{solved}/{len(rs)}", (k + 1, 1.0), xycoords=("data", "axes fraction"),
                            xytext=(0, -3), textcoords="offset points", ha="center", va="top",
                            fontsize=7, color="0.35" if solved == len(rs) else "C3")
        times = np.array([r[1] for cell in row for p in planners
                          for r in runs_db.get((cell["cell"], cell["ompl_names"][p]), [])
                          if r[1] is not None and r[1] > 0], dtype=float)
        if len(times):  # whole decades, and headroom for the counts
            axes[0].set_ylim(10.0 ** np.floor(np.log10(times.min())), 3.0 * times.max())
        axes[0].set_ylabel("solve time (s, log scale)")
        fig.suptitle(f"Solve time per planner, {space} state space (one shared time axis; "
                     "solved/runs above each box)", fontsize=10)
        path = out / f"times_{space}.png"
        with atomic_write(path, "wb") as handle:
            fig.savefig(handle, format="png", dpi=110, **labels)
        paths.append(path)
    return paths
