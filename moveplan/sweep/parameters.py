"""The ranges a sweep gives robot-file parameters, named by their addresses.

An address names one number of a robot file (:mod:`moveplan.robots.addresses`): a key, then
``[index]`` into a list or ``.key`` into an object, e.g. ``L1``, ``link_radius``, ``base[1][0]``
(the 3-RPR's second base point, x), ``obstacles[0].radius``. A range is written
``NAME=LO:HI:COUNT`` (a grid axis), ``NAME=LO:HI`` (a random design's interval) or
``NAME=VALUE`` (held fixed). Numbers may be written ``30deg``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from moveplan.errors import InputError
from moveplan.robots.addresses import get_value, numeric_addresses, parse_address, set_values

__all__ = ["ParameterRange", "get_value", "numeric_addresses", "parse_address",
           "parse_range", "set_values"]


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
