"""Files: atomic writes and JSON documents, for every layer that writes or reads a file."""

from __future__ import annotations

import json
import math
import os
import sys
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from moveplan.errors import InputError

__all__ = ["atomic_path", "atomic_write", "read_json", "write_json", "to_jsonable"]


@contextmanager
def atomic_path(path: str | os.PathLike, suffix: str = ".tmp", exists: bool = True):
    """Yield a temporary path beside ``path``; move it over ``path`` only on success.

    For writers that want a file name rather than a handle (GIF writers, sqlite). With
    ``exists=False`` the temporary file is removed before the writer runs, for writers that must
    create it themselves. A failure part-way leaves any previous file untouched and no partial
    file behind.
    """
    target = Path(path)
    directory = target.parent if str(target.parent) else Path(".")
    directory.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(prefix=f".{target.name}.", suffix=suffix,
                                         dir=directory)
    os.close(handle)
    os.chmod(temporary, 0o666 & ~_umask())  # mkstemp makes 0600; give the usual mode
    if not exists:
        os.unlink(temporary)
    try:
        yield temporary
        os.replace(temporary, target)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise


@contextmanager
def atomic_write(path: str | os.PathLike, mode: str = "w"):
    """Open a temporary file beside ``path`` and move it over ``path`` only on success.

    A failure part-way leaves any previous file untouched and no partial file behind.
    """
    with atomic_path(path) as temporary:
        with open(temporary, mode, **({} if "b" in mode else {"encoding": "utf-8"})) as out:
            yield out
            out.flush()
            os.fsync(out.fileno())


def read_json(path: str | os.PathLike, what: str, error: type[Exception] = InputError):
    """Parse a JSON file, raising ``error`` with a one-line reason when it cannot."""
    try:
        with open(path, encoding="utf-8") as handle:
            return json.load(handle)
    except (OSError, UnicodeDecodeError) as reason:
        raise error(f"cannot read {what} {os.fspath(path)!r}: {reason}") from None
    except json.JSONDecodeError as reason:
        raise error(f"{what} {os.fspath(path)!r} is not valid JSON: {reason}") from None


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def to_jsonable(value: Any) -> Any:
    """Convert numpy values, tuples and non-finite floats into plain JSON values (NaN -> None)."""
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, (np.bool_, bool)):
        return bool(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        number = float(value)
        return number if math.isfinite(number) else None
    return value


def write_json(path: str | os.PathLike, document: Any) -> None:
    """Write one JSON document to ``path`` atomically, or to stdout when ``path`` is ``-``."""
    text = json.dumps(to_jsonable(document), indent=2, allow_nan=False)
    if str(path) == "-":
        sys.stdout.write(text + "\n")
        sys.stdout.flush()
        return
    try:
        with atomic_write(path) as out:
            out.write(text + "\n")
    except OSError as error:  # a path the user gave: bad input, not an internal error
        raise InputError(f"cannot write {str(path)!r}: {error}") from None
