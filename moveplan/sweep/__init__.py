"""Design sweeps: the free aspects, measures and path verdicts of many designs of one robot.

A sweep varies numbers of a robot file (link lengths, base or platform points, obstacle
positions and radii, link radius) over a grid or a random design, computes each design's
aspect map and certifies the given paths in it, on local processes or a dask.distributed
cluster, and writes one table (Parquet and CSV) that a rerun resumes::

    from moveplan.sweep import sweep, atlas_figures

    result = sweep("fivebar", ["L1=5:9:21", "L3=3:7:21"],
                   paths={"EFG": [[3, 5], [6, 5], [10, 4]]}, out_dir="efg", jobs=2)
    print(result.summary())
    atlas_figures(result)          # heat maps of the design space, efg/atlas.png

Modules: :mod:`~moveplan.sweep.parameters` (addresses and ranges), :mod:`~.designs` (grids,
Sobol, Latin hypercube), :mod:`~.paths` (paths files), :mod:`~.evaluate` (one design, one row),
:mod:`~.storage` (part files, the table), :mod:`~.execute` (local or dask workers),
:mod:`~.run` (:func:`sweep`), :mod:`~.atlas` (figures); the command line's ``moveplan sweep`` is
:mod:`moveplan.cli.sweep`.
"""

from __future__ import annotations

from moveplan.sweep.atlas import atlas_figures, pareto_front
from moveplan.sweep.designs import DESIGN_KINDS, Design, make_design
from moveplan.sweep.evaluate import design_record, evaluate_design
from moveplan.sweep.parameters import (
    ParameterRange,
    get_value,
    numeric_addresses,
    parse_range,
    set_values,
)
from moveplan.sweep.paths import read_paths
from moveplan.sweep.run import SweepResult, sweep

__all__ = ["DESIGN_KINDS", "Design", "ParameterRange", "SweepResult", "atlas_figures",
           "design_record", "evaluate_design", "get_value", "make_design", "numeric_addresses",
           "pareto_front", "parse_range", "read_paths", "set_values", "sweep"]
