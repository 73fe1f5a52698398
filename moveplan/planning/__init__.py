"""Motion planning with OMPL in the (X, q) space of a fully-parallel manipulator."""

from __future__ import annotations

from moveplan.planning.motion import PlanResult, plan
from moveplan.planning.problem import PlanningProblem, planner_names, seed_ompl

__all__ = ["PlanResult", "PlanningProblem", "plan", "planner_names", "seed_ompl"]
