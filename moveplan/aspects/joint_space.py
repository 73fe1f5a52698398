"""The joint space Q: which joint vectors have an assembly mode in each aspect (sampled).

A joint vector q belongs to aspect k when one of its assembly modes (direct kinematics) lies in
k. The tree over the joint box is corner-sampled: its measures are estimates, not proofs.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from moveplan.aspects.map import AspectMap
from moveplan.core.progress import progress_bar
from moveplan.geometry.collision import CollisionChecker
from moveplan.regions import INSIDE, OUTSIDE, RegionTree
from moveplan.robots.base import ParallelManipulator

__all__ = ["cover_joint_space"]

_MAX_CHANNELS = 61  # + Q and Q_F: at most 63 bits in an int64 label


_Q_BATCH = 8192  # joint vectors per predicate batch: its arrays stay in cache (2-4x faster)


def _joint_space_labels(amap: AspectMap, checker: CollisionChecker, everything: list):
    """The Q-tree predicate: ``labels(q, bit_of, q_bits)`` -> (N,) int64, the OR over the
    assembly modes of q (N, n) of ``bit_of[k]`` for each aspect k (of ``everything``) the mode
    lies in, of ``q_bits[0]`` (Q: some assembly mode) and of ``q_bits[1]`` when the mode is
    collision-free (Q_F). ``bit_of`` has one more entry, 0, for "no aspect".

    The per-leaf lookups are built once: for each chart and each W-tree leaf, the aspect (free,
    and plain) that a pose there belongs to (the leaf's component if the leaf is inside the
    chart, the component it is attributed to if it is undecided, else none). Collisions are
    checked only where they decide a label, and, on a certified workspace tree, only where the
    tree has not proven them: a pose of chart c (by the floating-point signs of B and det A at
    it) in a leaf INSIDE the free chart c is collision-free, one in a leaf OUTSIDE it collides
    (it lies in the plain chart c, up to rounding at a singularity: the Q trees are estimates,
    and the collision check at such a pose could differ only there)."""
    robot, tree, charts = amap.robot, amap.w_tree, amap.charts
    column = {(a.free, a.chart, a.component): k for k, a in enumerate(everything)}
    tables = np.full((2, len(charts), tree.n_leaves), -1, dtype=np.int32)
    for free_index, free in enumerate((True, False)):
        for c in range(len(charts)):
            channel = amap.layout.chart_channel(c, free)
            comps = amap.components(channel)
            component = np.where(tree.leaf_class(channel) == INSIDE, comps.labels, comps.owner)
            lookup = np.array([column.get((free, c, k), -1) for k in range(comps.count)] + [-1])
            tables[free_index, c] = lookup[component]  # component -1 picks the trailing -1
    # per chart and leaf: 1 proven collision-free, -1 proven colliding, 0 to be checked
    known = np.zeros((len(charts), tree.n_leaves), dtype=np.int8)
    if tree.certified:
        for c in range(len(charts)):
            free_class = tree.leaf_class(amap.layout.chart_channel(c, True))
            known[c, free_class == INSIDE] = 1
            known[c, free_class == OUTSIDE] = -1  # (not free, yet in the plain chart c)
    # chart index from (sign diag B, sign det A): mode bits j = (B_jj > 0), det bit n
    dof = robot.dof
    chart_of_code = np.full(1 << (dof + 1), -1, dtype=np.int64)
    for c, chart in enumerate(charts):
        bits = sum(1 << j for j, s in enumerate(chart.working_mode) if s > 0)
        chart_of_code[bits | ((chart.det_sign > 0) << dof)] = c
    own_det = type(robot).det_A is not ParallelManipulator.det_A

    def collision_free(poses: np.ndarray, joints: np.ndarray) -> np.ndarray:
        if len(poses) == 0:  # (the checker cannot take an empty batch)
            return np.zeros(0, dtype=bool)
        return checker.collision_free(poses, joints)

    def labels(q: np.ndarray, bit_of: np.ndarray, q_bits: tuple[int, int]) -> np.ndarray:
        out = np.empty(len(q), dtype=np.int64)
        for start in range(0, len(q), _Q_BATCH):
            part = slice(start, start + _Q_BATCH)
            out[part] = batch(q[part], bit_of, *q_bits)
        return out

    def batch(q: np.ndarray, bit_of: np.ndarray, q_bit: int, q_free_bit: int) -> np.ndarray:
        X, valid = robot.direct(q)
        rows, modes = np.nonzero(valid)
        poses, joints = X[rows, modes], q[rows]
        A, B = robot.jacobians(poses, joints)
        det = robot.det_A(poses, joints) if own_det else np.linalg.det(A)
        # (columns written out: reductions over a short axis are slow)
        code, regular = (det > 0).astype(np.int64) << dof, det != 0
        for j in range(dof):
            code |= (B[:, j] > 0).astype(np.int64) << j
            regular &= B[:, j] != 0
        chart = np.where(regular, chart_of_code[code], -1)
        leaves = tree.locate(poses)
        chart[leaves < 0] = -1
        safe_chart, safe_leaf = np.maximum(chart, 0), np.maximum(leaves, 0)
        free_bit = bit_of[np.where(chart >= 0, tables[0, safe_chart, safe_leaf], -1)]
        value = bit_of[np.where(chart >= 0, tables[1, safe_chart, safe_leaf], -1)] | q_bit
        # collisions decide the free aspects; for Q_F only rows not yet known free need them
        proven = np.where(chart >= 0, known[safe_chart, safe_leaf], 0)
        needed = np.flatnonzero((free_bit != 0) & (proven == 0))
        free = np.concatenate([np.flatnonzero((free_bit != 0) & (proven > 0)),
                               needed[collision_free(poses[needed], joints[needed])]])
        value[free] |= free_bit[free] | q_free_bit
        if q_free_bit:
            # a pose proven collision-free is in Q_F even when its aspect has its bit in
            # another tree (free_bit 0 here: more aspects than one tree's channels)
            known_free = np.flatnonzero(proven > 0)
            value[known_free] |= q_free_bit
            row_free = np.zeros(len(q), dtype=bool)
            row_free[rows[free]] = True
            row_free[rows[known_free]] = True
            rest = np.flatnonzero((free_bit == 0) & ~row_free[rows] & (proven == 0))
            value[rest[collision_free(poses[rest], joints[rest])]] |= q_free_bit
        per_mode = np.zeros(valid.shape, dtype=np.int64)
        per_mode[rows, modes] = value
        out = per_mode[:, 0].copy()
        for k in range(1, per_mode.shape[1]):
            out |= per_mode[:, k]
        return out

    return labels


def cover_joint_space(amap: AspectMap, min_depth: int, depth: int, progress: bool
                      ) -> AspectMap:
    """The map ``amap`` (of the workspace) with Q covered: its joint-space trees, and every
    aspect with its Q measure. A joint vector belongs to aspect k when one of its assembly
    modes lies in it."""
    robot = amap.robot
    checker = CollisionChecker(robot)
    everything = amap.aspects + amap.plain_aspects
    chunks = [list(range(i, min(i + _MAX_CHANNELS, len(everything))))
              for i in range(0, max(len(everything), 1), _MAX_CHANNELS)]
    labels = _joint_space_labels(amap, checker, everything)

    trees, channels = [], []
    for index, chunk in enumerate(chunks):
        # this tree's channel of each aspect, then Q and Q_F (first tree only)
        bit_of = np.zeros(len(everything) + 1, dtype=np.int64)
        bit_of[chunk] = np.left_shift(np.int64(1), np.arange(len(chunk), dtype=np.int64))
        q_bits = (1 << len(chunk), 1 << (len(chunk) + 1)) if index == 0 else (0, 0)
        bar = progress_bar(progress, desc=f"aspects: joint space {index + 1}/{len(chunks)}",
                           unit="evals")

        def classify_q(q: np.ndarray, bit_of=bit_of, q_bits=q_bits) -> np.ndarray:
            return labels(q, bit_of, q_bits)

        trees.append(RegionTree.build(robot.joint_bounds, classify_q, min_depth=min_depth,
                                      max_depth=depth, periodic=robot.joint_periodic,
                                      progress=bar.update if bar is not None else None))
        if bar is not None:
            bar.close()
        channels.append(chunk)
    measured = list(everything)
    for tree, chunk in zip(trees, channels):
        for channel, k in enumerate(chunk):
            estimate, inner, outer = tree.measure(channel)
            measured[k] = replace(measured[k], q_measure=estimate,
                                  q_measure_bounds=(inner, outer))
    free = len(amap.aspects)
    return replace(amap, aspects=measured[:free], plain_aspects=measured[free:],
                   q_trees=trees, q_channels=channels)
