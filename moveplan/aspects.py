"""Free aspects: the connected, singularity- and collision-free regions of each working mode.

Because the inverse kinematics is unique inside a working mode s, the free aspects of s are the
connected components, in the workspace W, of the charts

    R_{s,sigma} = { X : q_s(X) exists, sign det A(X, q_s(X)) = sigma, no collision }.

:func:`free_aspects` classifies W with one adaptive 2^n-tree whose channels are every chart (with
and without collisions), W and W_F; the joint space Q is then covered by a second tree whose
predicate runs the direct kinematics of each q and locates every assembly mode in the W-aspects,
which gives the Q-aspects of any robot without assuming its shape.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np

from moveplan.collision import CollisionChecker
from moveplan.errors import FileFormatError, InputError
from moveplan.regions import BOUNDARY, INSIDE, RegionTree
from moveplan.robots.base import ParallelManipulator, format_mode

__all__ = ["Aspect", "AspectMap", "Chart", "free_aspects", "FORMAT_VERSION"]

FORMAT_VERSION = 1
MIN_CELLS = 16  # components of fewer finest cells are below the resolution
_MAX_CHANNELS = 61  # + Q and Q_F: at most 63 bits in an int64 label


@dataclass(frozen=True)
class Chart:
    """One chart R_{s,sigma}: a working mode and a sign of det A."""

    working_mode: tuple[int, ...]
    det_sign: int

    def label(self) -> str:
        return f"{format_mode(self.working_mode)} det{'+' if self.det_sign > 0 else '-'}"


@dataclass(frozen=True)
class Aspect:
    """A (free or plain) aspect: one connected component of one chart.

    Measures are areas for 2-DOF robots, volumes for 3-DOF ones; bounds are [inner, outer].
    """

    id: int
    chart: int
    component: int
    working_mode: tuple[int, ...]
    det_sign: int
    free: bool
    w_measure: float
    w_measure_bounds: tuple[float, float]
    q_measure: float = float("nan")
    q_measure_bounds: tuple[float, float] = (float("nan"), float("nan"))

    def to_json(self) -> dict:
        return {"id": self.id, "working_mode": list(self.working_mode),
                "det_sign": self.det_sign, "w_measure": self.w_measure,
                "w_measure_bounds": list(self.w_measure_bounds), "q_measure": self.q_measure,
                "q_measure_bounds": list(self.q_measure_bounds)}


def _chart_predicates(robot: ParallelManipulator, charts: list[Chart], X: np.ndarray,
                      checker: CollisionChecker) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For poses X (N, n): (free (N, C), plain (N, C), reachable-and-free (N, M) per mode)."""
    modes = robot.working_modes()
    n_points = len(X)
    free = np.zeros((n_points, len(charts)), dtype=bool)
    plain = np.zeros_like(free)
    reach = np.zeros((n_points, len(modes)), dtype=bool)
    reach_free = np.zeros_like(reach)
    for m, mode in enumerate(modes):  # loop over working modes; each is one batch
        q, valid = robot.inverse(X, mode)
        rows = np.flatnonzero(valid)
        sign = np.zeros(n_points, dtype=int)
        collision_free = np.zeros(n_points, dtype=bool)
        if len(rows):
            sign[rows] = np.sign(robot.det_A(X[rows], q[rows])).astype(int)
            collision_free[rows] = checker.collision_free(X[rows], q[rows])
        reach[:, m] = valid
        reach_free[:, m] = valid & collision_free
        for c, chart in enumerate(charts):
            if chart.working_mode == tuple(mode):
                plain[:, c] = valid & (sign == chart.det_sign)
                free[:, c] = plain[:, c] & collision_free
    return free, plain, np.column_stack([reach.any(axis=1), reach_free.any(axis=1)])


def _pack(bits: np.ndarray) -> np.ndarray:
    """(N, C) bool -> (N,) int64 bitmask."""
    weights = np.left_shift(np.int64(1), np.arange(bits.shape[1], dtype=np.int64))
    return (bits.astype(np.int64) * weights).sum(axis=1)


@dataclass
class AspectMap:
    """The free aspects of a robot, with the trees that represent them.

    Attributes
    ----------
    robot:
        The manipulator.
    charts:
        Every (working mode, det sign) pair.
    aspects, plain_aspects:
        The free aspects, and the aspects with collisions ignored.
    w_tree:
        Tree over the workspace box: channel c is free chart c, channel C + c plain chart c,
        then W and W_F.
    q_trees:
        Trees over the joint box, each covering a slice of the aspects (free first, then plain);
        the first one also carries Q and Q_F as its last two channels.
    """

    robot: ParallelManipulator
    charts: list[Chart]
    aspects: list[Aspect]
    plain_aspects: list[Aspect]
    w_tree: RegionTree
    q_trees: list[RegionTree] = field(default_factory=list)
    q_channels: list[list[int]] = field(default_factory=list)
    settings: dict = field(default_factory=dict)

    # ------------------------------------------------------------------------------ measures
    def _w(self, channel: int) -> tuple[float, float, float]:
        return self.w_tree.measure(channel)

    @property
    def workspace_measure(self) -> tuple[float, float, float]:
        """(estimate, inner, outer) measure of W."""
        return self._w(2 * len(self.charts))

    @property
    def free_workspace_measure(self) -> tuple[float, float, float]:
        return self._w(2 * len(self.charts) + 1)

    def _q(self, offset: int) -> tuple[float, float, float]:
        tree = self.q_trees[0]
        return tree.measure(len(self.q_channels[0]) + offset)

    @property
    def joint_space_measure(self) -> tuple[float, float, float]:
        """(estimate, inner, outer) measure of Q (joints with at least one assembly mode)."""
        return self._q(0)

    @property
    def free_joint_space_measure(self) -> tuple[float, float, float]:
        return self._q(1)

    @property
    def joint_box_measure(self) -> float:
        bounds = self.robot.joint_bounds
        return float(np.prod(bounds[:, 1] - bounds[:, 0]))

    def counts(self) -> dict[tuple[tuple[int, ...], int], int]:
        """Number of free aspects per (working mode, det sign)."""
        out: dict[tuple[tuple[int, ...], int], int] = {}
        for chart in self.charts:
            out[(chart.working_mode, chart.det_sign)] = sum(
                1 for a in self.aspects
                if a.working_mode == chart.working_mode and a.det_sign == chart.det_sign)
        return out

    # ------------------------------------------------------------------------------ location
    def locate(self, X, plain: bool = False) -> np.ndarray:
        """Which aspects contain each pose: (N, K) bool, column k for ``aspects[k]``.

        Poses in a leaf that straddles a chart boundary are decided by evaluating the chart
        predicate at the pose itself, then given to the adjacent component.
        """
        poses, _ = self.robot.check_poses(X, "X")
        poses = self.robot.wrap_poses(poses)
        aspects = self.plain_aspects if plain else self.aspects
        offset = len(self.charts) if plain else 0
        leaves = self.w_tree.locate(poses)
        inside_box = leaves >= 0
        safe = np.where(inside_box, leaves, 0)
        result = np.zeros((len(poses), len(aspects)), dtype=bool)
        boundary = [inside_box & (self.w_tree.leaf_class(offset + c)[safe] == BOUNDARY)
                    for c in range(len(self.charts))]
        # the exact predicate only where some chart needs it (a few percent of the poses)
        rows = np.flatnonzero(np.logical_or.reduce(boundary)) if boundary else np.empty(0, int)
        exact = np.zeros((len(poses), len(self.charts)), dtype=bool)
        if rows.size:
            exact[rows] = self._exact(poses[rows], plain)
        for chart_index in range(len(self.charts)):
            channel = offset + chart_index
            components = self.components(channel)
            labels = components.labels[safe]
            owners = components.boundary_owner[safe]
            on_boundary = boundary[chart_index]
            for k, aspect in enumerate(aspects):
                if aspect.chart != chart_index:
                    continue
                hit = inside_box & (labels == aspect.component)
                hit |= on_boundary & exact[:, chart_index] & (owners == aspect.component)
                result[:, k] = hit
        return result

    def _exact(self, poses: np.ndarray, plain: bool) -> np.ndarray:
        free, plain_bits, _ = _chart_predicates(self.robot, self.charts, poses,
                                                CollisionChecker(self.robot))
        return plain_bits if plain else free

    def aspect_ids(self, X) -> list[list[int]]:
        """For each pose, the ids of the free aspects that contain it."""
        hits = self.locate(X)
        return [[self.aspects[k].id for k in np.flatnonzero(row)] for row in hits]

    def components(self, channel: int):
        """Components of one workspace-tree channel, at this map's resolution threshold."""
        return self.w_tree.components(channel, self.settings.get("min_cells", MIN_CELLS))

    def chart_of(self, aspect: Aspect) -> Chart:
        """The chart (working mode, det sign) an aspect belongs to."""
        return self.charts[aspect.chart]

    # ------------------------------------------------------------------------------ output
    def to_json(self) -> dict:
        def triple(value):
            return {"estimate": value[0], "bounds": [value[1], value[2]]}

        return {
            "format_version": FORMAT_VERSION,
            "robot": self.robot.to_json(),
            "workspace_measure": self.workspace_measure[0],
            "free_workspace_measure": self.free_workspace_measure[0],
            "joint_space_measure": self.joint_space_measure[0] if self.q_trees else None,
            "free_joint_space_measure": (self.free_joint_space_measure[0]
                                         if self.q_trees else None),
            "joint_box_measure": self.joint_box_measure,
            "measure_bounds": {
                "workspace": triple(self.workspace_measure),
                "free_workspace": triple(self.free_workspace_measure),
                **({"joint_space": triple(self.joint_space_measure),
                    "free_joint_space": triple(self.free_joint_space_measure)}
                   if self.q_trees else {}),
            },
            "working_modes": [[int(s) for s in m] for m in self.robot.working_modes()],
            "aspect_counts": [
                {"working_mode": list(mode), "det_sign": sign, "free_aspects": count}
                for (mode, sign), count in self.counts().items()
            ],
            "aspects": [a.to_json() for a in self.aspects],
            "plain_aspects": [a.to_json() for a in self.plain_aspects],
            "tree": {"w_leaves": self.w_tree.n_leaves, "w_evaluations": self.w_tree.evaluations,
                     "q_leaves": sum(t.n_leaves for t in self.q_trees),
                     "q_evaluations": sum(t.evaluations for t in self.q_trees),
                     **self.settings},
        }

    def save(self, path) -> None:
        """Save to one ``.npz`` file (tree arrays + JSON metadata with a format version)."""
        from moveplan.io import atomic_write

        arrays = {f"w_{k}": v for k, v in self.w_tree.to_arrays().items()}
        for i, tree in enumerate(self.q_trees):
            arrays.update({f"q{i}_{k}": v for k, v in tree.to_arrays().items()})
        meta = {"format_version": FORMAT_VERSION, "robot": self.robot.to_json(),
                "charts": [[list(c.working_mode), c.det_sign] for c in self.charts],
                "aspects": [_aspect_record(a) for a in self.aspects],
                "plain_aspects": [_aspect_record(a) for a in self.plain_aspects],
                "q_channels": self.q_channels, "settings": self.settings}
        arrays["metadata"] = np.array(json.dumps(meta))
        with atomic_write(path, "wb") as out:
            np.savez_compressed(out, **arrays)

    @classmethod
    def load(cls, path) -> AspectMap:
        """Load a file written by :meth:`save`; refuses files of another format version."""
        from moveplan.robots import robot_from_dict

        try:
            with np.load(path, allow_pickle=False) as data:
                arrays = {k: data[k] for k in data.files}
        except (OSError, ValueError) as error:
            raise FileFormatError(f"cannot read aspect map {str(path)!r}: {error}") from None
        if "metadata" not in arrays:
            raise FileFormatError(f"{str(path)!r} is not a moveplan aspect map (no metadata)")
        meta = json.loads(str(arrays.pop("metadata")))
        version = meta.get("format_version")
        if version != FORMAT_VERSION:
            raise FileFormatError(
                f"aspect map {str(path)!r} has format version {version!r}; this moveplan reads "
                f"version {FORMAT_VERSION} only: recompute it with 'moveplan aspects'"
            )
        robot = robot_from_dict(meta["robot"])
        w_tree = RegionTree.from_arrays({k[2:]: v for k, v in arrays.items()
                                         if k.startswith("w_")})
        q_trees = []
        for i in range(len(meta["q_channels"])):
            prefix = f"q{i}_"
            q_trees.append(RegionTree.from_arrays(
                {k[len(prefix):]: v for k, v in arrays.items() if k.startswith(prefix)}))
        return cls(robot=robot,
                   charts=[Chart(tuple(m), s) for m, s in meta["charts"]],
                   aspects=[_aspect_from(r) for r in meta["aspects"]],
                   plain_aspects=[_aspect_from(r) for r in meta["plain_aspects"]],
                   w_tree=w_tree, q_trees=q_trees, q_channels=meta["q_channels"],
                   settings=meta.get("settings", {}))


def _aspect_record(aspect: Aspect) -> dict:
    return {"id": aspect.id, "chart": aspect.chart, "component": aspect.component,
            "working_mode": list(aspect.working_mode), "det_sign": aspect.det_sign,
            "free": aspect.free, "w_measure": aspect.w_measure,
            "w_measure_bounds": list(aspect.w_measure_bounds), "q_measure": aspect.q_measure,
            "q_measure_bounds": list(aspect.q_measure_bounds)}


def _aspect_from(record: dict) -> Aspect:
    return Aspect(id=record["id"], chart=record["chart"], component=record["component"],
                  working_mode=tuple(record["working_mode"]), det_sign=record["det_sign"],
                  free=record["free"], w_measure=record["w_measure"],
                  w_measure_bounds=tuple(record["w_measure_bounds"]),
                  q_measure=_nan(record["q_measure"]),
                  q_measure_bounds=tuple(_nan(v) for v in record["q_measure_bounds"]))


def _nan(value) -> float:
    return float("nan") if value is None else float(value)


# ------------------------------------------------------------------------------------ compute
def default_depth(dof: int) -> int:
    """The finest level that resolves the measures to about 0.5 % in a few seconds: 9 in 2-D
    (512 x 512 cells at most), 6 in 3-D."""
    return 9 if dof <= 2 else 6


def default_min_depth(dof: int) -> int:
    """The coarsest level: about 4096 initial cells whatever the dimension (6 in 2-D, 4 in
    3-D), so that features of a few percent of the box side are not missed between corners."""
    return max(1, round(12 / dof))


def free_aspects(robot: ParallelManipulator, *, depth: int | None = None,
                 min_depth: int | None = None,
                 q_depth: int | None = None, joint_space: bool = True,
                 min_cells: int = MIN_CELLS, progress: bool = False) -> AspectMap:
    """Compute the free aspects (and the plain ones) of ``robot``.

    Parameters
    ----------
    depth, min_depth:
        Finest and coarsest refinement levels of the workspace tree (a cell side is the box
        side / 2^depth). Every cell is refined to ``min_depth`` (default
        :func:`default_min_depth`); a region smaller than such a cell can be missed.
    q_depth:
        Finest level of the joint-space trees (default: ``depth``).
    min_cells:
        Components smaller than this many finest cells are below the resolution: they are
        merged into the component they touch, or dropped.
    joint_space:
        Also cover Q to get Q, Q_F and the Q-aspects (the slower half of the work).
    progress:
        Show a progress bar on stderr.

    Returns
    -------
    AspectMap
    """
    if depth is None:
        depth = default_depth(robot.dof)
    if min_depth is None and isinstance(depth, (int, np.integer)):
        min_depth = min(default_min_depth(robot.dof), depth)
    for name, value in (("depth", depth), ("min_depth", min_depth)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
            raise InputError(f"{name} must be a whole number; got {value!r}")
    if not 1 <= min_depth <= depth <= 14:
        raise InputError(f"need 1 <= min_depth <= depth <= 14; got min_depth={min_depth}, "
                         f"depth={depth}")
    q_depth = depth if q_depth is None else q_depth
    if not min_depth <= q_depth <= 14:
        raise InputError(f"q_depth must lie in [min_depth, 14]; got {q_depth}")
    charts = [Chart(tuple(int(m) for m in mode), sign)
              for sign in (1, -1) for mode in robot.working_modes()]
    checker = CollisionChecker(robot)
    bar = _progress_bar(progress, "workspace")

    def classify_w(X: np.ndarray) -> np.ndarray:
        free, plain, spaces = _chart_predicates(robot, charts, X, checker)
        return _pack(np.column_stack([free, plain, spaces]))

    w_tree = RegionTree.build(robot.workspace_bounds, classify_w, min_depth=min_depth,
                              max_depth=depth, periodic=robot.pose_periodic,
                              progress=bar.update if bar is not None else None)
    if bar is not None:
        bar.close()
    aspects = _components_to_aspects(w_tree, charts, 0, True, min_cells)
    plain = _components_to_aspects(w_tree, charts, len(charts), False, min_cells,
                                   first_id=len(aspects))
    amap = AspectMap(robot, charts, aspects, plain, w_tree,
                     settings={"depth": depth, "min_depth": min_depth, "q_depth": q_depth,
                               "min_cells": min_cells})
    if joint_space:
        _cover_joint_space(amap, checker, min_depth, q_depth, progress)
    return amap


def _components_to_aspects(tree: RegionTree, charts: list[Chart], offset: int, free: bool,
                           min_cells: int, first_id: int = 0) -> list[Aspect]:
    out = []
    for c, chart in enumerate(charts):
        comps = tree.components(offset + c, min_cells)
        for k in range(comps.count):
            out.append(Aspect(id=first_id + len(out), chart=c, component=k,
                              working_mode=chart.working_mode, det_sign=chart.det_sign,
                              free=free, w_measure=float(comps.estimate[k]),
                              w_measure_bounds=(float(comps.inner[k]), float(comps.outer[k]))))
    return out


_Q_BATCH = 8192  # joint vectors per predicate batch: its arrays stay in cache (2-4x faster)


def _joint_space_labels(amap: AspectMap, checker: CollisionChecker, everything: list[Aspect]):
    """The Q-tree predicate: ``labels(q, bit_of, q_bits)`` -> (N,) int64, the OR over the
    assembly modes of q (N, n) of ``bit_of[k]`` for each aspect k (of ``everything``) the mode
    lies in, of ``q_bits[0]`` (Q: some assembly mode) and of ``q_bits[1]`` when the mode is
    collision-free (Q_F). ``bit_of`` has one more entry, 0, for "no aspect".

    The per-leaf lookups are built once: for each chart and each W-tree leaf, the aspect (free,
    and plain) that a pose there belongs to (the leaf's component if the leaf is inside the
    chart, the component owning it if it straddles the boundary, else none). Collisions are
    checked only where they decide a label."""
    robot, tree, charts = amap.robot, amap.w_tree, amap.charts
    column = {(a.free, a.chart, a.component): k for k, a in enumerate(everything)}
    tables = np.full((2, len(charts), tree.n_leaves), -1, dtype=np.int32)
    for free_index, (offset, free) in enumerate(((0, True), (len(charts), False))):
        for c in range(len(charts)):
            channel = offset + c
            comps = amap.components(channel)
            component = np.where(tree.leaf_class(channel) == INSIDE, comps.labels,
                                 comps.boundary_owner)
            lookup = np.array([column.get((free, c, k), -1) for k in range(comps.count)] + [-1])
            tables[free_index, c] = lookup[component]  # component -1 picks the trailing -1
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
        needed = np.flatnonzero(free_bit != 0)
        free = needed[collision_free(poses[needed], joints[needed])]
        value[free] |= free_bit[free] | q_free_bit
        if q_free_bit:
            row_free = np.zeros(len(q), dtype=bool)
            row_free[rows[free]] = True
            rest = np.flatnonzero((free_bit == 0) & ~row_free[rows])
            value[rest[collision_free(poses[rest], joints[rest])]] |= q_free_bit
        per_mode = np.zeros(valid.shape, dtype=np.int64)
        per_mode[rows, modes] = value
        out = per_mode[:, 0].copy()
        for k in range(1, per_mode.shape[1]):
            out |= per_mode[:, k]
        return out

    return labels


def _cover_joint_space(amap: AspectMap, checker: CollisionChecker, min_depth: int,
                       depth: int, progress: bool) -> None:
    """Cover Q: a joint vector belongs to aspect k when one of its assembly modes lies in it."""
    robot = amap.robot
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
        bar = _progress_bar(progress, f"joint space {index + 1}/{len(chunks)}")

        def classify_q(q: np.ndarray, bit_of=bit_of, q_bits=q_bits) -> np.ndarray:
            return labels(q, bit_of, q_bits)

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
        target[index] = Aspect(**{**old.__dict__, "q_measure": estimate,
                                  "q_measure_bounds": (inner, outer)})


def _progress_bar(enabled: bool, what: str):
    if not enabled:
        return None
    import sys

    from tqdm import tqdm

    return tqdm(desc=f"aspects: {what}", unit=" evals", file=sys.stderr, leave=False,
                disable=not sys.stderr.isatty())
