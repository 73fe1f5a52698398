"""Designs: the parameter values a sweep evaluates, as a full grid or a random sample.

A grid takes every combination of its axes (``NAME=LO:HI:COUNT``, evenly spaced, ends
included). Random designs draw ``samples`` points in the box of the intervals (``NAME=LO:HI``)
with scipy's quasi-Monte Carlo engines: ``sobol`` (scrambled Sobol' points; their balance
properties hold when ``samples`` is a power of 2) or ``lhs`` (a Latin hypercube: each interval
cut into ``samples`` strata, one point per stratum). Fixed parameters (``NAME=VALUE``) take
their value in every design.
"""

from __future__ import annotations

import inspect
import warnings
from dataclasses import dataclass

import numpy as np

from moveplan.core.checks import is_whole
from moveplan.errors import InputError
from moveplan.sweep.parameters import ParameterRange, parse_range

__all__ = ["DESIGN_KINDS", "Design", "make_design"]

DESIGN_KINDS = ("grid", "sobol", "lhs")
MAX_DESIGNS = 10_000_000


@dataclass(frozen=True)
class Design:
    """The designs of a sweep.

    Attributes
    ----------
    parameters:
        The swept (and fixed) parameters, one column each.
    values:
        (N, d) array, row i the parameter values of design i.
    kind:
        ``"grid"``, ``"sobol"`` or ``"lhs"``.
    shape:
        For a grid, the number of values along each parameter (row-major: the last
        parameter varies fastest); None for random designs.
    seed:
        The seed of a random design.
    """

    parameters: tuple[ParameterRange, ...]
    values: np.ndarray
    kind: str
    shape: tuple[int, ...] | None = None
    seed: int | None = None

    @property
    def names(self) -> list[str]:
        return [p.name for p in self.parameters]

    @property
    def varying(self) -> list[str]:
        """The names of the parameters that are not held fixed."""
        return [p.name for p in self.parameters if not p.fixed]

    def __len__(self) -> int:
        return len(self.values)

    def rows(self):
        """Each design as a {name: value} dict."""
        names = self.names
        for row in self.values:
            yield dict(zip(names, (float(v) for v in row)))

    def to_json(self) -> dict:
        return {"kind": self.kind, "parameters": [p.to_json() for p in self.parameters],
                "designs": len(self), "shape": None if self.shape is None else list(self.shape),
                "seed": self.seed}


def make_design(parameters, kind: str = "grid", samples: int | None = None,
                seed: int | None = 0) -> Design:
    """The designs of a sweep over ``parameters`` (ParameterRange or ``NAME=...`` strings).

    Raises
    ------
    InputError
        Unknown kind, a grid axis without COUNT, a random design with COUNT or without
        ``samples``, repeated names, too many designs.
    """
    ranges = tuple(p if isinstance(p, ParameterRange) else parse_range(p) for p in parameters)
    if not ranges:
        raise InputError("a sweep needs at least one --param NAME=LO:HI:COUNT")
    names = [p.name for p in ranges]
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise InputError(f"parameter(s) given more than once: {', '.join(repeated)}")
    if kind not in DESIGN_KINDS:
        raise InputError(f"unknown design {kind!r}; allowed: {', '.join(DESIGN_KINDS)}")
    if kind == "grid":
        return _grid(ranges, samples)
    return _random(ranges, kind, samples, seed)


def _grid(ranges: tuple[ParameterRange, ...], samples) -> Design:
    if samples is not None:
        raise InputError("--samples is for random designs (sobol, lhs); a grid takes COUNT "
                         "in each NAME=LO:HI:COUNT")
    missing = [p.spec() for p in ranges if not p.fixed and p.count is None]
    if missing:
        raise InputError(f"a grid needs NAME=LO:HI:COUNT; no COUNT in {', '.join(missing)} "
                         "(or use --design sobol|lhs --samples N)")
    shape = tuple(1 if p.fixed else p.count for p in ranges)
    total = int(np.prod(shape, dtype=np.int64))
    if total > MAX_DESIGNS:
        raise InputError(f"the grid has {total} designs; at most {MAX_DESIGNS} are allowed")
    # 12 significant digits: the values a user means (5.4, not 5.4000000000000004)
    axes = [np.array([float(f"{v:.12g}") for v in np.linspace(p.low, p.high, n)])
            for p, n in zip(ranges, shape)]
    values = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(total, len(ranges))
    return Design(ranges, values, "grid", shape=shape)


def _random(ranges: tuple[ParameterRange, ...], kind: str, samples, seed) -> Design:
    counted = [p.spec() for p in ranges if p.count is not None and not p.fixed]
    if counted:
        raise InputError(f"COUNT is for --design grid; a {kind} design takes NAME=LO:HI and "
                         f"--samples N (got {', '.join(counted)})")
    if not (is_whole(samples) and samples >= 1):
        raise InputError(f"a {kind} design needs --samples N with N >= 1; got {samples!r}")
    if not 1 <= samples <= MAX_DESIGNS:
        raise InputError(f"--samples must lie in 1..{MAX_DESIGNS}; got {samples}")
    samples = int(samples)
    varying = [i for i, p in enumerate(ranges) if not p.fixed]
    values = np.array([[p.low for p in ranges]] * samples, dtype=float)
    if varying:
        from scipy.stats import qmc

        engine_class = qmc.Sobol if kind == "sobol" else qmc.LatinHypercube
        engine = engine_class(len(varying), **_seed_keyword(engine_class, seed))
        with warnings.catch_warnings():  # n not a power of 2: documented above
            warnings.filterwarnings("ignore", message=".*balance properties.*")
            unit = engine.random(samples)
        low = np.array([ranges[i].low for i in varying])
        high = np.array([ranges[i].high for i in varying])
        values[:, varying] = qmc.scale(unit, low, high)
    return Design(ranges, values, kind, seed=seed)


def _seed_keyword(engine_class, seed) -> dict:
    # scipy >= 1.15 names it rng; older releases seed
    parameters = inspect.signature(engine_class.__init__).parameters
    return {"rng" if "rng" in parameters else "seed": seed}
