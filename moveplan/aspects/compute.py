"""Compute the free aspects of a robot: the workspace tree, proven connections, the joint space.

Because the inverse kinematics is unique inside a working mode s, the free aspects of s are the
connected components, in the workspace W, of the charts

    R_{s,sigma} = { X : q_s(X) exists, sign det A(X, q_s(X)) = sigma, no collision }.

:func:`free_aspects` classifies W with one adaptive 2^n-tree whose channels are every chart
(with and without collisions), W and W_F (:mod:`moveplan.aspects.channels`). By default every label
is proven with interval enclosures (:class:`~moveplan.aspects.channels.ChartClassifier`); undecided
cells are refined to the finest level. Where a chart's proven-inside cells fall into several pieces
inside one outer component (a thin tail cut by undecided cells, say), a certified path between
the pieces proves them one aspect. The joint space Q is then covered by a corner-sampled tree
(:mod:`moveplan.aspects.joint_space`).
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

from moveplan.aspects.channels import ChannelLayout, ChartClassifier
from moveplan.aspects.data import channel_components
from moveplan.aspects.map import MIN_CELLS, Aspect, AspectMap
from moveplan.core.angles import wrap_steps
from moveplan.core.arith import NEGATIVE, POSITIVE
from moveplan.core.checks import check_flag, check_whole, is_whole, shown
from moveplan.core.heap import retained_heap
from moveplan.core.progress import progress_bar, stage
from moveplan.errors import InputError
from moveplan.regions import INSIDE, RegionTree
from moveplan.robots import load_robot
from moveplan.robots.base import ParallelManipulator

__all__ = ["METHODS", "MIN_CELLS", "aspect_map_of", "default_depth", "default_min_depth",
           "free_aspects", "robot_and_map"]

METHODS = ("certified", "sampled")
_PATH_DEPTH = 14  # bisections of one path segment before a connection proof gives up


def aspect_map_of(value, robot: ParallelManipulator | None, what: str = "aspect_map"
                  ) -> AspectMap | None:
    """The aspect map ``value`` stands for, checked against ``robot``: an :class:`AspectMap`,
    or the path of a map file (:meth:`AspectMap.save`, ``moveplan aspects --out``), loaded;
    None stays None. ``robot`` None: the map is not checked against a robot (it is its own).

    Raises
    ------
    InputError
        ``value`` is neither, or the map was computed for another robot.
    FileFormatError
        The file cannot be read as an aspect map.
    """
    if value is None:
        return None
    if isinstance(value, AspectMap):
        amap = value
    elif isinstance(value, (str, bytes, os.PathLike)):
        amap = AspectMap.load(os.fsdecode(value) if isinstance(value, bytes) else value)
    else:
        raise InputError(f"{what} must be an AspectMap or the path of a map file "
                         f"(AspectMap.save, 'moveplan aspects --out': aspects.npz); got "
                         f"{shown(value)}")
    if robot is not None:
        amap.check_robot(robot, what)
    return amap


def robot_and_map(robot, aspect_map, what: str = "aspect_map"):
    """The robot and the map a caller of ``certify_path`` or ``plan`` gave: a robot (or anything
    :func:`~moveplan.robots.load_robot` takes) with or without ``aspect_map``, or a map alone (an
    :class:`AspectMap` given as the robot, or ``robot=None`` with ``aspect_map``), whose robot is
    then used. A map given with a robot is returned as given: :func:`aspect_map_of` checks it
    against the robot once the caller's other arguments are checked.

    Raises
    ------
    InputError
        A map given twice.
    RobotDefinitionError
        Neither a robot nor a map.
    """
    if isinstance(robot, AspectMap):
        if aspect_map is not None:
            raise InputError(f"an aspect map was given as the robot and as {what}: give it once")
        return robot.robot, robot
    if robot is None and aspect_map is not None:
        amap = aspect_map_of(aspect_map, None, what)
        return amap.robot, amap
    return load_robot(robot), aspect_map  # (None alone: load_robot says what a robot is)


def default_depth(dof: int) -> int:
    """The finest level that resolves the measures to about 0.5 % in a few seconds: 9 in 2-D
    (512 x 512 cells at most), 6 in 3-D."""
    return 9 if dof <= 2 else 6


def default_min_depth(dof: int) -> int:
    """The coarsest level: about 4096 initial cells whatever the dimension (6 in 2-D, 4 in
    3-D)."""
    return max(1, round(12 / dof))


def _check_depths(robot, depth, min_depth, q_depth):
    if depth is None:  # a robot may choose its own (the Delta's maps are slower per cell)
        depth = getattr(robot, "aspect_depth", None) or default_depth(robot.dof)
    if min_depth is None and is_whole(depth):
        min_depth = min(default_min_depth(robot.dof), depth)
    depth, min_depth = check_whole(depth, "depth"), check_whole(min_depth, "min_depth")
    if not 1 <= min_depth <= depth <= 14:
        raise InputError(f"need 1 <= min_depth <= depth <= 14; got min_depth={min_depth}, "
                         f"depth={depth}")
    q_depth = depth if q_depth is None else q_depth
    q_depth = check_whole(q_depth, "q_depth", min_depth, 14, "in [min_depth, 14]")
    return depth, min_depth, q_depth


#: the largest number of pose coordinates of a global map: a cell's candidate slide directions,
#: the 3^n - 1 nonzero vectors of {-1, 0, 1}^n, are the bits of one 64-bit word (26 in 3-D,
#: 80 in 4-D, 728 in 6-D)
MAX_MAP_DOF = 3
#: the most channels of a workspace tree: its labels are two 63-bit masks per leaf, and a map
#: uses two channels per chart (free and plain) and two for W and W_F
MAX_CHANNELS = 63


def check_map_limits(robot: ParallelManipulator) -> None:
    """Refuse, before any work, a robot whose global map the region engine cannot hold: more
    than :data:`MAX_MAP_DOF` pose coordinates, or more than :data:`MAX_CHANNELS` channels."""
    if robot.dof > MAX_MAP_DOF:
        raise InputError(
            f"a global aspect map is built for robots of at most {MAX_MAP_DOF} degrees of "
            f"freedom (a cell's 3^n - 1 slide directions are the bits of one 64-bit word: "
            f"{3 ** robot.dof - 1} at {robot.dof} DOF); for this {robot.dof}-DOF robot, prove "
            "what you need locally: 'moveplan verify' (boxes of poses), 'moveplan certify' "
            "(paths), 'moveplan plan'")
    charts = 2 * len(robot.working_modes())
    if 2 * charts + 2 > MAX_CHANNELS:
        raise InputError(
            f"a global aspect map holds at most {MAX_CHANNELS} channels (two per chart, free and "
            f"plain, and two for W and W_F); this robot has {charts} charts "
            f"({len(robot.working_modes())} working modes x 2 signs of det A), "
            f"{2 * charts + 2} channels")


def free_aspects(robot: ParallelManipulator | str | dict, *, depth: int | None = None,
                 min_depth: int | None = None, q_depth: int | None = None,
                 joint_space: bool = True, method: str = "certified",
                 min_cells: int = MIN_CELLS, progress: bool = False) -> AspectMap:
    """Compute the free aspects (and the plain ones) of ``robot``.

    Parameters
    ----------
    robot:
        The manipulator, or anything :func:`moveplan.robots.load_robot` takes (a preset name
        such as ``"fivebar"``, a robot-file path, a robot-file dict).
    depth, min_depth:
        Finest and coarsest refinement levels of the workspace tree (a cell side is the box
        side / 2^depth); every cell is refined to ``min_depth`` (default
        :func:`default_min_depth`).
    q_depth:
        Finest level of the joint-space trees (default: ``depth``).
    joint_space:
        Also cover Q to get Q, Q_F and the Q-aspects (corner-sampled estimates).
    method:
        ``"certified"`` (default): every cell label is proven with interval enclosures, and
        the map says which counts are proven (:attr:`AspectMap.certified`). ``"sampled"``:
        the corner-sampled fast mode, which proves nothing (a region thinner than a cell can
        hide between corners).
    min_cells:
        Sampled maps only: components smaller than this many finest cells are below the
        resolution; they are merged into the component they touch, or dropped.
    progress:
        Show a progress bar on stderr.

    Returns
    -------
    AspectMap

    Raises
    ------
    RobotDefinitionError
        ``robot`` is not a robot, nor anything :func:`~moveplan.robots.load_robot` takes.
    InputError
        A depth, flag, method or ``min_cells`` of the wrong type or out of range.

    Examples
    --------
    The paper's five-bar, the workspace only, at a coarse resolution: ten free aspects, two of
    them in working mode (-,+) with det A > 0, and the pose (4, 6) in two of them:

    >>> from moveplan.aspects import free_aspects
    >>> from moveplan.robots import load_robot
    >>> amap = free_aspects(load_robot("fivebar"), depth=7, joint_space=False)
    >>> len(amap.aspects), amap.counts()[((-1, 1), 1)]
    (10, 2)
    >>> amap.aspect_ids([[4.0, 6.0]])
    [[0, 1]]
    >>> estimate, inner, outer = amap.workspace_measure
    >>> bool(inner <= estimate <= outer), round(estimate)
    (True, 251)
    """
    robot = load_robot(robot)
    check_map_limits(robot)
    depth, min_depth, q_depth = _check_depths(robot, depth, min_depth, q_depth)
    joint_space, progress = check_flag(joint_space, "joint_space"), check_flag(progress,
                                                                               "progress")
    if not isinstance(method, str) or method not in METHODS:
        raise InputError(f"method must be one of {', '.join(METHODS)}; got {method!r}")
    # (2**62: more cells than any tree has)
    min_cells = check_whole(min_cells, "min_cells", 0, 2**62, "in [0, 2**62]")
    with retained_heap():  # the enclosures' temporaries: see moveplan.core.heap
        return _build(robot, depth, min_depth, q_depth, joint_space, method, min_cells,
                      progress)


def _build(robot, depth, min_depth, q_depth, joint_space, method, min_cells, progress):
    """The work of :func:`free_aspects`, its arguments checked."""
    classifier = ChartClassifier(robot)
    layout: ChannelLayout = classifier.layout
    bar = progress_bar(progress, desc="aspects: workspace",
                       unit="cells" if method == "certified" else "evals")
    update = bar.update if bar is not None else None
    if method == "certified":
        tree = RegionTree.certify(robot.workspace_bounds, classifier, min_depth=min_depth,
                                  max_depth=depth, periodic=robot.pose_periodic,
                                  progress=update, estimate=_budget(depth, bar))
    else:
        tree = RegionTree.build(robot.workspace_bounds, classifier.sample,
                                min_depth=min_depth, max_depth=depth,
                                periodic=robot.pose_periodic, progress=update)
    if bar is not None:
        bar.close()
    settings = {"method": method, "depth": depth, "min_depth": min_depth, "q_depth": q_depth}
    if method == "sampled":
        settings["min_cells"] = int(min_cells)
    links: dict[int, list] = {}
    if method == "certified":
        with stage(progress, "aspects: proving links between components"):
            links = _prove_links(_Workspace(robot, layout, tree), classifier)
    min_cells = settings.get("min_cells", 0)
    aspects = _aspects_of(tree, layout, links, min_cells, free=True)
    plain_aspects = _aspects_of(tree, layout, links, min_cells, free=False,
                                first_id=len(aspects))
    tree.release_faces()  # the components are known: their face structures can go
    amap = AspectMap(robot, layout, aspects, plain_aspects, tree, links=links,
                     settings=settings)
    if joint_space:
        from moveplan.aspects.joint_space import cover_joint_space

        amap = cover_joint_space(amap, min_depth, q_depth, progress)
    return amap


@dataclass(frozen=True)
class _Workspace:
    """What the connection proofs read: the robot, its channel layout and the workspace tree
    (the parts of the map they help to build)."""

    robot: ParallelManipulator
    layout: ChannelLayout
    w_tree: RegionTree

    @property
    def charts(self) -> list:
        return list(self.layout.charts)


def _aspects_of(tree: RegionTree, layout: ChannelLayout, links: dict, min_cells: int,
                free: bool, first_id: int = 0) -> list[Aspect]:
    """The (free or plain) aspects: every component of every chart's channel, numbered from
    ``first_id`` chart by chart."""
    out = []
    for c, chart in enumerate(layout.charts):
        comps = channel_components(tree, layout.chart_channel(c, free), links, min_cells)
        for k in range(comps.count):
            out.append(Aspect(id=first_id + len(out), chart=c, component=k,
                              working_mode=chart.working_mode, det_sign=chart.det_sign,
                              free=free, w_measure=float(comps.estimate[k]),
                              w_measure_bounds=(float(comps.inner[k]), float(comps.outer[k]))))
    return out


# ------------------------------------------------------------------------- connection proofs
def _prove_links(work: _Workspace, classifier: ChartClassifier) -> dict[int, list]:
    """For every chart channel whose outer component holds several inner components, try to
    join each smaller one to the largest by a path proven to lie in the chart (all channels'
    paths proven together, in a few rounds: a link can make the next one possible)."""
    tree = work.w_tree
    links: dict[int, list] = {}
    channels = [(c, free) for c in range(len(work.charts)) for free in (True, False)]
    geometry = None  # (leaf boxes, edge lengths): built once, for the first crowded channel
    for _ in range(3):
        jobs = []  # (channel, leaf pair, path, chart, free)
        for c, free in channels:
            channel = work.layout.chart_channel(c, free)
            comps = tree.components(channel, 0, tuple(links.get(channel, ())))
            crowded = _crowded(comps)
            if not crowded:
                continue
            if geometry is None:
                geometry = _leaf_geometry(work)
            for pair, path in _candidate_paths(work, classifier, channel, c, free, comps,
                                               crowded, geometry):
                jobs.append((channel, pair, path, c, free))
        if not jobs:
            break
        proven = _prove_paths(classifier, work, [(path, c, free) for _, _, path, c, free in jobs])
        found = False
        for (channel, pair, _, _, _), ok in zip(jobs, proven):
            if ok:
                links.setdefault(channel, []).append(pair)
                found = True
        if not found:
            break
        channels = [(c, free) for c, free in channels
                    if work.layout.chart_channel(c, free) in links]
    return links


def _crowded(comps) -> list:
    """The outer components that hold several inner ones."""
    if comps.count < 2:
        return []
    outer = comps.outer_of
    return [o for o in np.unique(outer) if np.count_nonzero(outer == o) > 1]


def _leaf_geometry(work):
    """The leaf boxes of the workspace tree, and its adjacency with, on every entry, the
    distance between the two leaves' centres in box sides (the short way across glued faces),
    plus 1e-12 so that no edge is free."""
    tree = work.w_tree
    boxes = tree.leaf_boxes()
    centers = boxes.mean(axis=2)
    side = tree.box[:, 1] - tree.box[:, 0]
    periodic = np.asarray(work.robot.pose_periodic, dtype=bool)
    adjacency = tree.adjacency()
    rows = np.repeat(np.arange(tree.n_leaves), np.diff(adjacency.indptr))
    step = wrap_steps(centers[rows] - centers[adjacency.indices], periodic)
    lengths = np.sqrt(((step / side) ** 2).sum(axis=1)) + 1e-12
    return boxes, sp.csr_matrix((lengths, adjacency.indices, adjacency.indptr),
                                shape=adjacency.shape)


def _candidate_paths(work, classifier, channel, chart, free, comps, crowded, geometry):
    """(leaf pair, polyline) from each smaller inner component of a crowded outer component
    (``crowded``: :func:`_crowded`) to the largest one, along the shortest chain of leaves
    through the outer component (``geometry``: :func:`_leaf_geometry`)."""
    outer = comps.outer_of
    tree = work.w_tree
    boxes, lengths = geometry
    out = []
    for o in crowded:
        members = np.flatnonzero(comps.outer_labels == o)
        position = np.full(tree.n_leaves, -1, dtype=np.int64)
        position[members] = np.arange(members.size)
        graph = lengths[members][:, members].tocoo()
        # through leaves that hold chart points (by their samples) where possible
        empty = tree.leaf_fraction(channel)[members[graph.col]] == 0
        weights = graph.data * np.where(empty, 50.0, 1.0)
        matrix = sp.csr_matrix((weights, (graph.row, graph.col)), shape=(members.size,) * 2)
        groups = [k for k in range(comps.count) if outer[k] == o]
        main = groups[0]  # ids run by decreasing volume
        targets = position[np.flatnonzero(comps.labels == main)]
        distance, predecessor = dijkstra(matrix, indices=targets, min_only=True,
                                         return_predecessors=True)[:2]
        for k in groups[1:]:
            sources = position[np.flatnonzero(comps.labels == k)]
            if not sources.size:
                continue
            start = sources[np.argmin(distance[sources])]
            if not np.isfinite(distance[start]):
                continue
            chain = [start]
            while predecessor[chain[-1]] >= 0:
                chain.append(predecessor[chain[-1]])
            leaves = members[np.array(chain)]
            path = _waypoints(classifier, boxes[leaves], chart, free, work, tree, channel,
                              leaves)
            if path is not None:
                out.append(((int(leaves[0]), int(leaves[-1])), path))
    return out


def _waypoints(classifier, boxes, chart, free, work, tree, channel, leaves):
    """The path through a chain of leaves: the centre of INSIDE leaves, and in undecided
    leaves the point of a small grid (5^n in 2-D, 3^n above) that lies deepest in the chart
    (floating point; all leaves of the chain in one batch)."""
    functions = classifier.functions
    n = work.robot.dof
    side = 5 if n <= 2 else 3
    ticks = (np.arange(side) + 0.5) / side
    grid = np.stack(np.meshgrid(*[ticks] * n, indexing="ij"), axis=-1).reshape(-1, n)
    cls = tree.leaf_class(channel)[leaves]
    m = functions.modes.index(tuple(work.charts[chart].working_mode))
    idx = functions.chart_functions(work.charts[chart].det_sign, free)
    points = boxes.mean(axis=2)
    keep = np.ones(len(leaves), dtype=bool)
    open_ = np.flatnonzero(cls != INSIDE)
    if open_.size:
        low, high = boxes[open_, :, 0], boxes[open_, :, 1]
        candidates = (low[:, None, :] + (high - low)[:, None, :] * grid[None]).reshape(-1, n)
        values = functions.point_values(candidates, m, collisions=free)[idx]
        values = np.where(np.isfinite(values), values, -np.inf)  # undefined: outside
        values = values.reshape(len(idx), open_.size, len(grid))
        scale = np.maximum(np.abs(np.where(np.isfinite(values), values, 0.0)).max(
            axis=(1, 2), keepdims=True), 1e-300)
        depth = (values / scale).min(axis=0)  # (leaves, grid)
        best = np.argmax(depth, axis=1)
        points[open_] = candidates.reshape(open_.size, len(grid), n)[np.arange(open_.size),
                                                                      best]
        # a leaf with no chart point on the grid is stepped over
        keep[open_] = depth[np.arange(open_.size), best] > 0
    path = points[keep]
    if len(path) < 2:
        return None
    periodic = np.asarray(work.robot.pose_periodic, dtype=bool)
    if periodic.any():  # the short way across glued faces
        steps = wrap_steps(np.diff(path, axis=0), periodic)
        path = np.vstack([path[:1], path[:1] + np.cumsum(steps, axis=0)])
    return path


def _prove_paths(classifier, work, paths) -> list[bool]:
    """For each (polyline, chart, free): whether a path from its first vertex to its last is
    proven to lie in the chart. Every segment is bisected until each piece's bounding box has
    every watched function proven > 0; the boxes form a chain (consecutive ones share a
    corner), so the polyline through the pieces' float end points lies in proven boxes. All
    paths are proven together, one batch per round of bisection."""
    functions = classifier.functions
    rows_a, rows_b, owner, modes, masks = [], [], [], [], []
    for index, (path, chart, free) in enumerate(paths):
        chart_ = work.charts[chart]
        mask = np.zeros(functions.n_functions, dtype=bool)
        mask[functions.chart_functions(chart_.det_sign, free)] = True
        rows_a.append(path[:-1])
        rows_b.append(path[1:])
        owner.append(np.full(len(path) - 1, index))
        modes.append(np.full(len(path) - 1, functions.modes.index(tuple(chart_.working_mode))))
        masks.append(np.repeat(mask[None], len(path) - 1, axis=0))
    a, b = np.concatenate(rows_a), np.concatenate(rows_b)
    owner, modes, masks = np.concatenate(owner), np.concatenate(modes), np.concatenate(masks)
    failed = np.zeros(len(paths), dtype=bool)
    t0, t1 = np.zeros(len(a)), np.ones(len(a))
    piece = np.arange(len(a))
    for _ in range(_PATH_DEPTH + 1):
        alive = ~failed[owner[piece]]
        piece, t0, t1 = piece[alive], t0[alive], t1[alive]
        if not piece.size:
            break
        # consecutive pieces share their float end points, so the boxes form a chain from
        # vertex to vertex (a + 1 (b - a) can round away from b: t = 1 is b itself; a piece
        # never starts at t = 1)
        p = a[piece] + t0[:, None] * (b[piece] - a[piece])
        q = np.where((t1 == 1.0)[:, None], b[piece], a[piece] + t1[:, None] * (b[piece] - a[piece]))
        status, _ = functions.box_statuses(np.minimum(p, q), np.maximum(p, q), modes[piece],
                                           masks[piece])
        verdict = np.where(masks[piece], status, POSITIVE).min(axis=1)
        failed[owner[piece[verdict == NEGATIVE]]] = True
        open_ = verdict != POSITIVE
        mid = 0.5 * (t0[open_] + t1[open_])
        t0, t1 = (np.column_stack([t0[open_], mid]).ravel(),
                  np.column_stack([mid, t1[open_]]).ravel())
        piece = np.repeat(piece[open_], 2)
    else:
        failed[owner[piece]] = True  # still open at the finest bisection
    return [not f for f in failed]


def available_memory() -> int | None:
    """Bytes of memory available to this process (Linux /proc/meminfo), None if unknown."""
    try:
        with open("/proc/meminfo", encoding="ascii") as handle:
            for line in handle:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        return None
    return None


def _budget(depth: int, bar):
    """Check the projected cost of a build after its first levels: a build that would need
    more memory than the machine has available stops then, with the estimate and what fits;
    the estimate is shown on the progress bar."""
    limit = available_memory()

    def check(estimate) -> None:
        if bar is not None:
            bar.set_postfix_str(f"about {estimate.seconds:.0f} s and "
                                f"{estimate.bytes / 2**20:.0f} MB to go at depth {depth}")
        if limit is not None and estimate.bytes > 0.8 * limit:
            raise InputError(
                f"depth {depth} would need about {estimate.bytes / 2**30:.1f} GB of memory "
                f"(and about {estimate.seconds:.0f} s), more than the "
                f"{0.8 * limit / 2**30:.1f} GB available: choose a smaller depth "
                f"(the estimate at level {estimate.level}: {estimate.leaves:,} leaves)")

    return check
