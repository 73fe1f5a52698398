"""Collisions of spatial robots: exact numpy distances, vectorized, and a python-fcl reference.

The bodies and obstacle pieces are the primitives of :mod:`moveplan.geometry.separation3d`: spheres
(``point``), capsules (``segment``), oriented boxes (``boxes``), plates (a flat centrally
symmetric convex polygon swept by a sphere, ``plate``) and mesh ``triangle`` s. Bodies are closed
sets: touching counts as colliding. The checked pairs are those of
:func:`moveplan.geometry.pairs.plan_pairs` (bodies sharing a joint, or both fixed, are not checked).

- :class:`SpatialCollisionChecker` computes, for (N, n) batches, the distance of every checked
  pair minus the radii, in numpy: the closest pair of two convex primitives has a vertex or an
  edge of one of them (or the two meet, which a separating-axis test decides), so each
  distance is a least of point-to-primitive and segment-to-segment distances. Pairs whose
  bounding balls are apart are not computed when only the verdict is asked
  (:meth:`~SpatialCollisionChecker.collision_free`). Mesh obstacles are checked by python-fcl
  (a BVH model per mesh), one configuration at a time.
- :class:`FCLCollisionChecker3D` gives the same verdicts with python-fcl: one
  ``DynamicAABBTreeCollisionManager`` of named moving bodies and one of the environment
  (base, obstacles), objects built once and moved by updating their transforms. A plate enters
  the managers as the prism that holds it; a pair that meets there is decided by fcl's distance
  to the plate's core polygon minus its radius.

Verdicts agree with the signs of :mod:`moveplan.geometry.separation3d` (tested).
"""

from __future__ import annotations

import numpy as np

from moveplan.geometry.pairs import CollisionReport, obstacle_names, plan_pairs
from moveplan.robots.base import Body, ParallelManipulator

__all__ = ["FCLCollisionChecker3D", "SpatialCollisionChecker", "distance"]


# ------------------------------------------------------------------------------------ kernels
def _dot(a, b):
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]


def _point_segment(p, a, b):
    """Distance from points p to segments [a, b], arrays (..., 3) broadcast together."""
    d = b - a
    t = np.clip(_dot(p - a, d) / np.maximum(_dot(d, d), 1e-300), 0.0, 1.0)
    gap = p - a - t[..., None] * d
    return np.sqrt(_dot(gap, gap))


def _segment_segment(p1, q1, p2, q2):
    """Distance between segments (Ericson's clamped closest pair; see separation3d)."""
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a, e, b = _dot(d1, d1), _dot(d2, d2), _dot(d1, d2)
    c, f = _dot(d1, r), _dot(d2, r)
    den = a * e - b * b
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(den > 0, (b * f - c * e) / np.where(den > 0, den, 1.0), 0.0)
    s = np.clip(s, 0.0, 1.0)
    t = np.clip((b * s + f) / np.maximum(e, 1e-300), 0.0, 1.0)
    s = np.clip((b * t - c) / np.maximum(a, 1e-300), 0.0, 1.0)
    gap = r + s[..., None] * d1 - t[..., None] * d2
    return np.sqrt(_dot(gap, gap))


def _point_box(p, c, axes):
    """Distance from points p (..., 3) to boxes (centre c, half-axes (..., 3, 3))."""
    w = p - c
    total = 0.0
    for k in range(3):
        a = axes[..., k, :]
        h2 = _dot(a, a)
        total = total + np.maximum(np.abs(_dot(w, a)) - h2, 0.0) ** 2 / h2
    return np.sqrt(total)


def _box_corners(c, axes):
    signs = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float)
    return c[..., None, :] + np.einsum("sk,...ki->...si", signs, axes)


def _box_edges(c, axes):
    out = []
    for k in range(3):
        i, j = [m for m in range(3) if m != k]
        for si in (1.0, -1.0):
            for sj in (1.0, -1.0):
                mid = c + si * axes[..., i, :] + sj * axes[..., j, :]
                out.append((mid - axes[..., k, :], mid + axes[..., k, :]))
    return out


def _polygon_edges(v):
    k = v.shape[-2]
    return [(v[..., i, :], v[..., (i + 1) % k, :]) for i in range(k)]


def _point_polygon(p, v):
    """Distance from points p (..., 3) to flat convex polygons v (..., k, 3), counter-clockwise
    about their normal."""
    n = np.cross(v[..., 1, :] - v[..., 0, :], v[..., 2, :] - v[..., 0, :])
    n = n / np.linalg.norm(n, axis=-1, keepdims=True)
    inside = np.ones(np.broadcast_shapes(p.shape[:-1], v.shape[:-2]), dtype=bool)
    edges = _polygon_edges(v)
    for a, b in edges:
        inside &= _dot(np.cross(b - a, n), p - a) <= 0
    height = np.abs(_dot(n, p - v[..., 0, :]))
    edge = np.min([_point_segment(p, a, b) for a, b in edges], axis=0)
    return np.where(inside, height, edge)


def _axes_gap(first, second, axes):
    """Separating-axis gap of two convex point sets (..., m, 3) along the axes (..., 3):
    > 0 iff some axis separates them."""
    best = None
    for u in axes:
        t1 = np.einsum("...mi,...i->...m", first, u)
        t2 = np.einsum("...mi,...i->...m", second, u)
        gap = np.maximum(t2.min(axis=-1) - t1.max(axis=-1), t1.min(axis=-1) - t2.max(axis=-1))
        best = gap if best is None else np.maximum(best, gap)
    return best


def _polygon_axes(v):
    n = np.cross(v[..., 1, :] - v[..., 0, :], v[..., 2, :] - v[..., 0, :])
    edges = [b - a for a, b in _polygon_edges(v)]
    return n, edges


def _meets_segment_polygon(p, q, v):
    n, edges = _polygon_axes(v)
    d = q - p
    axes = [n] + [np.cross(n, e) for e in edges] + [np.cross(d, e) for e in edges] + [
        np.cross(d, n)]
    return ~(_axes_gap(np.stack([p, q], axis=-2), v, axes) > 0)


def _meets_segment_box(p, q, c, axes):
    d = q - p
    dirs = [axes[..., k, :] for k in range(3)]
    cand = dirs + [np.cross(d, a) for a in dirs]
    return ~(_axes_gap(np.stack([p, q], axis=-2), _box_corners(c, axes), cand) > 0)


def _meets_polytopes(first, first_faces, first_edges, second, second_faces, second_edges):
    axes = list(first_faces) + list(second_faces) + [np.cross(e, f) for e in first_edges
                                                     for f in second_edges]
    return ~(_axes_gap(first, second, axes) > 0)


# ---------------------------------------------------------------------------------- shapes
def _as_primitives(body: Body, count: int) -> list[tuple]:
    """(kind, arrays) per convex primitive: point (p,), segment (p, q), box (c, axes (N, 3, 3)),
    polygon (v (N, k, 3))."""
    v = body.array(count)
    if body.kind == "point":
        return [("point", (v[:, 0],))]
    if body.kind == "segment":
        return [("segment", (v[:, 0], v[:, 1]))]
    if body.kind == "boxes":
        return [("box", (v[:, i], v[:, i + 1:i + 4])) for i in range(0, v.shape[1], 4)]
    if body.kind in ("plate", "triangle"):
        return [("polygon", (v,))]
    raise ValueError(f"body {body.name!r}: no 3-D distance for kind {body.kind!r}")


def _polygon_faces_edges(v):
    n, edges = _polygon_axes(v)
    return [n] + [np.cross(n, e) for e in edges], [*edges, n]


def _primitive_distance(kind_a, a, kind_b, b):
    """Distance between two convex primitives' cores (0 where they meet), batched."""
    order = {"point": 0, "segment": 1, "box": 2, "polygon": 3}
    if order[kind_a] > order[kind_b]:
        kind_a, a, kind_b, b = kind_b, b, kind_a, a
    kinds = (kind_a, kind_b)
    if kinds == ("point", "point"):
        gap = a[0] - b[0]
        return np.sqrt(_dot(gap, gap))
    if kinds == ("point", "segment"):
        return _point_segment(a[0], *b)
    if kinds == ("point", "box"):
        return _point_box(a[0], *b)
    if kinds == ("point", "polygon"):
        return _point_polygon(a[0], b[0])
    if kinds == ("segment", "segment"):
        return _segment_segment(*a, *b)
    if kinds == ("segment", "box"):
        p, q = a
        c, axes = b
        near = np.min([_point_box(p, c, axes), _point_box(q, c, axes)]
                      + [_segment_segment(p, q, e0, e1) for e0, e1 in _box_edges(c, axes)],
                      axis=0)
        return np.where(_meets_segment_box(p, q, c, axes), 0.0, near)
    if kinds == ("segment", "polygon"):
        p, q = a
        v = b[0]
        near = np.min([_point_polygon(p, v), _point_polygon(q, v)]
                      + [_segment_segment(p, q, e0, e1) for e0, e1 in _polygon_edges(v)],
                      axis=0)
        return np.where(_meets_segment_polygon(p, q, v), 0.0, near)
    if kinds == ("box", "box"):
        (c1, ax1), (c2, ax2) = a, b
        corners1, corners2 = _box_corners(c1, ax1), _box_corners(c2, ax2)
        dirs1 = [ax1[..., k, :] for k in range(3)]
        dirs2 = [ax2[..., k, :] for k in range(3)]
        near = np.min([_point_box(corners1[..., i, :], c2, ax2) for i in range(8)]
                      + [_point_box(corners2[..., i, :], c1, ax1) for i in range(8)]
                      + [_segment_segment(e0, e1, f0, f1) for e0, e1 in _box_edges(c1, ax1)
                         for f0, f1 in _box_edges(c2, ax2)], axis=0)
        meets = _meets_polytopes(corners1, dirs1, dirs1, corners2, dirs2, dirs2)
        return np.where(meets, 0.0, near)
    if kinds == ("box", "polygon"):
        c, axes = a
        v = b[0]
        corners = _box_corners(c, axes)
        near = np.min([_point_polygon(corners[..., i, :], v) for i in range(8)]
                      + [_primitive_distance("segment", (e0, e1), "box", (c, axes))
                         for e0, e1 in _polygon_edges(v)], axis=0)
        dirs = [axes[..., k, :] for k in range(3)]
        faces, edges = _polygon_faces_edges(v)
        return np.where(_meets_polytopes(corners, dirs, dirs, v, faces, edges), 0.0, near)
    # polygon - polygon: an edge of one is nearest the other, unless they meet
    v, w = a[0], b[0]
    near = np.min([_primitive_distance("segment", (e0, e1), "polygon", (w,))
                   for e0, e1 in _polygon_edges(v)]
                  + [_primitive_distance("segment", (e0, e1), "polygon", (v,))
                     for e0, e1 in _polygon_edges(w)], axis=0)
    faces_v, edges_v = _polygon_faces_edges(v)
    faces_w, edges_w = _polygon_faces_edges(w)
    return np.where(_meets_polytopes(v, faces_v, edges_v, w, faces_w, edges_w), 0.0, near)


def _points_of(kind, arrays) -> np.ndarray:
    """The vertices whose hull is the primitive's core, (N, m, 3)."""
    if kind == "point":
        return arrays[0][:, None]
    if kind == "segment":
        return np.stack(arrays, axis=1)
    if kind == "box":
        return _box_corners(*arrays)
    return arrays[0]


def _projection_lower_bound(kind_a, a, kind_b, b) -> np.ndarray | None:
    """A cheap lower bound of the distance of the cores: the projection gap along the box's
    axes or the polygon's normal (None where neither is a box or a polygon)."""
    if kind_a in ("box", "polygon"):
        kind_a, a, kind_b, b = kind_b, b, kind_a, a
    if kind_b not in ("box", "polygon"):
        return None
    points = _points_of(kind_a, a)
    if kind_b == "box":
        c, axes = b
        best = None
        for k in range(3):
            u = axes[:, k]
            length = np.sqrt(_dot(u, u))
            t = np.einsum("nmi,ni->nm", points - c[:, None], u) / length[:, None]
            gap = np.maximum(t.min(axis=1), -t.max(axis=1)) - length
            best = gap if best is None else np.maximum(best, gap)
        return best
    v = b[0]
    n = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    n = n / np.linalg.norm(n, axis=-1, keepdims=True)
    t = np.einsum("nmi,ni->nm", points - v[:, :1], n)
    return np.maximum(t.min(axis=1), -t.max(axis=1))


def _rows(kind, arrays, rows):
    return tuple(x[rows] if np.shape(x)[0] > 1 else x for x in arrays)


def distance(a: Body, b: Body, count: int, threshold: float | None = None) -> np.ndarray:
    """(count,) distance between two spatial bodies minus their radii (<= 0: they meet).

    With ``threshold``, rows that a cheap lower bound already puts beyond it get that bound
    (a value > threshold) instead of the distance."""
    best = None
    radii = a.radius + b.radius
    for kind_a, pa in _as_primitives(a, count):
        for kind_b, pb in _as_primitives(b, count):
            pa_n = tuple(np.broadcast_to(x, (count, *np.shape(x)[1:])) for x in pa)
            pb_n = tuple(np.broadcast_to(x, (count, *np.shape(x)[1:])) for x in pb)
            bound = None if threshold is None else _projection_lower_bound(kind_a, pa_n,
                                                                           kind_b, pb_n)
            if bound is None:
                d = _primitive_distance(kind_a, pa_n, kind_b, pb_n)
            else:
                d = bound.copy()
                rows = np.flatnonzero(~(bound - radii > threshold))
                if rows.size:
                    d[rows] = _primitive_distance(kind_a, _rows(kind_a, pa_n, rows), kind_b,
                                                  _rows(kind_b, pb_n, rows))
            best = d if best is None else np.minimum(best, d)
    return best - radii


def _ball(body: Body, count: int) -> tuple:
    """Cheap outer shapes of the body: its bounding ball (centre (count, 3), radius (count,))
    and, for a segment, its ends (its own capsule); the body's radius included."""
    v = body.array(count)
    if body.kind == "segment":
        centre = 0.5 * (v[:, 0] + v[:, 1])
        half = v[:, 1] - centre
        return (centre, np.sqrt(_dot(half, half)) + body.radius, v[:, 0], v[:, 1], body.radius)
    if body.kind == "boxes":
        points = np.concatenate([_box_corners(v[:, i], v[:, i + 1:i + 4])
                                 for i in range(0, v.shape[1], 4)], axis=1)
    else:
        points = v
    centre = points.mean(axis=1)
    radius = np.sqrt(np.max(_dot(points - centre[:, None], points - centre[:, None]), axis=1))
    return (centre, radius + body.radius, None, None, None)


def _near(first, second, tolerance: float, rows: np.ndarray) -> np.ndarray:
    """Of ``rows``, those where the outer shapes of two bodies may meet: the bounding balls,
    then, for a segment against a compact body, the segment's own capsule."""
    everything = rows.size == np.shape(first[0])[0] or rows.size == np.shape(second[0])[0]

    def take(x):
        return x if everything or np.ndim(x) == 0 or np.shape(x)[0] == 1 else x[rows]

    c1, r1, p1, q1, s1 = first
    c2, r2, p2, q2, s2 = second
    gap = take(c1) - take(c2)
    near = _dot(gap, gap) <= (take(r1) + take(r2) + tolerance) ** 2
    rows = rows[near]
    if (p1 is None) == (p2 is None) or not rows.size:
        return rows
    if p1 is None:
        c1, r1, p1, q1, s1, c2, r2 = c2, r2, p2, q2, s2, c1, r1
    def take2(x):
        return x if np.ndim(x) == 0 or np.shape(x)[0] == 1 else x[rows]

    close = _point_segment(take2(c2), take2(p1), take2(q1)) <= take2(r2) + s1 + tolerance
    return rows[close]


# ---------------------------------------------------------------------------------- checkers
class SpatialCollisionChecker:
    """Vectorized collision checking of a spatial robot and its 3-D obstacles (numpy; meshes
    through python-fcl). The interface of :class:`moveplan.geometry.collision.CollisionChecker`.

    Parameters
    ----------
    robot:
        A manipulator whose bodies are 3-D.
    tolerance:
        Contact tolerance (default 1e-12 x the robot's length scale).
    """

    def __init__(self, robot: ParallelManipulator, tolerance: float | None = None) -> None:
        from moveplan.robots.obstacles3d import obstacle_pieces

        self.robot = robot
        self.tolerance = 1e-12 * robot.length_scale if tolerance is None else float(tolerance)
        self._names_of_obstacles = obstacle_names(robot)
        self._pieces = [obstacle_pieces(o, name) for o, name in
                        zip(robot.obstacles, self._names_of_obstacles)]
        self._meshes = [o.kind == "mesh" for o in robot.obstacles]
        self._fcl = None
        X = robot.workspace_bounds.mean(axis=1)[None]
        q = robot.joint_bounds.mean(axis=1)[None]
        reference = robot.bodies(X, q)
        self._pairs, self._obstacle_pairs = plan_pairs(reference, len(self._pieces))
        self._names = tuple((reference[i].name, reference[j].name) for i, j in self._pairs) + \
            tuple((reference[i].name, self._names_of_obstacles[k])
                  for i, k in self._obstacle_pairs)

    @property
    def pairs(self) -> tuple[tuple[str, str], ...]:
        """The checked pairs of names (body-body, then body-obstacle)."""
        return self._names

    def _mesh_checker(self):
        if self._fcl is None:
            self._fcl = FCLCollisionChecker3D(self.robot)
        return self._fcl

    def _clearance(self, bodies: list[Body], count: int, p: int,
                   rows: np.ndarray | None = None) -> np.ndarray:
        if rows is not None and rows.size == count:  # every row: no copies
            threshold_only = True
        else:
            threshold_only = False

        def pick(body):
            if rows is None or threshold_only:
                return body
            return Body(body.name, body.kind, body.array(count)[rows], body.radius, body.joints,
                        body.layer, body.thickness, body.fixed)

        size = count if rows is None else len(rows)
        threshold = None if rows is None else self.tolerance
        if p < len(self._pairs):
            i, j = self._pairs[p]
            return distance(pick(bodies[i]), pick(bodies[j]), size, threshold)
        i, k = self._obstacle_pairs[p - len(self._pairs)]
        return np.min([distance(pick(bodies[i]), piece, size, threshold)
                       for piece in self._pieces[k]], axis=0)

    def check(self, X: np.ndarray, q: np.ndarray) -> CollisionReport:
        """Clearances (distance minus radii) of every checked pair at (N, n) poses and joints."""
        X = np.asarray(X, dtype=float)
        q = np.asarray(q, dtype=float)
        N = len(X)
        valid = np.isfinite(X).all(axis=1) & np.isfinite(q).all(axis=1)
        clearance = np.full((N, len(self._names)), np.nan)
        rows = np.flatnonzero(valid)
        if rows.size:
            bodies = self.robot.bodies(X[rows], q[rows])
            for p in range(len(self._names)):
                if self._is_mesh(p):
                    clearance[rows, p] = self._mesh_checker().clearances(X[rows], q[rows], p)
                else:
                    with np.errstate(invalid="ignore", divide="ignore"):
                        clearance[rows, p] = self._clearance(bodies, rows.size, p)
        return CollisionReport(self._names, clearance, self.tolerance, valid)

    def _is_mesh(self, p: int) -> bool:
        return p >= len(self._pairs) and self._meshes[self._obstacle_pairs[p - len(
            self._pairs)][1]]

    def collision_free(self, X: np.ndarray, q: np.ndarray) -> np.ndarray:
        """(N,) True where (X, q) is valid and no checked pair meets; pairs whose bounding
        balls are apart are not computed."""
        X = np.asarray(X, dtype=float)
        q = np.asarray(q, dtype=float)
        free = np.isfinite(X).all(axis=1) & np.isfinite(q).all(axis=1)
        rows = np.flatnonzero(free)
        if not rows.size or not self._names:
            return free
        Xv, qv = X[rows], q[rows]
        bodies = self.robot.bodies(Xv, qv)
        count = len(rows)
        balls = [_ball(Body(b.name, b.kind, b.array(count)[:1], b.radius), 1) if b.fixed
                 else _ball(b, count) for b in bodies]
        piece_balls = [[_ball(piece, 1) for piece in pieces] for pieces in self._pieces]
        ok = np.ones(count, dtype=bool)
        meshes = []
        for p in range(len(self._names)):
            if self._is_mesh(p):
                meshes.append(p)
                continue
            alive = np.flatnonzero(ok)
            if not alive.size:
                break
            if p < len(self._pairs):
                i, j = self._pairs[p]
                idx = _near(balls[i], balls[j], self.tolerance, alive)
            else:
                i, k = self._obstacle_pairs[p - len(self._pairs)]
                idx = np.unique(np.concatenate(
                    [_near(balls[i], ball, self.tolerance, alive) for ball in piece_balls[k]]))
            if idx.size:
                with np.errstate(invalid="ignore", divide="ignore"):
                    ok[idx] &= self._clearance(bodies, count, p, idx) > self.tolerance
        if meshes and ok.any():
            idx = np.flatnonzero(ok)
            hits = self._mesh_checker().check(Xv[idx], qv[idx])
            ok[idx] &= ~hits[:, meshes].any(axis=1)
        free[rows] = ok
        return free


# --------------------------------------------------------------------------------- fcl backend
def _reference_configuration(robot: ParallelManipulator) -> tuple[np.ndarray, np.ndarray]:
    """A closed configuration (X, q), (1, n) each, at which rigid links have their lengths: the
    first assembly mode of the joint box's centre (or of a few other joint vectors)."""
    bounds = robot.joint_bounds
    rng = np.random.default_rng(0)
    q = np.vstack([bounds.mean(axis=1), rng.uniform(bounds[:, 0], bounds[:, 1], (64, len(bounds)))])
    X, valid = robot.direct(q)
    rows, cols = np.nonzero(valid)
    if not rows.size:
        return robot.workspace_bounds.mean(axis=1)[None], bounds.mean(axis=1)[None]
    return X[rows[:1], cols[:1]], q[rows[:1]]


def _fan(vertices: np.ndarray) -> np.ndarray:
    return np.array([[0, i, i + 1] for i in range(1, len(vertices) - 1)], dtype=np.int64)


class FCLCollisionChecker3D:
    """The verdicts of :class:`SpatialCollisionChecker`, computed by python-fcl.

    One collision manager holds the moving bodies, one the environment (fixed bodies and
    obstacles); every object is built once, at the robot's reference configuration, and moved
    to each configuration by a new transform (bodies whose shape changes with the
    configuration, such as capsules, keep their length: the Delta's links are rigid). A plate
    is registered as the prism that holds it; pairs that meet there are decided by the
    distance to its core polygon minus its radius. Configurations are checked one at a time
    (fcl has no batch interface).
    """

    def __init__(self, robot: ParallelManipulator) -> None:
        import fcl

        from moveplan.robots.obstacles3d import obstacle_pieces

        self._fcl = fcl
        self.robot = robot
        names = obstacle_names(robot)
        self._pieces = [obstacle_pieces(o, name) for o, name in zip(robot.obstacles, names)]
        reference = robot.bodies(*_reference_configuration(robot))
        self._pairs, self._obstacle_pairs = plan_pairs(reference, len(self._pieces))
        self._names = tuple((reference[i].name, reference[j].name) for i, j in self._pairs) + \
            tuple((reference[i].name, names[k]) for i, k in self._obstacle_pairs)
        self._index = {pair: p for p, pair in enumerate(self._names)}
        self._body_names = [b.name for b in reference]
        # one set of fcl objects per moving body, per environment piece
        self._objects: dict[str, list] = {}
        self._cores: dict[int, tuple] = {}  # id(object) -> (core object, radius) for plates
        self._owner: dict[int, str] = {}
        self._by_geometry: dict[int, object] = {}
        self._keep: list = []  # the geometries, kept alive while their ids are keys
        for body in reference:
            self._objects[body.name] = self._build(body, fixed=body.fixed)
        self._obstacle_objects = {}
        for obstacle, name, pieces in zip(robot.obstacles, names, self._pieces):
            if obstacle.kind == "mesh":  # one BVH model for the whole mesh
                mesh = fcl.BVHModel()
                vertices = np.asarray(obstacle.vertices, dtype=float)
                triangles = np.asarray(obstacle.triangles, dtype=np.int64)
                mesh.beginModel(len(vertices), len(triangles))
                mesh.addSubModel(vertices, triangles)
                mesh.endModel()
                objects = [self._register(name, mesh, fcl.Transform())]
            else:
                objects = [o for piece in pieces for o in self._build(piece, True)]
            self._obstacle_objects[name] = objects
        self._moving = fcl.DynamicAABBTreeCollisionManager()
        self._moving.registerObjects([o for b in reference if not b.fixed
                                      for o in self._objects[b.name]])
        self._moving.setup()
        self._environment = fcl.DynamicAABBTreeCollisionManager()
        self._environment.registerObjects(
            [o for b in reference if b.fixed for o in self._objects[b.name]]
            + [o for objs in self._obstacle_objects.values() for o in objs])
        self._environment.setup()

    @property
    def pairs(self) -> tuple[tuple[str, str], ...]:
        return self._names

    # ----------------------------------------------------------------------- construction
    def _register(self, name: str, geometry, transform, core=None, radius: float = 0.0):
        """A collision object of ``geometry``, owned by ``name``; fcl reports contacts by
        their geometries, which map back to the object and its owner."""
        obj = self._fcl.CollisionObject(geometry, transform)
        self._owner[id(obj)] = name
        self._by_geometry[id(geometry)] = obj
        self._keep.append(geometry)
        if core is not None:
            self._cores[id(obj)] = (core, radius)
        return obj

    def _build(self, body: Body, fixed: bool) -> list:
        """fcl objects for one body (its primitives), placed at the body's current vertices."""
        fcl = self._fcl
        v = body.array(1)[0]
        out = []
        if body.kind == "point":
            out.append(self._register(body.name, fcl.Sphere(max(body.radius, 1e-12)),
                                      fcl.Transform(v[0])))
        elif body.kind == "segment":
            from moveplan.robots.obstacles3d import rotation_z_to

            axis = v[1] - v[0]
            length = float(np.linalg.norm(axis))
            rotation = rotation_z_to(axis / length)
            out.append(self._register(body.name, fcl.Capsule(max(body.radius, 1e-12), length),
                                      fcl.Transform(rotation, 0.5 * (v[0] + v[1]))))
        elif body.kind == "boxes":
            for i in range(0, len(v), 4):
                axes = v[i + 1:i + 4]
                half = np.linalg.norm(axes, axis=1)
                rotation = (axes / half[:, None]).T
                out.append(self._register(body.name, fcl.Box(*(2 * half)),
                                          fcl.Transform(rotation, v[i])))
        else:  # plate or triangle: a BVH of the core polygon (local frame: its centroid)
            centre = v.mean(axis=0)
            local = v - centre
            core = fcl.BVHModel()
            core.beginModel(len(v), len(v) - 2)
            core.addSubModel(local, _fan(local))
            core.endModel()
            core_object = fcl.CollisionObject(core, fcl.Transform(centre))
            if body.radius > 0:
                n = np.cross(v[1] - v[0], v[2] - v[0])
                n = n / np.linalg.norm(n)
                # the polygon offset outward by the radius (each edge moved out), thickened
                # by the radius: a prism that holds the swept plate
                k = len(v)
                outward = [np.cross(local[(a + 1) % k] - local[a], n) for a in range(k)]
                outward = [u / np.linalg.norm(u) for u in outward]
                grown = np.array([local[a] + body.radius * (outward[a - 1] + outward[a])
                                  / (1.0 + outward[a - 1] @ outward[a]) for a in range(k)])
                hull = np.vstack([grown - body.radius * n, grown + body.radius * n])
                k = len(v)
                faces = [k, *range(k - 1, -1, -1), k, *range(k, 2 * k)]
                for a in range(k):
                    b = (a + 1) % k
                    faces += [4, a, b, k + b, k + a]
                prism = fcl.Convex(hull, 2 + k, np.array(faces, dtype=np.int64))
                out.append(self._register(body.name, prism, fcl.Transform(centre), core_object,
                                          body.radius))
                self._keep.append(core)
            else:
                out.append(self._register(body.name, core, fcl.Transform(centre)))
        return out

    def _place(self, body: Body, i: int) -> None:
        """Move the fcl objects of a moving body to configuration row i."""
        fcl = self._fcl
        v = np.asarray(body.vertices[i], dtype=float)
        objects = self._objects[body.name]
        if body.kind == "point":
            objects[0].setTransform(fcl.Transform(v[0]))
        elif body.kind == "segment":
            from moveplan.robots.obstacles3d import rotation_z_to

            axis = v[1] - v[0]
            objects[0].setTransform(fcl.Transform(rotation_z_to(axis / np.linalg.norm(axis)),
                                                  0.5 * (v[0] + v[1])))
        elif body.kind == "boxes":
            for obj, j in zip(objects, range(0, len(v), 4)):
                axes = v[j + 1:j + 4]
                rotation = (axes / np.linalg.norm(axes, axis=1)[:, None]).T
                obj.setTransform(fcl.Transform(rotation, v[j]))
        else:  # plates translate (the Delta's platform): their local shape is fixed
            transform = fcl.Transform(v.mean(axis=0))
            for obj in objects:
                obj.setTransform(transform)
                if id(obj) in self._cores:
                    self._cores[id(obj)][0].setTransform(transform)

    # ------------------------------------------------------------------------------ checks
    def _meet(self, o1, o2) -> bool:
        """Whether two fcl objects that the managers report as touching really meet."""
        fcl = self._fcl
        first = self._cores.get(id(o1), (o1, 0.0))
        second = self._cores.get(id(o2), (o2, 0.0))
        if first[1] == 0.0 and second[1] == 0.0:
            return True
        d = fcl.distance(first[0], second[0], fcl.DistanceRequest(), fcl.DistanceResult())
        return d <= first[1] + second[1]

    def check(self, X: np.ndarray, q: np.ndarray) -> np.ndarray:
        """(N, P) bool: pair p meets in configuration i (the pairs of :attr:`pairs`)."""
        fcl = self._fcl
        X = np.asarray(X, dtype=float)
        q = np.asarray(q, dtype=float)
        hits = np.zeros((len(X), len(self._names)), dtype=bool)
        finite = np.isfinite(X).all(axis=1) & np.isfinite(q).all(axis=1)
        hits[~finite] = True
        rows = np.flatnonzero(finite)
        if not rows.size:
            return hits
        bodies = [b for b in self.robot.bodies(X[rows], q[rows]) if not b.fixed]
        request = fcl.CollisionRequest(num_max_contacts=100000, enable_contact=True)
        for r, i in enumerate(rows):  # fcl checks one configuration at a time
            for body in bodies:
                self._place(body, r)
            self._moving.update()
            for manager_pair in ((self._moving, None), (self._moving, self._environment)):
                data = fcl.CollisionData(request=request)
                if manager_pair[1] is None:
                    manager_pair[0].collide(data, fcl.defaultCollisionCallback)
                else:
                    manager_pair[0].collide(manager_pair[1], data, fcl.defaultCollisionCallback)
                for contact in data.result.contacts:
                    pair = self._pair_of(contact.o1, contact.o2)
                    if pair is not None and not hits[i, pair] and self._meet(
                            self._object_of(contact.o1), self._object_of(contact.o2)):
                        hits[i, pair] = True
        return hits

    def _object_of(self, geometry):
        return self._by_geometry[id(geometry)]

    def _pair_of(self, g1, g2) -> int | None:
        o1, o2 = self._object_of(g1), self._object_of(g2)
        a, b = self._owner[id(o1)], self._owner[id(o2)]
        return self._index.get((a, b), self._index.get((b, a)))

    def clearances(self, X: np.ndarray, q: np.ndarray, p: int) -> np.ndarray:
        """(N,) fcl distance of pair p minus the radii, one configuration at a time."""
        fcl = self._fcl
        a, b = self._names[p]
        out = np.full(len(X), np.nan)
        bodies = {body.name: body for body in self.robot.bodies(X, q) if not body.fixed}
        for r in range(len(X)):
            for body in bodies.values():
                self._place(body, r)
            first = self._objects[a]
            second = self._objects.get(b, self._obstacle_objects.get(b))
            best = np.inf
            for o1 in first:
                for o2 in second:
                    c1, r1 = self._cores.get(id(o1), (o1, 0.0))
                    c2, r2 = self._cores.get(id(o2), (o2, 0.0))
                    d = fcl.distance(c1, c2, fcl.DistanceRequest(), fcl.DistanceResult())
                    best = min(best, d - r1 - r2)
            out[r] = best
        return out

