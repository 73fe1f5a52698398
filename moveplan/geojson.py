"""GeoJSON export of the free W-aspects of a 2-D aspect map (shapely polygons)."""

from __future__ import annotations

import json

import numpy as np

from moveplan.errors import InputError
from moveplan.files import write_json
from moveplan.regions import INSIDE, UNDECIDED

__all__ = ["aspect_polygons", "write_geojson"]


def aspect_polygons(aspect_map, plain: bool = False) -> list[tuple[object, object]]:
    """Shapely (multi)polygons of the 2-D W-aspects: [(aspect, geometry), ...].

    Each aspect is the union of its inside leaves and of the boundary leaves it owns.
    """
    import shapely

    tree = aspect_map.w_tree
    if tree.n != 2:
        raise InputError("GeoJSON polygons are for 2-D workspaces only")
    boxes = tree.leaf_boxes()
    # snapping to half the finest cell nodes the T-junctions of the quadtree exactly
    grid = 0.5 * float(np.min(boxes[:, :, 1] - boxes[:, :, 0]))
    out = []
    for aspect in aspect_map.plain_aspects if plain else aspect_map.aspects:
        channel = aspect_map.chart_channel(aspect)
        comps = aspect_map.components(channel)
        cls = tree.leaf_class(channel)
        members = np.flatnonzero(((cls == INSIDE) & (comps.labels == aspect.component)) |
                                 ((cls == UNDECIDED) & (comps.owner == aspect.component)))
        cells = shapely.box(boxes[members, 0, 0], boxes[members, 1, 0], boxes[members, 0, 1],
                            boxes[members, 1, 1])
        out.append((aspect, shapely.union_all(cells, grid_size=grid)))
    return out


def write_geojson(path, aspect_map) -> None:
    """Write the free W-aspects of a 2-D aspect map as a GeoJSON FeatureCollection."""
    import shapely

    features = [{"type": "Feature", "geometry": json.loads(shapely.to_geojson(geometry)),
                 "properties": aspect.to_json()}
                for aspect, geometry in aspect_polygons(aspect_map)]
    write_json(path, {"type": "FeatureCollection", "features": features})
