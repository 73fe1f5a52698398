"""GeoJSON export of the free W-aspects of a 2-D aspect map (shapely polygons)."""

from __future__ import annotations

import json
from collections.abc import Callable

import numpy as np

from moveplan.core.files import write_json
from moveplan.errors import InputError
from moveplan.regions import INSIDE, UNDECIDED

__all__ = ["aspect_polygons", "write_geojson"]


def aspect_polygons(aspect_map, collisions: bool = True,
                    progress: Callable[[int], object] | None = None) -> list[tuple[object, object]]:
    """Shapely (multi)polygons of the 2-D W-aspects: [(aspect, geometry), ...].

    The free aspects, or with ``collisions=False`` the plain ones. Each aspect is the union
    of its inside leaves and of the boundary leaves it owns.
    ``progress``, when given, is called with 1 after each aspect (a tqdm bar's ``update``).
    """
    import shapely

    tree = aspect_map.w_tree
    if tree.n != 2:
        raise InputError("GeoJSON polygons are for 2-D workspaces only")
    boxes = tree.leaf_boxes()
    # snapping to half the finest cell nodes the T-junctions of the quadtree exactly
    grid = 0.5 * float(np.min(boxes[:, :, 1] - boxes[:, :, 0]))
    out = []
    for aspect in aspect_map.aspects if collisions else aspect_map.plain_aspects:
        channel = aspect_map.chart_channel(aspect)
        comps = aspect_map.components(channel)
        cls = tree.leaf_class(channel)
        members = np.flatnonzero(((cls == INSIDE) & (comps.labels == aspect.component)) |
                                 ((cls == UNDECIDED) & (comps.owner == aspect.component)))
        cells = shapely.box(boxes[members, 0, 0], boxes[members, 1, 0], boxes[members, 0, 1],
                            boxes[members, 1, 1])
        out.append((aspect, shapely.union_all(cells, grid_size=grid)))
        if progress is not None:
            progress(1)
    return out


def write_geojson(path, aspect_map, progress: Callable[[int], object] | None = None) -> None:
    """Write the free W-aspects of a 2-D aspect map as a GeoJSON FeatureCollection
    (``progress``: called with 1 after each aspect).

    Every feature's properties are the aspect's JSON and ``robot_sha256``, the robot's
    fingerprint (:func:`moveplan.robots.fingerprint`), so that a polygon cannot pass for
    another robot's; the collection also carries ``robot_sha256`` and ``robot`` (its robot
    file) as foreign members (RFC 7946, section 6.1).
    """
    import shapely

    from moveplan.robots import fingerprint

    sha256 = fingerprint(aspect_map.robot)
    features = [{"type": "Feature", "geometry": json.loads(shapely.to_geojson(geometry)),
                 "properties": {**aspect.to_json(), "robot_sha256": sha256}}
                for aspect, geometry in aspect_polygons(aspect_map, progress=progress)]
    write_json(path, {"type": "FeatureCollection", "robot_sha256": sha256,
                      "robot": aspect_map.robot.to_json(), "features": features})
