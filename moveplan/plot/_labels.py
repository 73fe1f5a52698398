"""Text placed clear of what a figure draws: point labels and annotations beside paths.

Placement works in points (1/72 inch) from an estimate of the axes' size, so that offsets and
clearances read the same in every figure. Each label tries a ring of directions at growing
distances from its anchor and takes, on the nearest ring that has one, the most usual
direction (upper right first) whose text box keeps clear of the obstacles (segments and
markers, in data coordinates) and of the texts already there, inside the axes; a label that
ends up far from its anchor gets a leader line.
"""

from __future__ import annotations

import numpy as np

# directions tried around an anchor, in order of preference: the usual upper right first,
# then its neighbours, the opposite side last
_ANGLES = np.deg2rad([45, 67.5, 22.5, 90, 0, 112.5, -22.5, 135, -45, 157.5, -67.5, 180, -90,
                      -112.5, -135, -157.5])
_PREFERRED = np.column_stack([np.cos(_ANGLES), np.sin(_ANGLES)])
_CORNERS = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])


def _scale(ax) -> tuple[np.ndarray, np.ndarray]:
    """(origin, points per data unit) along x and y, for the current limits and position."""
    fig = ax.figure
    box = ax.get_position()
    width = box.width * fig.get_figwidth() * 72.0
    height = box.height * fig.get_figheight() * 72.0
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    scale = np.array([width / (x1 - x0), height / (y1 - y0)])
    if ax.get_aspect() == 1.0:  # "equal": one scale, the smaller, as apply_aspect will do
        scale[:] = scale.min()
    return np.array([x0, y0]), scale


def _segment_distance(points: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """(P,) distance from each point to the nearest of (M, 2, 2) segments."""
    a, b = segments[:, 0], segments[:, 1]
    ab = b - a
    length2 = np.maximum((ab ** 2).sum(axis=1), 1e-300)
    t = np.clip(((points[:, None, :] - a[None]) * ab[None]).sum(axis=2) / length2, 0.0, 1.0)
    nearest = a[None] + t[..., None] * ab[None]
    return np.linalg.norm(points[:, None, :] - nearest, axis=2).min(axis=1)


def _crosses(segments: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """(M,) whether each segment meets the box [lo, hi] (Liang-Barsky clipping)."""
    p, d = segments[:, 0], segments[:, 1] - segments[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t1, t2 = (lo - p) / d, (hi - p) / d
    flat = d == 0
    inside = (p >= lo) & (p <= hi)
    enter = np.where(flat, np.where(inside, -np.inf, np.inf), np.minimum(t1, t2)).max(axis=1)
    leave = np.where(flat, np.where(inside, np.inf, -np.inf), np.maximum(t1, t2)).min(axis=1)
    return (enter <= leave) & (leave >= 0.0) & (enter <= 1.0)


def _segments_meet(a: np.ndarray, b: np.ndarray, segments: np.ndarray) -> bool:
    """Whether the segment [a, b] meets any of (M, 2, 2) segments (proper or touching)."""
    if not len(segments):
        return False
    p, q = segments[:, 0], segments[:, 1]

    def side(u, v, w):
        return (v[..., 0] - u[..., 0]) * (w[..., 1] - u[..., 1]) - \
            (v[..., 1] - u[..., 1]) * (w[..., 0] - u[..., 0])

    d1, d2 = side(p, q, a), side(p, q, b)
    d3, d4 = side(a, b, p), side(a, b, q)
    return bool(np.any((d1 * d2 <= 0) & (d3 * d4 <= 0)))


def _point_box_distance(points: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    return np.linalg.norm(np.maximum(np.maximum(lo - points, points - hi), 0.0), axis=1)


def text_extent(text: str, fontsize: float) -> np.ndarray:
    """Half width and half height of a text's box in points (a generous estimate)."""
    lines = str(text).split("\n")
    return np.array([0.31 * fontsize * max(len(line) for line in lines) + 2.0,
                     0.62 * fontsize * len(lines) + 1.5])


class LabelPlacer:
    """Places texts on one axes clear of segments, markers and each other.

    Parameters
    ----------
    segments : (M, 2, 2) segments to avoid, data coordinates.
    points : (K, 2) markers to avoid, data coordinates, with ``radii`` (K,) in points.
    """

    def __init__(self, ax, segments=(), points=(), radii=()) -> None:
        self.ax = ax
        self.origin, self.scale = _scale(ax)
        segments = np.asarray(segments, dtype=float).reshape(-1, 2, 2)
        self.segments = self._to_points(segments.reshape(-1, 2)).reshape(-1, 2, 2)
        self.points = self._to_points(np.asarray(points, dtype=float).reshape(-1, 2))
        self.radii = np.broadcast_to(np.asarray(radii, dtype=float), len(self.points)).copy()
        self.boxes: list[tuple[np.ndarray, np.ndarray]] = []  # (centre, half) of texts
        (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
        self.frame = np.array([x1 - x0, y1 - y0]) * self.scale  # the limits, in points

    def _to_points(self, xy: np.ndarray) -> np.ndarray:
        return (xy - self.origin) * self.scale

    def avoid_texts(self, texts) -> None:
        """Keep clear of existing text artists (e.g. aspect tags), centred on their anchor."""
        for text in texts:
            x, y = text.get_position()
            self.boxes.append((self._to_points(np.array([x, y], dtype=float)),
                               text_extent(text.get_text(), text.get_fontsize())))

    def clearance(self, centre: np.ndarray, half: np.ndarray) -> float:
        """The gap in points between the text box (centre, half) and the nearest obstacle;
        negative when it overlaps one."""
        lo, hi = centre - half, centre + half
        gaps = [np.inf]
        if len(self.segments):
            if _crosses(self.segments, lo, hi).any():
                return -1.0
            gaps += [_segment_distance(centre + half * _CORNERS, self.segments).min(),
                     _point_box_distance(self.segments.reshape(-1, 2), lo, hi).min()]
        if len(self.points):
            gaps.append((_point_box_distance(self.points, lo, hi) - self.radii).min())
        for other, other_half in self.boxes:
            apart = np.abs(centre - other) - half - other_half
            gaps.append(float(np.linalg.norm(np.maximum(apart, 0.0))) if np.any(apart > 0)
                        else float(apart.max()))
        return float(min(gaps))

    def place(self, anchor, text: str, fontsize: float = 10.0, near: float = 6.0,
              need: float = 3.0, leader_beyond: float = 14.0, **text_kwargs):
        """Write ``text`` beside ``anchor`` (data coordinates) with its box ``near`` points
        or more away, where it keeps ``need`` points clear of everything; a leader line joins
        it to the anchor when it is ``leader_beyond`` points away or more. Returns the
        annotation (further keywords go to ``ax.annotate``)."""
        anchor = np.asarray(anchor, dtype=float)[:2]
        at = self._to_points(anchor)
        half = text_extent(text, fontsize)
        best = None
        for gap in (near, near + 6, near + 14, near + 26, near + 42, near + 64):
            fits = []
            for rank, d in enumerate(_PREFERRED):
                # the box's edge nearest the anchor sits ``gap`` points away along d
                with np.errstate(divide="ignore"):
                    reach = float(np.min(half / np.abs(d)))
                centre = at + d * (gap + reach)
                lo, hi = centre - half, centre + half
                inside = bool(np.all(lo >= 2.0) and np.all(hi <= self.frame - 2.0))
                score = self.clearance(centre, half) - (0.0 if inside else 1e3)
                # a leader line must not cross a segment either (it starts a few points out
                # from the anchor, which may lie on the path itself)
                if gap >= leader_beyond and _segments_meet(at + d * 4.0, at + d * gap,
                                                           self.segments):
                    score = min(score, -1.0)
                if score >= need:
                    fits.append((rank, centre))
                if best is None or score > best[0] + 1e-9:
                    best = (score, centre, gap)
            if fits:  # the preferred direction among those that keep clear
                best = (need, min(fits, key=lambda f: f[0])[1], gap)
                break
        _, centre, gap = best
        self.boxes.append((centre, half))
        arrow = None
        if gap >= leader_beyond:
            arrow = {"arrowstyle": "-", "color": text_kwargs.get("color", "k"), "lw": 0.9,
                     "shrinkA": 1.0, "shrinkB": 4.0}
        return self.ax.annotate(text, anchor, xytext=tuple(centre - at),
                                textcoords="offset points", ha="center", va="center",
                                fontsize=fontsize, arrowprops=arrow, **text_kwargs)
