"""The charts of a robot and the functions they watch, decided on points and proven on boxes.

A chart R_{s,sigma} (working mode s, sign sigma of det A) holds a pose X exactly when every one of
its *watched functions* is > 0 at X:

- ``reach``: the robot's functions that are > 0 where q_s(X) exists within the joint limits;
- ``serial``: s_j B_jj for every leg (no serial singularity);
- ``det``: sigma det A (no parallel singularity, the chart's sign);
- ``collision``: for every checked pair of bodies (body-body and body-obstacle), the functions
  of :func:`moveplan.geometry.separation.pair_terms` (the plain chart, collisions ignored, skips
  them).

The functions come from :meth:`ParallelManipulator.chart_terms`, written once over
:mod:`moveplan.core.arith`. :class:`ChartFunctions` evaluates them on floats (the floating-point
verdict at a pose) and on boxes, where each function is enclosed by the better of its natural
interval extension and its mean-value form f(m) + grad f(box) . (box - m), both rounded outward:
a sign read off such an enclosure is proven for every pose of the box. Three-valued logic then
decides the conditions: a chart holds a whole box when every function is proven > 0 there, and
misses it when one is proven <= 0 there; otherwise the box is undecided.
"""

from __future__ import annotations

import numpy as np

from moveplan.core import arith
from moveplan.core.arith import UNKNOWN
from moveplan.geometry.pairs import obstacle_names, plan_pairs
from moveplan.geometry.separation import pair_terms
from moveplan.regions.labels import corner_offsets
from moveplan.robots.base import Body, Obstacle, ParallelManipulator

__all__ = ["ChartFunctions", "obstacle_bodies"]


def _ccw(points):
    (ax, ay), (bx, by), (cx, cy) = points[:3]
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax) > 0


def obstacle_bodies(obstacles: tuple[Obstacle, ...], names: list[str]) -> list[list[Body]]:
    """Each obstacle as fixed convex bodies: a circle is a disk, a polygon its triangles (one
    piece when it is convex), all counter-clockwise; a 3-D obstacle the primitives of
    :func:`moveplan.robots.obstacles3d.obstacle_pieces`."""
    import shapely

    out = []
    for obstacle, name in zip(obstacles, names):
        if obstacle.spatial:
            from moveplan.robots.obstacles3d import obstacle_pieces

            out.append(obstacle_pieces(obstacle, name))
            continue
        if obstacle.kind == "circle":
            out.append([Body(name, "point", (tuple(float(c) for c in obstacle.center),),
                             float(obstacle.radius), frozenset(), fixed=True)])
            continue
        shape = shapely.Polygon(obstacle.points)
        if shape.equals(shape.convex_hull):
            hull = list(shape.exterior.coords)[:-1]
            pieces = [hull]
        else:
            pieces = [list(t.exterior.coords)[:3] for t in
                      shapely.get_parts(shapely.constrained_delaunay_triangles(shape))]
        bodies = []
        for piece in pieces:
            piece = [tuple(float(c) for c in p) for p in piece]
            if not _ccw(piece):
                piece = piece[::-1]
            bodies.append(Body(name, "polygon", tuple(piece), 0.0, frozenset(), fixed=True))
        out.append(bodies)
    return out


#: corner points evaluated per batch by the probe of :meth:`ChartFunctions.box_statuses`
_PROBE_POINTS = 1 << 17


class ChartFunctions:
    """Every chart of one robot, and the functions it watches.

    The F watched functions of a working mode are, in order: the robot's reach functions, its
    serial functions s_j B_jj, det A, -det A, then the separation terms of every checked pair
    (:attr:`pair_of_term` gives the pair of each). :attr:`names` names them.

    Parameters
    ----------
    robot:
        A manipulator that implements :meth:`~ParallelManipulator.chart_terms`.
    collisions:
        Watch collisions too (the free charts); ``False`` gives the plain charts only.
    """

    def __init__(self, robot: ParallelManipulator, collisions: bool = True) -> None:
        self.robot = robot
        self.n = robot.dof
        self.modes = [tuple(int(s) for s in m) for m in robot.working_modes()]
        self.collisions = collisions
        names = obstacle_names(robot)
        self._obstacles = obstacle_bodies(robot.obstacles, names) if collisions else []
        center = tuple(np.array([c]) for c in robot.workspace_bounds.mean(axis=1))
        terms = robot.chart_terms(center, self.modes[0])
        reference = list(terms.bodies)
        if collisions:
            self._pairs, self._obstacle_pairs = plan_pairs(reference, len(self._obstacles))
        else:
            self._pairs, self._obstacle_pairs = [], []
        #: the checked pairs of names (body-body, then body-obstacle)
        self.pairs = tuple((reference[i].name, reference[j].name) for i, j in self._pairs) + tuple(
            (reference[i].name, names[k]) for i, k in self._obstacle_pairs)
        self.n_reach, self.n_serial = len(terms.reach), len(terms.serial)
        self.first_collision = self.n_reach + self.n_serial + 2
        self._slices = []  # per pair: (first, stop) in the function list
        position = self.first_collision
        for p in range(len(self.pairs)):
            count = len(self._pair_values(reference, p))
            self._slices.append((position, position + count))
            position += count
        self.n_functions = position
        self._entries = self._plan_entries(reference)
        self.pair_of_term = np.concatenate(
            [np.full(b - a, p, dtype=np.int64) for p, (a, b) in enumerate(self._slices)]
            or [np.zeros(0, dtype=np.int64)])
        self.names = (tuple(f"reach{i}" for i in range(self.n_reach))
                      + tuple(f"serial{j}" for j in range(self.n_serial)) + ("det", "-det")
                      + tuple(f"{self.pairs[p][0]}/{self.pairs[p][1]}"
                              for p in self.pair_of_term))

    # ----------------------------------------------------------------------------- structure
    def _pair_values(self, bodies, p: int) -> list:
        if p < len(self._pairs):
            i, j = self._pairs[p]
            return pair_terms(bodies[i], bodies[j])
        i, k = self._obstacle_pairs[p - len(self._pairs)]
        out = []
        for piece in self._obstacles[k]:
            out.extend(pair_terms(bodies[i], piece))
        return out

    def _plan_entries(self, reference: list[Body]) -> list[tuple]:
        """Group the (body, body or obstacle piece) entries whose separation terms share one
        shape, so that each group is evaluated in one vectorized call: a list of
        (entries, terms per entry), each entry (first function, body i, other) with other a
        body index or an obstacle piece."""
        groups: dict[tuple, list] = {}
        for p, (a, _) in enumerate(self._slices):
            position = a
            if p < len(self._pairs):
                i, j = self._pairs[p]
                others = [(j, reference[j])]
            else:
                i, k = self._obstacle_pairs[p - len(self._pairs)]
                others = [(piece, piece) for piece in self._obstacles[k]]
            for other, body in others:
                count = len(pair_terms(reference[i], body))
                key = (reference[i].kind, len(reference[i].vertices), body.kind,
                       len(body.vertices), reference[i].radius + body.radius,
                       isinstance(other, Body))
                groups.setdefault(key, []).append((position, i, other))
                position += count
        return [(entries, len(pair_terms(reference[entries[0][1]],
                                         reference[entries[0][2]]
                                         if not isinstance(entries[0][2], Body)
                                         else entries[0][2])))
                for entries in groups.values()]

    def chart_functions(self, det_sign: int, collisions: bool) -> np.ndarray:
        """Indices of the functions one chart of a mode watches."""
        r = self.n_reach + self.n_serial
        idx = [*range(r), r if det_sign > 0 else r + 1]
        if collisions and self.collisions:
            idx += list(range(self.first_collision, self.n_functions))
        return np.array(idx, dtype=np.int64)

    # ------------------------------------------------------------------------------- points
    def values_at(self, coords: tuple, mode_index: int, collisions: bool = True) -> list:
        """Every watched function of one mode at ``coords`` (n coordinate arrays of any kind of
        the arithmetic protocol: floats, intervals, centred forms, mpmath object arrays), in
        the order of :attr:`names` (collision terms only with ``collisions``)."""
        terms = self.robot.chart_terms(tuple(coords), self.modes[mode_index])
        out = [*terms.reach, *terms.serial, terms.det, -terms.det]
        if collisions and self.collisions:
            for p in range(len(self._slices)):
                out.extend(self._pair_values(list(terms.bodies), p))
        return out

    def enclosures(self, lower: np.ndarray, upper: np.ndarray, mode_index: int
                   ) -> tuple[np.ndarray, np.ndarray]:
        """Proven enclosures (lo, hi), each (F, N), of every watched function of one mode on
        the boxes [lower, upper]: the natural interval extension intersected with the centred
        form."""
        lower = np.asarray(lower, dtype=float)
        upper = np.asarray(upper, dtype=float)
        N = len(lower)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            natural = self.values_at(arith.box(lower, upper), mode_index)
            centred = self.values_at(arith.Dual.variables(arith.box(lower, upper)), mode_index)
        lo = np.empty((len(natural), N))
        hi = np.empty_like(lo)
        mask = np.ones(N, dtype=bool)
        for f, (a, d) in enumerate(zip(natural, centred)):
            a = _rows_of(a, mask, N)
            if isinstance(d, arith.Dual):
                d = _rows_of(d._tight(d.value, d.center, d.grad).value, mask, N)
            else:
                d = _rows_of(d, mask, N)
            lo[f] = np.where(np.isnan(a.lo), np.nan, np.fmax(a.lo, d.lo))
            hi[f] = np.where(np.isnan(a.hi), np.nan, np.fmin(a.hi, d.hi))
        return lo, hi

    def point_values(self, X: np.ndarray, mode_index: int, collisions: bool = True
                     ) -> np.ndarray:
        """Floating-point values (F, N) of the watched functions at poses X (N, n); collision
        terms are NaN without ``collisions``."""
        X = np.asarray(X, dtype=float)
        N = len(X)
        out = np.full((self.n_functions, N), np.nan)
        coords = tuple(X[:, k] for k in range(self.n))
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            terms = self.robot.chart_terms(coords, self.modes[mode_index])
            r = self.n_reach + self.n_serial
            for f, v in enumerate((*terms.reach, *terms.serial, terms.det)):
                out[f] = v
            out[r + 1] = -out[r]
            if collisions and self.collisions:
                for p, (a, b) in enumerate(self._slices):
                    for f, v in zip(range(a, b), self._pair_values(terms.bodies, p)):
                        out[f] = v
        return out

    # -------------------------------------------------------------------------------- boxes
    def signs(self, mode_rows: np.ndarray) -> tuple:
        """The working-mode signs of each row, as n arrays (or constants for one mode)."""
        modes = np.asarray(self.modes, dtype=float)
        if len(modes) == 1:
            return tuple(float(s) for s in modes[0])
        return tuple(np.ascontiguousarray(modes[mode_rows, j]) for j in range(self.n))

    def box_statuses(self, lower: np.ndarray, upper: np.ndarray, mode_rows: np.ndarray,
                     needed: np.ndarray | None = None, directions: np.ndarray | None = None,
                     segments: tuple | None = None, probe: bool = False, recheck=None):
        """Proven statuses (R, F) int8 of the watched functions on boxes [lower, upper].

        Row r is box r in working mode ``mode_rows[r]`` (an index into :attr:`modes`), so one
        call covers any mix of boxes and modes. Only the entries marked in ``needed`` ((R, F)
        bool, default all) are evaluated; the others stay UNKNOWN. Each function is first
        enclosed by its natural interval extension; where that leaves its sign open, by the
        mean-value form f(m) + grad f(box) . (box - m), intersected with the natural one.

        With ``directions`` ((D, n) vectors), also returns an (R, F) int64 bitmask per entry:
        bit d set when the function is proven to increase along ``directions[d]`` on the whole
        box (from its gradient enclosure; only entries that needed the mean-value form, i.e.
        whose sign is still open, get bits).

        ``segments`` = (center_lower, center_upper, step_lower, step_upper, span_lower,
        span_upper), arrays (R, n) and (R,), says that the poses of row r that matter are
        c + tau d for one c in the center box, d in the step box and every tau in the span,
        all inside box r (a straight piece of a path). Such rows use the mean-value form along
        the segment, f(center) + (grad f(box) . d) span, which does not see the box's extent
        across the segment; rows whose span is NaN use the box form.

        With ``probe``, entries that the natural extension leaves open are first evaluated in
        floating point at the box's corners; where they take both signs (> 0 at one corner,
        <= 0 at another) no enclosure can decide them on this box, and the mean-value form is
        not computed for them (they stay UNKNOWN; a rounding that fakes a sign change only
        leaves an entry open, which is always sound). Not with ``directions``: those entries
        still need their slopes. ``recheck(status)``, called with the statuses the natural
        extension gave, returns the (R, F) entries still worth the mean-value form (an entry
        it drops stays UNKNOWN).
        """
        lower = np.ascontiguousarray(lower, dtype=float)
        upper = np.ascontiguousarray(upper, dtype=float)
        mode_rows = np.broadcast_to(np.asarray(mode_rows, dtype=np.int64), (len(lower),))
        R, F = len(lower), self.n_functions
        if needed is None:
            needed = np.ones((R, F), dtype=bool)
        status = np.full((R, F), UNKNOWN, dtype=np.int8)
        bits = None if directions is None else np.zeros((R, F), dtype=np.int64)
        signs = self.signs(mode_rows)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            self._natural(lower, upper, signs, needed, status)
            open_ = needed & (status == UNKNOWN)
            if recheck is not None:
                open_ &= recheck(status)
            if probe and directions is None:
                open_ &= ~self._straddling(lower, upper, mode_rows, open_)
            self._mean_value(lower, upper, signs, open_, status, directions, bits, segments)
        return status, bits

    def _straddling(self, lower, upper, mode_rows, entries) -> np.ndarray:
        """(R, F) bool: the ``entries`` whose floating-point values at the corners of their
        box take both signs (> 0 somewhere, <= 0 elsewhere; NaN counts as neither)."""
        out = np.zeros_like(entries)
        rows = np.flatnonzero(entries.any(axis=1))
        if not rows.size:
            return out
        n, F = self.n, self.n_functions
        corners = corner_offsets(n).astype(bool)  # (2^n, n)
        collisions = bool(entries[rows, self.first_collision:].any())
        modes = mode_rows[rows]
        block = max(1, _PROBE_POINTS >> n)  # rows per batch: a bounded number of points
        for m in np.unique(modes):
            of_mode = rows[modes == m]
            for start in range(0, of_mode.size, block):
                pick = of_mode[start:start + block]
                points = np.where(corners[None], upper[pick][:, None, :],
                                  lower[pick][:, None, :]).reshape(-1, n)
                values = self.point_values(points, int(m), collisions).reshape(F, len(pick),
                                                                               -1)
                both = (values > 0).any(axis=2) & (values <= 0).any(axis=2)  # (F, rows)
                out[pick] = both.T & entries[pick]
        return out

    def _evaluate(self, coords, signs, rows: np.ndarray, needed: np.ndarray, store) -> None:
        """Evaluate the needed functions on ``rows``; ``store(f, rows, mask, value)`` gets each
        function's values on ``rows`` and the mask of the rows that need it."""
        rows = rows[needed[rows].any(axis=1)]
        if not rows.size:
            return
        local = needed[rows]
        terms = self.robot.chart_terms(tuple(arith.take(c, rows) for c in coords),
                                       tuple(arith.take(s, rows) for s in signs))
        r = self.n_reach + self.n_serial
        for f, value in enumerate((*terms.reach, *terms.serial)):
            if local[:, f].any():
                store(f, rows, local[:, f], value)
        if local[:, r].any():
            store(r, rows, local[:, r], terms.det)
        if local[:, r + 1].any():
            store(r + 1, rows, local[:, r + 1], -terms.det)
        if not local[:, self.first_collision:].any():
            return
        bodies = terms.bodies
        for entries, count in self._entries:
            picks, used = [], []
            for first, i, other in entries:
                pick = np.flatnonzero(local[:, first:first + count].any(axis=1))
                if pick.size:
                    picks.append(pick)
                    used.append((first, i, other))
            if not used:
                continue
            lengths = [len(pick) for pick in picks]
            radius = coords[0].radius if isinstance(coords[0], arith.Dual) else None
            if radius is not None:
                radius = tuple(arith.take(r, rows) for r in radius)
            side_a = _joined([bodies[i] for _, i, _ in used], picks, lengths, radius)
            side_b = _joined([o if isinstance(o, Body) else bodies[o] for _, _, o in used],
                             picks, lengths, radius)
            values = pair_terms(side_a, side_b)
            offsets = np.concatenate([[0], np.cumsum(lengths)])
            for (first, _, _), pick, start, stop in zip(used, picks, offsets[:-1], offsets[1:]):
                part = np.arange(start, stop)
                for t, value in enumerate(values):
                    f = first + t
                    store(f, rows[pick], local[pick, f], arith.take(value, part))

    def _natural(self, lower, upper, signs, needed, status) -> None:
        def store(f, rows, mask, value):
            signs3 = np.broadcast_to(arith.sign3(value), rows.shape)
            status[rows[mask], f] = signs3[mask]

        self._evaluate(arith.box(lower, upper), signs, np.arange(len(lower)), needed, store)

    def _mean_value(self, lower, upper, signs, needed, status, directions, bits,
                    segments=None) -> None:
        rows = np.flatnonzero(needed.any(axis=1))
        if not rows.size:
            return
        if directions is not None:
            vectors = np.asarray(directions, dtype=float)
            weights = np.left_shift(np.int64(1), np.arange(len(vectors), dtype=np.int64))
        along, centre = None, {}
        if segments is not None:
            c_lo, c_hi, d_lo, d_hi, s_lo, s_hi = (np.asarray(a, dtype=float) for a in segments)
            along = ~np.isnan(s_lo)
            if along[rows].any():
                step = arith.box(np.where(along[:, None], d_lo, 0.0),
                                 np.where(along[:, None], d_hi, 0.0))
                span = arith.Interval(np.where(along, s_lo, 0.0), np.where(along, s_hi, 0.0))

                def store_centre(f, rows_f, mask, value):
                    value = _rows_of(value, mask, len(mask))
                    lo = np.full(len(lower), np.nan)
                    hi = np.full(len(lower), np.nan)
                    lo[rows_f[mask]], hi[rows_f[mask]] = value.lo, value.hi
                    centre[f] = (lo, hi)

                centres = arith.box(np.where(along[:, None], c_lo, lower),
                                    np.where(along[:, None], c_hi, upper))
                self._evaluate(centres, signs, rows[along[rows]], needed, store_centre)
            else:
                along = None

        def store(f, rows_f, mask, value):
            rows_f = rows_f[mask]
            if isinstance(value, arith.Dual):
                if not mask.all():  # the rows that need f first: the form costs per row
                    value = arith.take(value, np.flatnonzero(mask))
                    mask = np.ones(rows_f.size, dtype=bool)
                value = value._tight(value.value, value.center, value.grad)
                enclosure = _rows_of(value.value, mask, len(mask))
                if along is not None and f in centre and along[rows_f].any():
                    # along a segment: f(centre) + (grad f . d) span
                    slope = 0.0
                    for k in range(self.n):
                        slope = slope + _rows_of(value.grad[k], mask, len(mask)) * \
                            arith.take(step[k], rows_f)
                    lo, hi = centre[f]
                    on_segment = arith.Interval(lo[rows_f], hi[rows_f]) + slope * \
                        arith.take(span, rows_f)
                    pick = along[rows_f] & ~np.isnan(on_segment.lo)
                    enclosure = arith.Interval(
                        np.where(pick, np.fmax(enclosure.lo, on_segment.lo), enclosure.lo),
                        np.where(pick, np.fmin(enclosure.hi, on_segment.hi), enclosure.hi))
                if bits is not None:
                    # lower bound of grad . v for every direction v
                    slope = np.zeros((rows_f.size, len(vectors)))
                    for k in range(self.n):
                        g = _rows_of(value.grad[k], mask, len(mask))
                        v = vectors[:, k]
                        slope += np.where(v > 0, v, 0.0) * np.nan_to_num(g.lo, nan=-np.inf)[
                            :, None]
                        slope += np.where(v < 0, v, 0.0) * np.nan_to_num(g.hi, nan=np.inf)[
                            :, None]
                    bits[rows_f, f] = ((np.nan_to_num(slope, nan=-1.0) > 0) * weights).sum(
                        axis=1)
            else:  # a constant function never changes sign: no direction needed
                enclosure = _rows_of(value, mask, len(mask))
            status[rows_f, f] = arith.sign3(enclosure)

        self._evaluate(arith.Dual.variables(arith.box(lower, upper)), signs, rows, needed,
                       store)


def _joined(bodies: list[Body], picks: list[np.ndarray], lengths: list[int],
            radius: tuple | None) -> Body:
    """One body whose vertex coordinates are those of ``bodies[e]`` at rows ``picks[e]``, one
    after the other (the bodies share a kind and a vertex count). With ``radius`` (the box
    half-widths of the rows, for centred forms) constant coordinates become centred forms
    over their own rows' boxes, so that every part keeps its true box."""
    first = bodies[0]

    def part(value, pick):
        value = arith.take(value, pick)
        if radius is None:
            return value
        return arith.lift(value, tuple(arith.take(r, pick) for r in radius))

    vertices = tuple(
        tuple(arith.concat([part(b.vertices[v][d], pick) for b, pick in zip(bodies, picks)],
                           lengths) for d in range(len(first.vertices[v])))
        for v in range(len(first.vertices)))
    return Body(first.name, first.kind, vertices, bodies[0].radius, first.joints, first.layer,
                first.thickness, first.fixed)


def _rows_of(value, mask: np.ndarray, size: int) -> arith.Interval:
    """The masked rows of an interval (or float) value of ``size`` rows, as an Interval."""
    if arith.is_interval(value):
        lo, hi = np.asarray(value.lo, dtype=float), np.asarray(value.hi, dtype=float)
    else:
        lo = hi = np.asarray(value, dtype=float)
    lo, hi = np.broadcast_to(lo, (size,)), np.broadcast_to(hi, (size,))
    if not mask.all():  # (every row: no copy by a boolean index)
        lo, hi = lo[mask], hi[mask]
    return arith.Interval(np.ascontiguousarray(lo), np.ascontiguousarray(hi))
