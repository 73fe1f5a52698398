"""Addresses of numeric robot-file parameters, and the ranges a sweep gives them.

An address names one number of a robot file: a key, then ``[index]`` into a list or ``.key``
into an object, e.g. ``L1``, ``link_radius``, ``base[1][0]`` (the 3-RPR's second base point,
x), ``obstacles[0].radius``, ``obstacles[0].center[1]``. A range is written
``NAME=LO:HI:COUNT`` (a grid axis), ``NAME=LO:HI`` (a random design's interval) or
``NAME=VALUE`` (held fixed). Numbers may be written ``30deg``.
"""

from __future__ import annotations

import copy
import math
import re
from dataclasses import dataclass
from typing import Any

from moveplan.errors import InputError

__all__ = ["ParameterRange", "get_value", "numeric_addresses", "parse_address",
           "parse_range", "set_values"]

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


def _walk(data: Any, address: str) -> tuple[Any, str | int]:
    """The container holding the number at ``address``, and its key there."""
    steps = parse_address(address)
    node = data
    for depth, step in enumerate(steps):
        where = _format(steps[:depth]) or "the robot file"
        if isinstance(step, int):
            if not isinstance(node, (list, tuple)):
                raise InputError(_unknown(address, data, f"{where} is not a list"))
            if step >= len(node):
                entries = f"{len(node)} entries (0..{len(node) - 1})" if node else "no entry"
                raise InputError(_unknown(address, data, f"{where} has {entries}"))
        else:
            if not isinstance(node, dict):
                raise InputError(_unknown(address, data, f"{where} is not an object"))
            if step not in node:
                raise InputError(_unknown(address, data, f"{where} has no key {step!r}"))
        if depth == len(steps) - 1:
            if not _is_number(node[step]):
                kind = "null" if node[step] is None else type(node[step]).__name__
                raise InputError(_unknown(address, data, f"{address} is {kind}, not a number"))
            return node, step
        node = node[step]
    raise AssertionError("unreachable")  # pragma: no cover


def _format(steps) -> str:
    text = ""
    for step in steps:
        text += f"[{step}]" if isinstance(step, int) else (f".{step}" if text else step)
    return text


def _unknown(address: str, data: Any, why: str) -> str:
    allowed = numeric_addresses(data)
    shown = ", ".join(allowed[:24]) + (", ..." if len(allowed) > 24 else "")
    kind = data.get("type", "robot") if isinstance(data, dict) else "robot"
    return (f"cannot sweep {address!r}: {why}; the numeric parameters of this {kind} are "
            f"{shown or 'none'}")


def get_value(data: Any, address: str) -> float:
    """The number at ``address`` in a robot description."""
    node, key = _walk(data, address)
    return float(node[key])


def set_values(data: dict, values: dict) -> dict:
    """A deep copy of the robot description with each address set to its value: a number,
    or a range ``(lo, hi)`` (written ``[lo, hi]``, a range of the robot file)."""
    out = copy.deepcopy(data)
    for address, value in values.items():
        node, key = _walk(out, address)
        node[key] = ([float(v) for v in value] if isinstance(value, (list, tuple))
                     else float(value))
    return out


@dataclass(frozen=True)
class ParameterRange:
    """One swept parameter: its address, its interval and, for a grid, its number of values.

    ``low == high`` (with ``count`` 1) holds the parameter fixed.
    """

    name: str
    low: float
    high: float
    count: int | None = None

    @property
    def fixed(self) -> bool:
        return self.low == self.high

    def spec(self) -> str:
        """The text form, ``NAME=LO:HI:COUNT``."""
        if self.fixed:
            return f"{self.name}={self.low:g}"
        tail = "" if self.count is None else f":{self.count}"
        return f"{self.name}={self.low:g}:{self.high:g}{tail}"

    def to_json(self) -> dict:
        return {"name": self.name, "low": self.low, "high": self.high, "count": self.count}


def parse_range(text: str) -> ParameterRange:
    """Parse ``NAME=LO:HI:COUNT``, ``NAME=LO:HI`` or ``NAME=VALUE`` (the address is checked
    against a robot later, by :func:`get_value`)."""
    name, sep, spec = str(text).partition("=")
    name = name.strip()
    if not sep or not name:
        raise InputError(f"--param {text!r}: write NAME=LO:HI:COUNT (a grid axis), NAME=LO:HI "
                         "(random designs) or NAME=VALUE (fixed), e.g. L1=5:9:21")
    parse_address(name)
    parts = spec.split(":")
    if len(parts) > 3 or any(not p.strip() for p in parts):
        raise InputError(f"--param {text!r}: the range must be LO:HI:COUNT, LO:HI or VALUE")
    if len(parts) == 1:
        value = _number(parts[0], text)
        return ParameterRange(name, value, value, 1)
    low, high = _number(parts[0], text), _number(parts[1], text)
    if not low < high:
        raise InputError(f"--param {text!r}: need LO < HI (write NAME=VALUE to hold it fixed)")
    count = None
    if len(parts) == 3:
        try:
            count = int(parts[2])
        except ValueError:
            raise InputError(f"--param {text!r}: COUNT must be a whole number >= 2; "
                             f"got {parts[2]!r}") from None
        if count < 2:
            raise InputError(f"--param {text!r}: COUNT must be >= 2 (write NAME=VALUE to hold "
                             "it fixed)")
    return ParameterRange(name, low, high, count)


def _number(token: str, text: str) -> float:
    token = token.strip()
    scale = 1.0
    if token.lower().endswith("deg"):
        token, scale = token[:-3], math.pi / 180.0
    try:
        value = float(token) * scale
    except ValueError:
        raise InputError(f"--param {text!r}: {token!r} is not a number") from None
    if not math.isfinite(value):
        raise InputError(f"--param {text!r}: {token!r} is not a finite number")
    return value
