"""Files: safe output writes and JSON documents, for every layer that writes or reads a file.

Where an output goes depends on what is already at its path:

- nothing, or a regular file: the data is written to a temporary file beside it, fsynced, and
  moved over the path in one step (``os.replace``), then the directory is fsynced. A failure
  part-way leaves any previous file untouched and no partial file behind.
- a symbolic link: the same, on the link's target; the link stays a link.
- anything else (a device such as ``/dev/null`` or ``/dev/full``, a FIFO, the pipe of a shell's
  process substitution ``>(jq .)``, any path under ``/dev`` or ``/proc``): the data is written
  through to it; such a destination is never replaced. A path that is the process's standard
  output (``/dev/stdout``) is written to ``sys.stdout``.

Every failure to write is an :class:`~moveplan.errors.InputError` naming the path: the path is
the user's to choose.

New files get the usual mode, 0o666 minus the process umask. The umask is read once from
``/proc/self/status`` (``Umask:``); where that is not available it is measured once by creating a
scratch file with mode 0o777 in the temporary directory. The umask itself is never changed (that
would race with other threads).
"""

from __future__ import annotations

import functools
import json
import math
import os
import shutil
import stat
import sys
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from moveplan.errors import InputError

__all__ = ["atomic_path", "atomic_write", "is_stdout", "read_json", "write_json",
           "to_jsonable"]

_WRITE_THROUGH_ROOTS = ("/dev/", "/proc/")


def is_stdout(path: str | os.PathLike) -> bool:
    """Whether ``path`` is ``-`` or names the file this process's standard output goes to
    (``/dev/stdout``, ``/dev/fd/1``, ...)."""
    text = os.fspath(path)
    if text == "-":
        return True
    if not text.startswith(_WRITE_THROUGH_ROOTS):
        return False
    try:
        return os.path.samestat(os.stat(text), os.fstat(sys.stdout.fileno()))
    except (OSError, ValueError, AttributeError):  # no such path, or stdout is not a file
        return False


def _destination(path: str | os.PathLike) -> tuple[Path, bool]:
    """Where to write for ``path``: (the file to replace, False) or (``path``, True) when the
    data must be written through to what is there."""
    text = os.fspath(path)
    try:
        info = os.stat(text)  # follows links
    except FileNotFoundError:
        info = None
    except OSError as error:
        raise InputError(f"cannot write {text!r}: {error.strerror or error}") from None
    if info is not None and stat.S_ISDIR(info.st_mode):
        raise InputError(f"cannot write {text!r}: it is a directory")
    if text.startswith(_WRITE_THROUGH_ROOTS) or (info is not None
                                                  and not stat.S_ISREG(info.st_mode)):
        return Path(text), True
    # a link (even a dangling one) is kept: its target is what gets replaced
    return Path(os.path.realpath(text)) if os.path.islink(text) else Path(text), False


@functools.cache
def _umask() -> int:
    """The process umask, read without changing it (see the module docstring)."""
    try:
        with open("/proc/self/status", encoding="ascii") as status:
            for line in status:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    with tempfile.TemporaryDirectory() as scratch:
        probe = os.path.join(scratch, "probe")
        os.close(os.open(probe, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o777))
        return 0o777 & ~stat.S_IMODE(os.stat(probe).st_mode)


def _fsync_path(path: str | os.PathLike, directory: bool = False) -> None:
    try:
        descriptor = os.open(path, os.O_RDONLY | (getattr(os, "O_DIRECTORY", 0) if directory
                                                  else 0))
    except OSError:
        if directory:  # some platforms cannot open a directory: nothing more to make durable
            return
        raise
    try:
        os.fsync(descriptor)
    except OSError:
        if not directory:  # a directory that cannot be fsynced (some file systems): skip
            raise
    finally:
        os.close(descriptor)


def _cannot_write(path, error: OSError) -> InputError:
    return InputError(f"cannot write {os.fspath(path)!r}: {error.strerror or error}")


@contextmanager
def atomic_path(path: str | os.PathLike, suffix: str = ".tmp", exists: bool = True):
    """Yield a temporary file name for ``path``; on success its content lands at ``path``.

    For writers that want a file name rather than a handle (GIF writers, sqlite). With
    ``exists=False`` the temporary file is removed before the writer runs, for writers that must
    create it themselves. A regular file (or a link's target) is replaced in one step; a special
    file (device, FIFO, pipe) gets the bytes written through (see the module docstring).
    """
    target, through = _destination(path)
    try:
        if through:
            directory = Path(tempfile.gettempdir())
        else:
            directory = target.parent if str(target.parent) else Path(".")
            directory.mkdir(parents=True, exist_ok=True)
        handle, temporary = tempfile.mkstemp(prefix=f".{target.name}.", suffix=suffix,
                                             dir=directory)
        os.close(handle)
        os.chmod(temporary, 0o666 & ~_umask())  # mkstemp makes 0600; give the usual mode
    except OSError as error:
        raise _cannot_write(path, error) from None
    if not exists:
        os.unlink(temporary)
    try:
        yield temporary
        if through:
            with open(temporary, "rb") as source, open(target, "wb") as out:
                shutil.copyfileobj(source, out)
        else:
            _fsync_path(temporary)
            os.replace(temporary, target)
            _fsync_path(directory, directory=True)
    except OSError as error:
        raise _cannot_write(path, error) from None
    finally:
        if os.path.exists(temporary):
            os.unlink(temporary)


@contextmanager
def atomic_write(path: str | os.PathLike, mode: str = "w"):
    """Open ``path`` for writing (``"w"`` text, ``"wb"`` binary) and commit on success.

    A regular file (or a link's target) is written to a temporary file that replaces it only
    when the block ends without an error; a special file is written through. Raises
    InputError when the destination cannot be written.
    """
    target, through = _destination(path)
    options = {} if "b" in mode else {"encoding": "utf-8"}
    if through:
        try:
            with open(target, mode, **options) as out:
                yield out
        except OSError as error:
            raise _cannot_write(path, error) from None
        return
    with atomic_path(target) as temporary:
        try:
            with open(temporary, mode, **options) as out:
                yield out
                out.flush()
                os.fsync(out.fileno())
        except OSError as error:
            raise _cannot_write(path, error) from None


class _DuplicateKey(Exception):
    """A JSON object names one key twice (raised inside the decoder, reported by read_json)."""


def _unique_keys(pairs: list[tuple[str, Any]]) -> dict:
    """A JSON object as a dict, refusing a key given twice (``json`` keeps the last one)."""
    seen: dict = {}
    for key, value in pairs:
        if key in seen:
            raise _DuplicateKey(key)
        seen[key] = value
    return seen


def read_json(path: str | os.PathLike, what: str, error: type[Exception] = InputError):
    """Parse a JSON file, raising ``error`` with a one-line reason when it cannot.

    The file is UTF-8, a byte-order mark allowed (editors on Windows write one). An object
    that gives one key twice is refused, the key named: JSON parsers disagree on which one
    wins, so the file does not say one thing.
    """
    try:
        with open(path, encoding="utf-8-sig") as handle:
            return json.load(handle, object_pairs_hook=_unique_keys)
    except (OSError, UnicodeDecodeError) as reason:
        raise error(f"cannot read {what} {os.fspath(path)!r}: {reason}") from None
    except json.JSONDecodeError as reason:
        raise error(f"{what} {os.fspath(path)!r} is not valid JSON: {reason}") from None
    except _DuplicateKey as key:
        raise error(f"{what} {os.fspath(path)!r} gives the key {key.args[0]!r} twice in one "
                    "object; give each key once") from None
    except RecursionError:
        raise error(f"{what} {os.fspath(path)!r} is nested too deeply to be read") from None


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
    """Write one JSON document to ``path`` (see the module docstring), or to stdout when
    ``path`` is ``-`` or names the process's standard output."""
    text = json.dumps(to_jsonable(document), indent=2, allow_nan=False)
    if is_stdout(path):
        sys.stdout.write(text + "\n")
        sys.stdout.flush()
        return
    with atomic_write(path) as out:
        out.write(text + "\n")
