"""Plan a motion that every design of a box of designs can follow (a robot file with ranges).

:func:`plan_designs` plans on the box's *outer* interval robot (docs/design.md, section 8):
its aspect map is built from enclosures with the parameters as intervals (a cell proven inside
is inside for every design), the planner's states are checked on the nominal kinematics with
the bodies grown to hold every design's, and the path is certified on the interval robot
before it is returned. So:

- ``solved``: the path is proven feasible for every design of the box (one chart holds it for
  every design).
- ``infeasible``, ``invalid_start``, ``invalid_goal``, ``invalid_via``: proven for every
  design: on the outer interval robot when no range changes a body (its map's cells proven
  outside are then outside for every design), else on the *inner* one (bodies shrunk to be
  held by every design's, so a collision proven there is one in every design). When only the
  outer robot rules the motion out, nothing is proven for every design: ``not_found``.
- ``timeout``, ``not_found``: no path feasible for every design was found, and none is ruled
  out for every design.

A motion some designs can make and others cannot is not a plan under tolerance: certify the
nominal design's plan with ``certify_designs`` to see which.
"""

from __future__ import annotations

from dataclasses import dataclass

from moveplan.errors import InputError
from moveplan.planning.motion import PlanResult, plan
from moveplan.robots.designs import describe_ranges, ranged_robot

__all__ = ["DesignPlan", "plan_designs"]

#: the statuses that rule a motion out (proven, when ``proof``)
RULED_OUT = ("infeasible", "invalid_start", "invalid_goal", "invalid_via")


@dataclass(frozen=True)
class DesignPlan:
    """The answer of :func:`plan_designs`.

    ``status``: one of plan's statuses, meant for every design of the box of designs
    (``solved``: the path ``result.X`` is proven feasible for every design; a motion ruled out
    is ruled out for every design); ``proof``: the status is proven; ``designs``: the box of
    designs; ``result``: the plan of the interval robot whose answer this is (``bodies``:
    ``"outer"`` or ``"inner"``); ``note``: why a status was not taken, when one was not.
    """

    status: str
    proof: bool
    designs: list[dict]
    result: PlanResult
    bodies: str
    note: str = ""

    @property
    def solved(self) -> bool:
        return self.status == "solved"

    def headline(self) -> str:
        box = describe_ranges(self.designs)
        if self.status == "solved":
            return (f"SOLVED FOR EVERY DESIGN ({box}): the path is certified on the interval "
                    "robot, so every design of the box follows it")
        if self.status in RULED_OUT:
            return (f"{self.status.upper().replace('_', ' ')} FOR EVERY DESIGN ({box}), proven "
                    f"on the {self.bodies} interval robot: {self.result.reason}")
        note = f" ({self.note})" if self.note else ""
        return (f"{self.status.upper().replace('_', ' ')} ({box}): no path feasible for every "
                f"design was found, and none is ruled out for every design{note}")

    def summary(self) -> str:
        lines = [self.headline()]
        lines += ["  " + line for line in self.result.summary().splitlines()]
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.summary()

    def to_json(self) -> dict:
        """Plan's JSON of ``result``, with ``status`` and ``proof`` for every design, and
        ``for_every_design`` (``designs``, ``bodies``, the interval robot's own ``status``,
        ``note``)."""
        out = self.result.to_json()
        out.update({"status": self.status, "proof": self.proof,
                    "for_every_design": {"designs": self.designs, "bodies": self.bodies,
                                         "interval_robot_status": self.result.status,
                                         "note": self.note or None}})
        return out


def plan_designs(robot, start, goal, via=(), **options) -> DesignPlan:
    """Plan a motion from ``start`` to ``goal`` (through ``via``) that every design of a robot
    file's box of designs follows (see the module).

    Parameters
    ----------
    robot:
        A robot with ranges (anything :func:`~moveplan.robots.load_robot` takes), whose
        ``design_box`` is the box of designs.
    start, goal, via:
        As :func:`~moveplan.planning.plan`.
    **options:
        :func:`~moveplan.planning.plan`'s other options (``planner``, ``space``, ``time``,
        ``seed``, ``attempts``, ``simplify``, ``collisions``, ``sampler``, ``progress``); an
        ``aspect_map`` is not taken (the map of every design is built here).

    Raises
    ------
    InputError
        The robot gives no ranges, a range the proofs do not enclose yet, or an
        ``aspect_map`` is given.

    Examples
    --------
    >>> from moveplan.planning.tolerance import plan_designs
    >>> robot = {"type": "fivebar", "L0": 8, "L1": {"nominal": 7, "tol": 0.05}, "L2": 7,
    ...          "L3": 5, "L4": 5}
    >>> plan_designs(robot, (4, 6), (10, 4), seed=1).status
    'solved'
    """
    if "aspect_map" in options:
        raise InputError("plan_designs builds the map of every design itself: an aspect map "
                         "names aspects of one design (leave aspect_map out)")
    _, box = ranged_robot(robot, "plan it with plan")
    outer = plan(box.interval_robot("outer"), start, goal, via, **options)
    designs = box.to_json()
    if outer.status not in RULED_OUT:
        return DesignPlan(outer.status, outer.proof, designs, outer, "outer")
    if not (options.get("collisions", True) and box.changes_bodies):
        return DesignPlan(outer.status, outer.proof, designs, outer, "outer")
    inner = plan(box.interval_robot("inner"), start, goal, via, **options)
    if inner.status in RULED_OUT and inner.proof:
        return DesignPlan(inner.status, True, designs, inner, "inner")
    return DesignPlan("not_found", False, designs, outer, "outer",
                      note=f"{outer.status} with the bodies grown to hold every design's, not "
                           f"with those every design's hold ({inner.status})")
