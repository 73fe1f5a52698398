"""Prove that every pose of a box lies in one chart, or refute it; the largest proven box
around a pose.

A box of poses B is *verified* in a chart R_{s,sigma} (working mode s, sign sigma of det A) when
every pose of B lies in it: every leg reaches the pose in its working mode within its limits
(strokes, joint cones), no B_jj vanishes, det A has the sign sigma and never vanishes, and no
checked pair of bodies meets. :func:`verify` proves it on a bisection of B (every sub-box
proven inside the chart by outward-rounded enclosures of the chart's watched functions; det A's
sign by the platform's regularity test of the interval matrix A over the sub-box), or refutes it
with a counterexample proven at a pose (a function proven <= 0 there, as a zero-width box), or
says which part of the box is left undecided when its budget of boxes runs out.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from moveplan.core.arith import NEGATIVE, POSITIVE
from moveplan.core.checks import check_flag, check_whole, shown
from moveplan.core.fmt import number, percent, vector
from moveplan.errors import InputError
from moveplan.geometry.charts import ChartFunctions
from moveplan.robots.base import ParallelManipulator, chart_label
from moveplan.robots.designs import describe_ranges
from moveplan.verification.search import ChartSearch, Counterexample, describe_function

__all__ = ["STATUSES", "ChartCheck", "Counterexample", "Verification", "check_box", "largest_box",
           "verify"]

STATUSES = ("proven", "violated", "undecided")
#: box enclosures per chart by default
DEFAULT_MAX_BOXES = 100_000


@dataclass(frozen=True)
class ChartCheck:
    """One chart's verdict on the box: ``proven`` (it holds every pose), ``violated`` (with a
    counterexample) or ``undecided``; the fractions of the box's volume proven inside it and
    left undecided, and the boxes enclosed."""

    working_mode: tuple[int, ...]
    det_sign: int
    status: str
    counterexample: Counterexample | None
    proven_fraction: float
    undecided_fraction: float
    boxes: int

    @property
    def label(self) -> str:
        return chart_label(self.working_mode, self.det_sign)

    def to_json(self) -> dict:
        return {"working_mode": list(self.working_mode), "det_sign": self.det_sign,
                "status": self.status,
                "counterexample": (None if self.counterexample is None
                                   else self.counterexample.to_json()),
                "proven_fraction": self.proven_fraction,
                "undecided_fraction": self.undecided_fraction, "boxes": self.boxes}


@dataclass
class Verification:
    """The answer of :func:`verify` (and of :func:`largest_box`).

    ``status``: ``proven`` (one chart, :attr:`chart`, holds every pose of :attr:`box`),
    ``violated`` (:attr:`counterexample`: a pose proven outside the chart that holds the box's
    centre, or two poses with det A of opposite signs; or the centre proven outside every
    chart) or ``undecided`` (:attr:`undecided_fraction` of the box's volume neither proven in
    the best chart nor refuted). ``candidates``: one check per chart that holds the centre.
    ``around``: for :func:`largest_box`, how the box was grown.
    """

    status: str
    box: np.ndarray
    names: tuple[str, ...]
    chart: tuple[tuple[int, ...], int] | None
    counterexample: Counterexample | None
    undecided_fraction: float
    proven_fraction: float
    boxes: int
    time_s: float
    collisions: bool
    candidates: list[ChartCheck] = field(default_factory=list)
    around: dict | None = None

    @property
    def proven(self) -> bool:
        return self.status == "proven"

    def to_json(self) -> dict:
        chart = None if self.chart is None else {"working_mode": list(self.chart[0]),
                                                 "det_sign": self.chart[1]}
        out = {"status": self.status, "box": {n: list(map(float, b))
                                               for n, b in zip(self.names, self.box)},
               "chart": chart,
               "counterexample": (None if self.counterexample is None
                                  else self.counterexample.to_json()),
               "undecided_fraction": self.undecided_fraction,
               "proven_fraction": self.proven_fraction, "boxes": self.boxes,
               "time_s": self.time_s, "collisions": self.collisions,
               "candidates": [c.to_json() for c in self.candidates],
               "proof": self.status != "undecided"}
        if self.around is not None:
            out["around"] = self.around
        return out

    def headline(self) -> str:
        if self.status == "proven":
            every = " FOR EVERY DESIGN" if (self.around or {}).get("designs") else ""
            return (f"PROVEN{every}: every pose of the box lies in chart "
                    f"{chart_label(*self.chart)}")
        if self.status == "violated":
            c = self.counterexample
            where = (f"X={vector(c.X)} and X2={vector(c.X2)}" if c.X2 is not None
                     else f"X={vector(c.X)}")
            chart = "" if self.chart is None else f" in chart {chart_label(*self.chart)}"
            return f"VIOLATED{chart}: {c.reason.replace('_', ' ')} at {where} ({c.detail}; proven)"
        best = "" if self.chart is None else f" in chart {chart_label(*self.chart)}"
        return (f"UNDECIDED{best}: {percent(self.undecided_fraction, 1.0)} of the box's volume "
                f"neither proven nor refuted ({percent(self.proven_fraction, 1.0)} proven "
                "inside); raise max_boxes (--max-boxes) or give a smaller box")

    def summary(self) -> str:
        lines = [self.headline()]
        lines.append("  box: " + ", ".join(f"{n} in [{number(lo)}, {number(hi)}]"
                                           for n, (lo, hi) in zip(self.names, self.box)))
        if self.around is not None:
            a = self.around
            lines.append(f"  around X={vector(a['X'])}: grown uniformly, X +- scale * unit, "
                         f"unit=({', '.join(number(u) for u in a['unit'])}); largest proven "
                         f"scale {number(a['scale'])}, "
                         + (f"refuted at {number(a['scale_refuted'])}"
                            if a['scale_refuted'] is not None else
                            f"not proven at {number(a['scale_upper'])}"
                            if a['scale_upper'] is not None else
                            "the largest tried (X +- unit is proven whole)"))
            if a.get("designs"):
                lines.append("  for every design of " + describe_ranges(a["designs"])
                             + " (the interval robot; a scale tried and not proven is not "
                             "refuted)")
        for c in self.candidates:
            lines.append(f"  {c.label}: {c.status}, {percent(c.proven_fraction, 1.0)} proven, "
                         f"{c.boxes} boxes")
        what = "collisions checked" if self.collisions else "collisions ignored"
        lines.append(f"  {self.boxes} boxes enclosed in {number(self.time_s)} s; {what}")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.summary()


# --------------------------------------------------------------------------------- checks
def check_box(robot: ParallelManipulator, box) -> np.ndarray:
    """``box`` as an (n, 2) float array of [low, high] per pose coordinate; InputError for a
    box of the wrong dimension, low > high, non-finite numbers, or angles out of range
    (a bounded angle outside the robot's range, e.g. pitch beyond +-90 deg; a periodic one
    outside [-2 pi, 2 pi] or wider than a turn)."""
    n = robot.dof
    names = tuple(robot.pose_names)
    if isinstance(box, dict):
        unknown = sorted(set(box) - set(names))
        if unknown:
            raise InputError(f"box: unknown coordinate(s) {', '.join(map(str, unknown))}; "
                             f"this robot's are {', '.join(names)}")
        missing = [name for name in names if name not in box]
        if missing:
            raise InputError(f"box: give every coordinate of this {n}-DOF robot "
                             f"({', '.join(names)}); missing {', '.join(missing)}")
        box = [box[name] for name in names]
    try:
        array = np.array(box, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"box must be {n} [low, high] pairs ({', '.join(names)}); got "
                         f"{shown(box)}") from None
    if array.shape != (n, 2):
        raise InputError(f"box must be {n} [low, high] pairs, one per coordinate "
                         f"({', '.join(names)}); got shape {array.shape}")
    if not np.isfinite(array).all():
        raise InputError("box: every bound must be a finite number")
    for name, (lo, hi) in zip(names, array):
        if lo > hi:
            raise InputError(f"box: {name} has LO > HI ({float(lo):.6g} > {float(hi):.6g}); "
                             "write LO:HI with LO <= HI")
    bounds = robot.workspace_bounds
    angles = tuple(robot.pose_angles)
    for k, (name, (lo, hi)) in enumerate(zip(names, array)):
        if not angles[k]:
            continue
        if robot.pose_periodic[k]:
            if lo < -2 * math.pi or hi > 2 * math.pi or hi - lo > 2 * math.pi:
                raise InputError(f"box: {name} = [{float(lo):.6g}, {float(hi):.6g}] rad is out "
                                 "of range: a "
                                 "periodic angle within [-2 pi, 2 pi], at most one turn wide")
        elif lo < bounds[k, 0] or hi > bounds[k, 1]:
            raise InputError(
                f"box: {name} = [{float(lo):.6g}, {float(hi):.6g}] rad is out of range: this "
                f"robot's {name} "
                f"lies in [{bounds[k, 0]:.6g}, {bounds[k, 1]:.6g}] rad "
                f"([{math.degrees(bounds[k, 0]):.6g}, {math.degrees(bounds[k, 1]):.6g}] deg)")
    return array


def _robot(robot) -> ParallelManipulator:
    from moveplan.robots import load_robot

    return load_robot(robot)


# --------------------------------------------------------------------------------- verify
def verify(robot, box, *, collisions: bool = True, max_boxes: int = DEFAULT_MAX_BOXES,
           charts=None) -> Verification:
    """Prove that one chart holds every pose of ``box``, or refute it.

    Parameters
    ----------
    robot:
        The manipulator, or anything :func:`moveplan.robots.load_robot` takes.
    box:
        (n, 2) [low, high] per pose coordinate (radians for angles), or a dict name ->
        (low, high) naming every coordinate.
    collisions:
        Watch collisions too (default); ``False``: reach, limits and singularities only.
    max_boxes:
        Most box enclosures per chart; what is left then is undecided.
    charts:
        The (working_mode, det_sign) pairs to try (default: every chart that holds the box's
        centre in floating point).

    Returns
    -------
    Verification
        ``status`` proven, violated or undecided; ``chart``, ``counterexample``,
        ``undecided_fraction``, ``boxes``, ``time_s``.

    Examples
    --------
    >>> import numpy as np
    >>> from moveplan.verification import verify
    >>> result = verify("fivebar", [[4.0, 5.0], [5.5, 6.5]])
    >>> result.status, result.chart[1] in (1, -1)
    ('proven', True)
    """
    started = time.perf_counter()
    robot = _robot(robot)
    box = check_box(robot, box)
    collisions = check_flag(collisions, "collisions")
    max_boxes = check_whole(max_boxes, "max_boxes", 1)
    functions = ChartFunctions(robot, collisions=collisions)
    lower, upper = box[:, 0].copy(), box[:, 1].copy()
    centre = 0.5 * (lower + upper)
    modes = functions.modes
    if charts is None:
        candidates = []
        for m in range(len(modes)):
            values = functions.point_values(centre[None], m, collisions)[:, 0]
            for sign in (1, -1):
                idx = functions.chart_functions(sign, collisions)
                if (values[idx] > 0).all():
                    candidates.append((m, sign))
    else:
        candidates = []
        for pair in charts:
            if isinstance(pair, (str, bytes)) or not hasattr(pair, "__len__") or len(pair) != 2:
                raise InputError("charts must be (working_mode, det_sign) pairs, e.g. "
                                 f"[((1, 1), 1)]; got the entry {shown(pair)}")
            mode = tuple(int(v) for v in robot.check_working_mode(pair[0]))
            if pair[1] not in (1, -1) or isinstance(pair[1], bool):
                raise InputError(f"det_sign must be +1 or -1; got {shown(pair[1])}")
            candidates.append((modes.index(mode), int(pair[1])))
    if not candidates:
        counterexample = _outside_every_chart(functions, centre, collisions)
        status = "violated" if counterexample is not None else "undecided"
        return Verification(status, box, tuple(robot.pose_names), None, counterexample,
                            1.0, 0.0, len(modes), time.perf_counter() - started, collisions)
    checks = []
    for m, sign in candidates:
        search = ChartSearch(functions, m, sign, lower, upper, collisions, max_boxes).run()
        checks.append(ChartCheck(modes[m], sign, search.status, search.counterexample,
                                 search.proven_fraction, search.undecided_fraction,
                                 search.boxes))
        if search.status == "proven":
            break
    boxes = sum(c.boxes for c in checks)
    names = tuple(robot.pose_names)
    elapsed = time.perf_counter() - started
    proven = [c for c in checks if c.status == "proven"]
    if proven:
        c = proven[0]
        return Verification("proven", box, names, (c.working_mode, c.det_sign), None, 0.0, 1.0,
                            boxes, elapsed, collisions, checks)
    if all(c.status == "violated" for c in checks):
        c = checks[0]
        return Verification("violated", box, names, (c.working_mode, c.det_sign),
                            c.counterexample, c.undecided_fraction, c.proven_fraction, boxes,
                            elapsed, collisions, checks)
    best = min((c for c in checks if c.status == "undecided"),
               key=lambda c: c.undecided_fraction)
    return Verification("undecided", box, names, (best.working_mode, best.det_sign), None,
                        best.undecided_fraction, best.proven_fraction, boxes, elapsed,
                        collisions, checks)


def _outside_every_chart(functions: ChartFunctions, centre: np.ndarray, collisions: bool
                         ) -> Counterexample | None:
    """The centre as a counterexample when it is proven outside every chart (a function of
    each proven <= 0 there); None when some chart is left in doubt (within rounding)."""
    first = None
    for m in range(len(functions.modes)):
        status, _ = functions.box_statuses(centre[None], centre[None], m)
        for sign in (1, -1):
            idx = functions.chart_functions(sign, collisions)
            bad = idx[status[0, idx] == NEGATIVE]
            if not bad.size:
                return None
            if first is None or (status[0, idx] == POSITIVE).sum() > first[1]:
                first = (int(bad[0]), int((status[0, idx] == POSITIVE).sum()))
    reason, detail = describe_function(functions, first[0])
    return Counterexample(centre.copy(), reason, "the box's centre lies in no chart: " + detail,
                          functions.names[first[0]])


# ----------------------------------------------------------------------------- around
def largest_box(robot, X, *, unit=None, collisions: bool = True,
                max_boxes: int = DEFAULT_MAX_BOXES // 10, iterations: int = 8
                ) -> Verification:
    """The largest box X +- scale * unit that :func:`verify` proves, grown uniformly.

    The box is grown uniformly: one scale factor on a per-axis unit box (default: the half
    widths of the robot's workspace box), found by bisection on the scale (``iterations``
    steps between 0 and the largest scale that keeps angles in range). A box proven at a
    scale proves every smaller one, so the answer is a proven lower bound on the largest
    such scale; ``around["scale_refuted"]`` is the smallest scale refuted (a counterexample
    proven), else ``around["scale_upper"]`` the smallest scale tried and not proven.

    Raises
    ------
    InputError
        X is proven outside every chart, or an argument is out of range.

    Returns
    -------
    Verification
        Of the largest proven box (``status`` proven), or of the pose itself when not even
        that is proven; ``around``: {X, unit, scale, scale_refuted, scale_upper, grown,
        steps}.
    """
    started = time.perf_counter()
    robot = _robot(robot)
    from moveplan.robots.base import as_batch

    pose, single = as_batch(X, robot.dof, "X")
    if not single and len(pose) != 1:
        raise InputError("X must be one pose")
    pose = pose[0]
    bounds = robot.workspace_bounds
    if unit is None:
        unit = 0.5 * (bounds[:, 1] - bounds[:, 0])
    else:
        unit, _ = as_batch(unit, robot.dof, "unit")
        unit = unit[0]
        if not (unit >= 0).all() or not (unit > 0).any():
            raise InputError("unit: half-widths must be >= 0, at least one > 0")
    iterations = check_whole(iterations, "iterations", 1, 60)
    check_box(robot, np.stack([pose, pose], axis=1))  # the pose's angles in range
    top = 1.0
    angles = np.asarray(robot.pose_angles, dtype=bool) & ~np.asarray(robot.pose_periodic,
                                                                     dtype=bool)
    for k in np.flatnonzero(angles & (unit > 0)):  # keep bounded angles in range
        top = min(top, (pose[k] - bounds[k, 0]) / unit[k], (bounds[k, 1] - pose[k]) / unit[k])
    point = verify(robot, np.stack([pose, pose], axis=1), collisions=collisions,
                   max_boxes=max_boxes)
    if point.status == "violated" and point.chart is None:
        c = point.counterexample
        raise InputError(f"X = {vector(pose)} lies in no chart (proven: "
                         f"{c.reason.replace('_', ' ')}, {c.detail.split(': ', 1)[-1]}): no box "
                         "to grow around it")
    steps = [{"scale": 0.0, "status": point.status, "boxes": point.boxes}]
    best, low, high, refuted = point, 0.0, max(top, 0.0), None
    if point.status == "proven" and high > 0:
        trial = verify(robot, _scaled(pose, unit, high), collisions=collisions,
                       max_boxes=max_boxes)
        steps.append({"scale": high, "status": trial.status, "boxes": trial.boxes})
        if trial.status == "proven":
            best, low = trial, high
        else:
            if trial.status == "violated":
                refuted = high
            for _ in range(iterations):
                middle = 0.5 * (low + high)
                trial = verify(robot, _scaled(pose, unit, middle), collisions=collisions,
                               max_boxes=max_boxes)
                steps.append({"scale": middle, "status": trial.status, "boxes": trial.boxes})
                if trial.status == "proven":
                    best, low = trial, middle
                else:
                    high = middle
                    if trial.status == "violated":
                        refuted = middle
    best.around = {"X": pose.tolist(), "unit": unit.tolist(), "scale": low,
                   "scale_refuted": refuted,
                   "scale_upper": None if low == high else high,
                   "grown": "uniformly: X +- scale * unit, the scale found by bisection",
                   "steps": steps}
    best.boxes = sum(s["boxes"] for s in steps)
    best.time_s = time.perf_counter() - started
    return best


def _scaled(pose: np.ndarray, unit: np.ndarray, scale: float) -> np.ndarray:
    return np.stack([pose - scale * unit, pose + scale * unit], axis=1)
