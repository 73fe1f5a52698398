"""Free aspects: the connected, singularity- and collision-free regions of each working mode.

:func:`free_aspects` computes an :class:`AspectMap` (:mod:`moveplan.aspects.compute`); the map
holds the trees, the aspects, their measures and proven counts, and locates poses
(:mod:`moveplan.aspects.map`). What each answer proves is stated in those modules.
"""

from moveplan.aspects.compute import (
    METHODS,
    MIN_CELLS,
    aspect_map_of,
    default_depth,
    default_min_depth,
    free_aspects,
)
from moveplan.aspects.map import FORMAT_VERSION, Aspect, AspectMap, ChartCount, robot_digest
from moveplan.channels import ChannelLayout, Chart

__all__ = ["Aspect", "AspectMap", "Chart", "ChannelLayout", "ChartCount", "FORMAT_VERSION",
           "METHODS", "MIN_CELLS", "aspect_map_of", "default_depth", "default_min_depth",
           "free_aspects", "robot_digest"]
