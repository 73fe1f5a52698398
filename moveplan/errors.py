"""Errors raised by moveplan.

Every error a user can cause is a :class:`MoveplanError` (a ``ValueError``), with a message that
says what was wrong and what is allowed. The command line turns them into one line on stderr and
exit status 2.
"""

from __future__ import annotations

__all__ = [
    "MoveplanError",
    "RobotDefinitionError",
    "InputError",
    "FileFormatError",
    "PlanningError",
]


class MoveplanError(ValueError):
    """Base class of every error a user of moveplan can cause."""


class RobotDefinitionError(MoveplanError):
    """A robot description (preset name, robot file, parameters) is invalid."""


class InputError(MoveplanError):
    """An argument (pose, path, option value) is malformed or out of range."""


class FileFormatError(MoveplanError):
    """A saved file is malformed, or was written by an incompatible version."""


class PlanningError(MoveplanError):
    """A planning request cannot be set up (unknown planner or space, bad option)."""
