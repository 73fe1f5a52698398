"""moveplan: moveability, free aspects and motion planning for fully-parallel manipulators.

Following Chablat & Wenger, a path is feasible exactly when one free aspect (a connected region
free of singularity and collision, in one working mode) contains all of it.
"""

from __future__ import annotations

from moveplan.errors import MoveplanError
from moveplan.robots import FiveBar, ParallelManipulator, load_robot

__version__ = "0.1.0"

__all__ = ["FiveBar", "MoveplanError", "ParallelManipulator", "load_robot", "__version__"]
