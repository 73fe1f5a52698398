"""Prove whether a manipulator can follow a Cartesian path continuously.

A path is feasible exactly when one chart R_{s,sigma} (working mode s, sign sigma of det A, no
collision) holds all of it; then q(t) = q_s(X(t)). :func:`certify_path` decides this for every
chart at once, on the path itself and not only at its vertices.

What is proven
--------------
A chart holds a pose when every function it watches is > 0 there
(:class:`moveplan.charts.ChartFunctions`: each leg's reach functions, s_j B_jj, sigma det A and
the separation functions of every checked body pair and body-obstacle pair). The path is the
polyline through the given vertices; each straight piece of it, and each run of consecutive
vertices, lies in the bounding box of its end points and vertices, so guaranteed (outward-rounded)
interval enclosures of the watched functions on that box bound them on the whole piece.

- *Feasible in a chart* (``proof: true``): every piece of a partition of the path has every
  watched function proven > 0 on its box. Pieces that are undecided are split and evaluated
  again; the proof holds for every pose of the polyline, not only for samples.
- *A violation at t*: some watched function is proven <= 0 on a box that contains the path's
  pose at t (a point is a box of zero width; points between vertices are widened by a bound on
  the rounding of their interpolation). Each chart's first violation is located to the relative
  ``tolerance``: the path is proven in the chart for every t < ``t_ok`` and proven outside it at
  ``t``, with t - t_ok <= tolerance.
- *A contact*: a piece still undecided when it is no longer than the tolerance (a function that
  touches zero, or crosses it too close to call). It is reported as a violation with
  ``contact: true``, its location and the function concerned; the chart is then not certified
  feasible, and its infeasibility is proven only if a proven violation follows later on the path.

The certificate's ``proof`` is true when its verdict is proven: feasible in the chosen chart, or
infeasible in every chart with a proven violation in each. What the proofs assume: the robot model
(its link lengths, bodies and obstacles exactly as given, touching counts as colliding), and the
polyline through the vertices as given (floating-point numbers) as the path.

Periodic pose coordinates (``robot.pose_periodic``, e.g. the 3-RPR's phi) take the short way
between two vertices: consecutive vertices are unwrapped so that no step exceeds pi (179 deg to
-179 deg is a 2 deg turn, not 358 deg). Poses reported along the path (``X``, the trajectory) are
on that unwrapped path; a step of exactly pi keeps its sign.

The margins (smallest |det A| and clearance) and the joint trajectory of the chosen chart are
floating-point values at samples of the path, refined around the smallest sample: estimates, not
proofs.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from moveplan.arith import NEGATIVE, POSITIVE, UNKNOWN
from moveplan.charts import ChartFunctions
from moveplan.errors import InputError
from moveplan.robots.base import ParallelManipulator, as_batch, format_mode

__all__ = ["Certificate", "ChartVerdict", "REASONS", "Violation", "certify_path",
           "unwrap_path"]

#: the reasons a Violation can give, in the order they are checked
REASONS = ("unreachable", "serial_singularity", "parallel_singularity", "collision")
_RUN = 32  # vertices in one first piece of a densely sampled path
_SPLIT = 16  # parts an undecided piece is split into per round
_FRONT = 64  # undecided pieces split per chart and round, those nearest the start first
_ZOOM = 32  # points per round when a crossing or a margin's minimum is located in floats
_EPS = np.finfo(float).eps


@dataclass(frozen=True)
class Violation:
    """The first place a path leaves (or may leave) a chart.

    ``t`` is the normalised arc length in [0, 1], ``s`` the arc length and ``X`` the pose there.
    A proven violation (``contact`` false) has ``function`` proven <= 0 at X, and the path is
    proven inside the chart for every t' < ``t_ok`` (t - t_ok <= the tolerance). A contact has
    ``function`` undecided on a piece of the path starting at t, no longer than the tolerance.
    """

    t: float
    s: float
    X: np.ndarray
    reason: str
    detail: str
    bodies: tuple[tuple[str, str], ...] = ()
    contact: bool = False
    function: str = ""
    t_ok: float = 0.0

    def to_json(self) -> dict:
        return {"t": self.t, "s": self.s, "X": self.X.tolist(), "reason": self.reason,
                "detail": self.detail, "bodies": [list(b) for b in self.bodies],
                "contact": self.contact, "function": self.function, "t_ok": self.t_ok}


@dataclass(frozen=True)
class ChartVerdict:
    """Whether one chart holds the whole path, whether that is proven, and its margins.

    ``proof``: the verdict is proven (the chart holds every pose of the path, or a violation is
    proven somewhere on it). ``min_det`` and ``min_clearance`` are floating-point estimates along
    the path for a feasible chart, NaN otherwise.
    """

    working_mode: tuple[int, ...]
    det_sign: int
    feasible: bool
    violation: Violation | None
    min_det: float
    min_clearance: float
    proof: bool = False

    def to_json(self) -> dict:
        return {"working_mode": list(self.working_mode), "det_sign": self.det_sign,
                "feasible": self.feasible, "proof": self.proof,
                "violation": None if self.violation is None else self.violation.to_json(),
                "min_abs_det_A": self.min_det, "min_clearance": self.min_clearance}

    def describe(self) -> str:
        head = f"{format_mode(self.working_mode)} det{'+' if self.det_sign > 0 else '-'}"
        if self.feasible:
            return f"{head}: feasible, proven (min |det A| {self.min_det:.4g}, " \
                   f"min clearance {self.min_clearance:.4g})"
        v = self.violation
        kind = "contact, unproven" if v.contact and not self.proof else (
            "contact; a later violation is proven" if v.contact else "proven")
        return f"{head}: {v.reason} at t={v.t:.4f} X={np.round(v.X, 4).tolist()} " \
               f"({v.detail}; {kind})"


@dataclass
class Certificate:
    """The verdict of :func:`certify_path`.

    Attributes
    ----------
    feasible:
        One chart is proven to hold the whole path.
    proof:
        The verdict is proven: feasible in the chosen chart, or infeasible in every chart with
        a proven violation in each (no chart left undecided by a contact).
    candidates:
        One verdict per chart.
    chart_index:
        Index in ``candidates`` of the chosen feasible chart (largest relative det A margin), or
        None.
    aspect:
        Id of the free aspect that holds the path, when an aspect map was given.
    t, X, q:
        Samples along the (unwrapped) path: normalised arc length (M,), poses (M, n) and, for
        the chosen chart, the joint trajectory (M, n) (None when infeasible). The samples are
        the vertices and an even grid of steps no longer than ``max_step``.
    rounds, boxes:
        The work of the proof: rounds of enclosures, and boxes (pieces and poses) enclosed.
    """

    feasible: bool
    candidates: list[ChartVerdict]
    chart_index: int | None
    aspect: int | None
    t: np.ndarray
    X: np.ndarray
    q: np.ndarray | None
    path_length: float
    aspects_at_start: list[int] = field(default_factory=list)
    aspects_at_end: list[int] = field(default_factory=list)
    proof: bool = False
    rounds: int = 0
    boxes: int = 0

    @property
    def working_mode(self) -> tuple[int, ...] | None:
        return None if self.chart_index is None else self.candidates[self.chart_index].working_mode

    @property
    def det_sign(self) -> int | None:
        return None if self.chart_index is None else self.candidates[self.chart_index].det_sign

    def to_json(self, samples: bool = True) -> dict:
        chosen = None if self.chart_index is None else self.candidates[self.chart_index]
        doc = {"feasible": self.feasible, "proof": self.proof, "aspect": self.aspect,
               "working_mode": None if chosen is None else list(chosen.working_mode),
               "det_sign": None if chosen is None else chosen.det_sign,
               "path_length": self.path_length,
               "margins": None if chosen is None else {"min_abs_det_A": chosen.min_det,
                                                       "min_clearance": chosen.min_clearance},
               "candidates": [c.to_json() for c in self.candidates],
               "aspects_at_start": self.aspects_at_start, "aspects_at_end": self.aspects_at_end,
               "search": {"rounds": self.rounds, "boxes": self.boxes}}
        if samples and self.q is not None:
            doc["trajectory"] = {"t": self.t.tolist(), "X": self.X.tolist(),
                                 "q": self.q.tolist()}
        return doc


# ------------------------------------------------------------------------------------ the path
def unwrap_path(robot: ParallelManipulator, poses: np.ndarray) -> np.ndarray:
    """The path that takes the short way on periodic pose coordinates: (N, n) poses whose
    consecutive steps on each periodic axis lie in [-pi, pi]; the first pose is kept."""
    poses = np.array(poses, dtype=float, copy=True)
    periodic = np.flatnonzero(np.asarray(robot.pose_periodic, dtype=bool))
    if periodic.size and len(poses) > 1:
        step = np.diff(poses[:, periodic], axis=0)
        step -= 2 * np.pi * np.round(step / (2 * np.pi))
        poses[1:, periodic] = poses[0, periodic] + np.cumsum(step, axis=0)
    return poses


class _Polyline:
    """Poses along a polyline by a parameter u in [0, N - 1]: vertex k at u = k, the segment
    from vertex k to k + 1 for u in [k, k + 1]; with boxes that contain each piece of it."""

    def __init__(self, vertices: np.ndarray) -> None:
        self.vertices = vertices
        self.n_vertices = len(vertices)
        self.steps = np.diff(vertices, axis=0)
        self.segment_length = np.linalg.norm(self.steps, axis=1)
        self.arc = np.concatenate([[0.0], np.cumsum(self.segment_length)])
        self.length = float(self.arc[-1])
        self._padded = np.vstack([vertices, vertices[-1:]])  # reduceat needs an end sentinel

    def _split(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        k = np.clip(np.floor(u).astype(np.int64), 0, max(self.n_vertices - 2, 0))
        return k, u - k  # u - k is exact in floating point for 0 <= u - k <= 1

    def pose(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Floating-point poses (M, n) at u and a bound (M, n) on their distance, per
        coordinate, to the exact point of the polyline (0 at vertices)."""
        u = np.asarray(u, dtype=float)
        if self.n_vertices == 1:
            return np.repeat(self.vertices, len(u), axis=0), np.zeros((len(u),
                                                                        self.vertices.shape[1]))
        k, w = self._split(u)
        step = self.steps[k]
        X = self.vertices[k] + w[:, None] * step
        # fl(V + w fl(V' - V)) is within 3 units in the last place of |X| + 3 |V' - V| of
        # V + w (V' - V); doubled, plus the smallest normal number
        error = 2 * _EPS * (np.abs(X) + 3 * np.abs(step)) + np.finfo(float).tiny
        at_vertex = w == np.floor(w)
        vertex = np.clip(np.round(u).astype(np.int64), 0, self.n_vertices - 1)
        X = np.where(at_vertex[:, None], self.vertices[vertex], X)
        error = np.where(at_vertex[:, None], 0.0, error)
        return X, error

    def s(self, u) -> np.ndarray:
        """Arc length at u."""
        u = np.asarray(u, dtype=float)
        if self.n_vertices == 1:
            return np.zeros(np.shape(u))
        k, w = self._split(u)
        vertex = np.clip(np.round(u).astype(np.int64), 0, self.n_vertices - 1)
        inner = self.arc[k] + w * self.segment_length[k]
        return np.where(u == np.round(u), self.arc[vertex], inner)

    def u_at(self, s: np.ndarray) -> np.ndarray:
        """The parameter u at arc lengths s (the first vertex of a run of repeated ones)."""
        if self.n_vertices == 1 or self.length == 0:
            return np.zeros(np.shape(s))
        s = np.clip(s, 0.0, self.length)
        k = np.clip(np.searchsorted(self.arc, s, side="right") - 1, 0, self.n_vertices - 2)
        span = self.segment_length[k]
        with np.errstate(invalid="ignore", divide="ignore"):
            w = np.where(span > 0, np.clip((s - self.arc[k]) / span, 0.0, 1.0), 0.0)
        return k + w

    def box(self, ua: np.ndarray, ub: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) corners (P, n) of boxes that contain the polyline on [ua, ub]."""
        Xa, ea = self.pose(ua)
        Xb, eb = self.pose(ub)
        lower = np.nextafter(np.minimum(Xa - ea, Xb - eb), -np.inf)
        upper = np.nextafter(np.maximum(Xa + ea, Xb + eb), np.inf)
        exact_a, exact_b = ~ea.any(axis=1), ~eb.any(axis=1)
        lower = np.where((exact_a & exact_b)[:, None], np.minimum(Xa, Xb), lower)
        upper = np.where((exact_a & exact_b)[:, None], np.maximum(Xa, Xb), upper)
        first = np.ceil(ua).astype(np.int64)
        last = np.floor(ub).astype(np.int64)
        rows = np.flatnonzero(last > first)  # vertices strictly inside the piece
        if rows.size:
            idx = np.empty(2 * rows.size, dtype=np.int64)
            idx[0::2], idx[1::2] = first[rows], last[rows] + 1
            lower[rows] = np.minimum(lower[rows],
                                     np.minimum.reduceat(self._padded, idx, axis=0)[0::2])
            upper[rows] = np.maximum(upper[rows],
                                     np.maximum.reduceat(self._padded, idx, axis=0)[0::2])
        return lower, upper

    def segments(self, ua: np.ndarray, ub: np.ndarray) -> tuple:
        """The pieces that lie on one segment as center + span * step (see
        :meth:`ChartFunctions.box_statuses`): the pose at the middle parameter (a box that
        holds the exact point), the segment's vector (a box that holds the exact difference of
        its vertices) and the parameter offsets; NaN spans for the other pieces."""
        R, n = len(ua), self.vertices.shape[1]
        nan = np.full(R, np.nan)
        if self.n_vertices == 1:
            zeros = np.zeros((R, n))
            return zeros, zeros, zeros, zeros, nan, nan
        k = np.clip(np.floor(ua).astype(np.int64), 0, self.n_vertices - 2)
        on_segment = (ub > ua) & (ub <= k + 1)
        middle = 0.5 * (ua + ub)
        X, error = self.pose(middle)
        step = self.steps[k]  # rounded to nearest: one step outward holds the exact difference
        return (np.nextafter(X - error, -np.inf), np.nextafter(X + error, np.inf),
                np.nextafter(step, -np.inf), np.nextafter(step, np.inf),
                np.where(on_segment, np.nextafter(ua - middle, -np.inf), nan),
                np.where(on_segment, np.nextafter(ub - middle, np.inf), nan))

    def cover(self, first: float, last: float, longest: float) -> np.ndarray:
        """Boundaries (in u) of pieces that cover [first, last]: runs of at most ``_RUN``
        vertices and about ``longest`` in length; longer segments are cut in parts."""
        if last <= first:
            return np.array([float(first)])
        start, stop = int(np.ceil(first)), int(np.floor(last))
        if start > stop:  # inside one segment
            return self._cut(first, last, longest)
        parts = []
        if first < start:
            parts.append(self._cut(first, start, longest))
        if stop > start:
            parts.append(self._runs(start, stop, longest))
        if last > stop:
            parts.append(self._cut(stop, last, longest))
        return np.unique(np.concatenate(parts))

    def _runs(self, start: int, stop: int, longest: float) -> np.ndarray:
        idx = np.arange(start, stop + 1)
        bucket = np.floor((self.arc[idx] - self.arc[start]) / longest)
        breaks = (idx - start) % _RUN == 0
        breaks[[0, -1]] = True
        breaks[1:] |= np.diff(bucket) != 0
        long_segment = self.segment_length[idx[:-1]] > longest
        breaks[:-1] |= long_segment
        breaks[1:] |= long_segment
        k = idx[:-1][long_segment]
        parts = np.ceil(self.segment_length[k] / longest).astype(np.int64)
        # the inner cut points k + j / parts, j = 1 .. parts - 1, of every long segment
        owner = np.repeat(np.arange(k.size), parts - 1)
        j = np.arange(owner.size) - np.repeat(np.cumsum(parts - 1) - (parts - 1), parts - 1) + 1
        cuts = k[owner] + j / parts[owner]
        return np.concatenate([idx[breaks].astype(float), cuts])

    def _cut(self, a: float, b: float, longest: float) -> np.ndarray:
        """Boundaries of equal parts, about ``longest`` long, of [a, b] inside one segment."""
        k = min(int(np.floor(a)), self.n_vertices - 2)
        length = (b - a) * self.segment_length[k]
        parts = max(int(np.ceil(length / longest)), 1)
        u = a + (b - a) * np.arange(parts + 1) / parts
        u[0], u[-1] = a, b
        return u

    def graded(self, first: int, last: float, step: float, longest: float) -> np.ndarray:
        """Boundaries from vertex ``first`` to u = ``last`` in its segment, pieces growing
        geometrically from ``step`` (in u) at ``last``, none longer than ``longest``: a piece
        then lies about its own length away from a crossing just past ``last``."""
        cap = longest / max(self.segment_length[first], np.finfo(float).tiny)
        count = int(np.ceil(np.log2(max((last - first) / step, 1.0)))) + 1
        widths = np.minimum(step * 2.0 ** np.arange(count), cap)
        total = np.cumsum(widths)
        if total[-1] < last - first:  # the rest in pieces of the cap
            more = int(np.ceil((last - first - total[-1]) / cap))
            total = np.concatenate([total, total[-1] + cap * np.arange(1, more + 1)])
        u = last - total[total < last - first]
        return np.unique(np.concatenate([[float(first)], u, [last]]))


# ------------------------------------------------------------------------------------ pieces
@dataclass
class _Pieces:
    """Pieces [ua, ub] of the path to decide for one chart each (a point when ua == ub).

    ``need`` (P, F) marks the functions to evaluate; ``assumed`` those proven > 0 on a piece
    that contains this one (so on every pose of it)."""

    chart: np.ndarray
    ua: np.ndarray
    ub: np.ndarray
    need: np.ndarray
    assumed: np.ndarray

    @classmethod
    def empty(cls, n_functions: int) -> _Pieces:
        return cls(np.zeros(0, np.int64), np.zeros(0), np.zeros(0),
                   np.zeros((0, n_functions), bool), np.zeros((0, n_functions), bool))

    @classmethod
    def join(cls, parts: list[_Pieces], n_functions: int) -> _Pieces:
        parts = [p for p in parts if len(p.chart)]
        if not parts:
            return cls.empty(n_functions)
        return cls(*(np.concatenate([getattr(p, name) for p in parts])
                     for name in ("chart", "ua", "ub", "need", "assumed")))

    def take(self, rows) -> _Pieces:
        return _Pieces(self.chart[rows], self.ua[rows], self.ub[rows], self.need[rows],
                       self.assumed[rows])

    def __len__(self) -> int:
        return len(self.chart)


class _Search:
    """The proof search over every chart: pieces evaluated in rounds of one batched enclosure
    call, undecided pieces split, each chart's first violation kept."""

    def __init__(self, functions: ChartFunctions, path: _Polyline, charts, collisions: bool,
                 tolerance: float, longest: float) -> None:
        self.functions = functions
        self.path = path
        self.charts = charts
        self.modes = np.array([functions.modes.index(mode) for mode, _ in charts])
        F = functions.n_functions
        self.watched = np.zeros((len(charts), F), dtype=bool)
        for c, (_, sign) in enumerate(charts):
            self.watched[c, functions.chart_functions(sign, collisions)] = True
        self.s_tolerance = tolerance * path.length
        self.longest = longest
        self.bad = np.full(len(charts), np.inf)  # first proven violation (u) per chart
        self.bad_status = np.zeros((len(charts), F), dtype=np.int8)
        self.proven: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []  # chart, ua, ub
        self.open: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []
        self.first_open = np.full(len(charts), np.inf)  # first contact (u) per chart
        self.rounds = 0
        self.boxes = 0

    def pieces(self, chart: int, boundaries: np.ndarray) -> _Pieces:
        """The pieces between consecutive ``boundaries`` (a point for one boundary)."""
        F = self.functions.n_functions
        if len(boundaries) == 1:
            ua = ub = boundaries
        else:
            ua, ub = boundaries[:-1], boundaries[1:]
        count = len(ua)
        return _Pieces(np.full(count, chart), ua.astype(float), ub.astype(float),
                       np.repeat(self.watched[chart][None], count, axis=0),
                       np.zeros((count, F), bool))

    def point(self, chart: int, u: float, functions: np.ndarray) -> _Pieces:
        """The pose at u, to evaluate only ``functions`` (F,) bool there."""
        piece = self.pieces(chart, np.array([u]))
        piece.need[:] = functions & self.watched[chart]
        return piece

    def run(self, pending: _Pieces, max_rounds: int, tails) -> None:
        """Decide pieces in rounds until none is left; ``tails(search)`` gives pieces to add
        after a round (the rest of a chart whose predicted violation was not proven).

        Per round and chart, the ``_FRONT`` undecided pieces nearest the start are split (the
        others wait): a chart's first event is what matters, and a contact can leave many tiny
        undecided pieces side by side. Pieces past a chart's first proven violation or first
        contact are dropped. Pieces still undecided after ``max_rounds`` become contacts."""
        F = self.functions.n_functions
        waiting, waiting_status = _Pieces.empty(F), np.zeros((0, F), dtype=np.int8)
        while (len(pending) or len(waiting)) and self.rounds < max_rounds:
            pending = pending.take(pending.ua < self._stop(pending, points=True))
            keep = waiting.ua < self._stop(waiting, points=False)
            waiting, waiting_status = waiting.take(keep), waiting_status[keep]
            if len(pending):
                self.rounds += 1
                status = self._evaluate(pending)
                verdict = status.min(axis=1)
                self._record_violations(pending, status, verdict)
                good = verdict == POSITIVE
                self.proven.append((pending.chart[good], pending.ua[good], pending.ub[good]))
                unknown = np.flatnonzero(verdict == UNKNOWN)
                width = self.path.s(pending.ub[unknown]) - self.path.s(pending.ua[unknown])
                point_like = pending.ua[unknown] == pending.ub[unknown]
                restricted = ((pending.need[unknown] | pending.assumed[unknown])
                              != self.watched[pending.chart[unknown]]).any(axis=1)
                small = (width <= 0.5 * self.s_tolerance) & ~point_like
                self._record_open(pending.take(unknown[small]), status[unknown[small]])
                # an undecided pose on its own is no piece of the path: it is not a contact,
                # except for a path that is one pose
                if self.path.n_vertices == 1:
                    alone = unknown[point_like & ~restricted]
                    self._record_open(pending.take(alone), status[alone])
                split = unknown[~small & ~point_like]
                waiting = _Pieces.join([waiting, pending.take(split)], F)
                waiting_status = np.concatenate([waiting_status, status[split]])
                keep = waiting.ua < self._stop(waiting, points=False)
                waiting, waiting_status = waiting.take(keep), waiting_status[keep]
            front = self._front(waiting)
            children = self._split(waiting.take(front), waiting_status[front])
            rest = np.ones(len(waiting), dtype=bool)
            rest[front] = False
            waiting, waiting_status = waiting.take(rest), waiting_status[rest]
            pending = _Pieces.join([children, tails(self)], F)
        left = _Pieces.join([pending, waiting], F)
        left = left.take(left.ua < self._stop(left, points=False))
        if len(left):  # out of rounds: what is left stays undecided
            self._record_open(left, np.where(left.assumed, POSITIVE, UNKNOWN).astype(np.int8))

    def _stop(self, pieces: _Pieces, points: bool) -> np.ndarray:
        """Per piece, where its chart stops needing pieces: its first proven violation and,
        for pieces (not poses), its first contact."""
        stop = self.bad[pieces.chart]
        if points:
            is_point = pieces.ua == pieces.ub
            return np.where(is_point, stop, np.minimum(stop, self.first_open[pieces.chart]))
        return np.minimum(stop, self.first_open[pieces.chart])

    def _front(self, pieces: _Pieces) -> np.ndarray:
        """Rows of the ``_FRONT`` pieces nearest the start, per chart."""
        order = np.lexsort((pieces.ua, pieces.chart))
        charts = pieces.chart[order]
        first = np.searchsorted(charts, charts, side="left")
        rank = np.arange(len(order)) - first
        return order[rank < _FRONT]

    def _record_open(self, pieces: _Pieces, status: np.ndarray) -> None:
        if not len(pieces):
            return
        self.open.append((pieces.chart, pieces.ua, pieces.ub, status))
        np.minimum.at(self.first_open, pieces.chart, pieces.ua)

    def _evaluate(self, pieces: _Pieces) -> np.ndarray:
        """Effective statuses (P, F): proven by this box, assumed from a larger piece, or
        UNKNOWN; functions the chart does not watch count as POSITIVE."""
        lower, upper = self.path.box(pieces.ua, pieces.ub)
        status, _ = self.functions.box_statuses(lower, upper, self.modes[pieces.chart],
                                                needed=pieces.need,
                                                segments=self.path.segments(pieces.ua,
                                                                            pieces.ub))
        self.boxes += len(pieces)
        status = np.where(pieces.need, status, UNKNOWN)
        status[pieces.assumed] = POSITIVE
        status[~self.watched[pieces.chart]] = POSITIVE
        return status.astype(np.int8)

    def _record_violations(self, pieces: _Pieces, status: np.ndarray,
                           verdict: np.ndarray) -> None:
        rows = np.flatnonzero(verdict == NEGATIVE)
        if not rows.size:
            return
        order = rows[np.lexsort((pieces.ua[rows], pieces.chart[rows]))]
        charts, first = np.unique(pieces.chart[order], return_index=True)
        best = order[first]
        better = pieces.ua[best] < self.bad[charts]
        self.bad[charts[better]] = pieces.ua[best[better]]
        self.bad_status[charts[better]] = status[best[better]]

    def _split(self, pieces: _Pieces, status: np.ndarray) -> _Pieces:
        """Each piece in ``_SPLIT`` parts (at vertices for a run of vertices), and the poses
        where they meet; each inherits what its parent proved."""
        if not len(pieces):
            return pieces
        assumed = pieces.assumed | (pieces.need & (status == POSITIVE))
        need = self.watched[pieces.chart] & ~assumed
        fractions = np.arange(_SPLIT + 1) / _SPLIT
        ua, ub = pieces.ua[:, None], pieces.ub[:, None]
        run = (np.floor(pieces.ua) == pieces.ua) & (np.floor(pieces.ub) == pieces.ub) & (
            pieces.ub - pieces.ua >= 2)
        bounds = ua + (ub - ua) * fractions[None]
        bounds[run] = np.floor(bounds[run] + 0.5)
        bounds[:, 0], bounds[:, -1] = pieces.ua, pieces.ub
        a, b = bounds[:, :-1], bounds[:, 1:]
        keep = b > a
        rows = np.repeat(np.arange(len(pieces)), _SPLIT).reshape(keep.shape)
        parts = _Pieces(pieces.chart[rows[keep]], a[keep], b[keep], need[rows[keep]],
                        assumed[rows[keep]])
        inner = bounds[:, 1:-1]
        fresh = inner > bounds[:, :-2]
        inner_rows = rows[:, 1:][fresh]
        points = _Pieces(pieces.chart[inner_rows], inner[fresh], inner[fresh],
                         need[inner_rows], assumed[inner_rows])
        return _Pieces.join([parts, points], self.functions.n_functions)

    def proven_until(self, chart: int) -> float:
        """The largest u such that the chart is proven on every pose of [0, u] (-1: none)."""
        pieces = [(ua[c == chart], ub[c == chart]) for c, ua, ub in self.proven]
        ua = np.concatenate([p[0] for p in pieces]) if pieces else np.zeros(0)
        ub = np.concatenate([p[1] for p in pieces]) if pieces else np.zeros(0)
        order = np.argsort(ua, kind="stable")
        ua, ub = ua[order], ub[order]
        if not ua.size or ua[0] > 0:
            return -1.0
        reach = np.maximum.accumulate(ub)
        gaps = np.flatnonzero(ua[1:] > reach[:-1])
        return float(reach[gaps[0]] if gaps.size else reach[-1])

    def open_at(self, chart: int, u: float) -> np.ndarray | None:
        """Statuses (F,) of the open piece of ``chart`` that starts at u (the first after u)."""
        best, where = None, np.inf
        for c, ua, _, status in self.open:
            rows = np.flatnonzero((c == chart) & (ua >= u))
            if rows.size:
                k = rows[np.argmin(ua[rows])]
                if ua[k] < where:
                    best, where = status[k], ua[k]
        return best


# ------------------------------------------------------------------------------- the verdict
def certify_path(robot: ParallelManipulator, path, *, aspect_map=None,
                 max_step: float | None = None, tolerance: float = 1e-9, charts=None,
                 collisions: bool = True, max_rounds: int = 60) -> Certificate:
    """Prove, for every chart, whether the whole polyline ``path`` stays in it.

    Parameters
    ----------
    robot:
        The manipulator; it must give :meth:`~ParallelManipulator.chart_terms`.
    path:
        (N, n) array of poses, a polyline followed vertex to vertex (N >= 1); periodic pose
        coordinates take the short way between vertices (see the module docstring).
    aspect_map:
        Optional :class:`moveplan.aspects.AspectMap`, to name the aspect that holds the path.
    max_step:
        Longest first piece of the path, and longest step between the returned samples
        (default: 1/200 of the workspace box diagonal).
    tolerance:
        Relative tolerance (a fraction of the path length) to which each chart's first
        violation is located, and below which an undecided piece is reported as a contact.
    charts:
        Restrict to these (working_mode, det_sign) pairs (default: every chart).
    collisions:
        Watch collisions too (default). ``False`` certifies the plain charts: singularities
        and reachability only.
    max_rounds:
        Most rounds of splitting undecided pieces; pieces still undecided then are contacts.

    Returns
    -------
    Certificate
    """
    poses, _ = as_batch(path, robot.dof, "path")
    if len(poses) == 0:
        raise InputError("the path is empty: give at least one pose")
    all_modes = [tuple(int(m) for m in mode) for mode in robot.working_modes()]
    if charts is None:
        charts = [(mode, sign) for sign in (1, -1) for mode in all_modes]
    else:
        charts = [(tuple(int(m) for m in robot.check_working_mode(mode)), int(sign))
                  for mode, sign in charts]
        if any(sign not in (1, -1) for _, sign in charts):
            raise InputError("det_sign must be +1 or -1")
    if not (0 < tolerance < 1e-2):
        raise InputError(f"tolerance must lie in (0, 0.01); got {tolerance!r}")
    if not (isinstance(max_rounds, (int, np.integer)) and max_rounds >= 1):
        raise InputError(f"max_rounds must be a positive integer; got {max_rounds!r}")
    bounds = robot.workspace_bounds
    if max_step is None:
        max_step = float(np.linalg.norm(bounds[:, 1] - bounds[:, 0])) / 200
    if not (max_step > 0 and np.isfinite(max_step)):
        raise InputError(f"max_step must be a positive length; got {max_step!r}")

    functions = ChartFunctions(robot, collisions=collisions)
    line = _Polyline(unwrap_path(robot, poses))
    search = _Search(functions, line, charts, collisions, tolerance, max_step)
    pending, tails = _seed(search, collisions)
    search.run(pending, max_rounds, tails)
    verdicts = [_verdict(search, c) for c in range(len(charts))]

    u = _sample_parameters(line, max_step)
    s = line.s(u)
    t = s / line.length if line.length > 0 else np.zeros_like(s)
    X = line.pose(u)[0]
    probe = _margin_parameters(line, u)
    checker = None
    if collisions and functions.pairs:
        from moveplan.collision import CollisionChecker

        checker = CollisionChecker(robot)
    relative = {}
    for c, verdict in enumerate(verdicts):
        if verdict.feasible:
            min_det, max_det, min_clear = _margins(robot, checker, line, probe, *charts[c])
            verdicts[c] = ChartVerdict(verdict.working_mode, verdict.det_sign, True, None,
                                       min_det, min_clear, True)
            relative[c] = min_det / max_det if max_det > 0 else 0.0
    chosen = max(relative, key=relative.get) if relative else None
    q = None
    if chosen is not None:
        q, _ = robot.inverse(X, np.asarray(charts[chosen][0]))
    proof = chosen is not None or all(v.proof for v in verdicts)
    cert = Certificate(feasible=chosen is not None, candidates=verdicts, chart_index=chosen,
                       aspect=None, t=t, X=X, q=q, path_length=line.length, proof=bool(proof),
                       rounds=search.rounds, boxes=search.boxes)
    if aspect_map is not None:
        _name_aspect(cert, aspect_map, poses, line.pose(probe)[0], charts,
                     plain=not collisions)
    return cert


def _seed(search: _Search, collisions: bool):
    """The first pieces, guided by the floating-point verdicts at the vertices.

    A chart that fails at the start in floating point gets only the start pose (to prove the
    violation there); one that holds the start gets pieces up to its first floating-point exit
    (located between vertices), pieces that shrink geometrically towards it, and the pose just
    past it. Where such a guess is not proven, the rest of the path follows in the next round
    (``tails``)."""
    functions, line, charts = search.functions, search.path, search.charts
    n_last = line.n_vertices - 1
    pieces = []
    covered = np.full(len(charts), float(n_last))  # proven violations at or before: no tail
    tail_from = np.full(len(charts), np.nan)
    start = {m: functions.point_values(line.vertices[:1], m, collisions)[:, 0]
             for m in set(search.modes.tolist())}
    holds = np.array([bool((start[search.modes[c]][search.watched[c]] > 0).all())
                      for c in range(len(charts))])
    for c in np.flatnonzero(~holds):
        pieces.append(search.point(c, 0.0, ~(start[search.modes[c]] > 0)))
        covered[c], tail_from[c] = 0.0, 0.0
    exits = {}  # chart -> (a, b, values at b): the chart holds u = a and not u = b in floats
    whole = line.cover(0.0, float(n_last), search.longest)
    for m in sorted({int(search.modes[c]) for c in np.flatnonzero(holds)}):
        values = functions.point_values(line.pose(whole)[0], m, collisions)
        for c in np.flatnonzero(holds & (search.modes == m)):
            inside = (values[search.watched[c]] > 0).all(axis=0)
            if inside.all():
                pieces.append(search.pieces(c, whole))
            else:
                j = max(int(np.argmin(inside)), 1)
                exits[int(c)] = (whole[j - 1], whole[j], values[:, j])
    for c, (a, b, failing) in _float_exits(search, exits, collisions).items():
        k = min(int(np.floor(a)), n_last - 1)  # the last proven piece ends in this segment
        tiny = np.finfo(float).tiny
        step = search.s_tolerance / max(line.segment_length[k], tiny) / 8
        step_b = search.s_tolerance / max(line.segment_length[min(int(b), n_last - 1)],
                                          tiny) / 8
        u_ok, u_bad = max(a - step, float(k)), min(b + step_b, float(np.ceil(b)))
        boundaries = np.unique(np.concatenate([
            line.cover(0.0, float(k), search.longest),
            line.graded(k, u_ok, step, search.longest)]))
        pieces.append(search.pieces(c, boundaries))
        pieces.append(search.point(c, u_bad, failing))
        covered[c], tail_from[c] = u_bad, u_ok

    def tails(search: _Search) -> _Pieces:
        rows = np.flatnonzero(~np.isnan(tail_from) & (search.bad > covered))
        out = [search.pieces(c, line.cover(tail_from[c], float(n_last), search.longest))
               for c in rows]
        tail_from[rows] = np.nan
        return _Pieces.join(out, functions.n_functions)

    return _Pieces.join(pieces, functions.n_functions), tails


def _float_exits(search: _Search, exits: dict, collisions: bool) -> dict:
    """Narrow each chart's bracket (a, b) of ``exits`` (it holds the pose at u = a and not the
    one at u = b in floating point) to half the tolerance; also return the functions that fail
    at b."""
    functions, line = search.functions, search.path
    out = {}
    fractions = np.arange(1, _ZOOM) / _ZOOM
    for m in sorted({int(search.modes[c]) for c in exits}):
        members = [c for c in exits if search.modes[c] == m]
        a = np.array([exits[c][0] for c in members], dtype=float)
        b = np.array([exits[c][1] for c in members], dtype=float)
        failing = np.array([~(exits[c][2] > 0) for c in members])
        for _ in range(64):
            wide = np.flatnonzero(line.s(b) - line.s(a) > 0.5 * search.s_tolerance)
            if not wide.size:
                break
            probes = a[wide, None] + (b - a)[wide, None] * fractions[None]
            values = functions.point_values(line.pose(probes.ravel())[0], m, collisions)
            values = values.reshape(functions.n_functions, wide.size, fractions.size)
            for i, row in enumerate(wide):
                inside = (values[search.watched[members[row]], i] > 0).all(axis=0)
                j = int(np.argmin(inside)) if not inside.all() else fractions.size
                if j < fractions.size:
                    b[row] = probes[i, j]
                    failing[row] = ~(values[:, i, j] > 0)
                if j > 0:
                    a[row] = probes[i, j - 1]
        for row, c in enumerate(members):
            out[c] = (float(a[row]), float(b[row]), failing[row])
    return out


def _verdict(search: _Search, c: int) -> ChartVerdict:
    """One chart's verdict from the search: feasible, a located violation, or a contact."""
    line, functions = search.path, search.functions
    mode, sign = search.charts[c]
    until = search.proven_until(c)
    bad = float(search.bad[c])
    if np.isinf(bad) and until >= line.n_vertices - 1:
        return ChartVerdict(mode, sign, True, None, np.nan, np.nan, True)
    u_ok = max(until, 0.0)
    slack = search.s_tolerance * (1 + 1e-6)
    if np.isfinite(bad) and (bad == 0 or line.s(bad) - line.s(u_ok) <= slack):
        status, target, where, contact = search.bad_status[c], NEGATIVE, bad, False
    else:
        status = search.open_at(c, u_ok)
        if status is None:  # nothing recorded: every function of the chart is in doubt
            status = np.where(search.watched[c], UNKNOWN, POSITIVE).astype(np.int8)
        target, where, contact = UNKNOWN, u_ok, True
    X = line.pose(np.array([where]))[0][0]
    s = float(line.s(where))
    t = s / line.length if line.length > 0 else 0.0
    t_ok = float(line.s(u_ok)) / line.length if line.length > 0 else 0.0
    reason, detail, bodies, name = _describe(functions, search.watched[c], status, target,
                                             at_start=where == 0 and not contact)
    if contact:
        detail += " (undecided down to the tolerance: a touch, or a crossing too close to call"
        if np.isfinite(bad):
            detail += f"; a violation is proven further on, at t={line.s(bad) / line.length:.6g}"
        detail += ")"
    violation = Violation(t, s, X, reason, detail, bodies, contact, name,
                          t_ok if until >= 0 else 0.0)
    return ChartVerdict(mode, sign, False, violation, np.nan, np.nan, bool(np.isfinite(bad)))


def _describe(functions: ChartFunctions, watched: np.ndarray, status: np.ndarray, target: int,
              at_start: bool) -> tuple[str, str, tuple, str]:
    """(reason, detail, colliding pairs, function name) of the first watched function whose
    status is ``target`` (NEGATIVE: proven violated; UNKNOWN: undecided)."""
    hits = np.flatnonzero(watched & (status == target))
    f = int(hits[0]) if hits.size else int(np.flatnonzero(watched)[0])
    r, serial, first_collision = functions.n_reach, functions.n_serial, functions.first_collision
    bodies: tuple = ()
    if f < r:
        reason = "unreachable"
        detail = "a leg cannot reach the pose in this working mode, or a joint limit is hit"
    elif f < r + serial:
        reason, detail = "serial_singularity", "a diagonal term of B vanishes"
    elif f < first_collision:
        reason = "parallel_singularity"
        detail = "det A has the other sign at the start" if at_start else "det A vanishes"
    else:
        terms = hits[hits >= first_collision] - first_collision
        pairs = dict.fromkeys(functions.pairs[p] for p in functions.pair_of_term[terms])
        bodies = tuple(pairs)
        reason, detail = "collision", "; ".join(f"{a} / {b}" for a, b in bodies)
        return reason, detail, bodies, functions.names[f]
    if at_start:
        detail = "the path starts outside this chart: " + detail
    return reason, detail, bodies, functions.names[f]


# ------------------------------------------------------------------------- samples, margins
def _sample_parameters(line: _Polyline, max_step: float) -> np.ndarray:
    """u of the returned samples: every vertex and an even grid of steps <= max_step, with
    repeated poses (zero-length segments) once."""
    count = max(int(np.ceil(line.length / max_step)), 1)
    grid = line.u_at(np.linspace(0.0, line.length, count + 1))
    u = np.unique(np.concatenate([np.arange(line.n_vertices, dtype=float), grid]))
    _, first = np.unique(line.s(u), return_index=True)
    return u[first]


def _margin_parameters(line: _Polyline, u: np.ndarray, most: int = 256) -> np.ndarray:
    """At most ``most`` of the samples, evenly spread, where the margins are measured."""
    if len(u) <= most:
        return u
    return u[np.unique(np.linspace(0, len(u) - 1, most).round().astype(np.int64))]


def _margins(robot, checker, line: _Polyline, u: np.ndarray, mode, sign: int
             ) -> tuple[float, float, float]:
    """(min |det A|, max |det A|, min clearance) along the path in a chart that holds it:
    floating-point values at the samples ``u``, each minimum then located more closely."""
    mode = np.asarray(mode)

    def det(u):
        X = line.pose(u)[0]
        q, _ = robot.inverse(X, mode)
        return sign * robot.det_A(X, q)

    def clearance(u):
        X = line.pose(u)[0]
        q, _ = robot.inverse(X, mode)
        return checker.check(X, q).clearance.min(axis=1)

    values = det(u)
    max_det = float(np.nanmax(values))
    min_det = _minimum(det, line, u, values)
    min_clear = np.inf if checker is None else _minimum(clearance, line, u, clearance(u))
    return min_det, max_det, float(min_clear)


def _minimum(function, line: _Polyline, u: np.ndarray, values: np.ndarray) -> float:
    """The smallest value of ``function`` along the path: the smallest sample, then up to four
    zooms of 128 points around the smallest one, down to 1e-7 of the path length."""
    j = int(np.nanargmin(values))
    best = float(values[j])
    lo, hi = u[max(j - 1, 0)], u[min(j + 1, len(u) - 1)]
    fractions = np.arange(129) / 128
    for _ in range(4):
        if line.s(hi) - line.s(lo) <= 1e-7 * line.length or hi <= lo:
            break
        probes = lo + (hi - lo) * fractions
        probes[-1] = hi
        v = function(probes)
        j = int(np.nanargmin(v))
        best = min(best, float(v[j]))
        lo, hi = probes[max(j - 1, 0)], probes[min(j + 1, len(probes) - 1)]
    return best


def _name_aspect(cert: Certificate, aspect_map, poses: np.ndarray, probes: np.ndarray, charts,
                 plain: bool) -> None:
    aspects = aspect_map.plain_aspects if plain else aspect_map.aspects
    ends = aspect_map.locate(poses[[0, -1]], plain=plain)
    cert.aspects_at_start, cert.aspects_at_end = (
        [aspects[k].id for k in np.flatnonzero(row)] for row in ends)
    if cert.chart_index is None:
        return
    mode, sign = charts[cert.chart_index]
    hits = aspect_map.locate(probes, plain=plain)
    votes = hits.sum(axis=0)
    for k in np.argsort(-votes):
        aspect = aspects[k]
        if votes[k] and aspect.working_mode == mode and aspect.det_sign == sign:
            cert.aspect = aspect.id
            return
