"""One design: its free aspects, measures and path verdicts, as one table row.

:func:`evaluate_design` is what a worker runs (a local spawned process or a dask worker): it
takes a plain dict (the design's robot description, the settings and the paths), so it pickles
small, and returns a plain dict, one value per column. An invalid design (a robot file the
robot model refuses, e.g. a five-bar that cannot close) becomes a row with its ``error``; so
does an unexpected failure (``error_kind`` ``"internal"``, retried when the sweep resumes).
:func:`design_record` turns an aspect map and the path certificates into the row's values: it
is the one place that reads them.
"""

from __future__ import annotations

import json
import math
import time

import numpy as np

from moveplan.errors import MoveplanError

__all__ = ["MAIN_COLUMNS", "column_kinds", "design_record", "evaluate_design"]

#: the leading result columns (docs/design.md, 5. File formats: sweep outputs)
MAIN_COLUMNS = ("free_aspects", "plain_aspects", "W", "W_F", "Q", "Q_F", "largest_free_aspect")
_MEASURES = ("W", "W_F", "Q", "Q_F", "largest_free_aspect")
_KINDS = {"free_aspects": "int", "plain_aspects": "int", **{m: "float" for m in _MEASURES}}


def column_kinds(parameters: list[str], paths: list[str]) -> list[tuple[str, str]]:
    """Every table column with its kind (``float``, ``int``, ``bool``, ``str``), in order:
    the parameters, the main results, one verdict per path, ``seconds``, ``error``, ``robot``,
    then the details (bounds, certified counts, feasible charts, keys)."""
    columns = [(p, "float") for p in parameters]
    columns += [(c, _KINDS[c]) for c in MAIN_COLUMNS]
    columns += [(p, "bool") for p in paths]
    columns += [("seconds", "float"), ("error", "str"), ("robot", "str")]
    columns += [("free_aspects_lo", "int"), ("free_aspects_hi", "int"), ("certified", "bool"),
                ("plain_aspects_lo", "int"), ("plain_aspects_hi", "int")]
    columns += [(f"{m}_{side}", "float") for m in _MEASURES for side in ("inner", "outer")]
    for p in paths:
        columns += [(f"{p}_charts", "str"), (f"{p}_aspect", "int"), (f"{p}_proof", "bool"),
                    (f"{p}_min_det", "float"), (f"{p}_min_clearance", "float")]
    columns += [("error_kind", "str"), ("key", "str"), ("design", "int")]
    return columns


def reserved_names(paths: list[str]) -> set[str]:
    """Column names that a parameter or path name must not take."""
    fixed = {name for name, _ in column_kinds([], [])}
    derived = {f"{p}_{suffix}" for p in paths
               for suffix in ("charts", "aspect", "proof", "min_det", "min_clearance")}
    return fixed | derived


def evaluate_design(task: dict) -> dict:
    """Compute one design; ``task`` holds ``key``, ``robot`` (a robot description),
    ``settings`` (keyword arguments of :func:`moveplan.aspects.free_aspects`) and ``paths``
    ({name: list of points})."""
    from moveplan.aspects import free_aspects
    from moveplan.certify import certify_path
    from moveplan.robots import robot_from_dict

    began = time.perf_counter()
    record: dict = {"key": task["key"], "robot": json.dumps(task["robot"]), "error": None,
                    "error_kind": None}
    settings = dict(task["settings"])
    try:
        robot = robot_from_dict(task["robot"])
        amap = free_aspects(robot, **settings)
        certificates = {name: certify_path(robot, np.asarray(points, dtype=float),
                                           aspect_map=amap)
                        for name, points in task["paths"].items()}
        record.update(design_record(amap, certificates,
                                    joint_space=settings.get("joint_space", True)))
    except MoveplanError as error:
        record.update(error=str(error), error_kind="invalid_design")
    except Exception as error:  # one design must not end a sweep of thousands; it is retried
        record.update(error=f"{type(error).__name__}: {error}", error_kind="internal")
    record["seconds"] = time.perf_counter() - began
    return record


def design_record(amap, certificates: dict, joint_space: bool = True) -> dict:
    """The result columns of one design from its :class:`~moveplan.aspects.AspectMap` and the
    :class:`~moveplan.certify.Certificate` of each named path.

    ``free_aspects`` and ``plain_aspects`` are the counts when proven exact and otherwise the
    map's estimate (``free_aspect_count.estimate`` of its JSON document), never the top of a
    range: like ``W`` beside ``W_inner`` / ``W_outer``, the proven range is in
    ``free_aspects_lo`` / ``_hi`` (``plain_aspects_lo`` / ``_hi``) with the map's
    ``certified`` flag, when the aspect map reports them (``count_range`` and
    ``plain_count_range`` in each ``aspect_counts`` entry, ``certified`` at its top level);
    otherwise those columns are null. A certificate's ``proof`` fills ``<path>_proof`` the
    same way.
    ``<path>_min_det`` and ``<path>_min_clearance`` are the smallest |det A| and the smallest
    distance between checked bodies along the path, in the chart that holds it: how far it
    stays from a parallel singularity and from a collision (null when infeasible).
    """
    document = amap.to_json()
    entries = document.get("aspect_counts") or []
    record: dict = {"free_aspects": _estimate(document.get("free_aspect_count"),
                                              len(amap.aspects)),
                    "plain_aspects": _estimate(document.get("plain_aspect_count"),
                                               len(amap.plain_aspects))}
    record.update(_count_range(entries, "count_range", "free_aspects"))
    record.update(_count_range(entries, "plain_count_range", "plain_aspects"))
    certified = document.get("certified")
    record["certified"] = None if certified is None else bool(certified)
    measures = {"W": amap.workspace_measure, "W_F": amap.free_workspace_measure}
    if joint_space:
        measures.update(Q=amap.joint_space_measure, Q_F=amap.free_joint_space_measure)
    if amap.aspects:
        largest = max(amap.aspects, key=lambda a: a.w_measure)
        measures["largest_free_aspect"] = (largest.w_measure, *largest.w_measure_bounds)
    else:
        measures["largest_free_aspect"] = (0.0, 0.0, 0.0)
    for name in _MEASURES:
        estimate, inner, outer = measures.get(name, (None, None, None))
        record[name] = _float(estimate)
        record[f"{name}_inner"], record[f"{name}_outer"] = _float(inner), _float(outer)
    for name, cert in certificates.items():
        record[name] = bool(cert.feasible)
        record[f"{name}_charts"] = "; ".join(c.label for c in cert.candidates if c.feasible)
        record[f"{name}_aspect"] = None if cert.aspect is None else int(cert.aspect)
        proof = getattr(cert, "proof", None)
        record[f"{name}_proof"] = None if proof is None else bool(proof)
        chosen = None if cert.chart_index is None else cert.candidates[cert.chart_index]
        record[f"{name}_min_det"] = None if chosen is None else _float(chosen.min_det)
        record[f"{name}_min_clearance"] = (None if chosen is None
                                           else _float(chosen.min_clearance))
    return record


def _estimate(total, listed: int) -> int:
    """The map's count estimate (the exact count when proven), or the aspects it lists when
    its document gives none."""
    value = total.get("estimate") if isinstance(total, dict) else None
    return listed if value is None else int(value)


def _count_range(entries: list, key: str, column: str) -> dict:
    """``<column>_lo`` and ``_hi``: the charts' ``key`` ranges summed (null when one is
    missing)."""
    ranges = [entry.get(key) for entry in entries]
    if not entries or any(not isinstance(r, (list, tuple)) or len(r) != 2 for r in ranges):
        return {f"{column}_lo": None, f"{column}_hi": None}
    lows = [r[0] for r in ranges]
    highs = [r[1] for r in ranges]
    return {f"{column}_lo": _whole_sum(lows), f"{column}_hi": _whole_sum(highs)}


def _whole_sum(values: list) -> int | None:
    """The sum of counts; None when one is unknown or unbounded."""
    total = 0
    for value in values:
        if value is None or not math.isfinite(float(value)):
            return None
        total += int(value)
    return total


def _float(value) -> float | None:
    if value is None:
        return None
    number = float(value)
    return number if math.isfinite(number) else None
