"""The proof search behind :func:`moveplan.certify.certify_path`: a polyline by a parameter,
boxes that contain its pieces, and rounds of batched interval enclosures that decide, for every
chart at once, which pieces the chart holds and where it is first left.

A piece is [ua, ub] in the parameter u of the polyline (vertex k at u = k; a point when
ua == ub). Each round encloses every open piece's watched functions in one call of
:meth:`moveplan.geometry.charts.ChartFunctions.box_statuses` (on a straight piece, with the
mean-value form along the segment); pieces proven to hold are kept, proven violations end their
chart there, and undecided pieces are split (those nearest the start first) until they are no
longer than half the tolerance, when they become contacts. Floating-point verdicts at the vertices
only choose the first pieces: where each chart is probably left, pieces shrink geometrically
towards that point and the pose just past it is enclosed, so that most charts are decided in one
round.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from moveplan.core.arith import NEGATIVE, POSITIVE, UNKNOWN
from moveplan.geometry.charts import ChartFunctions

__all__ = ["Pieces", "Polyline", "Search", "deep_probes", "seed_pieces"]

_RUN = 32  # vertices in one first piece of a densely sampled path
_SPLIT = 16  # parts an undecided piece is split into per round
_FRONT = 64  # undecided pieces split per chart and round, those nearest the start first
_ZOOM = 32  # points per round when a crossing is located in floating point
_PROBES = 2048  # poses where the floating-point verdicts first look for each chart's exit
_EPS = np.finfo(float).eps


class Polyline:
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
        rows = np.flatnonzero(last >= first)  # the vertices from ua to ub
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
        step = max(step, np.finfo(float).tiny)  # (a degenerate segment gives step 0 or inf)
        with np.errstate(over="ignore"):
            ratio = (last - first) / step
        count = int(min(np.ceil(np.log2(max(ratio, 1.0))), 64.0)) + 1
        widths = np.minimum(step * 2.0 ** np.arange(count), cap)
        total = np.cumsum(widths)
        if total[-1] < last - first:  # the rest in pieces of the cap
            more = int(np.ceil((last - first - total[-1]) / cap))
            total = np.concatenate([total, total[-1] + cap * np.arange(1, more + 1)])
        u = last - total[total < last - first]
        return np.unique(np.concatenate([[float(first)], u, [last]]))


# ------------------------------------------------------------------------------------ pieces
@dataclass
class Pieces:
    """Pieces [ua, ub] of the path to decide for one chart each (a point when ua == ub).

    ``need`` (P, F) marks the functions to evaluate; ``assumed`` those proven > 0 on a piece
    that contains this one (so on every pose of it)."""

    chart: np.ndarray
    ua: np.ndarray
    ub: np.ndarray
    need: np.ndarray
    assumed: np.ndarray

    @classmethod
    def empty(cls, n_functions: int) -> Pieces:
        return cls(np.zeros(0, np.int64), np.zeros(0), np.zeros(0),
                   np.zeros((0, n_functions), bool), np.zeros((0, n_functions), bool))

    @classmethod
    def join(cls, parts: list[Pieces], n_functions: int) -> Pieces:
        parts = [p for p in parts if len(p.chart)]
        if not parts:
            return cls.empty(n_functions)
        return cls(*(np.concatenate([getattr(p, name) for p in parts])
                     for name in ("chart", "ua", "ub", "need", "assumed")))

    def take(self, rows) -> Pieces:
        return Pieces(self.chart[rows], self.ua[rows], self.ub[rows], self.need[rows],
                       self.assumed[rows])

    def __len__(self) -> int:
        return len(self.chart)


class Search:
    """The proof search over every chart: pieces evaluated in rounds of one batched enclosure
    call, undecided pieces split, each chart's first violation kept."""

    def __init__(self, functions: ChartFunctions, path: Polyline, charts, collisions: bool,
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

    def pieces(self, chart: int, boundaries: np.ndarray) -> Pieces:
        """The pieces between consecutive ``boundaries`` (a point for one boundary)."""
        F = self.functions.n_functions
        if len(boundaries) == 1:
            ua = ub = boundaries
        else:
            ua, ub = boundaries[:-1], boundaries[1:]
        count = len(ua)
        return Pieces(np.full(count, chart), ua.astype(float), ub.astype(float),
                       np.repeat(self.watched[chart][None], count, axis=0),
                       np.zeros((count, F), bool))

    def point(self, chart: int, u: float, functions: np.ndarray) -> Pieces:
        """The pose at u, to evaluate only ``functions`` (F,) bool there."""
        piece = self.pieces(chart, np.array([u]))
        piece.need[:] = functions & self.watched[chart]
        return piece

    def run(self, pending: Pieces, max_rounds: int, tails) -> None:
        """Decide pieces in rounds until none is left; ``tails(search)`` gives pieces to add
        after a round (the rest of a chart whose predicted violation was not proven).

        Per round and chart, the ``_FRONT`` undecided pieces nearest the start are split (the
        others wait): a chart's first event is what matters, and a contact can leave many tiny
        undecided pieces side by side. Pieces past a chart's first proven violation or first
        contact are dropped. Pieces still undecided after ``max_rounds`` become contacts."""
        F = self.functions.n_functions
        waiting, waiting_status = Pieces.empty(F), np.zeros((0, F), dtype=np.int8)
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
                waiting = Pieces.join([waiting, pending.take(split)], F)
                waiting_status = np.concatenate([waiting_status, status[split]])
                keep = waiting.ua < self._stop(waiting, points=False)
                waiting, waiting_status = waiting.take(keep), waiting_status[keep]
            front = self._front(waiting)
            children = self._split(waiting.take(front), waiting_status[front])
            rest = np.ones(len(waiting), dtype=bool)
            rest[front] = False
            waiting, waiting_status = waiting.take(rest), waiting_status[rest]
            pending = Pieces.join([children, tails(self)], F)
        left = Pieces.join([pending, waiting], F)
        left = left.take(left.ua < self._stop(left, points=False))
        if len(left):  # out of rounds: what is left stays undecided
            self._record_open(left, np.where(left.assumed, POSITIVE, UNKNOWN).astype(np.int8))

    def _stop(self, pieces: Pieces, points: bool) -> np.ndarray:
        """Per piece, where its chart stops needing pieces: its first proven violation and,
        for pieces (not poses), its first contact."""
        stop = self.bad[pieces.chart]
        if points:
            is_point = pieces.ua == pieces.ub
            return np.where(is_point, stop, np.minimum(stop, self.first_open[pieces.chart]))
        return np.minimum(stop, self.first_open[pieces.chart])

    def _front(self, pieces: Pieces) -> np.ndarray:
        """Rows of the ``_FRONT`` pieces nearest the start, per chart."""
        order = np.lexsort((pieces.ua, pieces.chart))
        charts = pieces.chart[order]
        first = np.searchsorted(charts, charts, side="left")
        rank = np.arange(len(order)) - first
        return order[rank < _FRONT]

    def _record_open(self, pieces: Pieces, status: np.ndarray) -> None:
        if not len(pieces):
            return
        self.open.append((pieces.chart, pieces.ua, pieces.ub, status))
        np.minimum.at(self.first_open, pieces.chart, pieces.ua)

    def _evaluate(self, pieces: Pieces) -> np.ndarray:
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

    def _record_violations(self, pieces: Pieces, status: np.ndarray,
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

    def _split(self, pieces: Pieces, status: np.ndarray) -> Pieces:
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
        parts = Pieces(pieces.chart[rows[keep]], a[keep], b[keep], need[rows[keep]],
                        assumed[rows[keep]])
        inner = bounds[:, 1:-1]
        fresh = inner > bounds[:, :-2]
        inner_rows = rows[:, 1:][fresh]
        points = Pieces(pieces.chart[inner_rows], inner[fresh], inner[fresh],
                         need[inner_rows], assumed[inner_rows])
        return Pieces.join([parts, points], self.functions.n_functions)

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



def seed_pieces(search: Search, collisions: bool):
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
    probes = _probes(whole)
    for m in sorted({int(search.modes[c]) for c in np.flatnonzero(holds)}):
        values = functions.point_values(line.pose(probes)[0], m, collisions)
        for c in np.flatnonzero(holds & (search.modes == m)):
            inside = (values[search.watched[c]] > 0).all(axis=0)
            if inside.all():
                pieces.append(search.pieces(c, whole))
            else:
                j = max(int(np.argmin(inside)), 1)
                exits[int(c)] = (probes[j - 1], probes[j], values[:, j])
    for c, (a, b, failing) in float_exits(search, exits, collisions).items():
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

    def tails(search: Search) -> Pieces:
        rows = np.flatnonzero(~np.isnan(tail_from) & (search.bad > covered))
        out = [search.pieces(c, line.cover(tail_from[c], float(n_last), search.longest))
               for c in rows]
        tail_from[rows] = np.nan
        return Pieces.join(out, functions.n_functions)

    return Pieces.join(pieces, functions.n_functions), tails


def deep_probes(search: Search, collisions: bool) -> Pieces:
    """Poses deep inside each violation of the charts that a contact left undecided.

    A chart whose first event is a contact (a touch, a crossing too close to call, or one
    whose place moves with interval parameters) is proven infeasible by any pose of the path
    where one of its functions is proven <= 0. The pose just past the floating-point crossing
    rarely is when the parameters are intervals (the crossing moves with the design); the
    probe where the function is most negative in floating point is the likeliest to be: for
    each such chart, that probe per failing function, to be enclosed as a point. They decide
    nothing unless proven (a point proven violated is a violation; one left undecided is no
    contact)."""
    functions, line = search.functions, search.path
    rows = np.flatnonzero(np.isfinite(search.first_open) & np.isinf(search.bad))
    if not rows.size or line.n_vertices < 2:
        return Pieces.empty(functions.n_functions)
    probes = _probes(line.cover(0.0, float(line.n_vertices - 1), search.longest))
    out = []
    for m in sorted({int(search.modes[c]) for c in rows}):
        values = functions.point_values(line.pose(probes)[0], m, collisions)  # (F, P)
        for c in rows[search.modes[rows] == m]:
            watched = np.flatnonzero(search.watched[c])
            failing = watched[values[watched].min(axis=1) < 0]
            for f in failing:
                only = np.zeros(functions.n_functions, dtype=bool)
                only[f] = True
                out.append(search.point(int(c), float(probes[np.argmin(values[f])]), only))
    return Pieces.join(out, functions.n_functions)


def _probes(boundaries: np.ndarray, total: int = _PROBES) -> np.ndarray:
    """The boundaries and evenly spread parameters inside each piece, about ``total`` in all:
    where the floating-point verdicts look for each chart's exit (a short dip inside one long
    piece shows between two probes)."""
    if len(boundaries) < 2:
        return boundaries
    per_piece = max(total // (len(boundaries) - 1), 1)
    fractions = np.arange(per_piece) / per_piece
    a, b = boundaries[:-1, None], boundaries[1:, None]
    return np.concatenate([(a + (b - a) * fractions[None]).ravel(), boundaries[-1:]])


def float_exits(search: Search, exits: dict, collisions: bool) -> dict:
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
