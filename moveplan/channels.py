"""The channels of an aspect map, and the classifier that proves them on cells.

An aspect map classifies the workspace box in one tree whose channels are, for C charts
(working mode x det sign, in :attr:`ChannelLayout.charts` order):

    channel c          free chart c (singularity- and collision-free)
    channel C + c      plain chart c (collisions ignored)
    channel 2C         W: some working mode reaches X
    channel 2C + 1     W_F: some working mode reaches X without collision

:class:`ChannelLayout` owns that arithmetic. :class:`ChartClassifier` is the
:class:`~moveplan.regions.tree.BoxClassifier` of the workspace tree: each channel is a
three-valued formula (an OR over working modes of ANDs of watched functions) over the proven
signs of :class:`~moveplan.charts.ChartFunctions`. A cell's state row keeps the status of every
watched function of every mode; children inherit it and only the functions whose sign is still
open, in a channel still open, are evaluated again.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from moveplan.arith import NEGATIVE, POSITIVE, UNKNOWN
from moveplan.charts import ChartFunctions
from moveplan.robots.base import ParallelManipulator, chart_label

__all__ = ["Chart", "ChannelLayout", "ChartClassifier"]

_CHUNK = 1 << 16  # (cell, mode) rows per interval batch: large enough to amortise the
# per-operation cost, small enough that the intermediates of one batch stay in the tens of MB


@dataclass(frozen=True)
class Chart:
    """One chart R_{s,sigma}: a working mode and a sign of det A."""

    working_mode: tuple[int, ...]
    det_sign: int

    def label(self) -> str:
        return chart_label(self.working_mode, self.det_sign)


@dataclass(frozen=True)
class ChannelLayout:
    """Where each chart, W and W_F live in the bits of a workspace tree."""

    charts: tuple[Chart, ...]

    @classmethod
    def of(cls, robot: ParallelManipulator) -> ChannelLayout:
        """Every chart of a robot: det A > 0 first, then det A < 0, modes in robot order."""
        return cls(tuple(Chart(tuple(int(m) for m in mode), sign)
                         for sign in (1, -1) for mode in robot.working_modes()))

    @property
    def n_charts(self) -> int:
        return len(self.charts)

    def chart_channel(self, chart: int, free: bool = True) -> int:
        """The channel of chart ``chart``: its free version, or its plain one."""
        return chart if free else self.n_charts + chart

    @property
    def workspace(self) -> int:
        """The channel of W."""
        return 2 * self.n_charts

    @property
    def free_workspace(self) -> int:
        """The channel of W_F."""
        return 2 * self.n_charts + 1

    @property
    def channels(self) -> int:
        return 2 * self.n_charts + 2

    def chart_of_channel(self, channel: int) -> tuple[int, bool] | None:
        """(chart index, free) of a chart channel; None for W and W_F."""
        if channel < self.n_charts:
            return channel, True
        if channel < 2 * self.n_charts:
            return channel - self.n_charts, False
        return None


class ChartClassifier:
    """Proves the channels of a :class:`ChannelLayout` on workspace cells.

    Parameters
    ----------
    robot:
        The manipulator (it must implement ``chart_terms``).
    layout:
        The channel layout (default: every chart of the robot).
    """

    def __init__(self, robot: ParallelManipulator, layout: ChannelLayout | None = None) -> None:
        self.robot = robot
        self.layout = layout or ChannelLayout.of(robot)
        self.functions = ChartFunctions(robot)
        self.channels = self.layout.channels
        f = self.functions
        self.modes = f.modes
        self.M, self.F = len(f.modes), f.n_functions
        reach = np.arange(f.n_reach)
        collision = np.arange(f.first_collision, f.n_functions)
        # terms: (channel, mode, function indices); a channel is the OR of its terms
        terms = []
        for c, chart in enumerate(self.layout.charts):
            m = self.modes.index(tuple(chart.working_mode))
            terms.append((self.layout.chart_channel(c, True), m,
                          f.chart_functions(chart.det_sign, True)))
            terms.append((self.layout.chart_channel(c, False), m,
                          f.chart_functions(chart.det_sign, False)))
        for m in range(self.M):
            terms.append((self.layout.workspace, m, reach))
            terms.append((self.layout.free_workspace, m, np.concatenate([reach, collision])))
        self._terms = terms
        self._collision = collision

    # ---------------------------------------------------------------------------- logic
    def _packed(self, state: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """The NEGATIVE and UNKNOWN entries of every (cell, mode) as uint64 bitmasks over the
        functions (None when a mode has more than 64 functions)."""
        if self.F > 64:
            return None

        def bits(mask: np.ndarray) -> np.ndarray:
            packed = np.packbits(mask, axis=2, bitorder="little")  # (N, M, ceil(F / 8))
            padded = np.zeros((*packed.shape[:2], 8), dtype=np.uint8)
            padded[..., : packed.shape[2]] = packed
            return padded.view("<u8")[..., 0].astype(np.uint64)

        return bits(state == NEGATIVE), bits(state == UNKNOWN)

    def _term_masks(self) -> list[np.uint64]:
        cached = getattr(self, "_masks", None)
        if cached is None:
            cached = [np.uint64(sum(1 << int(f) for f in idx)) for _, _, idx in self._terms]
            self._masks = cached
        return cached

    def _term_status(self, state: np.ndarray) -> list[np.ndarray]:
        packed = self._packed(state)
        if packed is None:
            return [state[:, m, idx].min(axis=1) for _, m, idx in self._terms]
        negative, unknown = packed
        zero = np.uint64(0)
        out = []
        for (_, m, _), mask in zip(self._terms, self._term_masks()):
            status = np.where((unknown[:, m] & mask) != zero, UNKNOWN, POSITIVE)
            status[(negative[:, m] & mask) != zero] = NEGATIVE
            out.append(status.astype(np.int8))
        return out

    def _channel_status(self, term_status: list[np.ndarray], size: int) -> np.ndarray:
        out = np.full((size, self.channels), NEGATIVE, dtype=np.int8)
        for (c, _, _), status in zip(self._terms, term_status):
            out[:, c] = np.maximum(out[:, c], status)
        return out

    def _needed(self, state: np.ndarray, only: np.ndarray | None = None) -> np.ndarray:
        """(N, M, F) bool: functions whose sign is open in a term still open of a channel
        still open (restricted to the functions flagged in ``only``)."""
        term_status = self._term_status(state)
        channel = self._channel_status(term_status, len(state))
        packed = self._packed(state)
        if packed is None:
            needed = np.zeros(state.shape, dtype=bool)
            open_entry = state == UNKNOWN
            for (c, m, idx), status in zip(self._terms, term_status):
                rows = (channel[:, c] == UNKNOWN) & (status == UNKNOWN)
                if rows.any():
                    needed[:, m, idx] |= open_entry[:, m, idx] & rows[:, None]
        else:
            _, unknown = packed
            wanted = np.zeros((len(state), self.M), dtype=np.uint64)
            for (c, m, _), mask, status in zip(self._terms, self._term_masks(), term_status):
                rows = (channel[:, c] == UNKNOWN) & (status == UNKNOWN)
                wanted[rows, m] |= unknown[rows, m] & mask
            weights = np.left_shift(np.uint64(1), np.arange(self.F, dtype=np.uint64))
            needed = (wanted[:, :, None] & weights) != np.uint64(0)
        if only is not None:
            needed &= only
        return needed

    def _bits(self, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        channel = self._channel_status(self._term_status(state), len(state))
        weights = np.left_shift(np.int64(1), np.arange(self.channels, dtype=np.int64))
        inside = ((channel == POSITIVE) * weights).sum(axis=1)
        outside = ((channel == NEGATIVE) * weights).sum(axis=1)
        return inside.astype(np.int64), outside.astype(np.int64)

    # ------------------------------------------------------------------------ classifier
    def initial_state(self, count: int) -> np.ndarray:
        return np.full((count, self.M, self.F), UNKNOWN, dtype=np.int8)

    def classify(self, lower: np.ndarray, upper: np.ndarray, state: np.ndarray | None,
                 directions: np.ndarray | None = None):
        """Proven inside / outside bitmasks of the cells [lower, upper]; the new state rows;
        with ``directions`` (the candidate slide vectors, for the last level), also the (N, C)
        bitmasks of the directions along which each open channel only grows."""
        state = self.initial_state(len(lower)) if state is None else state.copy()
        kinematic = np.zeros((self.M, self.F), dtype=bool)
        kinematic[:, : self.functions.first_collision] = True
        growing = None if directions is None else np.zeros((len(lower), self.M, self.F),
                                                            dtype=np.int64)
        # kinematic conditions first: where they already decide a chart, no collision term
        # needs evaluating
        for only in (kinematic, ~kinematic):
            needed = self._needed(state, only)
            cells, modes = np.nonzero(needed.any(axis=2))
            # in chunks: the interval intermediates of a batch stay a bounded size
            for start in range(0, cells.size, _CHUNK):
                part = slice(start, start + _CHUNK)
                c, m = cells[part], modes[part]
                mask = needed[c, m]
                status, bits = self.functions.box_statuses(lower[c], upper[c], m, mask,
                                                           directions)
                block = state[c, m]
                block[mask] = status[mask]
                state[c, m] = block
                if growing is not None:
                    block = growing[c, m]
                    block[mask] = bits[mask]
                    growing[c, m] = block
        inside, outside = self._bits(state)
        if directions is None:
            return inside, outside, state
        return inside, outside, state, self._directions(state, growing, len(directions))

    def sample(self, points: np.ndarray) -> np.ndarray:
        """Floating-point channel bitmasks at points (N, n): estimates only."""
        points = np.asarray(points, dtype=float)
        state = np.empty((len(points), self.M, self.F), dtype=np.int8)
        for m in range(self.M):
            values = self.functions.point_values(points, m)
            state[:, m] = np.where(values > 0, POSITIVE, NEGATIVE).T
        inside, _ = self._bits(state)
        return inside

    def _directions(self, state: np.ndarray, growing: np.ndarray, count: int) -> np.ndarray:
        """(N, C) bitmasks: the directions along which every function still open in an open
        term of an open channel is proven to increase (``growing``: (N, M, F) bitmasks)."""
        N = len(state)
        out = np.zeros((N, self.channels), dtype=np.int64)
        term_status = self._term_status(state)
        channel = self._channel_status(term_status, N)
        every = np.int64((1 << count) - 1)
        acc = np.full((N, self.channels), every, dtype=np.int64)
        any_open = np.zeros((N, self.channels), dtype=bool)
        for (c, m, idx), status in zip(self._terms, term_status):
            open_functions = (state[:, m, idx] == UNKNOWN) & (status == UNKNOWN)[:, None]
            bits = np.where(open_functions, growing[:, m, idx], every)
            acc[:, c] &= np.bitwise_and.reduce(bits, axis=1)
            any_open[:, c] |= open_functions.any(axis=1)
        keep = any_open & (channel == UNKNOWN)
        out[keep] = acc[keep]
        return out
