"""Internal and external collisions of a manipulator's bodies, vectorized over configurations.

Bodies are closed sets: touching counts as colliding. Two bodies that share a joint meet there by
construction and are not checked against each other (docs/design.md, zero-thickness rule); bodies in
layers that do not overlap never meet. Every body is checked against every obstacle.

The numpy backend (:class:`CollisionChecker`) handles planar bodies (segments/capsules,
points/disks, convex polygons) and obstacles (circles, simple polygons) for (N, n) batches. The
python-fcl backend (:class:`FCLCollisionChecker`) builds 3-D shapes and serves spatial robots and
layered planar robots; it loops over configurations in Python, as fcl has no batch API.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from moveplan.geometry.pairs import CollisionReport, obstacle_names, plan_pairs
from moveplan.robots.base import Body, Obstacle, ParallelManipulator

__all__ = [
    "CollisionChecker",
    "CollisionReport",
    "FCLCollisionChecker",
    "segment_distance",
    "points_in_polygon",
]


# ------------------------------------------------------------------------------------ kernels
def segment_distance(p1, q1, p2, q2) -> np.ndarray:
    """Distance between segments [p1, q1] and [p2, q2]; arrays (..., d) broadcast together.

    Degenerate segments (points) are allowed. For d = 2, segments that cross or touch get an
    exact 0 from orientation tests, so a crossing is never mistaken for a near miss.
    """
    p1, q1, p2, q2 = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (p1, q1, p2, q2)))
    if p1.shape[-1] == 2:
        return _segment_distance_2d(p1, q1, p2, q2)
    d1 = q1 - p1
    d2 = q2 - p2
    r = p1 - p2
    a = (d1 * d1).sum(axis=-1)
    e = (d2 * d2).sum(axis=-1)
    f = (d2 * r).sum(axis=-1)
    c = (d1 * r).sum(axis=-1)
    b = (d1 * d2).sum(axis=-1)
    tiny = 1e-300
    a_zero, e_zero = a <= tiny, e <= tiny
    a_safe = np.where(a_zero, 1.0, a)
    e_safe = np.where(e_zero, 1.0, e)
    denom = a * e - b * b
    general = denom > 1e-14 * np.maximum(a * e, tiny)
    s = np.where(general, np.clip((b * f - c * e) / np.where(general, denom, 1.0), 0, 1), 0.0)
    s_low = np.where(a_zero, 0.0, np.clip(-c / a_safe, 0, 1))
    s_high = np.where(a_zero, 0.0, np.clip((b - c) / a_safe, 0, 1))
    s = np.where(a_zero, 0.0, np.where(e_zero, s_low, s))
    t = np.where(e_zero, 0.0, (b * s + f) / e_safe)
    # where t leaves [0, 1], clamp it and take the closest s for that end
    s = np.where(t < 0, s_low, np.where(t > 1, s_high, s))
    t = np.clip(t, 0, 1)
    gap = (p1 + s[..., None] * d1) - (p2 + t[..., None] * d2)
    distance = np.sqrt((gap * gap).sum(axis=-1))
    # (Nearly) parallel segments: s = 0 above is an arbitrary choice that can miss the closest
    # pair by up to |d1| x angle; the closest pair then has an endpoint, so take the best of the
    # four endpoint-to-segment distances too.
    parallel = ~general & ~a_zero & ~e_zero
    if np.any(parallel):
        ends = [_point_segment_distance(p1[parallel], p2[parallel], q2[parallel]),
                _point_segment_distance(q1[parallel], p2[parallel], q2[parallel]),
                _point_segment_distance(p2[parallel], p1[parallel], q1[parallel]),
                _point_segment_distance(q2[parallel], p1[parallel], q1[parallel])]
        distance = np.array(distance, copy=True)
        distance[parallel] = np.minimum(distance[parallel], np.min(ends, axis=0))
    if p1.shape[-1] == 2:
        distance = np.where(_segments_meet_2d(p1, q1, p2, q2), 0.0, distance)
    return distance


def _point_segment_distance(p, a, b) -> np.ndarray:
    """Distance from points p to non-degenerate segments [a, b], arrays (M, d)."""
    d = b - a
    t = np.clip(((p - a) * d).sum(axis=-1) / (d * d).sum(axis=-1), 0, 1)
    gap = p - (a + t[..., None] * d)
    return np.sqrt((gap * gap).sum(axis=-1))


def _point_segment_2d(px, py, ax, ay, dx, dy, inverse_length2) -> np.ndarray:
    """Distance from points (px, py) to segments a + t (dx, dy), t in [0, 1]."""
    t = ((px - ax) * dx + (py - ay) * dy) * inverse_length2
    np.clip(t, 0.0, 1.0, out=t)
    gx = px - ax - t * dx
    gy = py - ay - t * dy
    return np.sqrt(gx * gx + gy * gy)


def _segment_distance_2d(p1, q1, p2, q2) -> np.ndarray:
    """Planar segments: 0 when they meet, else the least of the four endpoint-to-segment
    distances (exact in the plane: disjoint segments are closest at an endpoint)."""
    ax, ay, bx, by, cx, cy, ex, ey = (np.ascontiguousarray(v[..., k]) for v in (p1, q1, p2, q2)
                                      for k in (0, 1))
    ux, uy, vx, vy = bx - ax, by - ay, ex - cx, ey - cy
    with np.errstate(divide="ignore"):
        # a point segment has t = 0 (0 * inf would be NaN, so inf is replaced by 0)
        inv_u = np.where((lu := ux * ux + uy * uy) > 0, 1.0 / lu, 0.0)
        inv_v = np.where((lv := vx * vx + vy * vy) > 0, 1.0 / lv, 0.0)
    distance = np.minimum(
        np.minimum(_point_segment_2d(ax, ay, cx, cy, vx, vy, inv_v),
                   _point_segment_2d(bx, by, cx, cy, vx, vy, inv_v)),
        np.minimum(_point_segment_2d(cx, cy, ax, ay, ux, uy, inv_u),
                   _point_segment_2d(ex, ey, ax, ay, ux, uy, inv_u)))
    # a proper crossing (each segment strictly straddles the other) is distance 0
    o1 = ux * (cy - ay) - uy * (cx - ax)
    o2 = ux * (ey - ay) - uy * (ex - ax)
    o3 = vx * (ay - cy) - vy * (ax - cx)
    o4 = vx * (by - cy) - vy * (bx - cx)
    distance[(o1 * o2 < 0) & (o3 * o4 < 0)] = 0.0
    return distance


def _orient(a, b, c) -> np.ndarray:
    return (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) - (b[..., 1] - a[..., 1]) * (
        c[..., 0] - a[..., 0]
    )


def _segments_meet_2d(p1, q1, p2, q2) -> np.ndarray:
    o1 = np.sign(_orient(p1, q1, p2))
    o2 = np.sign(_orient(p1, q1, q2))
    o3 = np.sign(_orient(p2, q2, p1))
    o4 = np.sign(_orient(p2, q2, q1))
    # Collinear touching is caught by the distance formula itself (it is exact there).
    return (o1 * o2 < 0) & (o3 * o4 < 0)


def segments_intersect_2d(p1, q1, p2, q2) -> np.ndarray:
    """Closed planar segments [p1, q1] and [p2, q2] share a point; arrays (..., 2), (...,).

    Orientation tests only, so it is exact for crossings and cheaper than a distance.
    """
    o1 = np.sign(_orient(p1, q1, p2))
    o2 = np.sign(_orient(p1, q1, q2))
    o3 = np.sign(_orient(p2, q2, p1))
    o4 = np.sign(_orient(p2, q2, q1))
    proper = (o1 * o2 <= 0) & (o3 * o4 <= 0)
    # o1 = o2 = 0 says [p2, q2] lies on the line of [p1, q1] only when [p1, q1] is no point
    point1 = np.all(p1 == q1, axis=-1)
    point2 = np.all(p2 == q2, axis=-1)
    collinear = (((o1 == 0) & (o2 == 0) & ~point1) | ((o3 == 0) & (o4 == 0) & ~point2)
                 | (point1 & point2))
    # collinear (or degenerate) segments meet only when their extents overlap on both axes
    overlap = np.ones(np.shape(o1), dtype=bool)
    for axis in (0, 1):
        overlap &= (np.maximum(np.minimum(p1[..., axis], q1[..., axis]),
                               np.minimum(p2[..., axis], q2[..., axis]))
                    <= np.minimum(np.maximum(p1[..., axis], q1[..., axis]),
                                  np.maximum(p2[..., axis], q2[..., axis])))
    return np.where(collinear, overlap, proper & overlap)


def points_in_polygon(points, polygon) -> np.ndarray:
    """Even-odd test: points (..., 2) inside closed polygons (..., k, 2) (broadcast), (...,)."""
    points = np.asarray(points, dtype=float)[..., None, :]
    start = np.asarray(polygon, dtype=float)
    end = np.roll(start, -1, axis=-2)
    px, py = points[..., 0], points[..., 1]
    x1, y1, x2, y2 = start[..., 0], start[..., 1], end[..., 0], end[..., 1]
    straddles = (y1 > py) != (y2 > py)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_cross = x1 + (py - y1) * (x2 - x1) / (y2 - y1)
    crossings = straddles & (px < x_cross)
    return np.count_nonzero(crossings, axis=-1) % 2 == 1


# ------------------------------------------------------------------------------------- shapes
@dataclass(frozen=True)
class _Shape:
    """A body or obstacle as edges (N or 1, k, 2, d), plus polygon vertices for containment."""

    name: str
    edges: np.ndarray
    radius: float
    polygon: np.ndarray | None
    anchor: np.ndarray  # one point of the shape, (N or 1, d)
    joints: frozenset[str]
    layer: float | None
    thickness: float
    fixed: bool = False


def _body_shape(body: Body) -> _Shape:
    v = np.asarray(body.vertices, dtype=float)
    if body.kind == "point":
        edges = np.stack([v, v], axis=2)
        polygon = None
    elif body.kind == "segment":
        edges = np.stack([v[:, 0:1], v[:, 1:2]], axis=2)
        polygon = None
    elif body.kind == "polygon":
        edges = np.stack([v, np.roll(v, -1, axis=1)], axis=2)
        polygon = v
    else:
        raise ValueError(f"unknown body kind {body.kind!r}")
    return _Shape(body.name, edges, float(body.radius), polygon, v[:, 0], body.joints,
                  body.layer, body.thickness, body.fixed)


def _obstacle_shape(obstacle: Obstacle, name: str) -> _Shape:
    if obstacle.kind == "circle":
        c = np.asarray(obstacle.center, dtype=float)[None, None]
        return _Shape(name, np.stack([c, c], axis=2), float(obstacle.radius), None, c[:, 0],
                      frozenset(), None, 0.0)
    v = np.asarray(obstacle.points, dtype=float)[None]
    return _Shape(name, np.stack([v, np.roll(v, -1, axis=1)], axis=2), 0.0, v, v[:, 0],
                  frozenset(), None, 0.0)


def _shape_clearance(a: _Shape, b: _Shape) -> np.ndarray:
    """Distance between the two shapes minus their radii, (N,); <= 0 means they meet."""
    ea = a.edges[:, :, None]  # (N, ka, 1, 2, d)
    eb = b.edges[:, None, :]  # (N, 1, kb, 2, d)
    dist = segment_distance(ea[..., 0, :], ea[..., 1, :], eb[..., 0, :], eb[..., 1, :])
    dist = dist.reshape(dist.shape[0], -1).min(axis=1)
    if a.polygon is not None:
        dist = np.where(points_in_polygon(b.anchor, a.polygon), 0.0, dist)
    if b.polygon is not None:
        dist = np.where(points_in_polygon(a.anchor, b.polygon), 0.0, dist)
    return dist - a.radius - b.radius


def _shapes_meet(a: _Shape, b: _Shape, tolerance: float) -> np.ndarray:
    """(N,) bool: the shapes meet. Zero-radius planar shapes use orientation tests only."""
    if a.radius + b.radius > 0 or a.edges.shape[-1] != 2:
        return ~(_shape_clearance(a, b) > tolerance)
    ea = a.edges[:, :, None]
    eb = b.edges[:, None, :]
    meet = segments_intersect_2d(ea[..., 0, :], ea[..., 1, :], eb[..., 0, :], eb[..., 1, :])
    meet = meet.reshape(meet.shape[0], -1).any(axis=1)
    if a.polygon is not None:
        meet |= points_in_polygon(b.anchor, a.polygon)
    if b.polygon is not None:
        meet |= points_in_polygon(a.anchor, b.polygon)
    return meet


class CollisionChecker:
    """Vectorized planar collision checking for one robot and its obstacles.

    For a spatial robot (``robot.spatial``) the constructor returns a
    :class:`moveplan.geometry.collision3d.SpatialCollisionChecker`, which has the same interface.

    Parameters
    ----------
    robot:
        The manipulator; its ``bodies`` must be planar (d = 2).
    tolerance:
        Contact tolerance (default 1e-12 x the robot's length scale).
    """

    def __new__(cls, robot: ParallelManipulator, tolerance: float | None = None):
        # a spatial robot (3-D bodies and obstacles) is checked by moveplan.geometry.collision3d
        if cls is CollisionChecker and getattr(robot, "spatial", False):
            from moveplan.geometry.collision3d import SpatialCollisionChecker

            return SpatialCollisionChecker(robot, tolerance)
        return super().__new__(cls)

    def __init__(self, robot: ParallelManipulator, tolerance: float | None = None) -> None:
        self.robot = robot
        self.tolerance = 1e-12 * robot.length_scale if tolerance is None else float(tolerance)
        self._obstacles = [
            _obstacle_shape(o, name) for o, name in zip(robot.obstacles, obstacle_names(robot))
        ]
        self._pairs: list[tuple[int, int]] | None = None
        self._names: tuple[tuple[str, str], ...] = ()
        self._obstacle_pairs: list[tuple[int, int]] = []

    def _plan_pairs(self, shapes: list[_Shape]) -> None:
        # the shared rules (moveplan.geometry.pairs): a _Shape carries the fields they read
        pairs, obstacle_pairs = plan_pairs(shapes, len(self._obstacles))
        self._pairs, self._obstacle_pairs = pairs, obstacle_pairs
        self._names = tuple((shapes[i].name, shapes[j].name) for i, j in pairs) + tuple(
            (shapes[i].name, self._obstacles[k].name) for i, k in obstacle_pairs
        )

    @property
    def pairs(self) -> tuple[tuple[str, str], ...]:
        """The checked pairs of names."""
        if self._pairs is None:
            X = self.robot.workspace_bounds.mean(axis=1)[None]
            q = self.robot.joint_bounds.mean(axis=1)[None]
            self._plan_pairs([_body_shape(b) for b in self.robot.bodies(X, q)])
        return self._names

    def check(self, X: np.ndarray, q: np.ndarray) -> CollisionReport:
        """Check (N, n) poses X with joints q; returns the per-pair clearances."""
        X = np.asarray(X, dtype=float)
        q = np.asarray(q, dtype=float)
        shapes = [_body_shape(b) for b in self.robot.bodies(X, q)]
        if self._pairs is None:
            self._plan_pairs(shapes)
        everything = [(shapes[i], shapes[j]) for i, j in self._pairs] + [
            (shapes[i], self._obstacles[k]) for i, k in self._obstacle_pairs]
        clearance = _clearances(everything, len(X))
        valid = np.isfinite(X).all(axis=1) & np.isfinite(q).all(axis=1)
        clearance[~valid] = np.nan
        return CollisionReport(self._names, clearance, self.tolerance, valid)

    def collision_free(self, X: np.ndarray, q: np.ndarray) -> np.ndarray:
        """(N,) True where configuration (X, q) is valid and free of any collision.

        The same verdict as ``check(X, q).collision_free``, without computing distances where
        the bodies have no thickness.
        """
        X = np.asarray(X, dtype=float)
        q = np.asarray(q, dtype=float)
        shapes = [_body_shape(b) for b in self.robot.bodies(X, q)]
        if self._pairs is None:
            self._plan_pairs(shapes)
        free = np.isfinite(X).all(axis=1) & np.isfinite(q).all(axis=1)
        everything = [(shapes[i], shapes[j]) for i, j in self._pairs] + [
            (shapes[i], self._obstacles[k]) for i, k in self._obstacle_pairs]
        thick = []
        for a, b in everything:
            if a.radius + b.radius > 0 or a.edges.shape[-1] != 2:
                thick.append((a, b))
            else:
                free &= ~_shapes_meet(a, b, self.tolerance)
        if thick:  # bodies with a radius need distances: one batched call for all of them
            free &= np.all(_clearances(thick, len(X)) > self.tolerance, axis=1)
        return free


def _clearances(pairs: list[tuple[_Shape, _Shape]], count: int) -> np.ndarray:
    """(count, P) clearances of the shape pairs; segment and point pairs in one kernel call."""
    clearance = np.zeros((count, len(pairs)))
    simple = [p for p, (a, b) in enumerate(pairs)
              if a.polygon is None and b.polygon is None and a.edges.shape[1] == 1
              and b.edges.shape[1] == 1]
    if simple:
        width = pairs[simple[0]][0].edges.shape[-1]
        ea = np.stack([np.broadcast_to(pairs[p][0].edges[:, 0], (count, 2, width))
                       for p in simple], axis=1)
        eb = np.stack([np.broadcast_to(pairs[p][1].edges[:, 0], (count, 2, width))
                       for p in simple], axis=1)
        radii = np.array([pairs[p][0].radius + pairs[p][1].radius for p in simple])
        clearance[:, simple] = segment_distance(ea[..., 0, :], ea[..., 1, :], eb[..., 0, :],
                                                eb[..., 1, :]) - radii
    for p in sorted(set(range(len(pairs))) - set(simple)):
        clearance[:, p] = _shape_clearance(*pairs[p])
    return clearance


# --------------------------------------------------------------------------------- fcl backend
def _rotation_z_to(direction: np.ndarray) -> np.ndarray:
    """Rotation matrix taking +z onto the unit vector ``direction``."""
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z, direction)
    sine, cosine = np.linalg.norm(axis), float(direction @ z)
    if sine < 1e-12:
        return np.eye(3) if cosine > 0 else np.diag([1.0, -1.0, -1.0])
    k = axis / sine
    skew = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + sine * skew + (1 - cosine) * skew @ skew


def _prism(fcl, polygon: np.ndarray, z_low: float, z_high: float):
    """A convex prism over a convex planar polygon (k, 2), as an fcl Convex."""
    k = len(polygon)
    vertices = np.vstack([np.column_stack([polygon, np.full(k, z_low)]),
                          np.column_stack([polygon, np.full(k, z_high)])])
    faces = [k, *range(k - 1, -1, -1), k, *range(k, 2 * k)]
    for i in range(k):
        j = (i + 1) % k
        faces += [4, i, j, k + j, k + i]
    return fcl.Convex(vertices, 2 + k, np.array(faces, dtype=np.int64))


class FCLCollisionChecker:
    """The same verdicts as :class:`CollisionChecker`, computed by python-fcl on 3-D shapes.

    Planar bodies become 3-D: a segment of radius r a capsule, a point a sphere, a polygon a
    prism of the body's thickness (``slab`` when it has none); a body's layer is its height.
    Circle obstacles are tall cylinders, polygon obstacles tall prisms over their triangles.
    Within one layer the verdicts equal the planar ones for capsules and disks (a plane through
    the axes cuts each capsule in its planar capsule); polygons with a radius are approximated
    by their prism. Configurations are checked one at a time (fcl has no batch interface).
    """

    def __init__(self, robot: ParallelManipulator, slab: float | None = None) -> None:
        import fcl

        self._fcl = fcl
        self.robot = robot
        self.slab = 1e-3 * robot.length_scale if slab is None else float(slab)
        self._planar = CollisionChecker(robot)
        height = 10.0 * robot.length_scale
        self._obstacles = []
        for obstacle, name in zip(robot.obstacles, obstacle_names(robot)):
            if obstacle.kind == "circle":
                geometry = [(fcl.Cylinder(obstacle.radius, height),
                             np.array([*obstacle.center, 0.0]))]
            else:
                geometry = [(_prism(fcl, tri, -height / 2, height / 2), np.zeros(3))
                            for tri in _triangles(np.asarray(obstacle.points))]
            objects = [fcl.CollisionObject(g, fcl.Transform(offset)) for g, offset in geometry]
            self._obstacles.append((name, objects))

    @property
    def pairs(self) -> tuple[tuple[str, str], ...]:
        return self._planar.pairs

    def _objects(self, body: Body, i: int) -> list:
        fcl = self._fcl
        v = np.asarray(body.vertices[i], dtype=float)
        z = 0.0 if body.layer is None else body.layer
        if v.shape[1] == 2:
            v = np.column_stack([v, np.full(len(v), z)])
        if body.kind == "point":
            return [fcl.CollisionObject(fcl.Sphere(max(body.radius, 1e-12)), fcl.Transform(v[0]))]
        if body.kind == "segment":
            axis = v[1] - v[0]
            length = float(np.linalg.norm(axis))
            rotation = _rotation_z_to(axis / length) if length > 0 else np.eye(3)
            shape = fcl.Capsule(max(body.radius, 1e-12), length)
            return [fcl.CollisionObject(shape, fcl.Transform(rotation, (v[0] + v[1]) / 2))]
        half = 0.5 * (body.thickness or self.slab)
        return [fcl.CollisionObject(_prism(self._fcl, v[:, :2], z - half, z + half),
                                    fcl.Transform())]

    def check(self, X: np.ndarray, q: np.ndarray) -> np.ndarray:
        """(N, P) bool: pair p meets in configuration i (the pairs of :attr:`pairs`)."""
        fcl = self._fcl
        X = np.asarray(X, dtype=float)
        q = np.asarray(q, dtype=float)
        names = self.pairs
        bodies = self.robot.bodies(X, q)
        by_name = {b.name: b for b in bodies}
        obstacles = dict(self._obstacles)
        hits = np.zeros((len(X), len(names)), dtype=bool)
        request = fcl.CollisionRequest()
        finite = np.isfinite(X).all(axis=1) & np.isfinite(q).all(axis=1)
        hits[~finite] = True  # invalid configurations count as colliding, as in the planar one
        for i in np.flatnonzero(finite):  # fcl checks one configuration at a time
            objects = {b.name: self._objects(b, i) for b in by_name.values()}
            for p, (a, b) in enumerate(names):
                others = objects[b] if b in objects else obstacles[b]
                hits[i, p] = any(
                    fcl.collide(oa, ob, request, fcl.CollisionResult()) > 0
                    for oa in objects[a] for ob in others
                )
        return hits


def _triangles(polygon: np.ndarray) -> list[np.ndarray]:
    """Triangles covering a simple polygon (k, 2), counter-clockwise."""
    import shapely

    shape = shapely.Polygon(polygon)
    triangles = shapely.constrained_delaunay_triangles(shape)
    out = []
    for triangle in shapely.get_parts(triangles):
        corners = np.asarray(triangle.exterior.coords)[:3]
        if _orient(corners[0], corners[1], corners[2]) < 0:
            corners = corners[::-1]
        out.append(corners)
    return out
