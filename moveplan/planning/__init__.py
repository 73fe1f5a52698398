"""Motion planning with OMPL in the (X, q) space of a fully-parallel manipulator."""

from __future__ import annotations

from moveplan.planning.plan import PlanResult, plan, planner_names, seed_ompl

__all__ = ["PlanResult", "plan", "planner_names", "seed_ompl"]
