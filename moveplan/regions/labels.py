"""The three labels of a tree leaf per channel, the corners of a cell and the candidate slide
directions."""

from __future__ import annotations

import itertools

import numpy as np

__all__ = ["BOUNDARY", "INSIDE", "OUTSIDE", "UNDECIDED", "corner_offsets", "direction_vectors"]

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
