"""``moveplan sweep ROBOT --param NAME=LO:HI:COUNT ... --out DIR``: a design sweep, locally or
on a dask cluster (the arguments and the run live in :mod:`moveplan.sweep.command`)."""

from __future__ import annotations

from moveplan.sweep.command import add_arguments, run

NAME = "sweep"
HELP = "design sweeps over robot parameters (Parquet table, atlases)"
#: --out is checked before any work (a file, /dev/null or a read-only place is refused); it is
#: a directory that a rerun resumes, not a set replaced whole
OUTPUTS = {"out": "dir"}

__all__ = ["HELP", "NAME", "OUTPUTS", "add_arguments", "run"]
