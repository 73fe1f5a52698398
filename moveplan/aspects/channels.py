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
signs of :class:`~moveplan.geometry.charts.ChartFunctions`. A cell's state row keeps the status of
every watched function of every mode; children inherit it and only the functions whose sign is still
open, in a channel still open, are evaluated again.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from moveplan.core.arith import NEGATIVE, POSITIVE, UNKNOWN
from moveplan.geometry.charts import ChartFunctions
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

    def chart_channel(self, chart: int, collisions: bool = True) -> int:
        """The channel of chart ``chart``: its free version (collisions counted), or with
        ``collisions=False`` its plain one."""
        return chart if collisions else self.n_charts + chart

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


def _words(flags: np.ndarray, words: int) -> np.ndarray:
    """(..., K) bool -> (..., words) uint64 bitmasks, flag k as bit k % 64 of word k // 64."""
    lead, K = flags.shape[:-1], flags.shape[-1]
    if K % 8:  # whole bytes per row, so that the rows can be packed as one flat array
        whole = np.zeros((*lead, K + 8 - K % 8), dtype=bool)
        whole[..., :K] = flags
        flags = whole
    # (np.packbits along the last axis of a 2-D or 3-D array is several times slower than
    # over the same bits flat)
    packed = np.packbits(np.ascontiguousarray(flags).reshape(-1), bitorder="little").reshape(
        (*lead, flags.shape[-1] // 8))
    padded = np.zeros((*lead, 8 * words), dtype=np.uint8)
    padded[..., : packed.shape[-1]] = packed
    return padded.view("<u8").astype(np.uint64, copy=False)


class ChartClassifier:
    """Proves the channels of a :class:`ChannelLayout` on workspace cells.

    A cell's state row is, per working mode, two bitmasks over the watched functions (W words
    of 64 bits for F functions): the functions whose sign is still open (UNKNOWN) and those
    proven <= 0 (NEGATIVE); every other function is proven > 0. Each channel is an OR of
    terms, a term an AND of one mode's functions, so every status is a few bitwise operations
    on these masks.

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
        self.words = (self.F + 63) // 64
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
        terms.sort(key=lambda t: t[0])  # by channel, for the OR over each channel's terms
        self._terms = terms
        self._term_channel = np.array([c for c, _, _ in terms], dtype=np.int64)
        self._term_mode = np.array([m for _, m, _ in terms], dtype=np.int64)
        self._term_masks = np.stack([self._pack_indices(idx) for _, _, idx in terms])  # (T, W)
        # atoms: the functions of one mode that belong to exactly the same terms (about five
        # per mode: reach, serial, det, -det, collisions); a term meets a bitmask where one of
        # its atoms does, so the tests run on (N,) words and bools instead of (N, T) words
        atoms: dict[tuple, list] = {}
        for m in range(self.M):
            of_mode = [t for t, (_, tm, _) in enumerate(terms) if tm == m]
            members = [set(terms[t][2].tolist()) for t in of_mode]
            for fn in range(self.F):
                key = tuple(t for t, idx in zip(of_mode, members) if fn in idx)
                if key:
                    atoms.setdefault((m, key), []).append(fn)
        self._atoms = [(m, self._pack_indices(fns)) for (m, _), fns in atoms.items()]
        self._term_atoms = [[a for a, (_, key) in enumerate(atoms) if t in key]
                            for t in range(len(terms))]
        self._channel_start = np.searchsorted(self._term_channel, np.arange(self.channels))
        self._all = self._pack_indices(np.arange(self.F))
        self._kinematic = self._pack_indices(np.arange(f.first_collision))
        self._collision = self._pack_indices(collision)
        n = robot.dof
        #: bytes a cell of the level being classified takes (the tree's memory estimate): its
        #: state row, slide bits per function, corners, coordinates and channel bitmasks
        self.bytes_per_cell = (2 * self.M * self.words * 8 + 4 * self.M * self.F
                               + 8 * (4 * n + 2 + self.channels))

    # ---------------------------------------------------------------------------- masks
    def _pack_indices(self, idx) -> np.ndarray:
        """(W,) uint64 bitmask of the function indices ``idx``."""
        flags = np.zeros(self.F, dtype=bool)
        flags[np.asarray(idx, dtype=np.int64)] = True
        return self._pack(flags[None])[0]

    def _pack(self, flags: np.ndarray) -> np.ndarray:
        """(..., F) bool -> (..., W) uint64 bitmasks (bit f of word f // 64)."""
        return _words(flags, self.words)

    def _unpack(self, bits: np.ndarray) -> np.ndarray:
        """(..., W) uint64 bitmasks -> (..., F) bool."""
        raw = np.ascontiguousarray(bits, dtype="<u8").view(np.uint8)
        return np.unpackbits(raw, axis=-1, count=self.F, bitorder="little").astype(bool)

    # ---------------------------------------------------------------------------- logic
    def _hits(self, bits: np.ndarray) -> np.ndarray:
        """(N, T) bool: whether the (N, M, W) bitmasks ``bits`` meet each term's functions:
        per atom, word by word, then per term the OR of its atoms."""
        atom_hit = []
        for m, mask in self._atoms:
            hit = (bits[:, m, 0] & mask[0]) != 0
            for w in range(1, self.words):
                hit |= (bits[:, m, w] & mask[w]) != 0
            atom_hit.append(hit)
        out = np.empty((len(bits), len(self._terms)), dtype=bool)
        for t, parts in enumerate(self._term_atoms):
            if not parts:  # (a term that watches no function meets nothing)
                out[:, t] = False
                continue
            hit = atom_hit[parts[0]].copy()
            for a in parts[1:]:
                hit |= atom_hit[a]
            out[:, t] = hit
        return out

    def _term_status(self, state: np.ndarray) -> np.ndarray:
        """(N, T) int8: the three-valued status of every term."""
        status = np.where(self._hits(state[:, 0]), UNKNOWN, POSITIVE).astype(np.int8)
        status[self._hits(state[:, 1])] = NEGATIVE
        return status

    def _channel_status(self, term_status: np.ndarray) -> np.ndarray:
        """(N, channels) int8: the OR (maximum) of each channel's terms."""
        return np.maximum.reduceat(term_status, self._channel_start, axis=1)

    def _open_terms(self, state: np.ndarray):
        """(term status, channel status, (N, T) bool: terms still open in a channel still
        open)."""
        terms = self._term_status(state)
        channel = self._channel_status(terms)
        open_terms = (terms == UNKNOWN) & (channel[:, self._term_channel] == UNKNOWN)
        return terms, channel, open_terms

    def _needed(self, state: np.ndarray, only: np.ndarray) -> np.ndarray:
        """(N, M, W) uint64: functions whose sign is open in a term still open of a channel
        still open, restricted to the bitmask ``only`` ((W,) uint64)."""
        _, _, open_terms = self._open_terms(state)
        needed = np.zeros((len(state), self.M, self.words), dtype=np.uint64)
        zero = np.uint64(0)
        for t, m in enumerate(self._term_mode):  # (a reduction over a short axis is slow)
            needed[:, m] |= np.where(open_terms[:, t, None], self._term_masks[t], zero)
        return needed & state[:, 0] & only

    def _bits(self, channel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(N,) int64 bitmasks of the channels proven inside, and proven outside (at most
        63 channels: one word)."""
        return tuple(_words(channel == status, 1)[:, 0].view(np.int64)
                     for status in (POSITIVE, NEGATIVE))

    # ------------------------------------------------------------------------ classifier
    def initial_state(self, count: int) -> np.ndarray:
        """``count`` state rows with every function's sign open."""
        state = np.zeros((count, 2, self.M, self.words), dtype=np.uint64)
        state[:, 0] = self._all
        return state

    def classify(self, lower: np.ndarray, upper: np.ndarray, state: np.ndarray | None,
                 directions: np.ndarray | None = None):
        """Proven inside / outside bitmasks of the cells [lower, upper]; the new state rows;
        with ``directions`` (the candidate slide vectors, for the last level), also the (N, C)
        bitmasks of the directions along which each open channel only grows."""
        state = self.initial_state(len(lower)) if state is None else state.copy()
        # (one bit per direction: 8 in 2-D, 26 in 3-D fit an int32)
        growing = None if directions is None else np.zeros(
            (len(lower), self.M, self.F), dtype=np.int32 if len(directions) < 32 else np.int64)
        # kinematic conditions first: where they already decide a chart, no collision term
        # needs evaluating
        for only in (self._kinematic, self._collision):
            needed = self._needed(state, only)
            cells, modes = np.nonzero(needed.any(axis=2))
            # in chunks: the interval intermediates of a batch stay a bounded size
            for start in range(0, cells.size, _CHUNK):
                part = slice(start, start + _CHUNK)
                c, m = cells[part], modes[part]
                bits = needed[c, m]
                mask = self._unpack(bits)

                def record(status, c=c, m=m, bits=bits, mask=mask):
                    state[c, 0, m] &= ~bits
                    state[c, 0, m] |= self._pack(mask & (status == UNKNOWN))
                    state[c, 1, m] |= self._pack(mask & (status == NEGATIVE))

                def recheck(status, c=c, m=m, mask=mask, only=only, record=record):
                    # a function the natural extension proved <= 0 closes its terms: the
                    # entries only closed terms needed are not enclosed again (rows with no
                    # such proof keep every entry)
                    record(status)
                    still = np.ones_like(mask)
                    rows = np.flatnonzero((mask & (status == NEGATIVE)).any(axis=1)
                                          & (mask & (status == UNKNOWN)).any(axis=1))
                    if rows.size:
                        still[rows] = self._unpack(self._needed(state[c[rows]], only)[
                            np.arange(rows.size), m[rows]])
                    return still

                status, slopes = self.functions.box_statuses(lower[c], upper[c], m, mask,
                                                             directions, probe=True,
                                                             recheck=recheck)
                record(status)
                if growing is not None:
                    growing[c, m] = np.where(mask, slopes, growing[c, m])
        _, channel, open_terms = self._open_terms(state)
        inside, outside = self._bits(channel)
        if directions is None:
            return inside, outside, state
        return inside, outside, state, self._directions(state, open_terms, growing,
                                                        len(directions))

    def sample(self, points: np.ndarray) -> np.ndarray:
        """Floating-point channel bitmasks at points (N, n): estimates only."""
        points = np.asarray(points, dtype=float)
        state = np.zeros((len(points), 2, self.M, self.words), dtype=np.uint64)
        for m in range(self.M):
            values = self.functions.point_values(points, m)
            state[:, 1, m] = self._pack(~(values > 0).T)  # NaN (undefined): NEGATIVE
        inside, _ = self._bits(self._channel_status(self._term_status(state)))
        return inside

    def _directions(self, state: np.ndarray, open_terms: np.ndarray, growing: np.ndarray,
                    count: int) -> np.ndarray:
        """(N, C) bitmasks: the directions along which every function still open in an open
        term of an open channel is proven to increase (``growing``: (N, M, F) bitmasks)."""
        N = len(state)
        every = np.int64((1 << count) - 1)
        acc = np.full((N, self.channels), every, dtype=np.int64)
        any_open = np.zeros((N, self.channels), dtype=bool)
        for m in range(self.M):
            of_mode = np.flatnonzero(self._term_mode == m)
            rows = np.flatnonzero(open_terms[:, of_mode].any(axis=1))
            if not rows.size:
                continue
            open_functions = self._unpack(state[rows, 0, m])  # (R, F)
            bits = np.where(open_functions, growing[rows, m], every)
            for t in of_mode:
                idx = self.functions_of_term(t)
                live = open_terms[rows, t]
                if not live.any():
                    continue
                where = rows[live]
                c = self._term_channel[t]
                acc[where, c] &= np.bitwise_and.reduce(bits[live][:, idx], axis=1)
                any_open[where, c] = True
        return np.where(any_open, acc, 0)

    def functions_of_term(self, t: int) -> np.ndarray:
        """The function indices of term ``t``."""
        return self._terms[t][2]
