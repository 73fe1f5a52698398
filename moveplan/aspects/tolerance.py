"""Aspect maps under tolerance: what every design of a box of designs has in its workspace.

:func:`design_aspects` builds the map of a robot file with ranges on its *outer* interval robot
(docs/design.md, section 8: kinematic parameters as intervals, bodies grown to hold every
design's) and, when a range changes a body, on its *inner* one (bodies shrunk to be held by
every design's):

- a cell proven inside W (or W_F) on the outer robot is inside it for every design: the
  *robust region*;
- a cell proven outside W on the outer robot, or outside W_F on the inner one, is outside it
  for every design;
- every other cell is the *band*: in it, W or W_F depends on the design, or is undecided at the
  map's depth.

So each design's measure of W and of W_F lies between the robust region's measure and that
plus the band's: proven bounds that hold for every design. Aspect counts are not: a design's
aspects may join through the band or lie in it, so the map gives the number of connected sets of
cells proven free for every design (robust sets), never a count of every design's aspects.
The joint space is not covered (its trees are corner-sampled, nothing there would be proven).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from moveplan.errors import InputError
from moveplan.robots.designs import describe_ranges, ranged_robot

__all__ = ["DesignMap", "design_aspects"]


@dataclass(frozen=True)
class DesignMap:
    """The answer of :func:`design_aspects`.

    ``designs``: the box of designs (JSON); ``outer``: the map of the outer interval robot;
    ``inner``: that of the inner one, or None when no range changes a body (the outer map then
    proves the outside too).
    """

    designs: list[dict]
    outer: object
    inner: object | None = None

    def _proves_outside(self):
        return self.outer if self.inner is None else self.inner

    def measures(self) -> dict[str, tuple[float, float]]:
        """``{"W": (lo, hi), "W_F": (lo, hi)}``: every design's measure of its workspace and of
        its collision-free workspace lies in [lo, hi] (proven)."""
        outside = self._proves_outside()
        return {"W": (self.outer.workspace_measure[1], self.outer.workspace_measure[2]),
                "W_F": (self.outer.free_workspace_measure[1],
                        outside.free_workspace_measure[2])}

    def robust_sets(self) -> int:
        """Connected sets of cells proven free for every design, in all charts (the outer
        map's aspects): not a count of any design's aspects."""
        return len(self.outer.aspects)

    def summary(self) -> str:
        m = self.measures()
        total = float(np.prod(np.diff(self.outer.w_tree.box, axis=1)))
        lines = [f"ASPECT MAP FOR EVERY DESIGN ({describe_ranges(self.designs)}), depth "
                 f"{self.outer.settings.get('depth')}"]
        for name, label in (("W", "workspace W"), ("W_F", "free workspace W_F")):
            lo, hi = m[name]
            lines.append(f"  {label}: every design's measure lies in [{lo:.6g}, {hi:.6g}] "
                         f"(proven; the robust region {lo:.6g}, the band {hi - lo:.6g}, of a "
                         f"box of {total:.6g})")
        lines.append(f"  robust sets: {self.robust_sets()} connected sets of cells proven free "
                     "for every design (not a count of any design's aspects: they may join "
                     "through the band or lie in it)")
        lines.append("  bodies: grown to hold every design's for the robust region"
                     + ("" if self.inner is None else
                        "; shrunk to be held by every design's for what lies outside"))
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.summary()

    def to_json(self) -> dict:
        m = self.measures()
        return {"for_every_design": True, "designs": self.designs,
                "depth": self.outer.settings.get("depth"),
                "W": {"low": m["W"][0], "high": m["W"][1], "proof": True},
                "W_F": {"low": m["W_F"][0], "high": m["W_F"][1], "proof": True},
                "robust_sets": self.robust_sets(),
                "inner_bodies_map": self.inner is not None,
                "proof": "every design's measure of W and W_F lies in [low, high]; "
                         "robust_sets counts connected sets of cells proven free for every "
                         "design, not any design's aspects"}


def design_aspects(robot, *, depth: int | None = None, min_depth: int | None = None,
                   progress: bool = False) -> DesignMap:
    """The aspect map of every design of a robot file's box of designs (see the module).

    Parameters
    ----------
    robot:
        A robot with ranges (anything :func:`~moveplan.robots.load_robot` takes).
    depth, min_depth:
        As :func:`~moveplan.aspects.free_aspects`.
    progress:
        Progress bars on stderr.

    Raises
    ------
    InputError
        The robot gives no ranges, or ranges the proofs do not enclose yet.
    """
    from moveplan.aspects.compute import free_aspects

    _, box = ranged_robot(robot, "map it with free_aspects")
    options = {"depth": depth, "min_depth": min_depth, "joint_space": False,
               "progress": progress}
    outer = free_aspects(box.interval_robot("outer"), **options)
    inner = None
    # W_F's outside for every design needs the shrunk bodies whenever a range changes a body
    # (the outer map's collisions are with the grown ones)
    if box.changes_bodies:
        inner = free_aspects(box.interval_robot("inner"), **options)
    return DesignMap(box.to_json(), outer, inner)


def design_figure(answer: DesignMap):
    """For a 2-DOF robot: the robust region (cells proven in W_F for every design), the band
    and what is outside W_F for every design, over the workspace box."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Patch, Rectangle

    from moveplan.regions import INSIDE, OUTSIDE

    outer = answer.outer
    if outer.robot.dof != 2:
        raise InputError("the figure of a map under tolerance is drawn for 2-DOF robots")
    tree = outer.w_tree
    cls = tree.leaf_class(outer.layout.free_workspace)
    colours = ("#2ca02c", "#ff9f40")
    boxes = tree.leaf_boxes()
    figure, ax = plt.subplots(figsize=(6.0, 6.6))

    def draw(rows, tree_boxes, faces, order):
        patches = [Rectangle((b[0, 0], b[1, 0]), b[0, 1] - b[0, 0], b[1, 1] - b[1, 0])
                   for b in tree_boxes[rows]]
        ax.add_collection(PatchCollection(patches, facecolors=faces, edgecolors="none",
                                          zorder=order))

    if answer.inner is None:  # the outer map proves the outside too: leave it blank
        shown = cls != OUTSIDE
        draw(shown, boxes, [colours[0] if c == INSIDE else colours[1] for c in cls[shown]], 1)
    else:  # the band is everything not robust, less what the inner map proves outside
        draw(np.ones(tree.n_leaves, dtype=bool), boxes,
             [colours[0] if c == INSIDE else colours[1] for c in cls], 1)
        inner = answer.inner
        out = inner.w_tree.leaf_class(inner.layout.free_workspace) == OUTSIDE
        draw(out, inner.w_tree.leaf_boxes(), "white", 2)
    ax.set_xlim(*tree.box[0])
    ax.set_ylim(*tree.box[1])
    ax.set_aspect("equal")
    names = outer.robot.pose_names
    ax.set_xlabel(names[0])
    ax.set_ylabel(names[1])
    lo, hi = answer.measures()["W_F"]
    designs = answer.designs
    ax.set_title("Free workspace W_F for every design of\n"
                 + "\n".join(describe_ranges(designs[k:k + 2])
                              for k in range(0, len(designs), 2))
                 + f"\nevery design's measure in [{lo:.4g}, {hi:.4g}] (proven)", fontsize=9)
    ax.legend(handles=[Patch(color=colours[0], label="free for every design (robust region)"),
                       Patch(color=colours[1], label="band: depends on the design, or "
                                                     "undecided at this depth")],
              loc="lower center", bbox_to_anchor=(0.5, -0.28), ncol=1, fontsize=8,
              frameon=False)
    figure.tight_layout()
    return figure
