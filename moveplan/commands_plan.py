"""The ``plan``, ``bench`` and ``demo`` subcommands (registered when available)."""

from __future__ import annotations


def register(commands, add_common) -> None:
    """Add the planning-side subcommands."""
