"""The :class:`AspectMap`: free aspects with their trees, measures, counts, location and files.

What a certified map proves (``amap.method == "certified"``, the default):

- every W-measure comes as (estimate, inner, outer) with inner <= measure <= outer proven: inner
  is the volume of cells proven inside, outer adds the undecided ones;
- every reported aspect holds a connected set of cells proven inside its chart, and aspects of
  one chart in different outer components (cells proven inside or undecided, face-connected)
  are proven distinct: ``count_range[0]`` of a chart is a proven lower bound on its number of
  aspects;
- ``count_range[1]`` counts the groups of inner components not proven to be one aspect: it is an
  upper bound on the aspects that hold a cell proven inside. Every aspect does when no
  undecided cell is left unattached (``resolved``); otherwise an aspect thinner than the finest
  cell everywhere could hide in the ``unresolved`` cells, which the JSON lists;
- a chart's count is *exact* when both ends agree, and the map is ``certified`` when every
  chart's (free and plain) count is exact.

Joint-space (Q) trees are corner-sampled: their measures are estimates, marked unproven.
"""

from __future__ import annotations

import json
import math
import os
import pickle
import struct
import tokenize
import zipfile
import zlib
from dataclasses import dataclass, field

import numpy as np

from moveplan.aspects.channels import ChannelLayout, Chart
from moveplan.aspects.data import MapData
from moveplan.core.checks import check_flag, check_whole, is_whole
from moveplan.core.fmt import count_of, interval, number, percent
from moveplan.errors import FileFormatError, InputError, MoveplanError
from moveplan.regions import RegionTree
from moveplan.robots.base import ParallelManipulator, chart_label

__all__ = ["Aspect", "AspectMap", "COUNT_ASSUMPTION", "ChartCount", "FORMAT_VERSION", "MIN_CELLS",
           "TotalCount", "robot_digest"]

FORMAT_VERSION = 2

#: corner-sampled maps: components of fewer finest cells are below resolution (and the
#: estimate of a certified map's count drops groups of fewer proven-inside cells)
MIN_CELLS = 16


# What a damaged or foreign file can raise while it is parsed. MemoryError is not among them:
# _read_arrays refuses an array larger than its file can hold before numpy allocates it.
_DAMAGE = (OSError, EOFError, ValueError, KeyError, TypeError, IndexError, AttributeError,
           OverflowError, RuntimeError, SyntaxError, struct.error, zlib.error,
           zipfile.BadZipFile, pickle.UnpicklingError, tokenize.TokenError)
_MAX_DEFLATE_RATIO = 1032  # deflate cannot expand its input more than about 1032-fold


def _one_line(error) -> str:
    """An exception's text on one line, shortened (it lands in a one-line CLI message)."""
    text = " ".join(str(error).split()) or type(error).__name__
    if isinstance(error, BaseException) and not isinstance(error, MoveplanError):
        text = f"{type(error).__name__}: {text}"
    return text if len(text) <= 160 else text[:157] + "..."


def _index(value) -> int:
    """A non-negative integer from JSON (an int, or the text of one as in a JSON key)."""
    if isinstance(value, bool) or not isinstance(value, (int, str)):
        raise TypeError(f"{value!r} is not an index")
    number = int(value)
    if number < 0:
        raise ValueError(f"{value!r} is not an index")
    return number


def _sign(value) -> int:
    if isinstance(value, bool) or value not in (1, -1):
        raise ValueError(f"{value!r} is not a sign (1 or -1)")
    return int(value)


def _read_arrays(path, where: str) -> dict[str, np.ndarray]:
    """The arrays of an ``.npz`` file; FileFormatError when it is not one, or is damaged.

    The file is closed on every outcome (numpy's own loader leaks it when the zip directory is
    broken), and no array is allocated larger than the file can hold (a damaged header could
    otherwise ask for terabytes)."""
    try:
        handle = open(path, "rb")  # closed by the with block below
    except OSError as error:
        raise FileFormatError(f"cannot read aspect map {where}: "
                              f"{error.strerror or _one_line(error)}") from None
    with handle:
        try:
            size = os.fstat(handle.fileno()).st_size
            arrays: dict[str, np.ndarray] = {}
            with zipfile.ZipFile(handle) as archive:
                for info in archive.infolist():
                    name = info.filename
                    if not name.endswith(".npy") or name[:-4] in arrays:
                        raise FileFormatError(f"aspect map {where} holds an unexpected "
                                              f"member {_one_line(repr(name))[:60]}")
                    with archive.open(info) as member:
                        arrays[name[:-4]] = _read_member(member, info, size, where)
            return arrays
        except FileFormatError:
            raise
        except _DAMAGE as error:
            raise FileFormatError(f"aspect map {where} is damaged or not an aspect map "
                                  f"({_one_line(error)})") from None


def _read_member(member, info: zipfile.ZipInfo, size: int, where: str) -> np.ndarray:
    """One ``.npy`` member, after checking that its header asks for no more bytes than the
    member (and the file) can hold."""
    from numpy.lib import format as npy

    version = npy.read_magic(member)
    read_header = {(1, 0): npy.read_array_header_1_0,
                   (2, 0): npy.read_array_header_2_0}.get(version)
    if read_header is None:
        raise FileFormatError(f"aspect map {where}: {info.filename} is in .npy format "
                              f"{version}, not 1.0 or 2.0")
    shape, _, dtype = read_header(member)
    needed = member.tell() + math.prod(shape) * dtype.itemsize
    room = min(info.file_size, _MAX_DEFLATE_RATIO * max(size, 1))
    if dtype.hasobject or needed > room:
        raise FileFormatError(f"aspect map {where} is damaged: {info.filename} claims a "
                              f"{dtype} array of shape {shape} ({needed} bytes) in "
                              f"{info.file_size} bytes")
    member.seek(0)
    array = npy.read_array(member, allow_pickle=False)
    if member.read(1):  # (reading to the end also checks the member's CRC)
        raise FileFormatError(f"aspect map {where} is damaged: {info.filename} holds bytes "
                              "after its array")
    return array


def robot_digest(robot: ParallelManipulator) -> str:
    """SHA-256 of the robot's canonical description: :func:`moveplan.robots.fingerprint`."""
    from moveplan.robots import fingerprint

    return fingerprint(robot)


def robot_differences(theirs: ParallelManipulator, mine: ParallelManipulator) -> str:
    """The top-level robot-file keys on which two robots differ, as ``key: theirs vs mine``
    (at most three)."""
    a, b = theirs.to_json(), mine.to_json()
    keys = sorted(set(a) | set(b), key=lambda k: (k != "type", k))
    parts = [f"{k}: {json.dumps(a.get(k))} vs {json.dumps(b.get(k))}"
             for k in keys if a.get(k) != b.get(k)]
    return "; ".join(parts[:3]) + ("; ..." if len(parts) > 3 else "")


@dataclass(frozen=True)
class Aspect:
    """A (free or plain) aspect: one connected component of one chart.

    Measures are areas for 2-DOF robots, volumes for 3-DOF ones; bounds are [inner, outer].
    ``component`` is its label among the chart channel's components.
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
        """The aspect as JSON (the record saved in map files, too)."""
        return {"id": self.id, "chart": self.chart, "component": self.component,
                "working_mode": list(self.working_mode), "det_sign": self.det_sign,
                "free": self.free, "w_measure": self.w_measure,
                "w_measure_bounds": list(self.w_measure_bounds), "q_measure": self.q_measure,
                "q_measure_bounds": list(self.q_measure_bounds)}

    @classmethod
    def from_json(cls, record: dict) -> Aspect:
        return cls(id=int(record["id"]), chart=int(record["chart"]),
                   component=int(record["component"]),
                   working_mode=tuple(int(m) for m in record["working_mode"]),
                   det_sign=int(record["det_sign"]), free=bool(record["free"]),
                   w_measure=float(record["w_measure"]),
                   w_measure_bounds=tuple(float(v) for v in record["w_measure_bounds"]),
                   q_measure=_nan(record["q_measure"]),
                   q_measure_bounds=tuple(_nan(v) for v in record["q_measure_bounds"]))


def _nan(value) -> float:
    return float("nan") if value is None else float(value)


@dataclass(frozen=True)
class ChartCount:
    """How many aspects one chart has, and how well that is known.

    ``count`` is the number of aspects the map lists (the top of ``count_range`` for a
    certified map), ``count_range`` the proven [lo, hi], ``estimate`` a best guess inside it
    (the groups whose proven-inside part holds at least ``MIN_CELLS`` finest cells: slivers
    of a cell or two are usually the edge of a larger aspect, as the corner-sampled mode
    assumes); not a proof."""

    count: int
    count_range: tuple[int, int]
    resolved: bool
    unresolved: np.ndarray  # (k, n) centres of the unattached undecided cells
    estimate: int = -1  # -1: not given (then the count)

    @property
    def exact(self) -> bool:
        return self.count_range[0] == self.count_range[1]

    @property
    def best(self) -> int:
        """The estimate (the count itself when the range is exact)."""
        return self.count if self.estimate < 0 else self.estimate

    def to_json(self, limit: int = 8) -> dict:
        return {"count": self.count, "count_range": list(self.count_range), "exact": self.exact,
                "estimate": self.best,
                "resolved": self.resolved, "unresolved_cells": len(self.unresolved),
                "unresolved_at": self.unresolved[:limit].tolist()}


@dataclass(frozen=True)
class TotalCount:
    """The free (or plain) aspects of a whole map: the proven range summed over the charts,
    the estimate, and whether the range is exact and rests on no assumption (``resolved``:
    every undecided cell of every chart is proven attached to an INSIDE cell)."""

    count_range: tuple[int, int]
    estimate: int
    proven: bool  # a certified map: the range is proven
    resolved: bool

    @property
    def exact(self) -> bool:
        return self.count_range[0] == self.count_range[1]

    def to_json(self) -> dict:
        return {"count_range": list(self.count_range), "estimate": self.estimate,
                "exact": self.exact, "proven": self.proven, "resolved": self.resolved}

    def text(self, noun: str, qualifier: str = "") -> str:
        """``10 free aspects``, ``4 to 19 free aspects: not certified, estimate 13`` (for a
        certified map), ``10 free aspects (estimated)`` (a corner-sampled one); the
        ``qualifier`` follows the noun in parentheses."""
        lo, hi = self.count_range
        if not self.proven:
            return f"{count_of(lo, noun)} ({qualifier + ', ' if qualifier else ''}estimated)"
        after = f" ({qualifier})" if qualifier else ""
        if self.exact:
            return count_of(lo, noun) + after
        return f"{lo} to {count_of(hi, noun)}{after}: not certified, estimate {self.estimate}"


#: what a certified map's counts assume unless every undecided cell is proven attached
COUNT_ASSUMPTION = ("assuming that every aspect holds a cell proven inside (an aspect thinner "
                    "than a finest cell everywhere is not sought)")


@dataclass(frozen=True, eq=False)
class AspectMap:
    """The free aspects of a robot, with the trees that represent them.

    A map is built whole from its parts (:func:`~moveplan.aspects.free_aspects` computes them
    first, :meth:`load` reads them) and does not change; what answering questions about it
    derives (chart functions, components with the links, planning's lookups) is kept in
    ``data``, a :class:`~moveplan.aspects.data.MapData` created empty with the map.

    Attributes
    ----------
    robot:
        The manipulator.
    layout:
        The channel layout of the workspace tree
        (:class:`~moveplan.aspects.channels.ChannelLayout`): which chart each channel is, and where
        W and W_F are.
    aspects, plain_aspects:
        The free aspects, and the aspects with collisions ignored.
    w_tree:
        The workspace tree (certified, or corner-sampled with ``method="sampled"``).
    q_trees, q_channels:
        Corner-sampled trees over the joint box, each covering a slice of the aspects (free
        first, then plain); the first also carries Q and Q_F as its last two channels.
    links:
        Per channel, pairs of INSIDE leaves proven to lie in one aspect by a certified path
        (they merge inner components that the tree alone does not connect).
    settings:
        How the map was computed (depths, method).
    data:
        The scratch data derived from the map, filled on first use (not a part of the map:
        not saved, not compared, not passed to the constructor).
    """

    robot: ParallelManipulator
    layout: ChannelLayout
    aspects: list[Aspect]
    plain_aspects: list[Aspect]
    w_tree: RegionTree
    q_trees: list[RegionTree] = field(default_factory=list)
    q_channels: list[list[int]] = field(default_factory=list)
    links: dict[int, list[tuple[int, int]]] = field(default_factory=dict)
    settings: dict = field(default_factory=dict)
    data: MapData = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        # (frozen: the one attribute set after the parts, derived from them)
        object.__setattr__(self, "data", MapData(self.robot, self.w_tree, self.links,
                                                 self.settings.get("min_cells", 0)))

    # ------------------------------------------------------------------------------ structure
    def check_robot(self, robot: ParallelManipulator, what: str = "aspect_map") -> None:
        """Raise InputError unless the map was computed for ``robot`` (same type and every
        parameter alike: :func:`moveplan.robots.fingerprint`): a map of another robot would
        give answers, and proofs, about that robot.

        >>> from moveplan.aspects import free_aspects
        >>> from moveplan.robots import FiveBar, load_robot
        >>> amap = free_aspects(load_robot("fivebar"), depth=5, joint_space=False)
        >>> try:
        ...     amap.check_robot(FiveBar(L0=7.0))
        ... except ValueError as error:
        ...     print(str(error).split("(")[1])
        map vs given: L0: 8.0 vs 7.0)
        """
        if robot is not self.robot and robot_digest(self.robot) != robot_digest(robot):
            raise InputError(f"{what} was computed for another robot than the one given (map "
                             f"vs given: {robot_differences(self.robot, robot)})")

    @property
    def charts(self) -> list[Chart]:
        """Every chart (working mode, det sign), in channel order."""
        return list(self.layout.charts)

    @property
    def method(self) -> str:
        """``"certified"`` (proven labels) or ``"sampled"`` (corner samples, fast mode)."""
        return "certified" if self.w_tree.certified else "sampled"

    def components(self, channel: int):
        """Components of one workspace-tree channel, with the map's proven links."""
        return self.data.components(channel)

    def chart_channel(self, aspect: Aspect) -> int:
        """The workspace-tree channel of an aspect's chart (free or plain)."""
        return self.layout.chart_channel(aspect.chart, aspect.free)

    # ------------------------------------------------------------------------------ measures
    @property
    def workspace_measure(self) -> tuple[float, float, float]:
        """(estimate, inner, outer) measure of W."""
        return self.w_tree.measure(self.layout.workspace)

    @property
    def free_workspace_measure(self) -> tuple[float, float, float]:
        """(estimate, inner, outer) measure of W_F."""
        return self.w_tree.measure(self.layout.free_workspace)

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

    # -------------------------------------------------------------------------------- counts
    def counts(self, collisions: bool = True) -> dict[tuple[tuple[int, ...], int], int]:
        """Number of free aspects (or, with ``collisions=False``, plain ones) per (working
        mode, det sign)."""
        aspects = self._aspects(collisions)
        return {(c.working_mode, c.det_sign): sum(1 for a in aspects if a.chart == i)
                for i, c in enumerate(self.charts)}

    def _aspects(self, collisions) -> list[Aspect]:
        """The free aspects (collisions counted) or the plain ones (``collisions`` False)."""
        return self.aspects if check_flag(collisions, "collisions") else self.plain_aspects

    def _chart_index(self, chart) -> int:
        """``chart`` checked: a whole number in [0, number of charts)."""
        n = self.layout.n_charts
        return check_whole(chart, "chart", 0, n - 1, f"in [0, {n})")

    def chart_count(self, chart: int, collisions: bool = True) -> ChartCount:
        """The aspect count of one chart with its proven range: of its free aspects, or with
        ``collisions=False`` of its plain ones."""
        channel = self.layout.chart_channel(self._chart_index(chart),
                                            check_flag(collisions, "collisions"))
        comps = self.components(channel)
        lo, hi = comps.count_range()
        unattached = comps.unattached() if self.w_tree.certified else np.zeros(0, dtype=int)
        centers = self.w_tree.leaf_boxes()[unattached].mean(axis=2) if unattached.size else \
            np.zeros((0, self.robot.dof))
        if not self.w_tree.certified:  # nothing is proven: the range is the count itself
            lo = hi = comps.count
        return ChartCount(count=comps.count, count_range=(lo, hi),
                          resolved=self.w_tree.certified and not unattached.size,
                          unresolved=centers, estimate=self._count_estimate(comps, lo, hi))

    def _count_estimate(self, comps, lo: int, hi: int) -> int:
        """The groups whose proven-inside part holds ``MIN_CELLS`` finest cells or more, kept
        in the proven range [lo, hi]."""
        tree = self.w_tree
        cell = float(np.prod(tree.box[:, 1] - tree.box[:, 0])) / 2.0 ** (tree.n * tree.max_depth)
        large = int(np.count_nonzero(np.asarray(comps.inner) >= MIN_CELLS * cell * (1 - 1e-9)))
        return min(max(large, lo), hi)

    def total_count(self, collisions: bool = True) -> TotalCount:
        """The free aspects (or, with ``collisions=False``, the plain ones) of every chart
        together: proven range, estimate."""
        counts = [self.chart_count(c, collisions) for c in range(len(self.charts))]
        return TotalCount(count_range=(sum(c.count_range[0] for c in counts),
                                       sum(c.count_range[1] for c in counts)),
                          estimate=sum(c.best for c in counts), proven=self.w_tree.certified,
                          resolved=all(c.resolved for c in counts))

    @property
    def certified(self) -> bool:
        """Whether every chart's count (free and plain) is proven exact."""
        if not self.w_tree.certified:
            return False
        return all(self.chart_count(c, collisions).exact
                   for c in range(len(self.charts)) for collisions in (True, False))

    # ------------------------------------------------------------------------------ location
    def chart_status(self, X, collisions: bool = True) -> np.ndarray:
        """(N, C) int8: per chart (free, or plain with ``collisions=False``), POSITIVE when the
        pose is proven in it, NEGATIVE when proven out, UNKNOWN when its enclosure cannot tell
        (the pose is within rounding of the chart's boundary). A pose in a cell proven inside
        or outside is decided by the cell (a pose on a face by any cell that holds it; one
        whose periodic coordinate was wrapped with rounding only when every cell it may lie in
        agrees: see :mod:`moveplan.aspects.location`); any other pose is evaluated itself, as
        given, as a zero-width box."""
        from moveplan.aspects.location import chart_status

        return chart_status(self, X, check_flag(collisions, "collisions"))

    def _point_status(self, poses: np.ndarray, collisions: bool) -> np.ndarray:
        """(N, C) proven chart statuses of poses as zero-width boxes."""
        functions = self._chart_functions()
        modes = functions.modes
        N = len(poses)
        out = np.zeros((N, len(self.charts)), dtype=np.int8)
        rows = np.repeat(np.arange(N), len(modes))
        mode_rows = np.tile(np.arange(len(modes)), N)
        status, _ = functions.box_statuses(poses[rows], poses[rows], mode_rows)
        status = status.reshape(N, len(modes), -1)
        for c, chart in enumerate(self.charts):
            m = modes.index(tuple(chart.working_mode))
            idx = functions.chart_functions(chart.det_sign, collisions)
            out[:, c] = status[:, m, idx].min(axis=1)
        return out

    def _chart_functions(self):
        return self.data.chart_functions()

    def locate(self, X, collisions: bool = True, proven: bool = False):
        """Which aspects hold each pose: (N, K) bool, column k for ``aspects[k]`` (or, with
        ``collisions=False``, ``plain_aspects[k]``). With ``proven=True`` also returns an (N, K)
        bool that says where the answer is proven (membership and non-membership alike).

        A pose in a cell proven inside belongs to that cell's aspect. Any other pose is
        evaluated itself: proven out of a chart, it is in none of its aspects; in the chart, it
        is in the aspect its undecided cell is proven to connect to, or, when no such proof
        exists, in the aspect nearest through the map (unproven), so that a pose inside a
        chart is never reported in no aspect of it. It is proven out of an aspect whose outer
        component is not that of its cells. A pose on a face belongs to every cell that holds
        it (:mod:`moveplan.aspects.location`). Corner-sampled maps prove only what the pose's
        own evaluation proves (out of a chart).
        """
        from moveplan.aspects.location import locate

        hits, sure = locate(self, X, check_flag(collisions, "collisions"))
        return (hits, sure) if check_flag(proven, "proven") else hits

    def _mode_index(self, chart: int) -> int:
        return self._chart_functions().modes.index(tuple(self.charts[chart].working_mode))

    def aspect_ids(self, X) -> list[list[int]]:
        """For each pose, the ids of the free aspects that contain it."""
        hits = self.locate(X)
        return [[self.aspects[k].id for k in np.flatnonzero(row)] for row in hits]

    def outer_component(self, X, chart: int, collisions: bool = True) -> np.ndarray:
        """(N,) the outer component (of the chart's channel: free, or plain with
        ``collisions=False``) that holds each pose if the chart
        holds it: -1 when the pose is proven not in the chart (outside the box, every cell
        that may hold it proven outside, or the cells that hold it in different outer
        components), -2 when a pose whose periodic coordinate was wrapped with rounding may
        lie in cells of different outer components. Two poses of one aspect never get two
        different labels >= 0, nor -1 (on a certified map)."""
        from moveplan.aspects.location import outer_component

        return outer_component(self, X, chart, check_flag(collisions, "collisions"))

    # ------------------------------------------------------------------------------ output
    def to_json(self) -> dict:
        """The map as a JSON document (see docs/design.md, the aspects contract)."""
        proven = self.w_tree.certified

        def triple(value, is_proven):
            return {"estimate": value[0], "bounds": [value[1], value[2]], "proven": is_proven}

        counts = []
        for c, chart in enumerate(self.charts):
            free, plain = self.chart_count(c), self.chart_count(c, collisions=False)
            counts.append({"working_mode": list(chart.working_mode),
                           "det_sign": chart.det_sign, "free_aspects": free.count,
                           "count_range": list(free.count_range), "exact": free.exact,
                           "resolved": free.resolved,
                           "unresolved_cells": len(free.unresolved),
                           "unresolved_at": free.unresolved[:8].tolist(),
                           "plain_aspects": plain.count,
                           "plain_count_range": list(plain.count_range),
                           "plain_exact": plain.exact,
                           "count_estimate": free.best, "plain_count_estimate": plain.best})
        return {
            "format_version": FORMAT_VERSION,
            "robot": self.robot.to_json(),
            "method": self.method,
            "certified": self.certified,
            "workspace_measure": self.workspace_measure[0],
            "free_workspace_measure": self.free_workspace_measure[0],
            "joint_space_measure": self.joint_space_measure[0] if self.q_trees else None,
            "free_joint_space_measure": (self.free_joint_space_measure[0]
                                         if self.q_trees else None),
            "joint_box_measure": self.joint_box_measure,
            "measure_bounds": {
                "workspace": triple(self.workspace_measure, proven),
                "free_workspace": triple(self.free_workspace_measure, proven),
                **({"joint_space": triple(self.joint_space_measure, False),
                    "free_joint_space": triple(self.free_joint_space_measure, False)}
                   if self.q_trees else {}),
            },
            "working_modes": [[int(s) for s in m] for m in self.robot.working_modes()],
            "free_aspect_count": self.total_count().to_json(),
            "plain_aspect_count": self.total_count(collisions=False).to_json(),
            "aspect_counts": counts,
            "aspects": [a.to_json() for a in self.aspects],
            "plain_aspects": [a.to_json() for a in self.plain_aspects],
            "tree": {"w_leaves": self.w_tree.n_leaves, "w_evaluations": self.w_tree.evaluations,
                     "q_leaves": sum(t.n_leaves for t in self.q_trees),
                     "q_evaluations": sum(t.evaluations for t in self.q_trees),
                     **self.settings},
        }

    def save(self, path) -> None:
        """Save to one ``.npz`` file: tree arrays and JSON metadata (format version, the robot
        and its digest)."""
        from moveplan.core.files import atomic_write

        arrays = {f"w_{k}": v for k, v in self.w_tree.to_arrays().items()}
        for i, tree in enumerate(self.q_trees):
            arrays.update({f"q{i}_{k}": v for k, v in tree.to_arrays().items()})
        meta = {"format_version": FORMAT_VERSION, "robot": self.robot.to_json(),
                "robot_sha256": robot_digest(self.robot),
                "charts": [[list(c.working_mode), c.det_sign] for c in self.charts],
                "aspects": [a.to_json() for a in self.aspects],
                "plain_aspects": [a.to_json() for a in self.plain_aspects],
                "q_channels": self.q_channels, "settings": self.settings,
                "links": {str(k): [list(map(int, p)) for p in v] for k, v in self.links.items()}}
        arrays["metadata"] = np.array(json.dumps(meta))
        with atomic_write(path, "wb") as out:
            np.savez_compressed(out, **arrays)

    @classmethod
    def load(cls, path) -> AspectMap:
        """Load a file written by :meth:`save`; refuses files of another format version and
        files that are not whole (FileFormatError naming the file and what was wrong). The file
        is closed on every outcome."""
        from moveplan.robots import robot_from_dict

        where = repr(str(path))
        arrays = _read_arrays(path, where)
        text = arrays.pop("metadata", None)
        if text is None:
            raise FileFormatError(f"{where} is not a moveplan aspect map (no metadata)")
        if text.dtype.kind != "U" or text.ndim != 0:
            raise FileFormatError(f"aspect map {where} has malformed metadata (a {text.dtype} "
                                  f"array of shape {text.shape}, not a JSON text)")
        try:
            meta = json.loads(str(text))
        except (json.JSONDecodeError, UnicodeDecodeError, RecursionError) as error:
            raise FileFormatError(f"aspect map {where} has unreadable metadata: "
                                  f"{_one_line(error)}") from None
        if not isinstance(meta, dict):
            raise FileFormatError(f"aspect map {where} has malformed metadata (not a JSON object)")
        version = meta.get("format_version")
        if version != FORMAT_VERSION:
            raise FileFormatError(
                f"aspect map {where} has format version {_one_line(repr(version))[:40]}; this "
                f"moveplan reads version {FORMAT_VERSION} only: recompute it with "
                "'moveplan aspects'")
        try:
            robot = robot_from_dict(meta["robot"])
        except _DAMAGE as error:
            raise FileFormatError(f"aspect map {where} holds no valid robot: "
                                  f"{_one_line(error)}") from None
        digest = meta.get("robot_sha256")
        if digest is not None and digest != robot_digest(robot):
            raise FileFormatError(f"aspect map {where} was edited: its robot does not match the "
                                  "digest stored with it")
        try:
            amap = cls._from_metadata(robot, meta, arrays)
            problem = amap._inconsistency()
        except _DAMAGE as error:
            raise FileFormatError(f"aspect map {where} is malformed: {_one_line(error)}") from None
        if problem:
            raise FileFormatError(f"aspect map {where} is inconsistent: {_one_line(problem)}")
        return amap

    @classmethod
    def _from_metadata(cls, robot, meta: dict, arrays: dict) -> AspectMap:
        """The map of checked metadata and tree arrays (TypeError, KeyError, ... when a part
        has the wrong type or is missing)."""
        for key, kind in (("charts", list), ("aspects", list), ("plain_aspects", list),
                          ("q_channels", list), ("settings", dict), ("links", dict)):
            if not isinstance(meta.get(key, {} if key == "links" else None), kind):
                raise TypeError(f"metadata {key!r} is not a JSON {kind.__name__}")
        q_channels = [[_index(k) for k in chunk] for chunk in meta["q_channels"]]
        prefixes = {f"q{i}_" for i in range(len(q_channels))} | {"w_"}
        stray = sorted(k for k in arrays if not any(k.startswith(p) for p in prefixes))
        if stray:
            raise KeyError(f"unexpected arrays {stray}")
        w_tree = RegionTree.from_arrays({k[2:]: v for k, v in arrays.items()
                                         if k.startswith("w_")})
        q_trees = [RegionTree.from_arrays({k[len(f"q{i}_"):]: v for k, v in arrays.items()
                                           if k.startswith(f"q{i}_")})
                   for i in range(len(q_channels))]
        layout = ChannelLayout(tuple(Chart(tuple(_sign(s) for s in m), _sign(sign))
                                     for m, sign in meta["charts"]))
        links = {_index(k): [(_index(a), _index(b)) for a, b in v]
                 for k, v in meta.get("links", {}).items()}
        return cls(robot=robot, layout=layout,
                   aspects=[Aspect.from_json(r) for r in meta["aspects"]],
                   plain_aspects=[Aspect.from_json(r) for r in meta["plain_aspects"]],
                   w_tree=w_tree, q_trees=q_trees, q_channels=q_channels, links=links,
                   settings=meta["settings"])

    def _inconsistency(self) -> str:
        """What makes a loaded map's parts disagree (empty when they agree): trees of the
        robot's dimensions with the channels the layout needs, the robot's charts, aspects
        that name an existing chart and component, links between existing leaves."""
        robot, tree = self.robot, self.w_tree
        if tree.box.shape[0] != robot.dof:
            return f"its workspace tree is {tree.box.shape[0]}-D, the robot has {robot.dof} DOF"
        if self.layout != ChannelLayout.of(robot):
            return "its charts are not the robot's (working modes x det signs)"
        if tree.channels < self.layout.channels:
            return f"its workspace tree has {tree.channels} channels, its charts need " \
                   f"{self.layout.channels}"
        joints = robot.joint_bounds.shape[0]
        everything = len(self.aspects) + len(self.plain_aspects)
        for i, (q_tree, chunk) in enumerate(zip(self.q_trees, self.q_channels)):
            need = len(chunk) + (2 if i == 0 else 0)
            if q_tree.box.shape[0] != joints or q_tree.channels < need:
                return f"joint-space tree {i} does not fit the robot or its aspects"
            if any(k >= everything for k in chunk):
                return f"joint-space tree {i} covers aspects the map does not hold"
        min_cells = self.settings.get("min_cells", 0)
        if not (is_whole(min_cells) and 0 <= min_cells <= 2**62):
            return f"setting min_cells = {str(min_cells)[:30]!r} is not a count"
        for channel, pairs in self.links.items():
            if channel >= tree.channels or any(max(p) >= tree.n_leaves for p in pairs):
                return f"its links of channel {channel} name leaves or channels it lacks"
        for free, aspects in ((True, self.aspects), (False, self.plain_aspects)):
            for a in aspects:
                if a.free != free or not 0 <= a.chart < self.layout.n_charts:
                    return f"aspect A{a.id} names no chart of the map"
                chart = self.charts[a.chart]
                if (a.working_mode, a.det_sign) != (chart.working_mode, chart.det_sign):
                    return f"aspect A{a.id} disagrees with its chart {chart.label()}"
                if not 0 <= a.component < self.components(self.chart_channel(a)).count:
                    return f"aspect A{a.id} names component {a.component} its chart lacks"
        return ""

    # ------------------------------------------------------------------------------ summary
    def summary(self) -> str:
        """The map in words: W, W_F, Q, Q_F measures; the free aspects (collisions counted)
        and the plain ones (collisions ignored), a count that is a range printed as the range
        with its estimate, and what the counts assume; then the free and plain aspects of
        every chart with their W and Q measures and, for certified maps, the proven count
        range."""
        unit = "area" if self.robot.dof == 2 else "volume"
        w, wf = self.workspace_measure, self.free_workspace_measure
        lines = [f"{self.robot.describe()}",
                 f"W   {unit} {number(w[0]):>10}  {interval(w[1], w[2])}",
                 f"W_F {unit} {number(wf[0]):>10}  {interval(wf[1], wf[2])}  "
                 f"{_share(wf[0], w[0], 'W')}"]
        if self.q_trees:
            q, qf = self.joint_space_measure, self.free_joint_space_measure
            box = _share(q[0], self.joint_box_measure, "the joint box")
            lines.append(f"Q   {unit} {number(q[0]):>10}  {interval(q[1], q[2])}  "
                         f"{box[:-1]}; sampled)")
            lines.append(f"Q_F {unit} {number(qf[0]):>10}  {interval(qf[1], qf[2])}  "
                         f"{_share(qf[0], q[0], 'Q')}")
        lines += self.headline().splitlines()
        q_head = f"Q {unit}" if self.q_trees else "(Q not computed)"
        lines.append(f"  {'chart':<16}{'free':>7}{'plain':>7}   free aspects: id  W {unit} "
                     f"[bounds]  {q_head}")
        for index, chart in enumerate(self.charts):
            free = [a for a in self.aspects if a.chart == index]
            count, plain = self.chart_count(index), self.chart_count(index, collisions=False)
            head = (f"  {chart_label(chart.working_mode, chart.det_sign):<16}"
                    f"{_range_text(count):>7}{_range_text(plain):>7}   ")
            if not free:
                lines.append(head + "-")
            for a in free:
                q_text = number(a.q_measure) if math.isfinite(a.q_measure) else "-"
                lines.append(f"{head}A{a.id:<3} {number(a.w_measure):>9} "
                             f"{interval(*a.w_measure_bounds):<20} {q_text:>9}")
                head = " " * 33
        return "\n".join(lines)

    def headline(self) -> str:
        """The counts in two lines (the headline of :meth:`summary`): the working modes, the
        free aspects (collisions counted) and the plain ones (collisions ignored), a range
        printed as the range with its estimate; then what the counts are (certified,
        ranges, or corner-sampled estimates) and what they assume."""
        free, plain = self.total_count(), self.total_count(collisions=False)
        modes = count_of(len(self.robot.working_modes()), "working mode")
        counts = (f"{modes}; {free.text('free aspect', 'collisions counted')}; "
                  f"{plain.text('plain aspect', 'collisions ignored')}")
        if not self.w_tree.certified:
            return (f"{counts}\ncorner-sampled (fast mode): nothing proven, every count and "
                    "measure is an estimate")
        basis = COUNT_ASSUMPTION
        if free.resolved and plain.resolved:
            basis = ("with no assumption (every undecided cell is proven attached to a cell "
                     "proven inside)")
        hidden = self._charts_without_aspects_but_undecided()
        caution = "" if not hidden else (
            f"\n{hidden} of {len(self.charts)} charts show no aspect, yet hold cells not proven "
            "outside: a region thinner than the finest cell, or enclosures too loose at this "
            "depth (a finer --depth may find aspects there)")
        if self.certified:
            return f"{counts}\ncertified: every count proven exact, {basis}{caution}"
        return (f"{counts}\nnot certified: each count is a proven range, its upper end "
                f"{basis}; the estimate counts the aspects with {MIN_CELLS} or more finest "
                f"cells proven inside{caution}")

    def _charts_without_aspects_but_undecided(self) -> int:
        """How many charts count no aspect (collisions ignored: no plain aspect, so no free
        one) while some of their cells are undecided: the count 0 rests on the assumption that
        an aspect holds a cell proven inside."""
        if not self.w_tree.certified:
            return 0
        hidden = 0
        for i, _ in enumerate(self.charts):
            channel = self.layout.chart_channel(i, False)  # (the plain chart)
            _, inner, outer = self.w_tree.measure(channel)
            hidden += inner == 0 and outer > 0
        return hidden

    def __str__(self) -> str:
        return self.summary()


def _share(part: float, whole: float, of: str) -> str:
    """``(12.5 % of W)``, or what stands instead when ``whole`` has no (finite) measure."""
    if not math.isfinite(whole) or whole <= 0:
        return f"({of} has no measure)" if whole == 0 else f"({of}: measure {whole})"
    return f"({percent(part, whole)} of {of})"


def _range_text(count: ChartCount) -> str:
    lo, hi = count.count_range
    return str(lo) if lo == hi else f"{lo}-{hi}"
