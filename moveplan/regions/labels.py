"""The three labels of a tree leaf per channel, the corners of a cell and the candidate slide
directions; the checks and counts of the int64 label bitmasks a classifier returns."""

from __future__ import annotations

import itertools

import numpy as np

from moveplan.errors import InputError

__all__ = ["BOUNDARY", "INSIDE", "OUTSIDE", "UNDECIDED", "bit_counts", "bits_of", "check_labels",
           "corner_offsets", "direction_vectors"]

INSIDE, OUTSIDE, UNDECIDED = 1, 0, 2
#: the corner-sampled name of UNDECIDED (the corners of the leaf disagree)
BOUNDARY = UNDECIDED


def corner_offsets(n: int) -> np.ndarray:
    """The 2^n corners of a unit n-cube, (2^n, n) int64 of 0 and 1: corner k has bit j of k
    as coordinate j."""
    return (np.arange(1 << n)[:, None] >> np.arange(n)) & 1


def direction_vectors(n: int) -> np.ndarray:
    """The candidate slide directions of an n-D tree: every nonzero vector of {-1, 0, 1}^n,
    (3^n - 1, n) int64 (8 in 2-D, 26 in 3-D)."""
    vectors = [v for v in itertools.product((-1, 0, 1), repeat=n) if any(v)]
    return np.array(vectors, dtype=np.int64).reshape(-1, n)


def check_labels(out: object, n_points: int, what: str = "classify") -> np.ndarray:
    lab = np.asarray(out)
    if lab.shape != (n_points,):
        raise InputError(
            f"{what} must return an ({n_points},) array of int64 bitmasks for "
            f"{n_points} points, got shape {lab.shape}"
        )
    if lab.dtype.kind not in "biu":
        raise InputError(f"{what} must return integer bitmasks (int64), got dtype {lab.dtype}")
    if lab.dtype.kind == "u" and lab.size and lab.max() >= 2**63:
        raise InputError(f"{what} bitmasks must use bits 0..62 only (at most 63 channels)")
    lab = lab.astype(np.int64)
    if lab.size and lab.min() < 0:
        raise InputError(f"{what} bitmasks must be non-negative (bits 0..62, at most 63 "
                         "channels)")
    return lab


_COUNT_CHUNK = 1 << 15  # leaves per block of bit_counts: (block, k, 64) bytes stay small


def bits_of(labels: np.ndarray, channels: int) -> np.ndarray:
    """(..., ) int64 bitmasks -> (..., C) uint8 bits (little-endian unpacking)."""
    raw = np.ascontiguousarray(labels, dtype="<i8").view(np.uint8).reshape(*labels.shape, 8)
    return np.unpackbits(raw, axis=-1, count=channels, bitorder="little")


def bit_counts(labels: np.ndarray, channels: int) -> np.ndarray:
    """(L, k) bitmasks -> (L, C) uint8: how many of the k labels hold each channel. Leaves
    whose k labels agree (most of them) count k times their one label's bits; the others are
    unpacked in blocks, so that no (L, k, C) intermediate dwarfs the tree."""
    k = labels.shape[1]
    counts = np.empty((len(labels), channels), dtype=np.uint8)
    uniform = (labels == labels[:, :1]).all(axis=1)
    rows = np.flatnonzero(uniform)
    counts[rows] = bits_of(labels[rows, 0], channels) * np.uint8(k)
    rows = np.flatnonzero(~uniform)
    for start in range(0, rows.size, _COUNT_CHUNK):
        part = rows[start:start + _COUNT_CHUNK]
        counts[part] = bits_of(labels[part], channels).sum(axis=1, dtype=np.uint8)
    return counts

