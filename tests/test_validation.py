"""Bad input is refused with a MoveplanError (CLI: exit 2, one stderr line), at the shared
validation: robot parameters, poses and paths, seeds, maps made for another robot.

Tolerances: ``PI_ROUNDING = 1e-4`` rad, the documented slack for a printed rounding of pi.
"""

from __future__ import annotations

import json

import pytest

from moveplan.cli import main

TINY_LIMITS = {"type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 5, "L4": 5,
               "joint_limits": [[0, 1e-6], [3, 3.000001]]}


def _one_line_error(capsys) -> str:
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("moveplan: error: "), captured.err
    return lines[0]


def test_a_workspace_of_zero_measure_is_a_clear_error(tmp_path, capsys):
    """Joint limits this narrow leave W too thin for the tree: the summary divided by |W| = 0
    after writing --json; now nothing is written and the message says what is wrong."""
    robot = tmp_path / "thin.json"
    robot.write_text(json.dumps(TINY_LIMITS))
    answer = tmp_path / "answer.json"
    assert main(["aspects", str(robot), "--depth", "6", "--quiet", "--json", str(answer)]) == 2
    assert "zero measure" in _one_line_error(capsys)
    assert not answer.exists()
