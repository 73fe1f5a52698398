"""Certify a path for every design of a box of designs (a robot file with ranges).

A robot file may give parameters as ranges (:mod:`moveplan.robots.designs`); the robot it
loads is the nominal design, and its ``design_box`` the box. :func:`certify_designs` answers,
for the polyline ``path``:

- ``feasible`` (proven for every design): :func:`~moveplan.certify.certify_path` on the
  box's *interval robot* (kinematic parameters as intervals, bodies and obstacles grown to hold
  every design's) proves one chart holds the whole path: every piece's enclosure, with the
  parameters as intervals, is proven inside that chart, so every design of the box follows the
  path in that chart.
- ``infeasible`` (proven for every design): on the interval robot whose bodies and obstacles
  are shrunk to be held by every design's, every chart has a violation proven for every design
  (a watched function's enclosure, with interval parameters, proven <= 0 on a box holding a
  pose of the path).
- ``depends``: neither is proven, and the search found one design on each side, each
  re-certified as a point design with the ordinary certify_path (whose verdicts, proven, are the
  witnesses' proofs). That some design of the box follows the path and another does not is then
  proven; the witnesses themselves were found by a search (the nominal design, the box's centre,
  its corners, then random designs), not proven extreme in any sense.
- ``undecided``: not proven for every design, and the search found no witness on one side.

When the whole box is neither proven nor split by the witness search, it is bisected (breadth
first, up to ``boxes`` sub-boxes) and each sub-box decided for every one of its designs:
feasible on every sub-box (each maybe in a chart of its own) is feasible for every design;
infeasible on every sub-box is infeasible for every design; a feasible and an infeasible
sub-box give a witness each (its centre, re-certified as a point design).

:func:`largest_tolerance` bisects on a common tolerance of some parameters for the largest one
still proven feasible for every design.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from moveplan.certify.path import Certificate, certify_path
from moveplan.core.fmt import number
from moveplan.core.progress import progress_bar
from moveplan.errors import InputError, RobotDefinitionError
from moveplan.robots.addresses import get_value, set_values
from moveplan.robots.base import ParallelManipulator
from moveplan.robots.design_search import (
    answer_for_every_design,
    design_words,
    search_order,
    split_words,
    undecided_words,
)
from moveplan.robots.designs import describe_ranges, ranged_robot

__all__ = ["PathQuestion", "ToleranceCertificate", "ToleranceSearch", "VERDICTS", "Witness",
           "certify_designs", "largest_tolerance"]

#: the verdicts of :func:`certify_designs`
VERDICTS = ("feasible", "infeasible", "depends", "undecided")
#: certify_path's tolerance here (violations located to this fraction of the path length):
#: coarser than its own default, as wide design boxes leave many near-contacts to refine
DEFAULT_TOLERANCE = 1e-6


@dataclass
class Witness:
    """One point design of the box, re-certified as an ordinary robot.

    ``design`` maps each ranged parameter to its value; ``certificate`` is the ordinary
    :func:`~moveplan.certify.certify_path` verdict of that design, which proves it
    (``certificate.proof``)."""

    design: dict[str, float]
    certificate: Certificate

    @property
    def feasible(self) -> bool:
        return self.certificate.feasible

    @property
    def proof(self) -> bool:
        return self.certificate.proof

    def to_json(self) -> dict:
        return {"design": self.design, "feasible": self.feasible, "proof": self.proof,
                "headline": self.certificate.headline(),
                "certificate": self.certificate.to_json(samples=False)}


@dataclass
class ToleranceCertificate:
    """The verdict of :func:`certify_designs`.

    Attributes
    ----------
    verdict:
        ``feasible`` or ``infeasible`` (proven for every design of the box), ``depends`` (a
        proven witness on each side, found by a search) or ``undecided``.
    proof:
        The verdict is proven (true for ``feasible``, ``infeasible`` and ``depends``).
    designs:
        The box (:meth:`moveplan.robots.designs.DesignBox.to_json`).
    every_design:
        The certificate of the interval robot with bodies that hold every design's: feasible
        there is feasible for every design.
    every_design_inner:
        The certificate of the interval robot with bodies that every design's hold (None when
        no range changes a body: then it is ``every_design``): a chart refuted there is refuted
        for every design.
    witnesses:
        ``depends``: a feasible and an infeasible design; ``undecided``: what was found.
    tried:
        Point designs certified by the witness search.
    unbuildable:
        Designs the witness search drew that cannot be built (each with the reason).
    design_boxes:
        When the box was split: its sub-boxes (``designs``), what each is proven
        (``verdict``: feasible or infeasible for every design of it, or open) and, for a
        feasible one, the ``chart`` that holds the path for every design of it.
    """

    verdict: str
    proof: bool
    designs: list[dict]
    every_design: Certificate
    every_design_inner: Certificate | None
    witnesses: list[Witness] = field(default_factory=list)
    tried: int = 0
    unbuildable: list[dict] = field(default_factory=list)
    design_boxes: list[dict] = field(default_factory=list)

    @property
    def feasible(self) -> bool:
        """Proven feasible for every design of the box."""
        return self.verdict == "feasible"

    def headline(self) -> str:
        """The verdict in one line."""
        box = describe_ranges(self.designs)
        split = split_words(self.design_boxes)
        if self.verdict == "feasible":
            cert = self.every_design
            chart = (f"chart {cert.candidates[cert.chart_index].label}" if cert.feasible
                     else "one chart")
            return f"FEASIBLE FOR EVERY DESIGN ({box}), proven: {chart} holds the whole " \
                   f"path{split}"
        if self.verdict == "infeasible":
            return (f"INFEASIBLE FOR EVERY DESIGN ({box}), proven{split}: every chart has a "
                    "violation proven for every design")
        sides = {True: "feasible", False: "infeasible"}
        found = "; ".join(f"{sides[w.feasible]} (proven) at {design_words(w.design)}"
                          for w in self.witnesses)
        if self.verdict == "depends":
            return (f"DEPENDS ON THE DESIGN ({box}): witnesses found by search, each "
                    f"re-certified: {found}")
        return undecided_words(box, self.design_boxes, self.tried, found)

    def summary(self) -> str:
        """The headline, then the interval certificates' and the witnesses' headlines."""
        lines = [self.headline(),
                 f"  every design (bodies grown to hold every design's): "
                 f"{self.every_design.headline()}"]
        if self.every_design_inner is not None:
            lines.append(f"  every design (bodies shrunk to be held by every design's): "
                         f"{self.every_design_inner.headline()}")
        for w in self.witnesses:
            lines.append(f"  witness {design_words(w.design)}: {w.certificate.headline()}")
        if self.unbuildable:
            lines.append(f"  {len(self.unbuildable)} searched design(s) cannot be built, e.g. "
                         f"{design_words(self.unbuildable[0]['design'])}: "
                         f"{self.unbuildable[0]['reason']}")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.summary()

    def to_json(self) -> dict:
        """The verdict as JSON: ``verdict``, ``proof``, ``feasible`` (for every design),
        ``designs`` (the box), ``witnesses``, the interval certificates and the search."""
        return {"verdict": self.verdict, "proof": self.proof, "feasible": self.feasible,
                "designs": self.designs,
                "witnesses": [w.to_json() for w in self.witnesses],
                "design_boxes": self.design_boxes,
                "every_design": self.every_design.to_json(samples=False),
                "every_design_inner": None if self.every_design_inner is None
                else self.every_design_inner.to_json(samples=False),
                "witness_search": {"tried": self.tried, "unbuildable": self.unbuildable,
                                   "found": "the witnesses were found by a search (nominal, "
                                            "centre, corners, random designs); each one's "
                                            "verdict is proven by its own certificate"}}


def certify_designs(robot: ParallelManipulator | str | dict, path, *, samples: int = 32,
                    seed: int = 0, boxes: int = 16, collisions: bool = True,
                    **options) -> ToleranceCertificate:
    """Prove whether every design of a robot file's box follows ``path`` (see the module).

    Parameters
    ----------
    robot:
        A robot loaded from a file with ranges (anything :func:`~moveplan.robots.load_robot`
        takes), whose ``design_box`` is the box.
    path:
        (N, n) poses, as :func:`~moveplan.certify.certify_path` takes them.
    samples:
        Random designs the witness search draws after the nominal design, the centre and the
        corners (at most 64 corners), when neither verdict is proven for every design.
    seed:
        Seed of the random designs.
    boxes:
        Most sub-boxes of designs decided when the whole box is neither proven nor split by
        the witness search: the box is bisected (breadth first, along each sub-box's widest
        parameter) and each sub-box decided for every one of its designs; every sub-box
        feasible (each in a chart of its own) is feasible for every design.
    collisions:
        Watch collisions too (default).
    **options:
        ``max_step``, ``tolerance`` (default here :data:`DEFAULT_TOLERANCE`, 1e-6),
        ``charts``, ``max_rounds`` of certify_path.

    Returns
    -------
    ToleranceCertificate

    Raises
    ------
    InputError
        The robot has no ranges, a range the proofs do not enclose yet, or a bad argument.

    Examples
    --------
    >>> import numpy as np
    >>> from moveplan.certify.tolerance import certify_designs
    >>> robot = {"type": "fivebar", "L0": 8, "L1": {"nominal": 7, "tol": 0.01}, "L2": 7,
    ...          "L3": 5, "L4": 5}
    >>> certify_designs(robot, np.array([[4.0, 6.0], [10.0, 4.0]])).verdict
    'feasible'
    """
    from moveplan.core.checks import check_whole

    unknown = set(options) - {"max_step", "tolerance", "charts", "max_rounds"}
    if unknown:
        raise InputError(f"certify_designs: unknown option(s) {', '.join(sorted(unknown))}")
    check_whole(samples, "samples", 0, 10_000)
    _, box = ranged_robot(robot, "certify it with certify_path")
    check_whole(boxes, "boxes", 1, 4096)
    options["collisions"] = collisions
    options.setdefault("tolerance", DEFAULT_TOLERANCE)
    found = answer_for_every_design(box, PathQuestion(path, options), samples=samples,
                                    seed=seed, boxes=boxes)
    every, inner_cert = found.evidence
    verdict = _VERDICT[found.verdict]
    witnesses = [Witness(w.design, w.answer) for w in found.witnesses]
    leaves = [{"designs": leaf["designs"], "verdict": _LEAF[leaf["verdict"]],
               "chart": _chart_of(leaf["evidence"][0]) if leaf["verdict"] == "yes" else None}
              for leaf in found.leaves]
    return ToleranceCertificate(verdict, verdict != "undecided", box.to_json(), every,
                                inner_cert, witnesses, found.tried, found.unbuildable, leaves)


#: the design search's answers in certify's words
_VERDICT = {"yes": "feasible", "no": "infeasible", "depends": "depends",
            "undecided": "undecided"}
_LEAF = {"yes": "feasible", "no": "infeasible", "open": "open"}


def _chart_of(cert: Certificate) -> dict:
    """The chart a feasible certificate chose, as JSON."""
    chosen = cert.candidates[cert.chart_index]
    return {"working_mode": [int(s) for s in chosen.working_mode],
            "det_sign": int(chosen.det_sign)}


class PathQuestion:
    """Does a design follow the path? (a :class:`~moveplan.robots.design_search.DesignQuestion`)

    ``every(box)`` asks it of every design of a :class:`~moveplan.robots.designs.DesignBox`
    (``certify_path`` on its interval robots): ``"yes"``, ``"no"`` or ``"open"`` with the
    certificates; ``point(robot)`` of one design. ``options``: ``certify_path``'s, with
    ``collisions`` given."""

    def __init__(self, path, options: dict) -> None:
        self.path, self.options = path, options

    def every(self, box) -> tuple[str, tuple[Certificate, Certificate | None]]:
        """``yes`` or ``no`` when proven for every design of ``box``, else ``open``; with the
        interval certificates (outer bodies, and inner ones when a range changes a body)."""
        every = certify_path(box.interval_robot("outer"), self.path, **self.options)
        if every.feasible:
            return "yes", (every, None)
        changes_bodies = self.options["collisions"] and box.changes_bodies
        inner = certify_path(box.interval_robot("inner"), self.path, **self.options) \
            if changes_bodies else None
        refuted = inner if inner is not None else every
        if not refuted.feasible and refuted.proof:
            return "no", (every, inner)
        return "open", (every, inner)

    def point(self, robot) -> tuple[bool | None, Certificate]:
        cert = certify_path(robot, self.path, **self.options)
        return (cert.feasible if cert.proof else None), cert


# ---------------------------------------------------------------------------- the bisection
@dataclass
class ToleranceSearch:
    """The largest common tolerance proven feasible for every design (:func:`largest_tolerance`).

    ``proven`` is the largest tolerance tried whose box is proven feasible for every design
    (0 when none: then the nominal design itself was tried); ``failed`` the smallest tolerance
    tried that was not, with its verdict ``failed_verdict``; ``refuted`` the smallest tolerance
    tried whose box holds a design proven infeasible (verdict ``depends`` or ``infeasible``), or
    None (when the bisection met none, corners and random designs of boxes up to four times
    ``failed`` are searched for one). The true largest tolerance is proven to be at least
    ``proven`` and, when ``refuted`` is not None, at most ``refuted``.
    """

    parameters: tuple[str, ...]
    proven: float
    failed: float
    failed_verdict: str
    refuted: float | None
    steps: list[tuple[float, str]]

    def headline(self) -> str:
        names = ", ".join(self.parameters)
        text = (f"every design with {names} each within +-{number(self.proven)} of nominal is "
                f"proven feasible")
        text += f"; at +-{number(self.failed)} the verdict is {self.failed_verdict}"
        if self.refuted is not None:
            text += (f"; at +-{number(self.refuted)} a design is proven infeasible: the largest "
                     f"tolerance lies in [{number(self.proven)}, {number(self.refuted)}] "
                     "(proven)")
        return text

    def to_json(self) -> dict:
        return {"parameters": list(self.parameters), "proven": self.proven,
                "failed": self.failed, "failed_verdict": self.failed_verdict,
                "refuted": self.refuted,
                "steps": [{"tol": t, "verdict": v} for t, v in self.steps]}


def largest_tolerance(robot: dict, path, parameters, *, high: float | None = None,
                      steps: int = 8, samples: int = 16, boxes: int = 16,
                      progress: bool = False, **options) -> ToleranceSearch:
    """Bisect on a tolerance t given to every one of ``parameters`` (each nominal +- t) for
    the largest t proven feasible for every design.

    Parameters
    ----------
    robot:
        A robot file (dict) without ranges on ``parameters``: their values are the nominals.
    path:
        The path, as :func:`~moveplan.certify.certify_path` takes it.
    parameters:
        Addresses of numbers of the robot file (:mod:`moveplan.robots.addresses`: e.g.
        ``["L1", "L2", "L3", "L4"]``, ``["legs[0].base[0]", "obstacles[0].center[1]"]``).
    high:
        The first tolerance tried above (default: a tenth of the smallest nominal); doubled
        while it is still proven feasible.
    steps:
        Bisection steps after the bracket is found.
    samples, boxes:
        Random designs of each witness search, and sub-boxes of designs decided at each
        tolerance (see :func:`certify_designs`).
    progress:
        Show a bar of the tolerances tried on stderr (when it is a terminal).
    **options:
        ``collisions`` and certify_path's ``max_step``, ``tolerance``, ``charts``,
        ``max_rounds``.
    """
    if not isinstance(robot, dict):
        raise InputError("largest_tolerance takes a robot file as a dict")
    names = tuple(parameters)
    if not names:
        raise InputError("give at least one parameter to bisect a tolerance on")
    purpose = "give a tolerance to"
    nominal = {name: get_value(robot, name, purpose) for name in names}
    bad = [name for name, value in nominal.items() if not math.isfinite(value)]
    if bad:
        raise InputError(f"{bad[0]!r} is not a finite number of this robot file")
    if isinstance(steps, bool) or not isinstance(steps, int) or not 1 <= steps <= 60:
        raise InputError(f"steps must be a whole number in [1, 60]; got {steps!r}")
    if high is None:
        high = 0.1 * min(abs(v) for v in nominal.values()) or 0.1
    if not (isinstance(high, (int, float)) and math.isfinite(high) and high > 0):
        raise InputError(f"high must be a positive tolerance; got {high!r}")
    trail: list[tuple[float, str]] = []
    bar = progress_bar(progress, desc="largest tolerance", unit="tolerances")

    def ranged(tol: float) -> dict:
        return set_values(robot, {name: {"nominal": nominal[name], "tol": tol}
                                  for name in names}, purpose)

    def verdict(tol: float) -> str:
        data = ranged(tol)
        try:
            answer = certify_designs(data, path, samples=samples, boxes=boxes,
                                     **options).verdict
        except RobotDefinitionError:
            answer = "unbuildable"
        trail.append((tol, answer))
        if bar is not None:
            bar.update()
        return answer

    low, failed = 0.0, float(high)
    answer = verdict(failed)
    while answer == "feasible" and len(trail) < 40:
        low, failed = failed, 2 * failed
        answer = verdict(failed)
    failed_verdict = answer
    for _ in range(steps):
        middle = 0.5 * (low + failed)
        answer = verdict(middle)
        if answer == "feasible":
            low = middle
        else:
            failed, failed_verdict = middle, answer
    if bar is not None:
        bar.close()
    refuted = [t for t, v in trail if v in ("depends", "infeasible")]
    if not refuted:  # look above for a design proven infeasible: a proven upper bound
        for factor in (1.0, 1.5, 2.0, 3.0, 4.0):
            if _infeasible_design(ranged(failed * factor), path, samples, options):
                refuted = [failed * factor]
                trail.append((failed * factor, "a design proven infeasible"))
                break
    return ToleranceSearch(names, low, failed, failed_verdict,
                           min(refuted) if refuted else None, trail)


def _infeasible_design(data: dict, path, samples: int, options: dict) -> bool:
    """Whether the witness search finds a design of the box proven infeasible."""
    from moveplan.robots import load_robot

    try:
        box = load_robot(data).design_box
    except RobotDefinitionError:
        return False
    options = dict(options)
    options.setdefault("tolerance", DEFAULT_TOLERANCE)
    for values in search_order(box, samples, 0):
        try:
            robot = box.design(values)
        except RobotDefinitionError:
            continue
        cert = certify_path(robot, path, **options)
        if cert.proof and not cert.feasible:
            return True
    return False
