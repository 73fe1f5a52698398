"""Sweep storage: rows appended in atomic Parquet part files, consolidated into one table.

Layout of a sweep directory::

    parts/part-<ns>-<pid>-<n>.parquet   computed rows, one file per flush, keyed by ``key``
    results.parquet, results.csv        the sweep's table, in design order (written at the end)
    sweep.json                          what was swept, the settings, the preset's row, timing

Why Parquet: the table is columnar and typed (floats stay floats, nulls stay nulls, booleans
stay booleans), compressed, self-describing, and read without conversion by pyarrow, pandas,
polars, DuckDB and Spark; a 10^5-design sweep reads back in a fraction of a second, and one
column (``largest_free_aspect``) without reading the others. The CSV is the same table for
spreadsheets and ``grep``.

Why part files: a part is written to a temporary name and renamed into place (atomic on a
POSIX file system), so an interrupted sweep leaves only whole rows; temporary files (dot
names) are never read. A rerun reads the ``key`` column of the parts and skips those designs.
A key is a hash of the design's robot description, the aspect settings and the paths, so a
different resolution or path set never reuses a row. Rows that failed with an internal error
are recomputed. One sweep directory takes one sweep at a time.

A part file that cannot be read whole (cut short by a full disk, overwritten, not Parquet at
all) is set aside when a sweep starts: renamed ``parts/damaged-<name>`` (kept for a look,
never read again) and its designs computed again; :meth:`SweepStore.prepare` says so. A sweep
directory that cannot be one (a file, ``/dev/null``, a read-only place, ``parts`` a file) is
an :class:`~moveplan.errors.InputError` naming the path, before any design is computed.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from moveplan.core.files import atomic_path
from moveplan.errors import FileFormatError, InputError, MoveplanError
from moveplan.sweep.evaluate import column_kinds

__all__ = ["STORE_VERSION", "SweepStore", "design_key", "require_pyarrow"]

# 2: free_aspects holds the estimate (the exact count when proven), no longer a range's top
STORE_VERSION = 2


def require_pyarrow():
    """The pyarrow module, or a MoveplanError that says how to install it."""
    try:
        import pyarrow
        import pyarrow.csv
        import pyarrow.parquet
    except ImportError:
        raise MoveplanError("design sweeps write Parquet tables and need pyarrow, which is not "
                            "installed: pip install 'moveplan[sweep]'") from None
    return pyarrow


def design_key(robot: dict, settings: dict, paths_json: str) -> str:
    """The resume key of a design: a hash of its robot description, the settings and the paths
    (``paths_json``: the paths as canonical JSON)."""
    text = json.dumps({"version": STORE_VERSION, "robot": robot, "settings": settings},
                      sort_keys=True, separators=(",", ":")) + paths_json
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:32]


def _arrow_type(kind: str):
    pa = require_pyarrow()
    return {"float": pa.float64(), "int": pa.int64(), "bool": pa.bool_(),
            "str": pa.string()}[kind]


def schema(parameters: list[str], paths: list[str]):
    """The pyarrow schema of a sweep table."""
    pa = require_pyarrow()
    return pa.schema([(name, _arrow_type(kind)) for name, kind in column_kinds(parameters,
                                                                                paths)])


class SweepStore:
    """The part files and the consolidated table of one sweep directory."""

    def __init__(self, out_dir) -> None:
        self.root = Path(out_dir)
        self.parts = self.root / "parts"
        self.table_path = self.root / "results.parquet"
        self.csv_path = self.root / "results.csv"
        self.manifest_path = self.root / "sweep.json"
        self._written = 0

    # ------------------------------------------------------------------------ the directory
    def prepare(self) -> list[str]:
        """Make the sweep directory and its ``parts`` folder, check that files can be written
        there, and set aside every damaged part file (see the module docstring).

        Returns one sentence per part set aside. Raises InputError naming the path when the
        directory cannot be a sweep directory.
        """
        for folder in (self.root, self.parts):
            if folder.exists() and not folder.is_dir():
                what = ("a sweep keeps its rows in parts/ there; move it away or give another "
                        "--out" if folder == self.parts else
                        "give a directory (it is created when missing)")
                raise InputError(f"sweep directory: {str(folder)!r} exists and is not a "
                                 f"directory; {what}")
            try:
                folder.mkdir(parents=True, exist_ok=True)
            except OSError as error:
                raise InputError(f"cannot create the sweep directory {str(folder)!r}: "
                                 f"{error.strerror or error}") from None
        try:
            with tempfile.TemporaryFile(dir=self.parts):
                pass
        except OSError as error:
            raise InputError(f"cannot write into the sweep directory {str(self.parts)!r}: "
                             f"{error.strerror or error}") from None
        return [self._set_aside(path, reason) for path, reason in self._damaged_parts()]

    def _damaged_parts(self) -> list[tuple[Path, str]]:
        """The part files that cannot be read whole, with the reason."""
        import pyarrow.parquet as pq

        damaged = []
        for path in self.part_files():
            try:
                names = pq.read_table(path).column_names
            except Exception as error:  # pyarrow's errors have no common base but Exception
                damaged.append((path, f"{type(error).__name__}: {error}"))
                continue
            missing = [c for c in ("key", "error_kind") if c not in names]
            if missing:
                damaged.append((path, f"no {' or '.join(missing)} column"))
        return damaged

    def _set_aside(self, path: Path, reason: str) -> str:
        target = path.with_name(f"damaged-{path.name}")
        try:
            os.replace(path, target)
        except OSError as error:
            raise InputError(f"the part file {str(path)!r} is damaged ({reason}) and cannot be "
                             f"set aside: {error.strerror or error}; remove it") from None
        reason = reason.splitlines()[0] if reason else "unreadable"
        return (f"part file {str(path)!r} is damaged ({reason}); its designs are computed "
                f"again (the file is kept as {target.name})")

    # ------------------------------------------------------------------------------ parts
    def part_files(self) -> list[Path]:
        """Complete part files, oldest first (temporary files are dot names: never listed)."""
        if not self.parts.is_dir():
            return []
        return sorted(self.parts.glob("part-*.parquet"))

    def append(self, records: list[dict], paths: list[str]) -> Path | None:
        """Write ``records`` (one dict per computed design) as one new part file, atomically."""
        if not records:
            return None
        pa = require_pyarrow()
        import pyarrow.parquet as pq

        part_schema = pa.schema([f for f in schema([], paths) if f.name != "design"])
        table = pa.Table.from_pylist(records, schema=part_schema)
        try:
            self.parts.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise InputError(f"cannot create {str(self.parts)!r}: {error.strerror or error}"
                             ) from None
        self._written += 1
        target = self.parts / f"part-{time.time_ns():020d}-{os.getpid()}-{self._written}.parquet"
        with atomic_path(target) as temporary:
            pq.write_table(table, temporary)
        return target

    def read_parts(self):
        """Every stored row, one per key (the newest wins), as a pyarrow Table (or None)."""
        pa = require_pyarrow()
        import pyarrow.parquet as pq

        files = self.part_files()
        if not files:
            return None
        table = pa.concat_tables([pq.read_table(f) for f in files], promote_options="default")
        keys = table.column("key").to_pylist()
        last = {key: i for i, key in enumerate(keys)}
        if len(last) < len(keys):
            table = table.take(sorted(last.values()))
        return table

    def done_keys(self) -> set[str]:
        """Keys of the designs that need no recomputation (all but internal errors)."""
        import pyarrow.parquet as pq

        done: dict[str, bool] = {}
        for f in self.part_files():
            columns = pq.read_table(f, columns=["key", "error_kind"]).to_pydict()
            for key, kind in zip(columns["key"], columns["error_kind"]):
                done[key] = kind != "internal"
        return {key for key, ok in done.items() if ok}

    def compact(self) -> None:
        """Merge the part files into one (the rows of every sweep run in this directory)."""
        import pyarrow.parquet as pq

        files = self.part_files()
        if len(files) <= 1:
            return
        table = self.read_parts()
        target = self.parts / f"part-{time.time_ns():020d}-{os.getpid()}-compact.parquet"
        with atomic_path(target) as temporary:
            pq.write_table(table, temporary)
        for f in files:  # a crash here leaves duplicates, which read_parts drops
            try:
                f.unlink(missing_ok=True)
            except OSError as error:
                raise InputError(f"cannot remove the merged part file {str(f)!r}: "
                                 f"{error.strerror or error}") from None

    # ------------------------------------------------------------------------------ table
    def write_results(self, names: list[str], values: np.ndarray, keys: list[str],
                      paths: list[str]):
        """Write results.parquet and results.csv: one row per design (design order), the
        parameter columns from ``values`` (N, d), the rest from the stored row of each key."""
        pa = require_pyarrow()
        import pyarrow.csv as pcsv
        import pyarrow.parquet as pq

        stored = self.read_parts()
        index = {} if stored is None else {k: i for i, k in
                                           enumerate(stored.column("key").to_pylist())}
        missing = [k for k in keys if k not in index]
        if missing:
            raise MoveplanError(f"{len(missing)} design(s) have no stored row; rerun the sweep")
        rows = stored.take(pa.array([index[k] for k in keys], type=pa.int64()))
        target_schema = schema(names, paths)
        columns = []
        for field in target_schema:
            if field.name in names:
                columns.append(pa.array(values[:, names.index(field.name)], type=pa.float64()))
            elif field.name == "design":
                columns.append(pa.array(np.arange(len(keys)), type=pa.int64()))
            elif field.name in rows.column_names:
                columns.append(rows.column(field.name).cast(field.type))
            else:
                columns.append(pa.nulls(len(keys), type=field.type))
        table = pa.Table.from_arrays(columns, schema=target_schema)
        with atomic_path(self.table_path) as temporary:
            pq.write_table(table, temporary)
        with atomic_path(self.csv_path) as temporary:
            pcsv.write_csv(table, temporary)
        return table

    def read_results(self):
        """The consolidated table (results.parquet)."""
        import pyarrow.parquet as pq

        require_pyarrow()
        if not self.table_path.exists():
            raise MoveplanError(f"no sweep table in {str(self.root)!r} (results.parquet): run "
                                "the sweep first")
        try:
            return pq.read_table(self.table_path)
        except Exception as error:  # pyarrow's errors have no common base but Exception
            raise FileFormatError(f"cannot read the sweep table {str(self.table_path)!r}: "
                                  f"{type(error).__name__}: {error}; run the sweep again to "
                                  "rewrite it") from None
