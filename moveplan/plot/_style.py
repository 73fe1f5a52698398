"""Colours and small helpers shared by the plotting modules."""

from __future__ import annotations

import numpy as np

# tab10 without its grey, which is kept for backgrounds and obstacles
_PALETTE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
            "#bcbd22", "#17becf")
_BACKGROUND = "0.88"
_OBSTACLE = "0.6"
_RASTER_LEVEL = 11  # finest lattice on which leaves are rasterised for drawing
_DPI = 110


def aspect_color(aspect_id: int) -> str:
    """The colour of a free aspect, the same in every figure."""
    return _PALETTE[int(aspect_id) % len(_PALETTE)]


def _axes(ax):
    if ax is None:
        import matplotlib.pyplot as plt

        ax = plt.gca()
    return ax


def _lighter(color, amount: float = 0.55):
    from matplotlib.colors import to_rgba

    rgba = np.array(to_rgba(color))
    rgba[:3] = rgba[:3] + (1 - rgba[:3]) * amount
    return tuple(rgba)


def _darker(color, amount: float = 0.35):
    from matplotlib.colors import to_rgba

    rgba = np.array(to_rgba(color))
    rgba[:3] = rgba[:3] * (1 - amount)
    return tuple(rgba)


