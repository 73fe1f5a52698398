"""What algorithms derive from an :class:`~moveplan.aspects.AspectMap` and keep between calls.

An aspect map is a finished, immutable description (pinocchio's *Model*): the robot, the channel
layout, the trees, the aspects, the proven links. The scratch data that answering questions
about it needs (pinocchio's *Data*) lives apart from it, in one :class:`MapData` that the map
creates empty along with itself (``amap.data``) and that goes with it:

- the chart functions of the robot (:class:`~moveplan.geometry.charts.ChartFunctions`), with and
  without the collision conditions, for exact checks of single poses;
- the components of every workspace-tree channel with the map's links (the tree caches the
  components without links and its face structures itself: :class:`~moveplan.regions.RegionTree`);
- the lookups the layers above build once per map (:meth:`MapData.derived`): planning keeps
  there, per aspect, its leaf codes (``("cells", chart, component, free)``), its sampling
  region (``("region", chart, component, free, undecided)``) and its route graph
  (``("route graph", chart, component, free)``).

Every entry is built on first use from the parts the map was constructed with, which never
change, so an entry is never stale. Copies of a map made with :func:`dataclasses.replace` get a
new, empty ``MapData``; a pickled map carries none of it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from moveplan.geometry.charts import ChartFunctions
    from moveplan.regions import Components, RegionTree
    from moveplan.robots.base import ParallelManipulator

__all__ = ["MapData", "channel_components"]


def channel_components(tree: RegionTree, channel: int, links: dict, min_cells: int
                       ) -> Components:
    """The components of one channel of a map's workspace ``tree`` with the map's proven
    ``links`` (channel -> pairs of leaves) merged, and components under ``min_cells`` finest
    cells merged or dropped (corner-sampled maps)."""
    return tree.components(channel, min_cells, tuple(links.get(int(channel), ())))


class MapData:
    """The scratch data derived from one aspect map (see the module's text): created empty,
    filled on first use, dropped with the map.

    Parameters
    ----------
    robot, w_tree, links, min_cells
        The parts of the map everything here is derived from (the map's own objects).
    """

    def __init__(self, robot: ParallelManipulator, w_tree: RegionTree, links: dict,
                 min_cells: int) -> None:
        self._robot, self._tree, self._links, self._min_cells = robot, w_tree, links, min_cells
        self._functions: dict[bool, ChartFunctions] = {}
        self._components: dict[int, Components] = {}
        self._derived: dict[Any, Any] = {}

    def chart_functions(self, collisions: bool = True) -> ChartFunctions:
        """The robot's :class:`~moveplan.geometry.charts.ChartFunctions`, with the collision
        conditions or without them (built once each)."""
        collisions = bool(collisions)
        functions = self._functions.get(collisions)
        if functions is None:
            from moveplan.geometry.charts import ChartFunctions

            functions = self._functions[collisions] = ChartFunctions(self._robot,
                                                                     collisions=collisions)
        return functions

    def components(self, channel: int) -> Components:
        """The components of one workspace-tree channel with the map's links
        (:func:`channel_components`, built once per channel)."""
        if isinstance(channel, bool) or not isinstance(channel, (int, np.integer)):
            # (not a channel number: the tree says what is wrong with it, nothing is kept)
            return channel_components(self._tree, channel, self._links, self._min_cells)
        channel = int(channel)
        comps = self._components.get(channel)
        if comps is None:
            comps = self._components[channel] = channel_components(
                self._tree, channel, self._links, self._min_cells)
        return comps

    def derived(self, key, build: Callable[[], Any]) -> Any:
        """``build()`` once per ``key`` (hashable; by convention a tuple whose first entry
        names the kind of object); later calls return the same object."""
        if key not in self._derived:
            self._derived[key] = build()
        return self._derived[key]

    def clear(self) -> None:
        """Drop everything built so far (it is rebuilt on demand)."""
        self._functions.clear()
        self._components.clear()
        self._derived.clear()

    def __getstate__(self) -> dict:
        # the parts only: what is derived is rebuilt where the map is used
        return {"parts": (self._robot, self._tree, self._links, self._min_cells)}

    def __setstate__(self, state: dict) -> None:
        self.__init__(*state["parts"])

    def __repr__(self) -> str:
        return (f"MapData(chart functions: {len(self._functions)}, components: "
                f"{len(self._components)}, derived: {len(self._derived)})")
