"""Subcommands beyond ``pose``; each registers itself on the ``moveplan`` parser."""

from __future__ import annotations


def register(commands, add_common) -> None:
    """Add the analysis, certification, planning, benchmark and demo subcommands."""
