"""`moveplan demo --quick`: every file, a self-consistent index.html, the paper's counts."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from collections import Counter
from pathlib import Path

import pytest


@pytest.fixture(scope="module")
def demo_dir(tmp_path_factory) -> tuple[Path, subprocess.CompletedProcess]:
    out = tmp_path_factory.mktemp("demo")
    result = subprocess.run([sys.executable, "-m", "moveplan", "demo", "--quick", "--out",
                             str(out), "--quiet"], capture_output=True, text=True, timeout=300)
    return out, result


@pytest.mark.slow
def test_demo_runs_and_summarises(demo_dir):
    _, result = demo_dir
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""  # --quiet: no progress, and no OMPL shutdown noise
    for word in ("10 free aspects (collisions counted); 10 plain aspects (collisions ignored)",
                 "certified: every count proven exact, assuming that every aspect holds a cell "
                 "proven inside", "trajectory AB: INFEASIBLE", "trajectory CD: FEASIBLE",
                 "trajectory EFG: INFEASIBLE", "planned motion"):
        assert word in result.stdout


def test_the_page_says_what_the_counts_rest_on(demo_dir):
    out, _ = demo_dir
    page = (out / "index.html").read_text()
    assert "<p>4 working modes; 10 free aspects (collisions counted); 10 plain aspects " \
           "(collisions ignored).</p>" in page
    assert "assuming that every aspect holds a cell proven inside" in page
    # the measures say what they are: estimates with proven bounds, or sampled
    assert "estimates with their proven bounds [inner, outer]" in page
    assert "corner-sampled estimates" in page and "<th>proven bounds</th>" in page


def test_demo_words_and_numbers_read_well(demo_dir):
    """Working modes as (+,-) in index.html, no fixed decimals, and a feasible trajectory that
    names its chart and why the others fail (not "FEASIBLE ... (chart violations: ...)")."""
    out, result = demo_dir
    page = (out / "index.html").read_text()
    assert "<td>(+,-)</td>" in page and "(1, -1)" not in page
    assert not re.search(r"\d\.\d*000</td>", page)
    assert "chart violations" not in result.stdout
    assert re.search(r"trajectory CD: FEASIBLE in aspect A\d+ of chart \(\+,\+\) det\+; .*the "
                     r"other charts fail: ", result.stdout)


def test_demo_writes_every_file(demo_dir):
    out, _ = demo_dir
    expected = ["index.html", "report.json", "joint_space.png", "workspace.png",
                "working_modes.png", "trajectory_AB.png", "trajectory_CD.png",
                "trajectory_EFG.png", "planned_motion.png", "planned_motion.gif",
                "hexapod.png", "verified_slices.png", "cueing_path.png"]
    expected += [f"{kind}_aspects_{mode}.png" for kind in "wq" for mode in
                 ("pp", "pm", "mp", "mm")]
    for name in expected:
        path = out / name
        assert path.is_file() and path.stat().st_size > 0, name
    for png in out.glob("*.png"):
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (out / "planned_motion.gif").read_bytes()[:6] == b"GIF89a"


def test_index_references_only_existing_files(demo_dir):
    out, _ = demo_dir
    page = (out / "index.html").read_text()
    sources = re.findall(r'src="([^"]+)"', page)
    assert len(sources) >= 15
    for source in sources:
        assert (out / source).is_file(), source


def test_report_has_the_papers_counts(demo_dir):
    out, _ = demo_dir
    report = json.loads((out / "report.json").read_text())
    aspects = report["aspects"]["aspects"]
    assert len(aspects) == 10
    positive = Counter(tuple(a["working_mode"]) for a in aspects if a["det_sign"] > 0)
    assert sorted(positive.values()) == [1, 1, 1, 2]
    negative = Counter(tuple(a["working_mode"]) for a in aspects if a["det_sign"] < 0)
    # mirror about the x-axis flips every working-mode sign
    assert negative == Counter({tuple(-m for m in mode): c for mode, c in positive.items()})
    verdicts = {name: t["feasible"] for name, t in report["trajectories"].items()}
    assert verdicts == {"AB": False, "CD": True, "EFG": False}
    assert report["planned_motion"]["status"] == "solved"


def test_the_hexapod_section_says_what_is_proven(demo_dir):
    """Issue 24.6: the page gains a hexapod section; its verdicts are the report's."""
    out, _ = demo_dir
    report = json.loads((out / "report.json").read_text())["hexapod"]
    assert report["robot"] == "gough"
    assert report["verification"]["status"] == "proven"
    assert report["verification"]["undecided_fraction"] == 0
    assert report["path"]["feasible"] is True and report["path"]["proof"] is True
    page = (out / "index.html").read_text()
    assert "<h2>The Gough-Stewart hexapod</h2>" in page
    assert "no global map is built" in page and "<b>proven</b> in chart (-,-,-,-,-,-) det -" \
        in page
    assert "1,000-vertex motion-cueing path is <b>feasible</b> (proven)" in page
    for name in ("hexapod.png", "verified_slices.png", "cueing_path.png"):
        assert f'src="{name}"' in page


@pytest.mark.skipif(shutil.which("chromium") is None, reason="Debian's chromium not installed")
def test_index_renders_in_a_headless_browser(demo_dir, tmp_path):
    out, _ = demo_dir
    shot = tmp_path / "page.png"
    subprocess.run(["chromium", "--headless", "--no-sandbox", "--disable-gpu",
                    "--disable-background-networking", "--disable-component-update",
                    "--disable-sync", "--no-first-run", f"--user-data-dir={tmp_path / 'u'}",
                    f"--screenshot={shot}", "--window-size=1280,2400",
                    (out / "index.html").as_uri()], capture_output=True, timeout=120)
    assert shot.is_file() and shot.stat().st_size > 50_000  # a page with figures, not blank


def test_demo_files_are_one_set_that_names_its_robot(demo_dir):
    """One set: a manifest lists every file with its SHA-256; report.json, index.html and
    every PNG carry the five-bar's fingerprint."""
    import hashlib

    from PIL import Image

    from moveplan.robots import fingerprint, load_robot

    out, _ = demo_dir
    sha256 = fingerprint(load_robot("fivebar"))
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["command"] == "demo" and manifest["robot_sha256"] == sha256
    listed = {entry["name"]: entry["sha256"] for entry in manifest["files"]}
    assert set(listed) == {p.name for p in out.iterdir()} - {"manifest.json"}
    for name, digest in listed.items():
        assert hashlib.sha256((out / name).read_bytes()).hexdigest() == digest
    assert json.loads((out / "report.json").read_text())["robot_sha256"] == sha256
    assert f'<meta name="moveplan-robot-sha256" content="{sha256}">' in (
        out / "index.html").read_text()
    gough = fingerprint(load_robot("gough"))  # the hexapod section's figures are gough's
    hexapod = {"hexapod.png", "verified_slices.png", "cueing_path.png"}
    assert json.loads((out / "report.json").read_text())["hexapod"]["robot_sha256"] == gough
    for png in out.glob("*.png"):
        with Image.open(png) as image:
            assert image.text["Robot sha256"] == (gough if png.name in hexapod else sha256), \
                png.name
