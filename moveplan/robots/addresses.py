"""Addresses of the numbers of a robot file: a key, then ``[index]`` into a list or ``.key`` into
an object, e.g. ``L1``, ``link_radius``, ``legs[0].base[1]``, ``obstacles[0].center[1]``. The
sweep (:mod:`moveplan.sweep.parameters`) and the tolerance search
(:func:`moveplan.certify.tolerance.largest_tolerance`) name the parameters they change so.
"""

from __future__ import annotations

import copy
import re
from typing import Any

from moveplan.errors import InputError

__all__ = ["get_value", "numeric_addresses", "parse_address", "set_values"]

_KEY = re.compile(r"[A-Za-z_]\w*")
_STEP = re.compile(r"\[(\d+)\]|\.([A-Za-z_]\w*)")
_NOT_PARAMETERS = frozenset({"type", "name"})  # strings in a robot file, never swept


def parse_address(address: str) -> tuple[str | int, ...]:
    """Split ``"obstacles[0].center[1]"`` into ``("obstacles", 0, "center", 1)``."""
    text = str(address).strip()
    head = _KEY.match(text)
    if head is None:
        raise InputError(_syntax(address))
    steps: list[str | int] = [head.group(0)]
    position = head.end()
    while position < len(text):
        step = _STEP.match(text, position)
        if step is None:
            raise InputError(_syntax(address))
        steps.append(int(step.group(1)) if step.group(1) is not None else step.group(2))
        position = step.end()
    return tuple(steps)


def _syntax(address: str) -> str:
    return (f"parameter {address!r} is not an address: write a robot-file key, then [index] "
            "or .key, e.g. L1, link_radius, base[1][0], obstacles[0].center[1]")


def numeric_addresses(data: Any, prefix: str = "") -> list[str]:
    """Every address of a number in a robot description (a parsed robot file)."""
    if isinstance(data, dict):
        out = []
        for key, value in data.items():
            if key not in _NOT_PARAMETERS:
                out += numeric_addresses(value, f"{prefix}.{key}" if prefix else str(key))
        return out
    if isinstance(data, (list, tuple)):
        return [a for i, value in enumerate(data) for a in numeric_addresses(value,
                                                                              f"{prefix}[{i}]")]
    return [prefix] if _is_number(data) else []


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _walk(data: Any, address: str, purpose: str) -> tuple[Any, str | int]:
    """The container holding the number at ``address``, and its key there (InputError: cannot
    ``purpose`` it, and why, with the file's numeric addresses)."""
    steps = parse_address(address)
    node = data
    for depth, step in enumerate(steps):
        where = _format(steps[:depth]) or "the robot file"
        if isinstance(step, int):
            if not isinstance(node, (list, tuple)):
                raise InputError(_unknown(address, data, purpose, f"{where} is not a list"))
            if step >= len(node):
                entries = f"{len(node)} entries (0..{len(node) - 1})" if node else "no entry"
                raise InputError(_unknown(address, data, purpose, f"{where} has {entries}"))
        else:
            if not isinstance(node, dict):
                raise InputError(_unknown(address, data, purpose, f"{where} is not an object"))
            if step not in node:
                raise InputError(_unknown(address, data, purpose, f"{where} has no key {step!r}"))
        if depth == len(steps) - 1:
            if not _is_number(node[step]):
                kind = "null" if node[step] is None else type(node[step]).__name__
                raise InputError(_unknown(address, data, purpose,
                                          f"{address} is {kind}, not a number"))
            return node, step
        node = node[step]
    raise AssertionError("unreachable")  # pragma: no cover


def _format(steps) -> str:
    text = ""
    for step in steps:
        text += f"[{step}]" if isinstance(step, int) else (f".{step}" if text else step)
    return text


def _unknown(address: str, data: Any, purpose: str, why: str) -> str:
    allowed = numeric_addresses(data)
    shown = ", ".join(allowed[:24]) + (", ..." if len(allowed) > 24 else "")
    kind = data.get("type", "robot") if isinstance(data, dict) else "robot"
    return (f"cannot {purpose} {address!r}: {why}; the numeric parameters of this {kind} are "
            f"{shown or 'none'}")


def get_value(data: Any, address: str, purpose: str = "sweep") -> float:
    """The number at ``address`` in a robot description (InputError: cannot ``purpose`` it)."""
    node, key = _walk(data, address, purpose)
    return float(node[key])


def set_values(data: dict, values: dict, purpose: str = "sweep") -> dict:
    """A deep copy of the robot description with each address set to its value: a number, a
    range ``(lo, hi)`` (written ``[lo, hi]``, a range of the robot file) or a range object
    ``{"nominal": v, "tol": t}``."""
    out = copy.deepcopy(data)
    for address, value in values.items():
        node, key = _walk(out, address, purpose)
        node[key] = (dict(value) if isinstance(value, dict) else
                     [float(v) for v in value] if isinstance(value, (list, tuple))
                     else float(value))
    return out
