"""3-D obstacles of spatial robots: their robot-file form and the primitives that model them.

Robot-file forms (lengths in the robot's unit)::

    {"type": "box", "center": [x, y, z], "size": [sx, sy, sz]}            axis-aligned
    {"type": "box", "center": ..., "size": ..., "rotation": [[..], [..], [..]]}   oriented
    {"type": "sphere", "center": [x, y, z], "radius": r}
    {"type": "cylinder", "center": [x, y, z], "radius": r, "height": h,
     "axis": [0, 0, 1], "sides": 8}
    {"type": "mesh", "vertices": [[x, y, z], ...], "triangles": [[i, j, k], ...]}
    {"type": "mesh", "file": "part.stl"}      (STL, OBJ, ... read with trimesh: extra "mesh")

Every obstacle may carry a ``name``. A box's ``rotation`` is the matrix whose columns are the
box's axes in the world frame (orthonormal, determinant +1).

What is checked (the same model for the proofs, the numpy and the fcl checks, the drawings):
boxes and spheres as they are; a cylinder as the regular ``sides``-gon prism circumscribing it
(apothem = radius), the union of sides / 2 oriented boxes (a cylinder's separation from a
capsule has no closed form, a box's has); a mesh as its surface triangles (as fcl's BVH models
do: a body wholly inside a closed mesh, touching none of its triangles, is not a collision).
"""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np

from moveplan.core.checks import is_whole, short
from moveplan.errors import RobotDefinitionError
from moveplan.robots.base import Body, Obstacle

__all__ = ["obstacle_pieces", "parse_spatial_obstacle", "prism_boxes", "rotation_z_to"]

_KEYS = {
    "box": {"type", "center", "size", "rotation", "name"},
    "sphere": {"type", "center", "radius", "name"},
    "cylinder": {"type", "center", "radius", "height", "axis", "sides", "name"},
    "mesh": {"type", "vertices", "triangles", "file", "name"},
}


def _number(value: Any, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise RobotDefinitionError(f"{what} must be a finite number; got {value!r}")
    return float(value)


def _positive(value: Any, what: str) -> float:
    number = _number(value, what)
    if number <= 0:
        raise RobotDefinitionError(f"{what} must be > 0; got {value!r}")
    return number


def _vector(value: Any, what: str) -> tuple[float, float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise RobotDefinitionError(f"{what} must be a point [x, y, z]; got {value!r}")
    return tuple(_number(v, f"{what}[{k}]") for k, v in enumerate(value))


def _only(data: dict, allowed: set[str], where: str) -> None:
    unknown = sorted(set(data) - allowed)
    if unknown:
        raise RobotDefinitionError(
            f"{where}: unknown key(s) {', '.join(map(repr, unknown))}; allowed: "
            f"{', '.join(sorted(allowed))}")


def _require(data: dict, keys: tuple[str, ...], where: str, kind: str) -> None:
    missing = [k for k in keys if k not in data]
    if missing:
        raise RobotDefinitionError(f"{where}: a {kind} needs {', '.join(map(repr, keys))}; "
                                   f"missing {', '.join(map(repr, missing))}")


def _rotation(value: Any, what: str) -> tuple[tuple[float, ...], ...]:
    try:
        matrix = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        matrix = None
    if matrix is None or matrix.shape != (3, 3) or not np.all(np.isfinite(matrix)):
        raise RobotDefinitionError(f"{what} must be a 3x3 rotation matrix [[..], [..], [..]]; "
                                   f"got {value!r}")
    if not (np.allclose(matrix.T @ matrix, np.eye(3), atol=1e-9)
            and np.linalg.det(matrix) > 0):
        raise RobotDefinitionError(f"{what} must be a rotation (orthonormal columns, "
                                   f"determinant +1); got {value!r}")
    return tuple(tuple(float(v) for v in row) for row in matrix)


def rotation_z_to(direction) -> np.ndarray:
    """A rotation matrix taking +z onto the unit vector ``direction`` (3,)."""
    direction = np.asarray(direction, dtype=float)
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z, direction)
    sine, cosine = float(np.linalg.norm(axis)), float(direction @ z)
    if sine < 1e-12:
        return np.eye(3) if cosine > 0 else np.diag([1.0, -1.0, -1.0])
    k = axis / sine
    skew = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + sine * skew + (1 - cosine) * skew @ skew


def _read_mesh(path: str, where: str) -> tuple[np.ndarray, np.ndarray]:
    try:
        import trimesh
    except ImportError:
        raise RobotDefinitionError(
            f"{where}: reading mesh files needs trimesh (pip install 'moveplan[mesh]')"
        ) from None
    if not os.path.exists(path):
        raise RobotDefinitionError(f"{where}.file: no such file {path!r}")
    try:
        mesh = trimesh.load(path, force="mesh")
    except Exception as error:  # trimesh raises many kinds for unreadable files
        raise RobotDefinitionError(f"{where}.file: cannot read mesh {path!r}: {error}") from None
    return np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=np.int64)


def _mesh(data: dict, where: str, base_dir: str | None):
    source = ""
    if "file" in data:
        if "vertices" in data or "triangles" in data:
            raise RobotDefinitionError(f"{where}: give either 'file' or 'vertices' and "
                                       "'triangles', not both")
        source = data["file"]
        if not isinstance(source, str) or not source:
            raise RobotDefinitionError(f"{where}.file must be a path; got {source!r}")
        path = source if os.path.isabs(source) or base_dir is None else os.path.join(
            base_dir, source)
        vertices, triangles = _read_mesh(path, where)
    else:
        _require(data, ("vertices", "triangles"), where, "mesh")
        try:
            vertices = np.asarray(data["vertices"], dtype=float)
            triangles = np.asarray(data["triangles"])
        except (TypeError, ValueError):
            raise RobotDefinitionError(f"{where}: vertices must be [x, y, z] points and "
                                       "triangles [i, j, k] indices") from None
        if vertices.ndim != 2 or vertices.shape[1] != 3 or not np.all(np.isfinite(vertices)):
            raise RobotDefinitionError(f"{where}.vertices must be a list of finite [x, y, z]")
        if (triangles.ndim != 2 or triangles.shape[1] != 3 or len(triangles) == 0
                or not np.issubdtype(triangles.dtype, np.integer)):
            raise RobotDefinitionError(f"{where}.triangles must be a non-empty list of "
                                       "[i, j, k] vertex indices (whole numbers)")
    if len(triangles) == 0 or triangles.min() < 0 or triangles.max() >= len(vertices):
        raise RobotDefinitionError(f"{where}.triangles: indices must lie in 0..{len(vertices) - 1}")
    v = vertices[triangles]
    area2 = np.linalg.norm(np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]), axis=1)
    size = np.ptp(vertices, axis=0).max() if len(vertices) else 0.0
    keep = area2 > 1e-12 * size ** 2  # a degenerate triangle adds nothing to a surface
    if not keep.any():
        raise RobotDefinitionError(f"{where}: every triangle of the mesh is degenerate")
    return source, vertices, triangles[keep]


def parse_spatial_obstacle(data: dict, index: int, name: str,
                           base_dir: str | None = None) -> Obstacle:
    """One 3-D obstacle from its robot-file form (see the module docstring)."""
    where = f"obstacles[{index}]"
    kind = data["type"]
    _only(data, _KEYS[kind], where)
    if kind == "sphere":
        _require(data, ("center", "radius"), where, kind)
        return Obstacle("sphere", center=_vector(data["center"], f"{where}.center"),
                        radius=_positive(data["radius"], f"{where}.radius"), name=name)
    if kind == "box":
        _require(data, ("center", "size"), where, kind)
        size = _vector(data["size"], f"{where}.size")
        if min(size) <= 0:
            raise RobotDefinitionError(f"{where}.size must be three lengths > 0; got "
                                       f"{data['size']!r}")
        rotation = () if data.get("rotation") is None else _rotation(data["rotation"],
                                                                     f"{where}.rotation")
        return Obstacle("box", center=_vector(data["center"], f"{where}.center"), size=size,
                        rotation=rotation, name=name)
    if kind == "cylinder":
        _require(data, ("center", "radius", "height"), where, kind)
        axis = np.asarray(_vector(data.get("axis", [0.0, 0.0, 1.0]), f"{where}.axis"))
        if not np.linalg.norm(axis) > 0:
            raise RobotDefinitionError(f"{where}.axis must be a non-zero vector")
        sides = data.get("sides", 8)
        if not (is_whole(sides) and sides >= 4 and sides % 2 == 0):
            raise RobotDefinitionError(f"{where}.sides must be an even whole number >= 4; got "
                                       f"{short(sides)}")
        return Obstacle("cylinder", center=_vector(data["center"], f"{where}.center"),
                        radius=_positive(data["radius"], f"{where}.radius"),
                        height=_positive(data["height"], f"{where}.height"),
                        axis=tuple(float(a) for a in axis / np.linalg.norm(axis)), sides=sides,
                        name=name)
    source, vertices, triangles = _mesh(data, where, base_dir)
    return Obstacle("mesh", vertices=tuple(tuple(map(float, v)) for v in vertices),
                    triangles=tuple(tuple(int(i) for i in t) for t in triangles),
                    source=source, name=name)


def prism_boxes(center, apothem: float, height: float, sides: int = 6, angle: float = 0.0,
                frame=None) -> tuple:
    """The regular ``sides``-gon prism as the union of sides / 2 oriented boxes.

    Box j is rotated by ``angle + j 2 pi / sides`` about the prism's axis, with half-sizes
    ``apothem`` (towards a face), ``apothem tan(pi / sides)`` and ``height / 2``: their union is
    exactly the prism (every point of the polygon lies within apothem tan(pi / sides) of one of
    the boxes' long axes). ``center`` is a coordinate triple of protocol values; ``frame`` a
    3x3 rotation whose columns are the prism's local x, y and axis (default: the identity).

    Returns the box vertices in coordinate form: per box its centre and three half-axis vectors.
    """
    if sides < 4 or sides % 2:
        raise RobotDefinitionError(f"a polygonal prism needs an even number of sides >= 4; got "
                                   f"{sides!r}")
    frame = np.eye(3) if frame is None else np.asarray(frame, dtype=float)
    half_width = apothem * math.tan(math.pi / sides)
    out = []
    for j in range(sides // 2):
        a = angle + 2.0 * math.pi * j / sides
        local = ((apothem * math.cos(a), apothem * math.sin(a), 0.0),
                 (-half_width * math.sin(a), half_width * math.cos(a), 0.0),
                 (0.0, 0.0, 0.5 * height))
        out.append(tuple(center))
        for v in local:
            out.append(tuple(float(frame[k] @ np.asarray(v)) for k in range(3)))
    return tuple(out)


def _box_vertices(center, half_axes) -> tuple:
    return (tuple(float(c) for c in center),
            *(tuple(float(c) for c in axis) for axis in half_axes))


def obstacle_pieces(obstacle: Obstacle, name: str) -> list[Body]:
    """The fixed primitive bodies that model a 3-D obstacle (see the module docstring), with
    constant coordinates: a sphere is a ``point`` of its radius, a box one ``boxes`` body, a
    cylinder one ``boxes`` body of sides / 2 boxes, a mesh one ``triangle`` per triangle."""
    kind = obstacle.kind
    if kind == "sphere":
        return [Body(name, "point", (tuple(float(c) for c in obstacle.center),),
                     float(obstacle.radius), frozenset(), fixed=True)]
    if kind == "box":
        rotation = np.asarray(obstacle.rotation) if obstacle.rotation else np.eye(3)
        half = [rotation[:, k] * (0.5 * obstacle.size[k]) for k in range(3)]
        return [Body(name, "boxes", _box_vertices(obstacle.center, half), 0.0, frozenset(),
                     fixed=True)]
    if kind == "cylinder":
        frame = rotation_z_to(obstacle.axis)
        boxes = prism_boxes(tuple(float(c) for c in obstacle.center), obstacle.radius,
                            obstacle.height, obstacle.sides, frame=frame)
        return [Body(name, "boxes", boxes, 0.0, frozenset(), fixed=True)]
    if kind == "mesh":
        vertices = np.asarray(obstacle.vertices, dtype=float)
        return [Body(name, "triangle", tuple(tuple(float(c) for c in vertices[i]) for i in tri),
                     0.0, frozenset(), fixed=True) for tri in obstacle.triangles]
    raise ValueError(f"not a 3-D obstacle: {kind!r}")
