"""The joint space Q: which joint vectors have an assembly mode in each aspect (sampled).

A joint vector q belongs to aspect k when one of its assembly modes (direct kinematics) lies in
k. The tree over the joint box is corner-sampled: its measures are estimates, not proofs.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from moveplan.aspects.map import AspectMap
from moveplan.collision import CollisionChecker
from moveplan.regions import INSIDE, RegionTree

__all__ = ["cover_joint_space"]

_MAX_CHANNELS = 61  # + Q and Q_F: at most 63 bits in an int64 label


def _pack(bits: np.ndarray) -> np.ndarray:
    """(N, C) bool -> (N,) int64 bitmask."""
    weights = np.left_shift(np.int64(1), np.arange(bits.shape[1], dtype=np.int64))
    return (bits.astype(np.int64) * weights).sum(axis=1)


def cover_joint_space(amap: AspectMap, min_depth: int, depth: int, progress: bool) -> None:
    """Cover Q: a joint vector belongs to aspect k when one of its assembly modes lies in it."""
    robot = amap.robot
    checker = CollisionChecker(robot)
    everything = amap.aspects + amap.plain_aspects
    chunks = [list(range(i, min(i + _MAX_CHANNELS, len(everything))))
              for i in range(0, max(len(everything), 1), _MAX_CHANNELS)]

    def membership(q: np.ndarray) -> np.ndarray:
        """(N, K_all + 2) bool: aspects, then Q and Q_F."""
        X, valid = robot.direct(q)
        n_points = valid.shape[0]
        rows, cols = np.nonzero(valid)
        poses = X[rows, cols]
        joints = q[rows]
        _, B = robot.jacobians(poses, joints)
        modes = np.sign(B).astype(int)
        det_sign = np.sign(robot.det_A(poses, joints)).astype(int)
        collision_free = checker.collision_free(poses, joints)
        leaves = amap.w_tree.locate(poses)
        safe = np.where(leaves >= 0, leaves, 0)
        bits = np.zeros((n_points, len(everything) + 2), dtype=bool)
        for chart_index, chart in enumerate(amap.charts):
            in_chart = (leaves >= 0) & (det_sign == chart.det_sign) & np.all(
                modes == np.asarray(chart.working_mode), axis=1)
            for needs_free in (True, False):
                channel = amap.layout.chart_channel(chart_index, needs_free)
                comps = amap.components(channel)
                ok = in_chart & (collision_free if needs_free else True)
                component = np.where(
                    amap.w_tree.leaf_class(channel)[safe] == INSIDE, comps.labels[safe],
                    comps.owner[safe])
                for k, aspect in enumerate(everything):
                    if aspect.free == needs_free and aspect.chart == chart_index:
                        hit = ok & (component == aspect.component)
                        np.logical_or.at(bits[:, k], rows[hit], True)
        np.logical_or.at(bits[:, -2], rows, True)
        np.logical_or.at(bits[:, -1], rows[collision_free], True)
        return bits

    trees, channels = [], []
    for index, chunk in enumerate(chunks):
        extra = [len(everything), len(everything) + 1] if index == 0 else []
        columns = chunk + extra
        bar = _progress_bar(progress, f"joint space {index + 1}/{len(chunks)}")

        def classify_q(q: np.ndarray, columns=columns) -> np.ndarray:
            return _pack(membership(q)[:, columns])

        trees.append(RegionTree.build(robot.joint_bounds, classify_q, min_depth=min_depth,
                                      max_depth=depth, periodic=robot.joint_periodic,
                                      progress=bar.update if bar is not None else None))
        if bar is not None:
            bar.close()
        channels.append(chunk)
    amap.q_trees, amap.q_channels = trees, channels
    updated = []
    for tree, chunk in zip(trees, channels):
        for channel, k in enumerate(chunk):
            estimate, inner, outer = tree.measure(channel)
            updated.append((k, estimate, inner, outer))
    for k, estimate, inner, outer in updated:
        target = amap.aspects if k < len(amap.aspects) else amap.plain_aspects
        index = k if k < len(amap.aspects) else k - len(amap.aspects)
        old = target[index]
        target[index] = replace(old, q_measure=estimate, q_measure_bounds=(inner, outer))


def _progress_bar(enabled: bool, what: str):
    if not enabled:
        return None
    import sys

    from tqdm import tqdm

    return tqdm(desc=f"aspects: {what}", unit=" evals", file=sys.stderr, leave=False,
                disable=not sys.stderr.isatty())
