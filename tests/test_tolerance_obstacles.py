"""Obstacles under tolerance: polygons whose vertices move, rotated boxes and cylinders whose
centres and sizes are ranges, bounded by one obstacle that holds every design's (outer) or that
every design's holds (inner), checked against the designs' own obstacles."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from moveplan.certify import certify_path
from moveplan.certify.tolerance import certify_designs
from moveplan.errors import RobotDefinitionError
from moveplan.robots import load_robot

FIVEBAR = {"type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 5, "L4": 5}
CD = np.array([[4.0, 6.0], [10.0, 4.0]])


def _bounds_hold(points) -> tuple[float, float, float]:
    """Check that every design's polygon (the box's corners, 64 of them at most, and 60 random
    designs) is covered by the outer polygon and covers the inner one (shapely's exact
    predicates on the floats); return the areas of the inner, nominal and outer polygons."""
    robot = load_robot(FIVEBAR | {"obstacles": [{"type": "polygon", "name": "wall",
                                                 "points": points}]})
    box = robot.design_box
    outer = box.interval_robot("outer").point.obstacles
    inner = box.interval_robot("inner").point.obstacles
    assert outer[0].name == "wall"
    big = shapely.Polygon(outer[0].points)
    small = shapely.Polygon(inner[0].points) if inner else shapely.Polygon()
    assert big.is_valid and small.is_valid
    rng = np.random.default_rng(3)
    corners = box.corners()
    if len(corners) > 64:
        corners = corners[rng.choice(len(corners), 64, replace=False)]
    designs = np.vstack([corners, box.sample(60, rng)])
    checked = 0
    for values in designs:
        try:
            design = box.design(values)
        except RobotDefinitionError:
            continue  # a design whose polygon crosses itself is no robot
        polygon = shapely.Polygon(design.obstacles[0].points)
        assert big.covers(polygon), values
        assert small.is_empty or polygon.covers(small), values
        checked += 1
    assert checked >= 40
    return small.area, shapely.Polygon(robot.obstacles[0].points).area, big.area


def test_a_triangle_with_one_moving_vertex_is_bounded_tightly():
    inner, nominal, outer = _bounds_hold([[10, [1.9, 2.1]], [12, 2], [12, 4]])
    # exactly the union and the intersection of the designs' triangles (each of area 2): the
    # quadrilateral (10, 1.9) (12, 2) (12, 4) (10, 2.1), and the triangle (12, 2) (12, 4) (t, .)
    # where y = 2.1 - 0.05 (x - 10) meets y = 1.9 + 1.05 (x - 10), at x - 10 = 0.2 / 1.1
    assert nominal == pytest.approx(2.0)
    assert outer == pytest.approx(2.2, abs=1e-9)
    assert inner == pytest.approx(2 - 0.2 / 1.1, abs=1e-9)


def test_a_c_shape_whose_gap_closes_within_the_box():
    """A non-convex polygon whose two arms may move 0.3 towards each other across a gap of
    0.4: the outer polygon fills what the arms' bands enclose, the inner one loses the arms'
    tips and stays one piece."""
    c_shape = [[0, 0], [3, 0], [3, 1], [1, 1], [1, 1.4], [3, [1.1, 1.7]], [3, 2.4], [0, 2.4]]
    inner, nominal, outer = _bounds_hold(c_shape)
    assert 0 < inner < nominal < outer < 3 * 2.4


@pytest.mark.parametrize("seed", range(4))
def test_random_star_polygons_with_moving_vertices(seed):
    rng = np.random.default_rng(seed)
    count = int(rng.integers(4, 10))
    angles = np.sort(rng.uniform(0, 2 * math.pi, count))
    radii = rng.uniform(1.0, 2.0, count)
    points = []
    for a, r in zip(angles, radii):
        vertex = [20 + r * math.cos(a), 20 + r * math.sin(a)]
        for k in range(2):
            if rng.random() < 0.5:
                half = float(rng.uniform(0.0, 0.15))
                vertex[k] = [vertex[k] - half, vertex[k] + half]
        points.append(vertex)
    if all(not isinstance(c, list) for v in points for c in v):
        points[0][0] = [points[0][0] - 0.1, points[0][0] + 0.1]
    inner, nominal, outer = _bounds_hold(points)
    assert inner <= nominal <= outer


def test_a_vertex_sliding_along_its_edge():
    """A vertex that moves only along its edge's line: the edge's hull is a segment."""
    inner, nominal, outer = _bounds_hold([[[9.5, 10.5], 2], [12, 2], [12, 4]])
    assert (inner, nominal, outer) == pytest.approx((1.5, 2.0, 2.5), rel=1e-9)


# ---------------------------------------------------------------- verdicts for every design
@pytest.mark.parametrize("points, verdict", [
    ([[10, [1.9, 2.1]], [12, 2], [12, 4]], "feasible"),              # clear of the path
    ([[6.8, [4.75, 4.85]], [7.2, 4.8], [[6.95, 7.05], 5.5]], "infeasible"),  # across it
])
def test_certify_for_every_polygon(points, verdict):
    data = FIVEBAR | {"obstacles": [{"type": "polygon", "points": points}]}
    cert = certify_designs(data, CD)
    assert cert.verdict == verdict and cert.proof
    box = load_robot(data).design_box
    for values in box.corners():  # each corner design, as a point design, agrees
        assert certify_path(box.design(values), CD).feasible == (verdict == "feasible")


def test_a_polygon_whose_vertex_crosses_the_path_depends_on_the_design():
    """The triangle's top vertex reaches the path CD (y = 5 at x = 7) only above 4.9."""
    data = FIVEBAR | {"obstacles": [{"type": "polygon",
                                     "points": [[6.9, 4.0], [7.1, 4.0], [7.0, [4.5, 5.5]]]}]}
    cert = certify_designs(data, CD)
    assert cert.verdict == "depends" and cert.proof
    verdicts = {w.certificate.feasible: w.design["obstacles[0].points[2][1]"]
                for w in cert.witnesses}
    assert set(verdicts) == {True, False}
    assert verdicts[True] < 5.0 < verdicts[False] + 0.15  # (the links meet it a bit lower)
    box = load_robot(data).design_box
    for feasible, y in verdicts.items():  # each witness re-certified as a point design
        again = certify_path(box.design({"obstacles[0].points[2][1]": y}), CD)
        assert again.feasible == feasible and again.proof


# -------------------------------------------------------------------- boxes and cylinders
def _box_corners(center, size, rotation) -> np.ndarray:
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    return np.asarray(center) + (signs * 0.5 * np.asarray(size)) @ np.asarray(rotation).T


def _in_box(points, center, size, rotation, slack=1e-12) -> bool:
    local = (np.asarray(points) - center) @ np.asarray(rotation)
    return bool(np.all(np.abs(local) <= 0.5 * np.asarray(size) + slack))


def _prism_corners(center, radius, height, frame, sides) -> np.ndarray:
    """The prism's vertices: at the angles (2 k + 1) pi / sides, circumradius
    apothem / cos(pi / sides), at both ends of its axis (the third column of ``frame``)."""
    angles = (2 * np.arange(sides) + 1) * math.pi / sides
    ring = radius / math.cos(math.pi / sides) * np.stack([np.cos(angles), np.sin(angles)], 1)
    local = np.vstack([np.column_stack([ring, np.full(sides, z)])
                       for z in (-0.5 * height, 0.5 * height)])
    return np.asarray(center) + local @ np.asarray(frame).T


def _in_prism(points, center, radius, height, frame, sides, slack=1e-12) -> bool:
    local = (np.asarray(points) - center) @ np.asarray(frame)
    normals = 2 * np.arange(sides) * math.pi / sides
    faces = local[:, :1] * np.cos(normals) + local[:, 1:2] * np.sin(normals)
    return bool(np.all(faces <= radius + slack)
                and np.all(np.abs(local[:, 2]) <= 0.5 * height + slack))


def test_rotated_boxes_and_cylinders_are_bounded_for_every_design():
    """Every design's rotated box and tilted cylinder (corners and random designs) lies in the
    outer one and holds the inner one: their vertices checked against the other's faces."""
    from moveplan.robots.obstacles3d import rotation_z_to

    c, s = math.cos(0.5), math.sin(0.5)
    rotation = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
    axis = [0.3, -0.2, 1.0]
    data = {"type": "delta", "obstacles": [
        {"type": "box", "name": "crate", "rotation": rotation,
         "center": [[-0.01, 0.01], -0.05, {"nominal": -0.93, "tol": 0.005}],
         "size": [0.16, [0.29, 0.31], 0.2]},
        {"type": "cylinder", "name": "post", "axis": axis, "sides": 8,
         "center": [0.3, [0.29, 0.31], -0.9], "radius": [0.04, 0.05],
         "height": {"nominal": 0.3, "tol": 0.01}}]}
    box = load_robot(data).design_box
    assert len(box) == 6
    frame = rotation_z_to(np.asarray(axis) / np.linalg.norm(axis))
    outer = box.interval_robot("outer").point.obstacles
    inner = box.interval_robot("inner").point.obstacles
    designs = np.vstack([box.corners(), box.sample(40, np.random.default_rng(2))])
    for values in designs:
        crate, post = box.design(values).obstacles
        assert np.allclose(crate.rotation, rotation) and np.allclose(post.axis, outer[1].axis)
        corners = _box_corners(crate.center, crate.size, rotation)
        assert _in_box(corners, outer[0].center, outer[0].size, rotation)
        assert _in_box(_box_corners(inner[0].center, inner[0].size, rotation), crate.center,
                       crate.size, rotation)
        assert _in_prism(_prism_corners(post.center, post.radius, post.height, frame, 8),
                         outer[1].center, outer[1].radius, outer[1].height, frame, 8)
        assert _in_prism(_prism_corners(inner[1].center, inner[1].radius, inner[1].height,
                                        frame, 8),
                         post.center, post.radius, post.height, frame, 8)
    # and the bounds are not loose: the outer crate is the nominal grown by the centre's range
    # projected on its axes (2 x 0.01 cos 0.5 on x, ...), not by a sphere about it
    grown = np.asarray(outer[0].size) - np.asarray(load_robot(data).obstacles[0].size)
    assert grown == pytest.approx([0.02 * c, 0.01 + 0.02 * s, 0.01], abs=1e-9)
    assert outer[1].radius == pytest.approx(0.05 + 0.01, abs=1e-9)
    assert inner[1].radius == pytest.approx(0.04 - 0.01, abs=1e-9)


def test_an_obstacle_no_design_is_sure_to_hold_is_left_out_of_the_inner_robot():
    """A triangle of size 0.2 whose vertices move by 0.3, and a box whose centre moves by more
    than its half size: no point is inside every design's, so the inner robot has neither;
    the outer one has both, named as in the file."""
    data = FIVEBAR | {"obstacles": [
        {"type": "polygon", "name": "chip",
         "points": [[[9.7, 10.3], 2.0], [10.2, [1.7, 2.3]], [[9.8, 10.4], 2.2]]},
        {"type": "circle", "name": "pin", "center": [[13.0, 14.0], 9.0], "radius": 0.2},
        {"type": "circle", "name": "post", "center": [-3, 9], "radius": 0.5}]}
    box = load_robot(data).design_box
    outer = box.interval_robot("outer").point.obstacles
    inner = box.interval_robot("inner").point.obstacles
    assert [o.name for o in outer] == ["chip", "pin", "post"]
    assert [o.name for o in inner] == ["post"] and inner[0].radius == 0.5
    assert outer[1].radius == pytest.approx(0.2 + 0.5)
