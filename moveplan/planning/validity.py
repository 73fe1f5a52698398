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

from moveplan.regions import INSIDE, UNDECIDED

__all__ = ["AspectValidity", "ExactValidity"]


class ExactValidity:
    """Validity in one chart (working mode, det sign), evaluated from scratch per pose with the
    chart's watched functions (:class:`~moveplan.charts.ChartFunctions`, floating point)."""

    def __init__(self, robot, working_mode, det_sign: int, collisions: bool = True) -> None:
        from moveplan.charts import ChartFunctions

        self.robot = robot
        self.mode = np.asarray(working_mode, dtype=int)
        self.det_sign = int(det_sign)
        self.collisions = collisions
        self.functions = ChartFunctions(robot, collisions=collisions)
        self._mode_index = self.functions.modes.index(tuple(int(m) for m in self.mode))
        self._watched = self.functions.chart_functions(self.det_sign, collisions)
        #: spacing of the poses checked along a straight segment
        self.step = 1e-3 * robot.length_scale
        self.calls = 0

    def valid(self, X: np.ndarray) -> np.ndarray:
        """(N,) bool for poses X (N, n)."""
        X = np.asarray(X, dtype=float)
        self.calls += len(X)
        values = self.functions.point_values(X, self._mode_index, self.collisions)
        return np.all(values[self._watched] > 0, axis=0)

    def segment(self, a: np.ndarray, b: np.ndarray) -> bool:
        """Whether the straight segment from pose a to pose b is valid, checked as one batch
        of poses ``step`` apart (the constrained motion keeps X on this segment)."""
        count = max(int(np.ceil(np.linalg.norm(b - a) / self.step)) + 1, 2)
        w = np.linspace(0.0, 1.0, count)[:, None]
        return bool(self.valid(a + w * (b - a)).all())

    def valid_configuration(self, X: np.ndarray, q: np.ndarray) -> np.ndarray:
        """(N,) bool for full configurations: the joint vector must be in the chart's working
        mode too (it is q_s(X) up to 2 pi on periodic joints)."""
        ok = self.valid(X)
        _, B = self.robot.jacobians(X, q)
        return ok & np.all(np.sign(B) == self.mode, axis=1)


class AspectValidity(ExactValidity):
    """Validity in one free aspect of an :class:`~moveplan.aspects.AspectMap`."""

    def __init__(self, aspect_map, aspect) -> None:
        chart = aspect_map.charts[aspect.chart]
        # a plain aspect (collisions ignored) lives in the plain channels of the map
        super().__init__(aspect_map.robot, chart.working_mode, chart.det_sign,
                         collisions=aspect.free)
        channel = aspect_map.chart_channel(aspect)
        self.map = aspect_map
        self.aspect = aspect
        tree = aspect_map.w_tree
        components = aspect_map.components(channel)
        cls = tree.leaf_class(channel)
        self._tree = tree
        # half a finest cell: no leaf of the map is stepped over
        self.step = float(np.min(tree.box[:, 1] - tree.box[:, 0])) / 2 ** (tree.max_depth + 1)
        # the whole outer component of the aspect: its cells proven inside are accepted from
        # the map, its undecided cells are evaluated pose by pose (on a certified map the
        # other aspects of the chart lie in other outer components)
        outer = components.outer_of[aspect.component]
        self._inside = (cls == INSIDE) & (components.outer_labels == outer)
        self._boundary = (cls == UNDECIDED) & (components.outer_labels == outer)
        self.exact_calls = 0
        #: evaluate poses in "inside" leaves exactly too (set once a path built on the map's
        #: word failed certification: a leaf judged from samples can hide a small collision)
        self.exact_everywhere = False

    def valid(self, X: np.ndarray) -> np.ndarray:
        X = np.asarray(X, dtype=float)
        leaves = self._tree.locate(self.robot.wrap_poses(X))
        found = leaves >= 0
        safe = np.where(found, leaves, 0)
        ok = found & self._inside[safe]
        doubtful = self._boundary[safe] | (self.exact_everywhere & self._inside[safe])
        check = np.flatnonzero(found & doubtful)
        if len(check):
            self.exact_calls += len(check)
            ok[check] = super().valid(X[check])
        self.calls += len(X)
        return ok
