"""The (X, q) state space: an ambient RealVectorStateSpace(2n) constrained by F(X, q) = 0.

OMPL's Python bindings cannot subclass a state space, so the space over (X, q) is an ambient
``RealVectorStateSpace(2n)`` with the loop closure as an ``ob.Constraint`` (analytic Jacobian
[A | diag B]) and one of OMPL's constrained spaces on top. Where the robot has closed-form
inverse kinematics, projection keeps X and recomputes q in the working mode being planned in,
so a projected state can never slip into another working mode. Periodic joints are unwrapped to
the representative nearest to the state being projected, so interpolation never jumps by 2 pi.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from moveplan.core.angles import nearest_turn
from moveplan.errors import PlanningError
from moveplan.robots.base import ParallelManipulator

__all__ = ["SPACES", "LoopClosure", "ConstrainedProblem", "ompl_modules"]

SPACES = ("projected", "atlas", "tangent")
_JOINT_MARGIN = 3.0  # periodic joints may wander over +-3 pi around their period


def ompl_modules():
    """Import OMPL once, quietly (its default log level is DEBUG)."""
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_ERROR)
    return ob, og, ou


@functools.cache
def _constraint_class():
    """The loop-closure constraint class, defined once (OMPL is imported on first use only)."""
    ob, _, _ = ompl_modules()

    class _LoopClosure(ob.Constraint):
        """F(X, q) = 0 as an OMPL constraint on the ambient vector x = (X, q)."""

        def __init__(self, robot: ParallelManipulator, working_mode, closed_form: bool,
                     tolerance: float) -> None:
            n = robot.dof
            super().__init__(2 * n, n, tolerance)
            self.robot = robot
            self.n = n
            self.mode = np.asarray(working_mode, dtype=int)
            self.closed_form = closed_form
            self.periodic = np.asarray(robot.joint_periodic, dtype=bool)
            self._periodic = tuple(bool(p) for p in robot.joint_periodic)
            self._mode = tuple(int(m) for m in self.mode)
            self.error: Exception | None = None

        def function(self, x, out):
            try:
                out[:] = self.robot.constraint(x[None, : self.n], x[None, self.n :])[0]
            except Exception as error:  # never let an exception cross into C++
                self.error = error.with_traceback(None)
                out[:] = np.inf

        def jacobian(self, x, out):
            try:
                A, B = self.robot.jacobians(x[None, : self.n], x[None, self.n :])
                out[:, : self.n] = A[0]
                out[:, self.n :] = np.diag(B[0])
            except Exception as error:
                self.error = error.with_traceback(None)
                out[:] = 0.0

        def project(self, x):
            if not self.closed_form:
                return super().project(x)
            try:
                n = self.n
                values = x.tolist()  # Python floats: numpy scalars make round() slow here
                q = self.robot.inverse_one(values[:n], self._mode)
                if q is None:
                    return False
                for j in range(n):  # scalar on purpose: one state per call from C++
                    # the representative nearest the state: interpolation never jumps a turn
                    x[n + j] = nearest_turn(q[j], values[n + j]) if self._periodic[j] else q[j]
                return True
            except Exception as error:
                self.error = error.with_traceback(None)
                return False

    return _LoopClosure


def LoopClosure(robot, working_mode, closed_form=True, tolerance=1e-9):
    """Build the loop-closure constraint (an ``ob.Constraint``) for one working mode."""
    return _constraint_class()(robot, working_mode, closed_form, tolerance)


class ConstrainedProblem:
    """The constrained (X, q) space of one robot in one working mode, ready for a planner.

    Attributes: ``space`` (the constrained state space), ``si`` (its SpaceInformation),
    ``constraint``, ``n``. States are only ever built here, from checked numpy vectors.
    """

    def __init__(self, robot: ParallelManipulator, working_mode, space: str = "projected",
                 closed_form: bool = True) -> None:
        if space not in SPACES:
            raise PlanningError(f"unknown state space {space!r}; allowed: {', '.join(SPACES)}")
        ob, _, _ = ompl_modules()
        self.robot = robot
        self.n = n = robot.dof
        self.kind = space
        ambient = ob.RealVectorStateSpace(2 * n)
        bounds = ob.RealVectorBounds(2 * n)
        w = robot.workspace_bounds
        qb = robot.joint_bounds
        for i in range(n):
            if robot.pose_periodic[i]:  # an angle of the platform may wind past +-pi too
                bounds.setLow(i, -_JOINT_MARGIN * np.pi)
                bounds.setHigh(i, _JOINT_MARGIN * np.pi)
            else:
                bounds.setLow(i, float(w[i, 0]))
                bounds.setHigh(i, float(w[i, 1]))
            if robot.joint_periodic[i]:
                low, high = -_JOINT_MARGIN * np.pi, _JOINT_MARGIN * np.pi
            else:
                low, high = float(qb[i, 0]), float(qb[i, 1])
            bounds.setLow(n + i, low)
            bounds.setHigh(n + i, high)
        ambient.setBounds(bounds)
        self.ambient = ambient
        self.constraint = LoopClosure(robot, working_mode, closed_form)
        if space == "projected":
            self.space = ob.ProjectedStateSpace(ambient, self.constraint)
            self.si = ob.ConstrainedSpaceInformation(self.space)
        elif space == "atlas":
            self.space = ob.AtlasStateSpace(ambient, self.constraint)
            self.si = ob.ConstrainedSpaceInformation(self.space)
        else:
            self.space = ob.TangentBundleStateSpace(ambient, self.constraint)
            self.si = ob.TangentBundleSpaceInformation(self.space)
        # geodesic step: every step is one Python projection, and edges are checked by our own
        # validator at the map's resolution, so take it large (OMPL refuses a delta of about 1
        # or more: "fraction of the extent" in setup)
        self.space.setDelta(float(min(0.04 * np.max(w[:, 1] - w[:, 0]), 0.8)))

    def state(self, vector: np.ndarray):
        """A new OMPL state holding the 2n-vector (checked length and finiteness)."""
        vector = np.asarray(vector, dtype=float)
        if vector.shape != (2 * self.n,):
            raise PlanningError(f"a state needs {2 * self.n} finite numbers; got {vector!r}")
        s = self.space.allocState()
        self.write(s, vector.tolist())
        return s

    def write(self, state, values) -> None:
        """Write the 2n numbers ``values`` (a list of floats) into an existing OMPL state of this
        space, checked first: OMPL's copy does not check the length, and a wrong one corrupts
        memory. Scalar checks on purpose: samplers call it once per state from C++."""
        if len(values) != 2 * self.n or not all(map(math.isfinite, values)):
            raise PlanningError(f"a state needs {2 * self.n} finite numbers; got {values!r}")
        state.copy(values)

    def anchor(self, state) -> None:
        """Atlas and tangent-bundle spaces need charts at the start and goal."""
        if self.kind in ("atlas", "tangent"):
            self.space.anchorChart(state)

    def to_numpy(self, states) -> np.ndarray:
        """(M, 2n) array copied out of OMPL states (never keep the states themselves)."""
        width = 2 * self.n
        return np.array([[s[i] for i in range(width)] for s in states], dtype=float)
