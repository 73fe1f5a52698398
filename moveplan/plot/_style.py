"""Colours and small helpers shared by the plotting modules."""

from __future__ import annotations

import numpy as np

# tab10 without its grey (kept for backgrounds and obstacles), then eleven more chosen apart
# from those, from each other and from the greys (CIE76 distance 25 or more between any two,
# no pale ones: undecided cells are drawn in a lighter tint): the 3-RPR lists 19 free aspects
# and any 20 consecutive ids get 20 different colours
_PALETTE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
            "#bcbd22", "#17becf", "#f032e6", "#556b2f", "#1b9e77", "#b8860b", "#e7298a",
            "#b15928", "#911eb4", "#4363d8", "#8c6d31", "#7b4173", "#006400")
_BACKGROUND = "0.88"
_OBSTACLE = "0.6"
_RASTER_LEVEL = 11  # finest lattice on which leaves are rasterised for drawing
_DPI = 110


def aspect_color(aspect_id: int) -> str:
    """The colour of a free aspect, the same in every figure (20 colours: aspects whose ids
    differ by less than 20 never share one)."""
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




def coordinate_units(robot, joints: bool = False) -> tuple[str, ...]:
    """The unit of each pose coordinate (or joint): "rad" for angles (``robot.pose_angles``,
    ``robot.joint_angles``), else the robot's length unit (``robot.length_unit``: "m" for the
    Delta, "length" when the robot gives none)."""
    angles = robot.joint_angles if joints else robot.pose_angles
    length = robot.length_unit
    return tuple("rad" if flag else length for flag in angles)


def axis_label(name: str, unit: str | None) -> str:
    return f"{name} ({unit})" if unit else name


def measure_unit(units) -> str:
    """The unit of an area or volume over coordinates of these units: "m²", "rad²",
    "length³", "length² rad"."""
    counts: dict[str, int] = {}
    for unit in units:
        counts[unit] = counts.get(unit, 0) + 1
    powers = {1: "", 2: "²", 3: "³"}
    return " ".join(f"{unit}{powers[k]}" for unit, k in counts.items())


def frame_picks(count: int, frames: int) -> np.ndarray:
    """Indices of at most ``frames`` states, evenly spread over a path of ``count``."""
    return np.unique(np.linspace(0, count - 1, max(int(frames), 1)).round().astype(int))


def write_gif(fig, filename, picks, count: int, draw, fps: int = 10):
    """Write ``fig`` as an animated GIF, atomically: for each index k of ``picks``,
    ``draw(k)`` adds that frame's artists (and returns them), the title says the step of
    ``count``, and the artists are removed again after the frame is grabbed."""
    from pathlib import Path

    from matplotlib.animation import PillowWriter

    from moveplan.core.files import atomic_path

    target = Path(filename)
    ax = fig.axes[0]
    with atomic_path(target, suffix=".gif") as temporary:
        writer = PillowWriter(fps=fps)
        with writer.saving(fig, temporary, dpi=80):
            for k in picks:
                artists = draw(k)
                ax.set_title(f"step {k + 1} of {count}")
                writer.grab_frame()
                for artist in artists:
                    artist.remove()
    return target
