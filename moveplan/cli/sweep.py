"""``moveplan sweep ROBOT --param NAME=LO:HI:COUNT ... --out DIR``: a design sweep, locally or
on a dask cluster (the arguments and the run live in :mod:`moveplan.sweep.command`)."""

from __future__ import annotations

from moveplan.cli.common import examples
from moveplan.sweep.command import add_arguments, run

NAME = "sweep"
HELP = "design sweeps over robot parameters (Parquet table, atlases)"
EXAMPLES = examples(
    "moveplan sweep fivebar --param L1=5:9:21 --param L3=4:6:11 --out sweep",
    "moveplan sweep fivebar --param L1=5:9 --design sobol --samples 64 --jobs 2 --out sobol",
    "moveplan sweep fivebar --param L1=6:8:5 --paths paths.txt   # certify paths per design")

#: --out is checked before any work (a file, /dev/null or a read-only place is refused); it is
#: a directory that a rerun resumes, not a set replaced whole
OUTPUTS = {"out": "dir"}

__all__ = ["EXAMPLES", "HELP", "NAME", "OUTPUTS", "add_arguments", "run"]
