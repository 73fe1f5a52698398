"""Progress bars: on stderr in a terminal, silent under --quiet and when stderr is not a terminal.

A terminal is faked by a text buffer whose ``isatty`` says True (tqdm then draws as it would on
a real one).
"""

from __future__ import annotations

import io
import sys
import time

import pytest

from moveplan.cli import main
from moveplan.core.progress import progress_bar, shows_progress, stage


class FakeTerminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def fake_terminal(monkeypatch) -> FakeTerminal:
    """Replace stderr by a fake terminal (in the test itself: pytest sets its own capture
    stream at the start of every test phase, after the fixtures)."""
    fake = FakeTerminal()
    monkeypatch.setattr(sys, "stderr", fake)
    return fake


def test_no_bar_when_stderr_is_not_a_terminal(capsys):
    assert not shows_progress(True)
    assert progress_bar(True, desc="nothing") is None
    with stage(True, "nothing either"):
        pass
    assert capsys.readouterr().err == ""


def test_a_bar_in_a_terminal_and_none_when_turned_off(monkeypatch):
    terminal = fake_terminal(monkeypatch)
    bar = progress_bar(True, desc="cells", unit="cells", total=4)
    bar.update(4)
    bar.close()
    assert "cells:" in terminal.getvalue() and "/4 [" in terminal.getvalue()  # count, total
    drawn = len(terminal.getvalue())
    assert progress_bar(False, desc="quiet") is None
    with stage(False, "quiet stage"):
        pass
    assert len(terminal.getvalue()) == drawn


def test_a_stage_shows_its_name_and_running_time(monkeypatch):
    terminal = fake_terminal(monkeypatch)
    with stage(True, "drawing"):
        time.sleep(0.6)  # longer than one tick (0.5 s): redrawn at least once
    text = terminal.getvalue()
    assert text.count("drawing (00:00)") >= 2, text


def test_aspects_out_shows_every_step_in_a_terminal(monkeypatch, tmp_path):
    """The whole of ``aspects --out``: the map, the figures and the GeoJSON each show a bar.
    (The figures themselves are drawn in tests/test_plot.py: here their step draws none.)"""
    from moveplan import plot

    monkeypatch.setattr(plot, "aspect_figures", lambda amap, folder: [])
    terminal = fake_terminal(monkeypatch)
    assert main(["aspects", "fivebar", "--depth", "4", "--out", str(tmp_path / "out")]) == 0
    text = terminal.getvalue()
    for step in ("aspects: workspace", "aspects: joint space", "aspects: figures",
                 "aspects: GeoJSON"):
        assert step in text, step


@pytest.mark.slow
def test_aspects_out_quiet_prints_nothing_on_stderr(monkeypatch, tmp_path):
    terminal = fake_terminal(monkeypatch)
    assert main(["aspects", "fivebar", "--depth", "6", "--quiet",
                 "--out", str(tmp_path / "out")]) == 0
    assert terminal.getvalue() == ""
