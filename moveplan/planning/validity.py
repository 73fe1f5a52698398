"""State and motion validity for planning inside one free aspect.

A state (X, q) is valid when X lies in the target free aspect: q_s(X) exists in the aspect's
working mode, det A has the aspect's sign, the configuration is collision-free and the aspect
map puts X in the target component. Poses deep inside a leaf of the map that lies wholly in the
aspect are accepted from the map; poses in leaves that straddle its boundary are evaluated
exactly. Every returned path is certified independently afterwards, so the map is a
accelerator, never the last word.
"""

from __future__ import annotations

import numpy as np

from moveplan.planning.cells import ACCEPT, EXACT, REJECT, aspect_cells

__all__ = ["AspectValidity", "ExactValidity"]


class ExactValidity:
    """Validity in one chart (working mode, det sign), evaluated from scratch per pose with the
    chart's watched functions (:class:`~moveplan.geometry.charts.ChartFunctions`, floating
    point)."""

    def __init__(self, robot, working_mode, det_sign: int, collisions: bool = True,
                 functions=None) -> None:
        from moveplan.geometry.charts import ChartFunctions

        self.robot = robot
        self.mode = np.asarray(working_mode, dtype=int)
        self.det_sign = int(det_sign)
        self.collisions = collisions
        self.functions = ChartFunctions(robot, collisions=collisions) if functions is None \
            else functions
        self._mode_index = self.functions.modes.index(tuple(int(m) for m in self.mode))
        self._watched = self.functions.chart_functions(self.det_sign, collisions)
        #: largest step, per pose coordinate, between the poses checked along a segment
        self.step = np.full(robot.dof, 1e-3 * robot.length_scale)
        self.calls = 0

    def valid(self, X: np.ndarray) -> np.ndarray:
        """(N,) bool for poses X (N, n)."""
        X = np.asarray(X, dtype=float)
        self.calls += len(X)
        values = self.functions.point_values(X, self._mode_index, self.collisions)
        return np.all(values[self._watched] > 0, axis=0)

    def valid_pose(self, x) -> bool:
        """Whether one pose, n Python floats, is valid (OMPL's per-state check)."""
        return bool(self.valid(np.array([x], dtype=float))[0])

    def segment(self, a: np.ndarray, b: np.ndarray) -> bool:
        """Whether the straight segment from pose a to pose b is valid, checked as one batch
        of poses no more than ``step`` apart in any coordinate (the constrained motion keeps X
        on this segment)."""
        count = max(int(np.ceil(np.max(np.abs(b - a) / self.step))) + 1, 2)
        w = np.linspace(0.0, 1.0, count)[:, None]
        return bool(self.valid(a + w * (b - a)).all())

    def valid_configuration(self, X: np.ndarray, q: np.ndarray) -> np.ndarray:
        """(N,) bool for full configurations: the joint vector must be in the chart's working
        mode too (it is q_s(X) up to 2 pi on periodic joints)."""
        ok = self.valid(X)
        _, B = self.robot.jacobians(X, q)
        return ok & np.all(np.sign(B) == self.mode, axis=1)


class AspectValidity(ExactValidity):
    """Validity in one free aspect of an :class:`~moveplan.aspects.AspectMap`.

    What does not change between plans (the chart functions, the aspect's leaf masks) is built
    once per map and aspect; each instance has its own counters and ``exact_everywhere``.
    """

    def __init__(self, aspect_map, aspect) -> None:
        chart = aspect_map.charts[aspect.chart]
        robot = aspect_map.robot
        # a plain aspect (collisions ignored) lives in the plain channels of the map
        functions = aspect_map.data.chart_functions(collisions=aspect.free)
        super().__init__(robot, chart.working_mode, chart.det_sign, collisions=aspect.free,
                         functions=functions)
        self.map = aspect_map
        self.aspect = aspect
        tree = aspect_map.w_tree
        # half a finest cell along every axis: no leaf of the map is stepped over
        self.step = (tree.box[:, 1] - tree.box[:, 0]) / 2 ** (tree.max_depth + 1)
        # the whole outer component of the aspect: its cells proven inside are accepted from
        # the map, its undecided cells are evaluated pose by pose
        self.cells = aspect_cells(aspect_map, aspect)
        self.exact_calls = 0
        #: evaluate poses in "inside" leaves exactly too (set once a path built on the map's
        #: word failed certification: a leaf judged from samples can hide a small collision)
        self.exact_everywhere = False

    def valid(self, X: np.ndarray) -> np.ndarray:
        X = np.asarray(X, dtype=float)
        codes = self.cells.codes(X)
        ok = codes == ACCEPT
        doubtful = (codes == EXACT) | (ok & self.exact_everywhere)
        check = np.flatnonzero(doubtful)
        if len(check):
            self.exact_calls += len(check)
            ok[check] = super().valid(X[check])
            self.calls -= len(check)  # counted once, below
        self.calls += len(X)
        return ok

    def valid_pose(self, x) -> bool:
        code = self.cells.code(x)
        self.calls += 1
        if code == REJECT:
            return False
        if code == ACCEPT and not self.exact_everywhere:
            return True
        self.exact_calls += 1
        self.calls -= 1  # counted by the exact evaluation
        return bool(ExactValidity.valid(self, np.array([x], dtype=float))[0])
