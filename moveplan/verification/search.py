"""The proof search behind :func:`moveplan.verify.verify`: one chart over one box of poses.

Boxes are kept in a breadth-first queue. Each round encloses every queued box's watched
functions in one call of :meth:`moveplan.geometry.charts.ChartFunctions.box_statuses` (natural
extension, then the mean-value form; det A's sign by the preconditioned regularity test of the
platform). A box whose every watched function is proven > 0 is proven inside the chart; one
where a function is proven <= 0 gives a counterexample at once; an undecided box is bisected
across its widest side (widths measured relative to the box first given, so the splits take the
axes in turn, as a 2^n-tree does, but one axis at a time), its halves inheriting what it proved.
Between rounds the undecided boxes' centres (and, while they are few, their corners) are
checked in floating point: a pose that fails there is re-checked as a zero-width box, and only a
proven failure is a counterexample.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from moveplan.core.arith import NEGATIVE, POSITIVE
from moveplan.geometry.charts import ChartFunctions
from moveplan.regions.labels import corner_offsets

__all__ = ["ChartSearch", "Counterexample", "describe_function"]

#: boxes enclosed per call (bounds the memory of one round)
_CHUNK = 2048
#: corner points checked in floating point per round, at most
_CORNER_POINTS = 1 << 14


@dataclass(frozen=True)
class Counterexample:
    """A proven refutation: ``X`` violates the chart (``function`` proven <= 0 there), or, for
    ``reason`` ``parallel_singularity`` with ``X2`` given, X lies in the chart and X2 has det A of
    the other sign (both proven): no chart of one det sign holds the box."""

    X: np.ndarray
    reason: str
    detail: str
    function: str
    X2: np.ndarray | None = None

    def to_json(self) -> dict:
        return {"X": self.X.tolist(), "X2": None if self.X2 is None else self.X2.tolist(),
                "reason": self.reason, "detail": self.detail, "function": self.function}


def describe_function(functions: ChartFunctions, f: int) -> tuple[str, str]:
    """(reason, detail) of watched function ``f`` failing: the reasons of
    :data:`moveplan.certify.REASONS`."""
    r, serial, first_collision = functions.n_reach, functions.n_serial, functions.first_collision
    if f < r:
        return "unreachable", ("a leg cannot reach the pose in this working mode, or a joint "
                               "limit (stroke, cone) is hit")
    if f < r + serial:
        return "serial_singularity", "a diagonal term of B vanishes"
    if f < first_collision:
        return "parallel_singularity", "det A vanishes or has the other sign"
    pair = functions.pairs[functions.pair_of_term[f - first_collision]]
    return "collision", f"{pair[0]} / {pair[1]}"


class ChartSearch:
    """Prove or refute that the chart (``mode_index``, ``det_sign``) holds every pose of the
    box [lower, upper] (n,), with at most ``max_boxes`` box enclosures."""

    def __init__(self, functions: ChartFunctions, mode_index: int, det_sign: int,
                 lower: np.ndarray, upper: np.ndarray, collisions: bool, max_boxes: int,
                 max_splits: int = 24) -> None:
        self.functions = functions
        self.mode = mode_index
        self.det_sign = det_sign
        self.collisions = collisions
        self.lower, self.upper = lower, upper
        self.width = upper - lower
        self.flat = self.width <= 0  # a degenerate axis is never split
        self.max_boxes, self.max_splits = max_boxes, max_splits
        F = functions.n_functions
        self.watched = np.zeros(F, dtype=bool)
        self.watched[functions.chart_functions(det_sign, collisions)] = True
        self.det_index = functions.n_reach + functions.n_serial + (0 if det_sign > 0 else 1)
        self.boxes = 0
        self.rounds = 0
        self.proven_fraction = 0.0
        self.undecided_fraction = 1.0
        self.counterexample: Counterexample | None = None
        self.status = "undecided"

    # ---------------------------------------------------------------------------- helpers
    def _fraction(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """Each box's share of the given box's volume (degenerate axes left out)."""
        live = ~self.flat
        if not live.any():
            return np.ones(len(lo))
        return np.prod((hi[:, live] - lo[:, live]) / self.width[live], axis=1)

    def _point_status(self, X: np.ndarray) -> np.ndarray:
        """Proven statuses (N, F) at poses X, each a zero-width box (the exact check)."""
        need = np.repeat(self.watched[None], len(X), axis=0)
        status, _ = self.functions.box_statuses(X, X, self.mode, needed=need)
        status = status.copy()
        status[:, ~self.watched] = POSITIVE
        return status

    def _refute(self, X: np.ndarray) -> bool:
        """Look for a proven counterexample among poses X (M, n), floats first."""
        if not len(X):
            return False
        values = self.functions.point_values(X, self.mode, self.collisions)
        failing = ~(values[self.watched] > 0).all(axis=0)
        if not failing.any():
            return False
        candidates = X[failing][:64]
        status = self._point_status(candidates)
        proven = np.flatnonzero((status == NEGATIVE).any(axis=1))
        if not proven.size:
            return False
        row = status[proven[0]]
        X_bad = candidates[proven[0]]
        f = int(np.flatnonzero(self.watched & (row == NEGATIVE))[0])
        reason, detail = describe_function(self.functions, f)
        X2 = None
        if f == self.det_index:  # the other sign proven at X_bad? then two poses say it
            other = self.det_index + (1 if self.det_sign > 0 else -1)
            need = np.zeros((1, self.functions.n_functions), dtype=bool)
            need[0, other] = True
            strict, _ = self.functions.box_statuses(X_bad[None], X_bad[None], self.mode,
                                                    needed=need)
            inside = self._inside(X[~failing][:16]) if strict[0, other] == POSITIVE else None
            if inside is not None:
                X2, X_bad = X_bad, inside
                detail = "det A takes both signs in the box (X in the chart, X2 of the other sign)"
        self.counterexample = Counterexample(X_bad, reason, detail, self.functions.names[f], X2)
        return True

    def _inside(self, X: np.ndarray) -> np.ndarray | None:
        """A pose proven in the chart: the box's centre, else one of the poses X."""
        poses = np.concatenate([(0.5 * (self.lower + self.upper))[None], X])
        status = self._point_status(poses)
        rows = np.flatnonzero((status == POSITIVE).all(axis=1))
        return poses[rows[0]].copy() if rows.size else None

    # -------------------------------------------------------------------------------- run
    def run(self) -> ChartSearch:
        """Search until proven, refuted, or out of boxes; sets :attr:`status` (``proven``,
        ``violated``, ``undecided``), the fractions, :attr:`counterexample`."""
        n, F = len(self.lower), self.functions.n_functions
        centre = 0.5 * (self.lower + self.upper)
        if self._refute(centre[None]):
            return self._finish("violated", 0.0)
        lo, hi = self.lower[None].copy(), self.upper[None].copy()
        assumed = np.zeros((1, F), dtype=bool)
        splits = np.zeros(1, dtype=np.int64)
        corners = corner_offsets(n).astype(bool)
        proven = 0.0
        given_up = 0.0  # boxes too small to split
        while len(lo):
            if self.boxes >= self.max_boxes:
                break
            take = min(len(lo), _CHUNK, self.max_boxes - self.boxes)
            blo, bhi, bass, bsplit = lo[:take], hi[:take], assumed[:take], splits[:take]
            lo, hi, assumed, splits = lo[take:], hi[take:], assumed[take:], splits[take:]
            need = self.watched[None] & ~bass
            status, _ = self.functions.box_statuses(blo, bhi, self.mode, needed=need,
                                                    probe=True)
            status = np.where(bass, POSITIVE, status)
            status[:, ~self.watched] = POSITIVE
            self.boxes += take
            self.rounds += 1
            verdict = status.min(axis=1)
            negative = np.flatnonzero(verdict == NEGATIVE)
            if negative.size:
                mid = 0.5 * (blo[negative] + bhi[negative])
                if self._refute(mid):
                    return self._finish("violated", proven)
            good = verdict == POSITIVE
            proven += float(self._fraction(blo[good], bhi[good]).sum())
            open_ = np.flatnonzero(verdict != POSITIVE)
            if not open_.size:
                continue
            olo, ohi = blo[open_], bhi[open_]
            probes = [0.5 * (olo + ohi)]
            if len(open_) * len(corners) <= _CORNER_POINTS:
                probes.append(np.where(corners[None], ohi[:, None, :],
                                       olo[:, None, :]).reshape(-1, n))
            if self._refute(np.concatenate(probes)):
                return self._finish("violated", proven)
            oass = bass[open_] | (status[open_] == POSITIVE)
            osplit = bsplit[open_]
            small = osplit >= self.max_splits * max(int((~self.flat).sum()), 1)
            given_up += float(self._fraction(olo[small], ohi[small]).sum())
            keep = ~small
            olo, ohi, oass, osplit = olo[keep], ohi[keep], oass[keep], osplit[keep]
            if not len(olo):
                continue
            children = self._split(olo, ohi)  # child i halves box i % len(olo)
            count = len(children[0]) // len(olo)
            lo = np.concatenate([lo, children[0]])
            hi = np.concatenate([hi, children[1]])
            assumed = np.concatenate([assumed, np.tile(oass, (count, 1))])
            splits = np.concatenate([splits, np.tile(osplit + int(np.log2(count)), count)])
        if not len(lo) and given_up == 0.0:
            return self._finish("proven", 1.0)
        return self._finish("undecided", proven)

    def _split(self, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Each box halved across every side at least half as wide, relative to the given
        box, as its widest (a 2^n-tree's split when the sides are alike), into as many children
        for every box of one call: 2^k, k the most such sides of any box (a box with fewer
        is halved across its k widest sides). Child i halves box i % len(lo)."""
        live = ~self.flat
        relative = np.where(live, (hi - lo) / np.where(live, self.width, 1.0), -1.0)
        top = relative.max(axis=1, keepdims=True)
        wide = (relative >= 0.5 * top) & live
        k = max(int(wide.sum(axis=1).max()), 1)
        order = np.argsort(-relative, axis=1, kind="stable")[:, :k]  # the k widest sides
        for j in range(k):
            rows = np.arange(len(lo))
            axis = order[:, j]
            cut = 0.5 * lo[rows, axis] + 0.5 * hi[rows, axis]
            left_hi, right_lo = hi.copy(), lo.copy()
            left_hi[rows, axis] = cut
            right_lo[rows, axis] = cut
            lo, hi = np.concatenate([lo, right_lo]), np.concatenate([left_hi, hi])
            order = np.concatenate([order, order])
        return lo, hi

    def _finish(self, status: str, proven: float) -> ChartSearch:
        self.status = status
        self.proven_fraction = min(max(proven, 0.0), 1.0)
        self.undecided_fraction = 0.0 if status == "proven" else 1.0 - self.proven_fraction
        return self
