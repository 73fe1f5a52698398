"""A yes/no question about a robot, answered for every design of a box of designs.

``certify_designs`` (does every design follow this path?) and ``verify_designs`` (does one
chart hold this box of poses for every design?) ask different questions the same way, and
this module is that way, knowing neither question. A :class:`DesignQuestion` says how to
answer it on an interval robot (``every``: proven yes, proven no, or open, for every design of
a sub-box) and on one point design (``point``: the ordinary answer, proven or not);
:func:`answer_for_every_design` then answers:

- ``yes`` / ``no`` for every design: proven on the box's interval robots at once, or on every
  sub-box of a breadth-first bisection (each sub-box along its widest parameter, relative to
  the whole box, up to ``boxes`` sub-boxes);
- ``depends``: a point design proven on each side (the witnesses), found by a search (the
  nominal design, the box's centre, its corners up to 64, ``samples`` random designs, then the
  centres of sub-boxes decided either way), each proven by its own ordinary answer;
- ``undecided``: neither.

A design the search draws that cannot be built is listed with its reason, not answered.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from moveplan.core.fmt import number
from moveplan.errors import RobotDefinitionError
from moveplan.robots.designs import DesignBox

__all__ = ["DesignAnswer", "DesignQuestion", "DesignWitness", "answer_for_every_design",
           "design_words", "search_order", "split_words", "undecided_words"]


def design_words(design: dict) -> str:
    """One design ({name: value}) in words: ``L1 = 6.95, L3 = 4.95``."""
    return ", ".join(f"{k} = {number(v)}" for k, v in design.items())


def split_words(design_boxes: list[dict]) -> str:
    """What a headline adds when the box of designs was split (empty when it was not)."""
    return (f" on each of {len(design_boxes)} sub-boxes of designs" if design_boxes else "")


def undecided_words(box: str, design_boxes: list[dict], tried: int, found: str) -> str:
    """The headline of an answer neither proven nor refuted for every design, nor shown to
    depend on the design: what stays open and what the witness search found."""
    opened = sum(leaf["verdict"] == "open" for leaf in design_boxes)
    split = (f", {opened} of {len(design_boxes)} sub-boxes of designs still open"
             if design_boxes else "")
    return (f"UNDECIDED ({box}): not proven for every design{split}, and {tried} designs "
            f"searched found {'only: ' + found if found else 'no proven witness'}")

#: most corners the witness search tries (the box's corners when 2^k is at most this)
MAX_CORNERS = 64


class DesignQuestion(Protocol):
    """What :func:`answer_for_every_design` asks."""

    def every(self, box: DesignBox) -> tuple[str, Any]:
        """``("yes" | "no" | "open", evidence)`` for every design of ``box`` (its interval
        robots)."""

    def point(self, robot) -> tuple[bool | None, Any]:
        """The ordinary answer for one point design: ``(True | False, answer)`` when proven,
        ``(None, answer)`` when not."""


@dataclass
class DesignWitness:
    """One point design of the box, answered as an ordinary robot: ``design`` maps each ranged
    parameter to its value, ``holds`` is the proven answer, ``answer`` the ordinary answer
    that proves it."""

    design: dict[str, float]
    holds: bool
    answer: Any


@dataclass
class DesignAnswer:
    """What :func:`answer_for_every_design` found.

    ``verdict``: ``yes`` or ``no`` (proven for every design), ``depends`` (a proven witness on
    each side, yes first) or ``undecided``; ``evidence``: what ``question.every`` gave for the
    whole box; ``witnesses``; ``tried`` (point designs answered by the search);
    ``unbuildable`` (``{design, reason}``); ``leaves`` (when the box was split: each sub-box's
    ``designs`` and ``verdict``, yes, no or open, and a decided one's ``evidence``; empty when
    it was not).
    """

    verdict: str
    evidence: Any
    witnesses: list[DesignWitness] = field(default_factory=list)
    tried: int = 0
    unbuildable: list[dict] = field(default_factory=list)
    leaves: list[dict] = field(default_factory=list)


def search_order(box: DesignBox, samples: int, seed: int):
    """The designs the witness search tries, in order: nominal, centre, corners (when at most
    :data:`MAX_CORNERS`), then ``samples`` random designs."""
    yield box.nominal
    yield 0.5 * box.lower + 0.5 * box.upper
    if (1 << len(box)) <= MAX_CORNERS:
        yield from box.corners()
    yield from box.sample(samples, np.random.default_rng(seed))


def answer_for_every_design(box: DesignBox, question: DesignQuestion, *, samples: int,
                            seed: int, boxes: int) -> DesignAnswer:
    """Answer ``question`` for every design of ``box`` (see the module)."""
    state, evidence = question.every(box)
    if state != "open":
        return DesignAnswer(state, evidence)
    witnesses, tried, unbuildable = _witnesses(box, question, samples, seed)
    if len(witnesses) == 2:
        return DesignAnswer("depends", evidence, witnesses, tried, unbuildable)
    leaves = _split(box, question, boxes)
    states = {leaf["verdict"] for leaf in leaves}
    if len(leaves) > 1 and states in ({"yes"}, {"no"}):
        (state,) = states
        return DesignAnswer(state, evidence, [], tried, unbuildable, leaves)
    sides = {w.holds for w in witnesses}
    for leaf in leaves:  # a sub-box decided for every design: its centre is a witness
        if leaf["verdict"] not in ("yes", "no"):
            continue
        holds = leaf["verdict"] == "yes"
        if holds in sides:
            continue
        design = dict(zip(box.names, (d["nominal"] for d in leaf["designs"])))
        try:
            robot = box.design(design)
        except RobotDefinitionError as error:
            unbuildable.append({"design": design, "reason": str(error)})
            continue
        proven, answer = question.point(robot)
        if proven is holds:
            witnesses.append(DesignWitness(design, holds, answer))
            sides.add(holds)
    witnesses.sort(key=lambda w: not w.holds)
    verdict = "depends" if len(sides) == 2 else "undecided"
    return DesignAnswer(verdict, evidence, witnesses, tried, unbuildable,
                        leaves if len(leaves) > 1 else [])


def _witnesses(box: DesignBox, question: DesignQuestion, samples: int, seed: int):
    """One point design proven each way, as far as the search finds them."""
    found: dict[bool, DesignWitness] = {}
    tried, unbuildable, seen = 0, [], set()
    for values in search_order(box, samples, seed):
        key = tuple(float(v) for v in values)
        if key in seen:
            continue
        seen.add(key)
        design = dict(zip(box.names, key))
        try:
            robot = box.design(values)
        except RobotDefinitionError as error:
            unbuildable.append({"design": design, "reason": str(error)})
            continue
        proven, answer = question.point(robot)
        tried += 1
        if proven is not None and proven not in found:
            found[proven] = DesignWitness(design, proven, answer)
        if len(found) == 2:
            break
    return [found[k] for k in (True, False) if k in found], tried, unbuildable


def _split(box: DesignBox, question: DesignQuestion, budget: int) -> list[dict]:
    """Bisect the design box, breadth first, each sub-box along its widest parameter
    (relative to the whole box), deciding each for every one of its designs, until every
    leaf is decided, both answers are found, or ``budget`` sub-boxes were decided: the
    leaves, each ``{"designs": its ranges, "verdict": yes | no | open}`` and, when decided,
    the question's ``evidence`` for it."""
    width = np.where(box.upper > box.lower, box.upper - box.lower, 1.0)
    pending = [(box.lower, box.upper)]
    leaves: list[dict] = []
    used = 0
    axes = np.arange(len(box))
    while pending and used + 2 <= budget:
        lower, upper = pending.pop(0)
        k = int(np.argmax((upper - lower) / width))
        if not upper[k] > lower[k]:
            leaves.append({"designs": box.restricted(lower, upper).to_json(),
                           "verdict": "open"})
            continue
        middle = min(max(0.5 * lower[k] + 0.5 * upper[k], lower[k]), upper[k])
        for lo, hi in ((lower, np.where(axes == k, middle, upper)),
                       (np.where(axes == k, middle, lower), upper)):
            sub = box.restricted(lo, hi)
            state, evidence = question.every(sub)
            used += 1
            if state == "open":
                pending.append((lo, hi))
            else:
                leaves.append({"designs": sub.to_json(), "verdict": state,
                               "evidence": evidence})
        if {"yes", "no"} <= {leaf["verdict"] for leaf in leaves}:
            break
    leaves.extend({"designs": box.restricted(lo, hi).to_json(), "verdict": "open"}
                  for lo, hi in pending)
    return leaves or [{"designs": box.to_json(), "verdict": "open"}]
