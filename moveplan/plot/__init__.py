"""Figures: robots, region trees, workspaces, free aspects, paths and motions (matplotlib).

Every ``plot_*`` function draws on ``ax`` (default: the current pyplot axes), returns the artists
it made and never calls ``plt.show()``. matplotlib is imported inside the functions, so importing
moveplan stays light. Leaves and bodies are drawn as a few collections, never one patch per leaf.

Region trees are drawn from their leaves rasterised on the tree's lattice (at most 2^11 cells a
side) and merged into disjoint row rectangles, one PolyCollection per region: few polygons, no
seams, and translucent colours do not darken where leaves overlap. Trees of 3-D regions (the
3-RPR, X = (x, y, phi)) are drawn through a 2-D view: the *projection* onto the coordinates other
than ``axis`` (``value=None``) or the *slice* coordinate[axis] == ``value``.

:func:`aspect_figures` writes the paper's figure set as PNG files without touching pyplot.
"""

from __future__ import annotations

from moveplan.plot._style import aspect_color
from moveplan.plot.aspects import (
                                   plot_aspect,
                                   plot_end_aspects,
                                   plot_joint_space,
                                   plot_path,
                                   plot_q_aspects,
                                   plot_w_aspects,
                                   plot_workspace,
)
from moveplan.plot.files import aspect_figures, save_path_figure, save_plan_figure
from moveplan.plot.paths import draw_path, legend
from moveplan.plot.regions import (
                                   plot_components,
                                   plot_region,
                                   plot_region_projection,
                                   plot_region_slice,
)
from moveplan.plot.robot import (
                                   plot_motion,
                                   plot_obstacles,
                                   plot_robot,
                                   plot_working_modes,
                                   save_animation,
)

__all__ = ["aspect_color", "aspect_figures", "draw_path", "legend", "plot_aspect",
           "plot_components", "plot_end_aspects", "plot_joint_space",
           "plot_motion", "plot_obstacles", "plot_path", "plot_q_aspects", "plot_region",
           "plot_region_projection", "plot_region_slice", "plot_robot", "plot_w_aspects",
           "plot_working_modes", "plot_workspace", "save_animation", "save_path_figure",
           "save_plan_figure"]
