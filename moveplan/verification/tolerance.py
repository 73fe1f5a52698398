"""Verify a box of poses for every design of a box of designs (a robot file with ranges).

:func:`verify_designs` answers whether one chart holds every pose of ``box`` for every design
(docs/design.md, section 8):

- ``proven`` (for every design): :func:`~moveplan.verification.verify` on the box's *outer*
  interval robot (kinematic parameters as intervals, bodies and obstacles grown to hold every
  design's) proves the box in one chart: every sub-box's enclosure, with the parameters as
  intervals, is proven inside it, for every design.
- ``violated`` (for every design): on the *inner* interval robot (bodies shrunk to be held by
  every design's; the outer one when no range changes a body) *every* chart of the robot has a
  counterexample proven for every design (a watched function's enclosure proven <= 0 at a pose,
  with the parameters as intervals, or two poses whose det A signs are proven opposite).
- ``depends``: a point design proven each way, each verified as an ordinary robot (every chart
  tried: proven in one, or refuted in every one), found by the search of
  :mod:`moveplan.robots.design_search`.
- ``undecided``: neither.

:func:`largest_box_designs` grows the largest box about a pose that the outer interval robot
proves: a proven lower bound, for every design, on the largest such uniform box.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from moveplan.core.fmt import number, vector
from moveplan.errors import InputError
from moveplan.robots.base import ParallelManipulator, chart_label
from moveplan.robots.design_search import (
    answer_for_every_design,
    design_words,
    split_words,
    undecided_words,
)
from moveplan.robots.designs import describe_ranges, ranged_robot
from moveplan.verification.box import DEFAULT_MAX_BOXES, Verification, largest_box, verify

__all__ = ["DesignVerification", "VERDICTS", "largest_box_designs", "verify_designs"]

#: the verdicts of :func:`verify_designs`
VERDICTS = ("proven", "violated", "depends", "undecided")
_VERDICT = {"yes": "proven", "no": "violated", "depends": "depends", "undecided": "undecided"}
_LEAF = {"yes": "proven", "no": "violated", "open": "open"}


@dataclass
class DesignWitnessBox:
    """One point design of the box of designs, verified as an ordinary robot: ``design`` maps
    each ranged parameter to its value; ``verification`` (every chart tried) proves it."""

    design: dict[str, float]
    verification: Verification

    @property
    def proven(self) -> bool:
        return self.verification.status == "proven"

    def to_json(self) -> dict:
        return {"design": self.design, "status": self.verification.status,
                "headline": self.verification.headline(),
                "verification": self.verification.to_json()}


@dataclass
class DesignVerification:
    """The answer of :func:`verify_designs`.

    Attributes
    ----------
    status:
        ``proven`` or ``violated`` for every design of the box of designs, ``depends`` (a
        proven witness design each way, found by a search) or ``undecided``.
    designs:
        The box of designs (:meth:`moveplan.robots.designs.DesignBox.to_json`).
    every_design:
        :func:`verify` on the outer interval robot: proven there is proven for every design.
    every_design_inner:
        :func:`verify` on the inner interval robot with every chart tried: violated there is
        violated for every design (None when the whole box was proven at once).
    witnesses, tried, unbuildable:
        The witness search (see :class:`~moveplan.robots.design_search.DesignAnswer`).
    design_boxes:
        When the box of designs was split: each sub-box's ``designs``, its ``verdict``
        (proven, violated or open for every design of it) and, when proven, the ``chart``
        that holds every pose for every design of it.
    """

    status: str
    box: np.ndarray
    names: tuple[str, ...]
    designs: list[dict]
    every_design: Verification
    every_design_inner: Verification | None
    witnesses: list[DesignWitnessBox] = field(default_factory=list)
    tried: int = 0
    unbuildable: list[dict] = field(default_factory=list)
    design_boxes: list[dict] = field(default_factory=list)
    time_s: float = 0.0

    @property
    def proof(self) -> bool:
        return self.status != "undecided"

    @property
    def proven(self) -> bool:
        """Proven for every design of the box of designs."""
        return self.status == "proven"

    def headline(self) -> str:
        designs = describe_ranges(self.designs)
        split = split_words(self.design_boxes)
        if self.status == "proven":
            every = self.every_design
            where = (f"chart {chart_label(*every.chart)}" if every.status == "proven"
                     else "one chart")
            return (f"PROVEN FOR EVERY DESIGN ({designs}): every pose of the box lies in "
                    f"{where}{split}")
        if self.status == "violated":
            inner = self.every_design_inner
            c = None if inner is None else inner.counterexample
            at = "" if c is None else f", e.g. {c.reason.replace('_', ' ')} at X={vector(c.X)}"
            return (f"VIOLATED FOR EVERY DESIGN ({designs}), proven{split}: every chart has a "
                    f"counterexample proven for every design{at}")
        found = "; ".join(f"{w.verification.status} at {design_words(w.design)}"
                          for w in self.witnesses)
        if self.status == "depends":
            return (f"DEPENDS ON THE DESIGN ({designs}): witnesses found by search, each "
                    f"proven by its own verification as a point design: {found}")
        return undecided_words(designs, self.design_boxes, self.tried, found)

    def summary(self) -> str:
        lines = [self.headline()]
        lines.append("  box: " + ", ".join(f"{n} in [{number(lo)}, {number(hi)}]"
                                           for n, (lo, hi) in zip(self.names, self.box)))
        lines.append("  every design (bodies grown to hold every design's): "
                     + self.every_design.headline())
        if self.every_design_inner is not None:
            lines.append("  every design (bodies shrunk to be held by every design's; every "
                         "chart tried): " + self.every_design_inner.headline())
        for w in self.witnesses:
            lines.append(f"  witness {design_words(w.design)}: {w.verification.headline()}")
        if self.unbuildable:
            lines.append(f"  {len(self.unbuildable)} searched design(s) cannot be built, e.g. "
                         f"{design_words(self.unbuildable[0]['design'])}: "
                         f"{self.unbuildable[0]['reason']}")
        lines.append(f"  {number(self.time_s)} s")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.summary()

    def to_json(self) -> dict:
        return {"status": self.status, "proof": self.proof, "for_every_design": True,
                "box": {n: list(map(float, b)) for n, b in zip(self.names, self.box)},
                "chart": self.every_design.to_json()["chart"] if self.proven else None,
                "designs": self.designs,
                "witnesses": [w.to_json() for w in self.witnesses],
                "design_boxes": self.design_boxes,
                "every_design": self.every_design.to_json(),
                "every_design_inner": None if self.every_design_inner is None
                else self.every_design_inner.to_json(),
                "witness_search": {"tried": self.tried, "unbuildable": self.unbuildable,
                                   "found": "the witnesses were found by a search (nominal, "
                                            "centre, corners, random designs); each one's "
                                            "status is proven by its own verification"},
                "time_s": self.time_s}


class _BoxQuestion:
    """Does one chart hold every pose of the box? (a
    :class:`~moveplan.robots.design_search.DesignQuestion`)"""

    def __init__(self, box: np.ndarray, collisions: bool, max_boxes: int) -> None:
        self.box, self.collisions, self.max_boxes = box, collisions, max_boxes

    def _every_chart(self, robot: ParallelManipulator, dbox=None) -> Verification:
        modes = robot.working_modes()
        charts = [(mode, sign) for mode in modes for sign in (1, -1)]
        return verify(robot, self.box, collisions=self.collisions, max_boxes=self.max_boxes,
                      charts=charts)

    def every(self, dbox) -> tuple[str, tuple[Verification, Verification | None]]:
        outer = verify(dbox.interval_robot("outer"), self.box, collisions=self.collisions,
                       max_boxes=self.max_boxes)
        if outer.status == "proven":
            return "yes", (outer, None)
        changes_bodies = self.collisions and dbox.changes_bodies
        inner_robot = dbox.interval_robot("inner" if changes_bodies else "outer")
        inner = self._every_chart(inner_robot)
        if inner.status == "violated":
            return "no", (outer, inner)
        return "open", (outer, inner)

    def point(self, robot) -> tuple[bool | None, Verification]:
        found = self._every_chart(robot)
        if found.status == "undecided":
            return None, found
        return found.status == "proven", found


def verify_designs(robot, box, *, samples: int = 16, seed: int = 0, boxes: int = 8,
                   collisions: bool = True, max_boxes: int = DEFAULT_MAX_BOXES // 10
                   ) -> DesignVerification:
    """Prove that one chart holds every pose of ``box`` for every design of a robot file's
    box of designs, or that none does for any design, or find a design each way (see the
    module).

    Parameters
    ----------
    robot:
        A robot with ranges (anything :func:`~moveplan.robots.load_robot` takes), whose
        ``design_box`` is the box of designs.
    box:
        The box of poses, as :func:`~moveplan.verification.verify` takes it.
    samples, seed:
        Random designs the witness search tries after the nominal design, the centre and the
        corners, and their seed.
    boxes:
        Most sub-boxes of designs decided when the whole box of designs is neither proven
        nor split by the witness search.
    collisions, max_boxes:
        As :func:`~moveplan.verification.verify`; ``max_boxes`` (default 10,000) per chart
        and per question (the interval robots, each witness, each sub-box of designs): a box
        of poses whose answer depends on the design is never proven on the interval robots,
        so this bounds what those searches spend.

    Raises
    ------
    InputError
        The robot has no ranges, a range the proofs do not enclose yet, or a bad argument.

    Examples
    --------
    >>> from moveplan.verification import verify_designs
    >>> robot = {"type": "fivebar", "L0": 8, "L1": {"nominal": 7, "tol": 0.05}, "L2": 7,
    ...          "L3": 5, "L4": 5}
    >>> verify_designs(robot, [[4.0, 5.0], [5.5, 6.5]]).status
    'proven'
    """
    from moveplan.core.checks import check_flag, check_whole
    from moveplan.verification.box import check_box

    started = time.perf_counter()
    nominal, dbox = ranged_robot(robot, "verify it with verify")
    pose_box = check_box(nominal, box)
    samples = check_whole(samples, "samples", 0, 10_000)
    boxes = check_whole(boxes, "boxes", 1, 4096)
    max_boxes = check_whole(max_boxes, "max_boxes", 1, 10**9)
    question = _BoxQuestion(pose_box, check_flag(collisions, "collisions"), max_boxes)
    found = answer_for_every_design(dbox, question, samples=samples, seed=seed, boxes=boxes)
    outer, inner = found.evidence
    return DesignVerification(
        _VERDICT[found.verdict], pose_box, tuple(nominal.pose_names), dbox.to_json(), outer,
        inner, [DesignWitnessBox(w.design, w.answer) for w in found.witnesses], found.tried,
        found.unbuildable,
        [{"designs": leaf["designs"], "verdict": _LEAF[leaf["verdict"]],
          "chart": leaf["evidence"][0].to_json()["chart"] if leaf["verdict"] == "yes" else None}
         for leaf in found.leaves],
        time.perf_counter() - started)


def largest_box_designs(robot, X, **options) -> Verification:
    """The largest box X +- scale * unit proven for every design of a robot file's box of
    designs (:func:`~moveplan.verification.largest_box` on the outer interval robot).

    The scale is a proven lower bound, for every design, on the largest such uniform box. A
    refutation on the outer interval robot is not one for every design (its bodies are grown),
    so the answer's ``around`` gives no ``scale_refuted``: ``scale_upper`` is the smallest
    scale tried and not proven. ``around["designs"]`` is the box of designs.
    ``options``: those of :func:`~moveplan.verification.largest_box`.
    """
    _, dbox = ranged_robot(robot, "verify it with verify")
    try:
        result = largest_box(dbox.interval_robot("outer"), X, **options)
    except InputError as error:
        if "lies in no chart" not in str(error):
            raise
        # refuted with the grown bodies only: not a proof for every design
        raise InputError(f"X = {vector(np.asarray(X, dtype=float).ravel())} is not proven in "
                         "one chart for every design (with the bodies grown to hold every "
                         "design's, it lies in no chart): no box to grow around it for every "
                         "design") from None
    if result.status == "violated":  # refuted with the grown bodies: no proof for every design
        import dataclasses

        result = dataclasses.replace(result, status="undecided", counterexample=None)
    around = result.around
    if around["scale_refuted"] is not None:
        around["scale_upper"] = around["scale_refuted"]
        around["scale_refuted"] = None
    around["designs"] = dbox.to_json()
    return result
