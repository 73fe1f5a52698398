"""Which pairs a collision check looks at, the obstacles' names, and the verdict record.

Shared by the planar checker (:mod:`moveplan.geometry.collision`), the spatial one
(:mod:`moveplan.geometry.collision3d`) and the chart functions (:mod:`moveplan.geometry.charts`),
so that the three check the same pairs under the same names; it knows no geometry.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

import numpy as np

from moveplan.robots.base import Body, ParallelManipulator

__all__ = ["CollisionReport", "obstacle_names", "plan_pairs"]


def obstacle_names(robot: ParallelManipulator) -> list[str]:
    """Names of the robot's obstacles: their own when unique, else obstacle1, obstacle2, ..."""
    names = [o.name for o in robot.obstacles]
    if len(set(names)) != len(names) or any(n == "obstacle" for n in names):
        names = [f"obstacle{i + 1}" for i in range(len(robot.obstacles))]
    return names


@dataclass(frozen=True)
class CollisionReport:
    """Collision verdicts for N configurations.

    Attributes
    ----------
    pairs:
        The P checked pairs of names (body-body, then body-obstacle).
    clearance:
        (N, P) distance between the two minus their radii; <= ``tolerance`` means they meet.
        NaN for invalid configurations (which count as colliding).
    tolerance:
        Contact tolerance, in the robot's length unit.
    """

    pairs: tuple[tuple[str, str], ...]
    clearance: np.ndarray
    tolerance: float
    valid: np.ndarray

    @property
    def colliding(self) -> np.ndarray:
        """(N, P) bool: the pair meets (or the configuration is invalid)."""
        return ~(self.clearance > self.tolerance)

    @property
    def collision_free(self) -> np.ndarray:
        """(N,) bool: a valid configuration in which no pair meets."""
        return self.valid & ~self.colliding.any(axis=1)

    @property
    def min_clearance(self) -> np.ndarray:
        """(N,) smallest clearance over all pairs (inf when there is no pair)."""
        if not self.pairs:
            return np.where(self.valid, np.inf, np.nan)
        return self.clearance.min(axis=1)

    def colliding_pairs(self, i: int) -> list[tuple[str, str]]:
        """The pairs that meet in configuration i."""
        return [pair for pair, hit in zip(self.pairs, self.colliding[i]) if hit]



def _layers_meet(a: Body, b: Body) -> bool:
    if a.layer is None or b.layer is None:
        return True
    return abs(a.layer - b.layer) <= 0.5 * (a.thickness + b.thickness)  # closed slabs


def plan_pairs(bodies: list[Body], n_obstacles: int
               ) -> tuple[list[tuple[int, int]], list[tuple[int, int]]]:
    """The checked pairs: body pairs that share no joint, whose layers overlap and that are not
    both fixed; and every moving body against every obstacle (fixed bodies are part of the
    environment, which obstacles may touch)."""
    pairs = [(i, j) for i, j in combinations(range(len(bodies)), 2)
             if not (bodies[i].joints & bodies[j].joints) and _layers_meet(bodies[i], bodies[j])
             and not (bodies[i].fixed and bodies[j].fixed)]
    obstacle_pairs = [(i, k) for i in range(len(bodies)) if not bodies[i].fixed
                      for k in range(n_obstacles)]
    return pairs, obstacle_pairs
