"""``python -m benchmarks`` stops, with a non-zero status naming the script, when one fails."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_a_failing_script_fails_the_run():
    # a runner whose only script exits with an error; RESULTS.md must stay untouched
    results = ROOT / "benchmarks" / "RESULTS.md"
    before = results.read_bytes() if results.exists() else None
    code = ("import sys, benchmarks.__main__ as runner; runner.SCRIPTS = ('no_such_script',); "
            "sys.exit(runner.main(['--no-readme']))")
    run = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                         text=True, timeout=120)
    assert run.returncode == 1
    assert "benchmarks/no_such_script.py failed (exit status 2)" in run.stderr
    assert "No such file or directory" in run.stderr  # the script's own stderr is shown
    assert (results.read_bytes() if results.exists() else None) == before


def test_the_readme_keeps_the_markers_the_runner_rewrites():
    """The performance table and the Quick start's timings are written by the runner between
    these markers; without them the README's numbers could not be regenerated."""
    sys.path.insert(0, str(ROOT))
    import benchmarks.__main__ as runner

    text = (ROOT / "README.md").read_text()
    for marker in (runner.START, runner.END, runner.TIMES_START, runner.TIMES_END,
                   runner.COMMANDS_START, runner.COMMANDS_END):
        assert text.count(marker) == 1, marker
    rewritten = runner._replace_between(text, runner.TIMES_START, runner.TIMES_END,
                                        runner._quick_start_sentence(
                                            31.0, 300.0, "a machine",
                                            "20 s of CPU, load average 1.2", "load average 3.4"))
    assert "`moveplan demo` takes about 31 s (20 s of CPU, load average 1.2) and the test " \
           "command about 5 minutes (load average 3.4) on a machine" in rewritten
    assert rewritten.count(runner.TIMES_START) == 1
    assert runner._quick_start_times(rewritten) == (31.0, 300.0)
    assert runner._quick_start_notes(rewritten) == ("20 s of CPU, load average 1.2",
                                                    "load average 3.4")


def test_every_readme_timing_says_its_load():
    """Timings in the README (issue 27, item 14): the generated ones carry the load they were
    measured under, and the commands table times the Delta's map with its figures and plan."""
    text = (ROOT / "README.md").read_text()
    sentence = text.split("<!-- quick-start-times:start -->")[1].split("<!--")[0]
    assert sentence.count("load average ") == 3  # the demo, the test command, the footnote
    performance = text.split("<!-- performance-table:start -->")[1].split("<!--")[0]
    assert "load average" in performance.splitlines()[1]
    commands = text.split("<!-- commands-table:start -->")[1].split("<!--")[0]
    rows = [line for line in commands.splitlines() if line.startswith("| `moveplan")]
    assert any("aspects delta --out" in row for row in rows)
    assert sum("plan delta" in row for row in rows) >= 2  # building, then from the cache
    for row in rows:
        load = row.rstrip(" |").rsplit("|", 1)[1].strip()
        assert float(load) >= 0, row


def test_the_delta_s_map_time_is_written_only_in_the_measured_tables():
    """One source for a measured time (issue 25.8): design.md's Delta section, the Delta's
    module and the map cache's point to the README's tables (rewritten by ``python -m
    benchmarks``) and quote no seconds or minutes of their own; the README's prose about the
    Delta's commands does the same."""
    import re

    timing = re.compile(r"\b\d+(\.\d+)?\s*(s|sec|seconds?|min|minutes?)\b|\ba minute\b")
    design = (ROOT / "docs" / "design.md").read_text(encoding="utf-8")
    delta_section = design.split("### The Delta")[1].split("\n## ")[0].split("\nSeparation")[0]
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    delta_prose = readme.split("## A spatial robot: the Delta")[1].split("\n## ")[0]
    texts = {"design.md, the Delta": delta_section,
             "README, the Delta": delta_prose.split("```")[0],
             "robots/delta.py": (ROOT / "moveplan" / "robots" / "delta.py").read_text("utf-8"),
             "aspects/cache.py": (ROOT / "moveplan" / "aspects" / "cache.py").read_text("utf-8")}
    for name, text in texts.items():
        assert "commands table" in text or "commands-only" in text, name
        found = [m.group(0) for m in timing.finditer(text)]
        assert not found, (name, found)
