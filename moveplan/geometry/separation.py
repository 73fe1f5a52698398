"""Separation functions of planar bodies, over the arithmetic protocol.

For two bodies (points, segments, convex polygons, each inflated by a radius) this module gives a
short list of continuous functions of their vertex coordinates that are all > 0 exactly when the
two bodies are disjoint: touching counts as meeting, since bodies are closed sets. Because they
are written over :mod:`moveplan.core.arith`, the same functions give the floating-point verdict at a
configuration and guaranteed enclosures over a box of configurations.

- The *separating-axis gap* of two convex shapes is the largest, over candidate axes, of the gap
  between their projections: > 0 exactly when some axis separates them, which for convex planar
  shapes happens exactly when they are disjoint. The candidate axes are the edge normals of both
  shapes and, for a segment, its direction too (two collinear segments are separated only
  along it). The gaps along a segment's normal are orientation determinants, so a crossing is
  decided by the same signs as the classic orientation test.
- With radii r_a + r_b = R > 0 the cores must also be more than R apart: for disjoint convex
  planar shapes the distance is reached between a vertex of one and an edge of the other, so
  the second function is the least squared vertex-edge distance minus R^2.

Polygons must be convex and counter-clockwise. Values are in squared length units.
"""

from __future__ import annotations

from moveplan.core import arith
from moveplan.robots.base import Body

__all__ = ["pair_terms", "point_segment_distance2", "separating_gap"]


def _sub(p, q):
    return (p[0] - q[0], p[1] - q[1])


def _cross(u, v):
    return u[0] * v[1] - u[1] * v[0]


def _dot(u, v):
    if u is v:  # a squared length: tight on intervals ([-1, 2]^2 is [0, 4], not [-2, 4])
        return arith.sqr(u[0]) + arith.sqr(u[1])
    return u[0] * v[0] + u[1] * v[1]


def _two_sided(values):
    """max(min values, -max values): > 0 when all values are > 0 or all are < 0."""
    return arith.maximum(arith.minimum(*values), -arith.maximum(*values))


def _segment_gaps(a, b, points):
    """Two gaps of the points against the segment [a, b]: they lie strictly on one side of
    its line, and they project strictly outside [a, b] on its direction, all on one side (the
    vectors b - a and p - a computed once for both)."""
    d = _sub(b, a)
    rel = [_sub(p, a) for p in points]
    line = _two_sided([_cross(d, r) for r in rel])
    length2 = _dot(d, d)
    t = [_dot(d, r) for r in rel]
    along = arith.maximum(arith.minimum(*t) - length2, -arith.maximum(*t))
    return line, along


def _edge_gaps(polygon, points):
    """Per edge of a counter-clockwise convex polygon: the points all lie strictly outside it."""
    k = len(polygon)
    out = []
    for i in range(k):
        v, w = polygon[i], polygon[(i + 1) % k]
        e = _sub(w, v)
        out.append(arith.minimum(*[-_cross(e, _sub(p, v)) for p in points]))
    return out


def separating_gap(a: Body, b: Body):
    """The separating-axis gap of the cores of two bodies (radii ignored): > 0 iff disjoint.

    Two points are compared by their squared distance."""
    pa, pb = a.coordinates(), b.coordinates()
    kinds = (a.kind, b.kind)
    if kinds == ("point", "point"):
        gap = _sub(pa[0], pb[0])
        return _dot(gap, gap)
    gaps = []
    for shape, points, other in ((a, pa, pb), (b, pb, pa)):
        if shape.kind == "segment":
            gaps.extend(_segment_gaps(points[0], points[1], other))
        elif shape.kind == "polygon":
            gaps.extend(_edge_gaps(points, other))
    return arith.maximum(*gaps)


def point_segment_distance2(p, a, b):
    """Squared distance from point p to segment [a, b] (coordinate pairs)."""
    d = _sub(b, a)
    w = _sub(p, a)
    t = arith.minimum(arith.maximum(_dot(w, d) / _dot(d, d), 0.0), 1.0)
    gap = (w[0] - t * d[0], w[1] - t * d[1])
    return _dot(gap, gap)


def _edges(body: Body, points):
    if body.kind == "point":
        return []
    if body.kind == "segment":
        return [(points[0], points[1])]
    return [(points[i], points[(i + 1) % len(points)]) for i in range(len(points))]


def _vertex_edge_distance2(a: Body, b: Body):
    """min over (vertex of one, edge of the other) of the squared distance."""
    pa, pb = a.coordinates(), b.coordinates()
    values = []
    for points, body in ((pa, b), (pb, a)):
        for edge in _edges(body, pb if body is b else pa):
            values.extend(point_segment_distance2(p, *edge) for p in points)
    return arith.minimum(*values)


def pair_terms(a: Body, b: Body) -> list:
    """Functions that are all > 0 exactly when bodies ``a`` and ``b`` are disjoint.

    Planar bodies here; spatial ones (3 coordinates per vertex) are handled by
    :mod:`moveplan.geometry.separation3d`."""
    if len(a.coordinates()[0]) == 3:
        from moveplan.geometry.separation3d import pair_terms as spatial

        return spatial(a, b)
    radius = a.radius + b.radius
    if radius <= 0:
        return [separating_gap(a, b)]
    kinds = {a.kind, b.kind}
    if kinds == {"point"}:  # disks: the separating gap is the squared distance
        return [separating_gap(a, b) - radius * radius]
    if kinds == {"point", "segment"}:  # the point-segment distance is exact
        point, segment = (a, b) if a.kind == "point" else (b, a)
        p = point.coordinates()[0]
        s0, s1 = segment.coordinates()
        return [point_segment_distance2(p, s0, s1) - radius * radius]
    return [separating_gap(a, b), _vertex_edge_distance2(a, b) - radius * radius]
