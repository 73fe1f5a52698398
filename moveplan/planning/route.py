"""A coarse route through one aspect, read off the aspect map.

The inside leaves of an aspect and their face adjacency form a graph; its shortest path
(scipy.sparse.csgraph.dijkstra, leaf centres as nodes) is a route from start to goal that stays
in the aspect as far as the map can tell. The planner uses it twice: the aspect sampler draws
part of its states from the route's leaves (the corridor), so that thin passages on the way are
sampled as often as wide halls; and when OMPL alone does not connect two poses in time, OMPL
plans the short legs between route waypoints. Everything is certified afterwards as usual.

The graph (leaves, centres, edge weights) is built once per map and aspect; a route costs one
Dijkstra search.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

from moveplan.core.angles import wrap_steps
from moveplan.regions import INSIDE

__all__ = ["Route", "aspect_corridor", "aspect_route"]


@dataclass(frozen=True)
class Route:
    """A route through an aspect: ``points`` (M, n), start, leaf centres, goal (periodic
    coordinates unwrapped continuously from the start), and ``leaves`` (M - 2,), the map's
    leaf index of every centre."""

    points: np.ndarray
    leaves: np.ndarray


class _Graph:
    """The inside leaves of one aspect's inner component and their weighted adjacency."""

    def __init__(self, aspect_map, aspect) -> None:
        robot = aspect_map.robot
        tree = aspect_map.w_tree
        channel = aspect_map.chart_channel(aspect)
        components = aspect_map.components(channel)
        self.inside = np.flatnonzero((tree.leaf_class(channel) == INSIDE)
                                     & (components.labels == aspect.component))
        self.periodic = np.asarray(robot.pose_periodic, dtype=bool)
        self.side = tree.box[:, 1] - tree.box[:, 0]
        self.centers = tree.leaf_boxes()[self.inside].mean(axis=2)
        graph = tree.adjacency()[self.inside][:, self.inside].tocoo()
        steps = wrap_steps(self.centers[graph.row] - self.centers[graph.col],
                         self.periodic) / self.side
        weights = np.sqrt(np.einsum("ki,ki->k", steps, steps))
        self.matrix = sp.csr_matrix((weights, (graph.row, graph.col)),
                                    shape=(len(self.inside),) * 2)


def aspect_corridor(aspect_map, aspect, start, goal) -> Route | None:
    """The :class:`Route` from ``start`` to ``goal`` through the inside leaves of ``aspect``,
    or None when the map does not connect them."""
    robot = aspect_map.robot
    key = ("route graph", aspect.chart, aspect.component, aspect.free)
    graph = aspect_map.data.derived(key, lambda: _Graph(aspect_map, aspect))
    if not len(graph.inside):
        return None
    periodic = graph.periodic
    ends = np.stack([np.asarray(start, float), np.asarray(goal, float)])
    # the nearest inside leaf of the aspect to each end (the end itself may be in a boundary
    # leaf): the first and last legs are short
    gaps = wrap_steps(graph.centers[None] - robot.wrap_poses(ends)[:, None], periodic) / graph.side
    source, target = np.argmin(np.einsum("eki,eki->ek", gaps, gaps), axis=1)
    distance, predecessor = dijkstra(graph.matrix, indices=source, return_predecessors=True)
    if not np.isfinite(distance[target]):
        return None
    chain = [target]
    while chain[-1] != source:
        chain.append(predecessor[chain[-1]])
    chain = np.array(chain[::-1])
    points = np.vstack([ends[:1], graph.centers[chain], ends[1:]])
    # continuous periodic coordinates: accumulate wrapped increments from the start
    increments = wrap_steps(np.diff(points, axis=0), periodic)
    points = np.vstack([points[:1], points[:1] + np.cumsum(increments, axis=0)])
    return Route(points=points, leaves=graph.inside[chain])


def aspect_route(aspect_map, aspect, start, goal) -> np.ndarray | None:
    """A polyline (M, n) from ``start`` to ``goal`` through the inside leaves of ``aspect``.

    Periodic coordinates are unwrapped along the route (continuous from ``start``), so the last
    vertex is ``goal`` up to multiples of 2 pi. None when the map does not connect them.
    """
    route = aspect_corridor(aspect_map, aspect, start, goal)
    return None if route is None else route.points
