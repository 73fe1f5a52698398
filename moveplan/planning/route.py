"""A coarse route through one aspect, read off the aspect map.

The inside leaves of an aspect and their face adjacency form a graph; its shortest path
(scipy.sparse.csgraph.dijkstra, leaf centres as nodes) is a route from start to goal that stays
in the aspect as far as the map can tell. The planner uses it when OMPL alone does not connect
two poses in time: OMPL then plans the short legs between route waypoints, and everything is
certified afterwards as usual.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

from moveplan.angles import wrap_to_pi
from moveplan.regions import INSIDE

__all__ = ["aspect_route"]


def _wrapped(delta: np.ndarray, periodic: np.ndarray) -> np.ndarray:
    out = delta.copy()
    out[..., periodic] = wrap_to_pi(out[..., periodic])
    return out


def aspect_route(aspect_map, aspect, start, goal) -> np.ndarray | None:
    """A polyline (M, n) from ``start`` to ``goal`` through the inside leaves of ``aspect``.

    Periodic coordinates are unwrapped along the route (continuous from ``start``), so the last
    vertex is ``goal`` up to multiples of 2 pi. None when the map does not connect them.
    """
    robot = aspect_map.robot
    tree = aspect_map.w_tree
    channel = aspect_map.chart_channel(aspect)
    components = aspect_map.components(channel)
    inside = np.flatnonzero((tree.leaf_class(channel) == INSIDE)
                            & (components.labels == aspect.component))
    if not len(inside):
        return None
    periodic = np.asarray(robot.pose_periodic, dtype=bool)
    side = tree.box[:, 1] - tree.box[:, 0]
    centers = tree.leaf_boxes()[inside].mean(axis=2)
    ends = np.stack([np.asarray(start, float), np.asarray(goal, float)])
    # the nearest inside leaf of the aspect to each end (the end itself may be in a boundary
    # leaf): the first and last legs are short
    gaps = _wrapped(centers[None] - robot.wrap_poses(ends)[:, None], periodic) / side
    source, target = np.argmin(np.einsum("eki,eki->ek", gaps, gaps), axis=1)
    graph = tree.adjacency()[inside][:, inside].tocoo()
    steps = _wrapped(centers[graph.row] - centers[graph.col], periodic) / side
    weights = np.sqrt(np.einsum("ki,ki->k", steps, steps))
    matrix = sp.csr_matrix((weights, (graph.row, graph.col)), shape=(len(inside),) * 2)
    distance, predecessor = dijkstra(matrix, indices=source, return_predecessors=True)
    if not np.isfinite(distance[target]):
        return None
    chain = [target]
    while chain[-1] != source:
        chain.append(predecessor[chain[-1]])
    points = np.vstack([ends[:1], centers[chain[::-1]], ends[1:]])
    # continuous periodic coordinates: accumulate wrapped increments from the start
    increments = _wrapped(np.diff(points, axis=0), periodic)
    return np.vstack([points[:1], points[:1] + np.cumsum(increments, axis=0)])
