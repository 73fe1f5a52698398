"""Separation functions of spatial bodies, over the arithmetic protocol.

For two bodies in space this module gives a short list of continuous functions of their vertex
coordinates that are all > 0 exactly when the two are disjoint (bodies are closed: touching
counts as meeting). Written over :mod:`moveplan.core.arith` with ``+ - * /``, squares, square roots
and min / max only, the same functions give the floating-point verdict at a configuration and
guaranteed enclosures over a box of configurations. Values are in squared length units.

The primitives, and why each list is exact:

- ``point`` (a sphere of the body's radius) and ``segment`` (a capsule): two of them are
  disjoint when the squared distance of their cores exceeds (r_a + r_b)^2. The distance of two
  segments is Ericson's clamped closest pair written without branches (s from the lines' closest
  points, clamped; t the best for that s, clamped; s the best for that t, clamped): every step
  keeps a pair of points of the segments, and the last two reach the closest pair (parallel
  segments, where the lines' parameter is 0 / 0, reach it from any s in [0, 1]). Its value is
  raised to three projection lower bounds (along the differences of the segments' ends and
  midpoints), which changes no value but keeps enclosures tight where both segments' ends move
  together (the Delta's forearms, closest at their platform ends).
- ``boxes`` (a union of oriented boxes, each a centre c and three orthogonal half-axis vectors;
  radius 0): a segment is disjoint from a box exactly when one of the 6 axes a_k, d x a_k
  separates their projections (the separating-axis theorem: these are the facet normals of the
  box minus the segment); two boxes when one of their 15 axes does. A capsule is more than r
  away from a box exactly when they are disjoint and the least of the endpoint-to-box and
  segment-to-edge distances exceeds r: if the closest point of the segment is inside it and
  the box's is inside a face, the segment is parallel to that face, and sliding along it
  reaches an endpoint or a point above an edge at the same distance. A sphere's distance to a
  box is the clamp formula. A union is disjoint from a body when each of its boxes is.
- ``plate`` (a flat, centrally symmetric convex polygon, vertex i + k/2 opposite vertex i,
  swept by a sphere of the body's radius: the Delta's base and platform) and ``triangle`` (a
  triangle of a mesh surface, radius 0) are flat convex polygons P with a radius. Another body
  is more than R = r_a + r_b from P exactly when it misses the prism P x [-R, R] n (the
  separating axes of the two convex polytopes: their face normals and the cross products of
  their edge directions; a plate's opposite edges give the same axes) and every edge of P is a
  capsule of radius R clear of it (P + ball(R) is that prism and those edge capsules). A
  segment or a sphere is then one more segment- or point-to-edge distance; a box the capsule-box
  test per edge; another polygon the same test for each of its edges against P.

Every pair of primitives is guarded by their bounding balls (see :func:`_lazy`): where those
are proven apart, the functions are not computed and take a positive stand-in, so separation
functions must be read by their sign, never by their value.

Discs and cylinders are not primitives: a segment's distance to a circle is a root of a
quartic, with no closed form over these operations. Spatial robots model them with plates and
circumscribed prisms (:mod:`moveplan.robots.delta`, :mod:`moveplan.robots.obstacles3d`).

Not covered (a ``ValueError``): boxes with a radius, and pairs of two fixed environment pieces
(never checked).
"""

from __future__ import annotations

import numpy as np

from moveplan.core import arith
from moveplan.robots.base import Body

__all__ = ["box_box_gap", "pair_terms", "point_box_distance2", "point_segment_distance2",
           "segment_box_gap", "segment_distance2"]


# ------------------------------------------------------------------------------ vector helpers
def _sub(p, q):
    return (p[0] - q[0], p[1] - q[1], p[2] - q[2])


def _add(p, q):
    return (p[0] + q[0], p[1] + q[1], p[2] + q[2])


def _dot(u, v):
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def _norm2(u):
    return arith.sqr(u[0]) + arith.sqr(u[1]) + arith.sqr(u[2])


def _cross(u, v):
    return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


def _scale(u, k):
    return (u[0] * k, u[1] * k, u[2] * k)


def _abs(x):
    return arith.maximum(x, -x)


def _clamp01(t):
    return arith.minimum(arith.maximum(t, 0.0), 1.0)


def _ratio(num, den):
    """num / den; on plain floats 0 where den == 0 (the parallel case, where any value in
    [0, 1] serves), on intervals and centred forms the enclosing quotient (unbounded, hence
    clamped to [0, 1], where den may vanish)."""
    if isinstance(num, arith.Dual) or isinstance(den, arith.Dual) or arith.is_interval(
            num) or arith.is_interval(den):
        return num / den
    num = np.asarray(num, dtype=float)
    den = np.asarray(den, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)


# ---------------------------------------------------------------------------- lazy evaluation
def _lazy(guard, exact, points) -> list:
    """``exact(*points)`` (a list of functions) on the rows where ``guard`` is not proven > 0;
    elsewhere every function is replaced by the lower end of the guard (on intervals the
    enclosure [guard, +inf), on centred forms with an unbounded gradient).

    The guard is > 0 only where the two bodies' bounding balls are apart, where every
    separation function is > 0 too: the stand-in has the exact sign, and only signs are read
    from separation functions. Far-apart bodies are settled by a handful of operations
    instead of a full distance or separating-axis test."""
    lo = np.asarray(arith.lower(guard), dtype=float)
    if lo.ndim == 0 or not (lo > 0).any():
        return exact(*points)
    far = lo > 0
    rows = np.flatnonzero(~far)
    if rows.size:
        subs = exact(*arith.take_points(points, rows))
        return [_scatter(sub, rows, far, lo, guard) for sub in subs]
    count = len(exact(*arith.take_points(points, np.arange(1))))
    return [_scatter(None, rows, far, lo, guard) for _ in range(count)]


def _fill(part, rows, far_lo, far_hi, size):
    """Interval (or float array) of ``size`` rows: ``part`` on ``rows``, [far_lo, far_hi]
    elsewhere."""
    lo = np.empty(size)
    hi = np.empty(size)
    keep = np.ones(size, dtype=bool)
    keep[rows] = False
    lo[keep], hi[keep] = far_lo[keep], far_hi[keep]
    if rows.size:
        lo[rows] = np.broadcast_to(arith.lower(part), rows.shape)
        hi[rows] = np.broadcast_to(arith.upper(part), rows.shape)
    return lo, hi


def _scatter(sub, rows, far, lo, bound):
    size = len(far)
    inf = np.full(size, np.inf)
    if isinstance(bound, arith.Dual):
        def part(name, k=None):
            if sub is None:
                return 0.0
            value = getattr(sub, name) if k is None else getattr(sub, name)[k]
            return value

        value = arith.Interval(*_fill(part("value"), rows, lo, inf, size))
        center = arith.Interval(*_fill(part("center"), rows, lo, inf, size))
        grad = tuple(arith.Interval(*_fill(part("grad", k), rows, -inf, inf, size))
                     for k in range(len(bound.grad)))
        return arith.Dual(value, center, grad, bound.radius)
    if arith.is_interval(bound):
        return arith.Interval(*_fill(sub, rows, lo, inf, size))
    return _fill(sub, rows, lo, lo, size)[0]


def _midpoint(p, q):
    return (0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]), 0.5 * (p[2] + q[2]))


def _half_length(p, q):
    return 0.5 * arith.sqrt(_norm2(_sub(q, p)))


def _box_reach(box):
    return arith.sqrt(_norm2(box[1][0]) + _norm2(box[1][1]) + _norm2(box[1][2]))


# ------------------------------------------------------------------------------- distances
def point_segment_distance2(p, a, b):
    """Squared distance from point p to the segment [a, b] (coordinate triples; a != b)."""
    d = _sub(b, a)
    w = _sub(p, a)
    t = _clamp01(_dot(w, d) / _norm2(d))
    return _norm2(_sub(w, _scale(d, t)))


def segment_distance2(p1, q1, p2, q2):
    """Squared distance between the segments [p1, q1] and [p2, q2] (non-degenerate).

    The closest pair, clamped in turn: s from the lines' closest points (any value in [0, 1]
    where the segments are parallel), t the best for that s, then s the best for that t. Each
    step keeps a pair of points of the segments, so the value never falls below the distance,
    and the last two steps reach it: where the best t for s is inside [0, 1] the pair (s, t) is
    already the closest one (s is the lines' optimum clamped, and for parallel segments every
    s has a closest partner), and where t is clamped to an end, s becomes the point nearest
    that end, the closest pair."""
    d1, d2, r = _sub(q1, p1), _sub(q2, p2), _sub(p1, p2)
    a, e, b = _norm2(d1), _norm2(d2), _dot(d1, d2)
    c, f = _dot(d1, r), _dot(d2, r)
    s = _clamp01(_ratio(b * f - c * e, a * e - arith.sqr(b)))
    t = _clamp01((b * s + f) / e)
    s = _clamp01((b * t - c) / a)
    return _norm2(_sub(_add(r, _scale(d1, s)), _scale(d2, t)))


def _projection_bound(first, second, u, R2, extent=0.0):
    """A lower bound of dist(first, second)^2 - R2 from the gap of the two point sets'
    projections onto the direction u (``second`` widened by ``extent`` on both sides, for a
    box given by its centre): gap^2 / max(|u|^2, tiny) (a larger denominator only lowers the
    bound). The gap is taken over the differences of the points, pair by pair, so that
    offsets that do not change inside a box (ends moving together) stay exact in the centred
    forms."""
    t = [_dot(u, _sub(x, y)) for x in first for y in second]
    gap = arith.maximum(arith.minimum(*t), -arith.maximum(*t)) - extent
    return arith.sqr(arith.maximum(gap, 0.0)) / arith.maximum(_norm2(u), 1e-300) - R2


def _capsule_capsule(p1, q1, p2, q2, R2):
    """segment_distance2 - R2, raised to the best of three projection lower bounds (along the
    differences of the segments' first ends, last ends and midpoints).

    The value is the same (a lower bound never exceeds it), but its enclosures are far
    tighter where the segments' ends move together: the Delta's forearms, whose lower ends
    keep fixed offsets on the platform, are nearly parallel and closest at those ends."""
    first, second = (p1, q1), (p2, q2)
    bounds = [_projection_bound(first, second, _sub(q1, q2), R2),
              _projection_bound(first, second, _sub(p1, p2), R2),
              _projection_bound(first, second, _sub(_add(p1, q1), _add(p2, q2)), R2)]
    return arith.maximum(segment_distance2(p1, q1, p2, q2) - R2, *bounds)


def _capsule_box(p, q, box, R2):
    """min(endpoint-to-box, segment-to-edge distances^2) - R2: the capsule's clearance where
    the segment misses the box (see the module docstring), raised to projection lower bounds
    along the box's axes and the centre line."""
    c, axes = box
    exact = arith.minimum(point_box_distance2(p, box), point_box_distance2(q, box),
                          *[segment_distance2(p, q, e0, e1) for e0, e1 in _box_edges(box)]) - R2
    bounds = []
    for k, a in enumerate(axes):
        extent = _norm2(a)
        for j, other in enumerate(axes):
            if j != k:
                extent = extent + _abs(_dot(a, other))
        bounds.append(_projection_bound((p, q), (c,), a, R2, extent))
    return arith.maximum(exact, *bounds)


def _boxes_of(body: Body) -> list[tuple]:
    """The boxes of a ``boxes`` body: (centre, (a1, a2, a3)) per box."""
    v = body.coordinates()
    if len(v) % 4:
        raise ValueError(f"body {body.name!r}: a boxes body has 4 vertices per box")
    return [(v[i], (v[i + 1], v[i + 2], v[i + 3])) for i in range(0, len(v), 4)]


def point_box_distance2(p, box):
    """Squared distance from point p to the box (centre, (a1, a2, a3)): with w_k = (p - c) . a_k
    and h_k^2 = a_k . a_k, sum_k max(|w_k| - h_k^2, 0)^2 / h_k^2."""
    c, axes = box
    w = _sub(p, c)
    total = 0.0
    for a in axes:
        h2 = _norm2(a)
        total = total + arith.sqr(arith.maximum(_abs(_dot(w, a)) - h2, 0.0)) / h2
    return total


def _box_edges(box) -> list[tuple]:
    c, axes = box
    out = []
    for k in range(3):
        i, j = [m for m in range(3) if m != k]
        for si in (1.0, -1.0):
            for sj in (1.0, -1.0):
                mid = _add(c, _add(_scale(axes[i], si), _scale(axes[j], sj)))
                out.append((_sub(mid, axes[k]), _add(mid, axes[k])))
    return out


def segment_box_gap(p, q, box):
    """Separating-axis gap of the segment [p, q] and the box: > 0 iff they are disjoint."""
    c, axes = box
    d = _sub(q, p)
    twice = _sub(_add(p, q), _scale(c, 2.0))  # 2 (midpoint - centre)
    gaps = []
    for k, a in enumerate(axes):  # u = a_k: the box's extent is |a_k|^2
        radius = _norm2(a) + 0.5 * _abs(_dot(d, a))
        for j, other in enumerate(axes):
            if j != k:
                radius = radius + _abs(_dot(a, other))
        gaps.append(0.5 * _abs(_dot(twice, a)) - radius)
    for k, a in enumerate(axes):  # u = d x a_k: the segment projects to a point
        u = _cross(d, a)
        radius = 0.0
        for j, other in enumerate(axes):
            if j != k:
                radius = radius + _abs(_dot(u, other))
        gaps.append(0.5 * _abs(_dot(twice, u)) - radius)
    return arith.maximum(*gaps)


def box_box_gap(first, second):
    """Separating-axis gap of two boxes (15 axes): > 0 iff they are disjoint."""
    (c1, axes1), (c2, axes2) = first, second
    delta = _sub(c2, c1)
    gaps = []

    def extent(u, axes, skip=None, own=None):
        total = 0.0 if own is None else own
        for j, a in enumerate(axes):
            if j != skip:
                total = total + _abs(_dot(u, a))
        return total

    for k, a in enumerate(axes1):
        gaps.append(_abs(_dot(delta, a)) - extent(a, axes1, k, _norm2(a)) - extent(a, axes2))
    for k, b in enumerate(axes2):
        gaps.append(_abs(_dot(delta, b)) - extent(b, axes1) - extent(b, axes2, k, _norm2(b)))
    for i, a in enumerate(axes1):
        for j, b in enumerate(axes2):
            u = _cross(a, b)
            gaps.append(_abs(_dot(delta, u)) - extent(u, axes1, i) - extent(u, axes2, j))
    return arith.maximum(*gaps)


def _separated(lo_a, hi_a, lo_b, hi_b):
    """Gap of the projections [lo_a, hi_a] and [lo_b, hi_b]: > 0 iff they are disjoint."""
    return arith.maximum(lo_b - hi_a, lo_a - hi_b)


class _Shape:
    """A convex polytope for the separating-axis test: its projection onto an axis u (support),
    its face normals and its edge directions."""

    def __init__(self, support, faces, edges) -> None:
        self.support, self.faces, self.edges = support, faces, edges


def _segment_shape(p, q) -> _Shape:
    def support(u):
        up, uq = _dot(u, p), _dot(u, q)
        return arith.minimum(up, uq), arith.maximum(up, uq)

    return _Shape(support, [], [_sub(q, p)])


def _box_shape(box) -> _Shape:
    c, axes = box

    def support(u):
        centre = _dot(u, c)
        extent = _abs(_dot(u, axes[0])) + _abs(_dot(u, axes[1])) + _abs(_dot(u, axes[2]))
        return centre - extent, centre + extent

    return _Shape(support, list(axes), list(axes))


def _polygon_frame(polygon):
    k = len(polygon)
    edges = [_sub(polygon[(i + 1) % k], polygon[i]) for i in range(k)]
    n = _cross(edges[0], _sub(polygon[2], polygon[0]))
    return edges, n, arith.sqrt(_norm2(n))


class _Polygon(tuple):
    """The vertices of a flat convex polygon; ``symmetric`` when it is centrally symmetric
    (vertex i + k/2 opposite vertex i, as a plate's), whose opposite edges are parallel."""

    symmetric = False


def _polygon(points, symmetric: bool) -> _Polygon:
    out = _Polygon(points)
    out.symmetric = symmetric
    return out


def _prism_shape(polygon, radius: float) -> _Shape:
    """The flat convex polygon thickened to the prism polygon x [-radius, radius] n (for a
    centrally symmetric polygon the opposite edges give the same axes: half of them serve)."""
    edges, n, n_length = _polygon_frame(polygon)
    if getattr(polygon, "symmetric", False):
        edges = edges[: len(edges) // 2]

    def support(u):
        t = [_dot(u, v) for v in polygon]
        lo, hi = arith.minimum(*t), arith.maximum(*t)
        if radius > 0:
            thick = radius * _abs(_dot(u, n)) / n_length
            lo, hi = lo - thick, hi + thick
        return lo, hi

    # n is an edge direction of the prism (and of the flat polygon seen as a degenerate one)
    return _Shape(support, [n] + [_cross(n, e) for e in edges], [*edges, n])


def _sat(first: _Shape, second: _Shape):
    """Separating-axis gap of two convex polytopes: > 0 iff they are disjoint (the axes are
    their face normals and the cross products of their edge directions)."""
    axes = first.faces + second.faces + [_cross(e, f) for e in first.edges
                                         for f in second.edges]
    gaps = []
    for u in axes:
        lo_a, hi_a = first.support(u)
        lo_b, hi_b = second.support(u)
        gaps.append(_separated(lo_a, hi_a, lo_b, hi_b))
    return arith.maximum(*gaps)


def _point_outside_prism(p, polygon, radius: float):
    """> 0 iff p lies outside the prism polygon x [-radius, radius] n (the faces' functions
    are scaled by |n| and |e_k|)."""
    edges, n, n_length = _polygon_frame(polygon)
    height = _dot(n, _sub(p, polygon[0]))
    values = [height - radius * n_length, -height - radius * n_length]
    for v, e in zip(polygon, edges):  # outward side normals e x n (counter-clockwise about n)
        values.append(_dot(_cross(e, n), _sub(p, v)))
    return arith.maximum(*values)


def _polygon_edges(polygon) -> list[tuple]:
    k = len(polygon)
    return [(polygon[i], polygon[(i + 1) % k]) for i in range(k)]


def _centroid(polygon):
    k = len(polygon)
    return tuple(sum(v[c] for v in polygon) * (1.0 / k) for c in range(3))


def _polygon_reach(polygon, centre):
    return arith.sqrt(arith.maximum(*[_norm2(_sub(v, centre)) for v in polygon]))


def _segment_polygon_terms(p, q, polygon, radius: float) -> list:
    """A segment more than ``radius`` from a flat convex polygon: it misses the prism
    polygon x [-radius, radius] n and every edge capsule."""
    out = [_sat(_segment_shape(p, q), _prism_shape(polygon, radius))]
    if radius > 0:
        out.append(_capsule_polygon(p, q, polygon, radius * radius))
    return out


def _capsule_polygon(p, q, polygon, R2):
    """The least segment-to-edge distance^2 - R2, raised to projection lower bounds along the
    polygon's normal and the centre line."""
    _, n, _ = _polygon_frame(polygon)
    exact = arith.minimum(*[segment_distance2(p, q, a, b) for a, b in _polygon_edges(polygon)])
    along = _sub(_centroid(polygon), _midpoint(p, q))
    return arith.maximum(exact - R2, _projection_bound((p, q), polygon, n, R2),
                         _projection_bound((p, q), polygon, along, R2))


def _point_polygon_terms(p, polygon, radius: float) -> list:
    out = [_point_outside_prism(p, polygon, radius)]
    if radius > 0:
        out.append(arith.minimum(*[point_segment_distance2(p, a, b)
                                   for a, b in _polygon_edges(polygon)]) - radius * radius)
    return out


def _polygon_polygon_terms(first, second, radius: float) -> list:
    """Two flat convex polygons more than ``radius`` apart: ``first`` misses the prism of
    ``second`` and every edge of ``second`` is more than ``radius`` from ``first``."""
    out = [_sat(_prism_shape(first, 0.0), _prism_shape(second, radius))]
    for a, b in _polygon_edges(second):
        out.extend(_segment_polygon_terms(a, b, first, radius))
    return out


def _box_polygon_terms(box, polygon, radius: float) -> list:
    """A box more than ``radius`` from a flat convex polygon: it misses the polygon's prism and
    each edge of the polygon is a capsule of that radius clear of the box."""
    out = [_sat(_box_shape(box), _prism_shape(polygon, radius))]
    if radius > 0:
        R2 = radius * radius
        for a, b in _polygon_edges(polygon):
            out.append(segment_box_gap(a, b, box))
            out.append(_capsule_box(a, b, box, R2))
    return out


# ------------------------------------------------------------------------------------ pairs
_ORDER = {"point": 0, "segment": 1, "boxes": 2, "plate": 3, "triangle": 3}


def _primitives(body: Body) -> list[tuple]:
    """(kind, points, centre, reach) per convex primitive of a body: a ``boxes`` body gives one
    per box (points: centre and half-axes), the others themselves; reach bounds the distance
    of the primitive's core from its centre."""
    v = body.coordinates()
    if body.kind == "point":
        return [("point", v, v[0], 0.0)]
    if body.kind == "segment":
        return [("segment", v, _midpoint(*v), _half_length(*v))]
    if body.kind == "boxes":
        return [("boxes", box[:1] + box[1], box[0], _box_reach(box)) for box in
                [(c, axes) for c, axes in _boxes_of(body)]]
    centre = _centroid(v)
    return [(body.kind, v, centre, _polygon_reach(v, centre))]


def pair_terms(a: Body, b: Body) -> list:
    """Functions that are all > 0 exactly when the spatial bodies ``a`` and ``b`` are disjoint
    (see the module docstring for the kinds).

    Each pair of primitives is guarded by the separation of their bounding balls: where that
    is proven, its functions are not computed (see :func:`_lazy`)."""
    if _ORDER.get(a.kind, 9) > _ORDER.get(b.kind, 9):
        a, b = b, a
    for body in (a, b):
        if body.kind not in _ORDER:
            raise ValueError(f"body {body.name!r}: kind {body.kind!r} has no 3-D separation "
                             f"functions (allowed: {', '.join(_ORDER)})")
        if body.kind == "boxes" and body.radius:
            raise ValueError(f"body {body.name!r}: a boxes body takes no radius")
    radius = a.radius + b.radius
    out = []
    for kind_a, points_a, centre_a, reach_a in _primitives(a):
        for kind_b, points_b, centre_b, reach_b in _primitives(b):
            guard = _norm2(_sub(centre_a, centre_b)) - arith.sqr(reach_a + reach_b + radius)
            split = len(points_a)

            def exact(*points, kinds=(kind_a, kind_b), split=split):
                return _primitive_terms(kinds, points[:split], points[split:], radius)

            out.extend(_lazy(guard, exact, (*points_a, *points_b)))
    return out


def _primitive_terms(kinds, pa, pb, radius: float) -> list:
    """The separation functions of two convex primitives (``boxes`` here: one box, points
    centre and half-axes)."""
    if kinds[0] in ("plate", "triangle"):
        pa = _polygon(pa, kinds[0] == "plate")
    if kinds[1] in ("plate", "triangle"):
        pb = _polygon(pb, kinds[1] == "plate")
    kinds = tuple("polygon" if k in ("plate", "triangle") else k for k in kinds)
    R2 = radius * radius
    if kinds == ("point", "point"):
        return [_norm2(_sub(pa[0], pb[0])) - R2]
    if kinds == ("point", "segment"):
        return [point_segment_distance2(pa[0], pb[0], pb[1]) - R2]
    if kinds == ("segment", "segment"):
        return [_capsule_capsule(pa[0], pa[1], pb[0], pb[1], R2)]
    if kinds == ("point", "boxes"):
        return [point_box_distance2(pa[0], (pb[0], pb[1:])) - R2]
    if kinds == ("segment", "boxes"):
        box = (pb[0], pb[1:])
        out = [segment_box_gap(pa[0], pa[1], box)]
        if radius > 0:
            out.append(_capsule_box(pa[0], pa[1], box, R2))
        return out
    if kinds == ("boxes", "boxes"):
        return [box_box_gap((pa[0], pa[1:]), (pb[0], pb[1:]))]
    if kinds == ("point", "polygon"):
        return _point_polygon_terms(pa[0], pb, radius)
    if kinds == ("segment", "polygon"):
        return _segment_polygon_terms(pa[0], pa[1], pb, radius)
    if kinds == ("boxes", "polygon"):
        return _box_polygon_terms((pa[0], pa[1:]), pb, radius)
    if kinds == ("polygon", "polygon"):
        return _polygon_polygon_terms(pa, pb, radius)
    raise ValueError(f"no separation functions for a {kinds[0]} and a {kinds[1]}")
