"""Free aspects: the connected, singularity- and collision-free regions of each working mode.

:func:`free_aspects` computes an :class:`AspectMap` (:mod:`moveplan.aspects.compute`); the map
holds the trees, the aspects, their measures and proven counts, and locates poses
(:mod:`moveplan.aspects.map`). What each answer proves is stated in those modules.
"""

from moveplan.aspects.channels import ChannelLayout, Chart
from moveplan.aspects.compute import (
    METHODS,
    MIN_CELLS,
    aspect_map_of,
    default_depth,
    default_min_depth,
    free_aspects,
)
from moveplan.aspects.map import (
    FORMAT_VERSION,
    Aspect,
    AspectMap,
    ChartCount,
    TotalCount,
    robot_digest,
)

__all__ = ["Aspect", "AspectMap", "Chart", "ChannelLayout", "ChartCount", "FORMAT_VERSION",
           "METHODS", "MIN_CELLS", "TotalCount", "aspect_map_of", "default_depth",
           "default_min_depth", "free_aspects", "robot_digest"]
