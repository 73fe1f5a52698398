"""Argument checks shared by the public entry points.

Each check returns the value as a plain Python value, or raises
:class:`~moveplan.errors.InputError` saying what was expected and what was given (its type and
a short form of it): a caller who passes the wrong kind of value learns it at the call, before
any work, never as an AttributeError from deep inside.
"""

from __future__ import annotations

import numbers
import os
from collections.abc import Iterable

import numpy as np

from moveplan.errors import InputError, MoveplanError

__all__ = ["check_choice", "check_flag", "check_path", "check_whole", "is_whole", "short",
           "shown"]


def short(value, limit: int = 60) -> str:
    """``value``'s ``repr``, cut to ``limit`` characters (ending "...") when longer: what a
    message quotes of a value that may be huge (a whole robot file, a long list)."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def shown(value, limit: int = 40) -> str:
    """``value``'s type and a short ``repr``, for messages: ``int 3``, ``str 'fivebar'``."""
    return f"{type(value).__name__} {short(value, limit)}"


def check_flag(value, name: str) -> bool:
    """``value`` as a bool: True or False (numpy's too); InputError for anything else (1,
    "yes", None: a flag given a number or a text is a mistake, not a truth value)."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    raise InputError(f"{name} must be True or False; got {shown(value)}")


def check_choice(value, allowed: Iterable[str], name: str) -> str:
    """``value`` when it is one of the ``allowed`` names; InputError otherwise."""
    allowed = tuple(allowed)
    if isinstance(value, str) and value in allowed:
        return value
    raise InputError(f"{name} must be one of {', '.join(allowed)}; got {shown(value)}")


def is_whole(value) -> bool:
    """Whether ``value`` is a whole number: Python's or numpy's, not a bool (True is not 1
    here), not a float with no fraction (2.0 is a mistake where a count is asked for)."""
    return isinstance(value, (numbers.Integral, np.integer)) and not isinstance(
        value, (bool, np.bool_))


def check_whole(value, name: str, low: int | None = None, high: int | None = None,
                bounds: str | None = None, error: type[MoveplanError] = InputError) -> int:
    """``value`` as an int: a whole number (:func:`is_whole`) in [low, high] (either end
    None: open); ``error`` (InputError unless told) otherwise, saying "NAME must be a whole
    number BOUNDS; got ...", BOUNDS ``bounds`` when given (``"in [0, 8)"``, ``"from 1 to
    2**32 - 1"``: the range as the caller's users think of it), else written from low and
    high."""
    ok = is_whole(value) and (low is None or value >= low) and (high is None or value <= high)
    if not ok:
        if bounds is None:
            bounds = (f"in [{low}, {high}]" if low is not None and high is not None
                      else f">= {low}" if low is not None else
                      f"<= {high}" if high is not None else "")
        bounds = f" {bounds}" if bounds else ""
        raise error(f"{name} must be a whole number{bounds}; got {shown(value)}")
    return int(value)


def check_path(value, name: str) -> str:
    """``value`` as a file-system path (a text, ``os.PathLike`` or bytes); InputError
    otherwise."""
    if isinstance(value, bytes):
        return os.fsdecode(value)
    if isinstance(value, (str, os.PathLike)):
        text = os.fspath(value)
        return os.fsdecode(text) if isinstance(text, bytes) else text
    raise InputError(f"{name} must be a file path; got {shown(value)}")
