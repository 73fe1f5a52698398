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

A command that writes a *set* of files into a directory (``aspects``, ``demo``, ``bench``
``--out DIR``) writes them through :func:`output_set`: into a new directory beside DIR, with a
``manifest.json`` that names the set (the command, the robot and its fingerprint, each file's
size and SHA-256), which then replaces DIR in one step (``renameat2(RENAME_EXCHANGE)`` on
Linux, two renames with Ctrl-C held back elsewhere). DIR holds the old set whole or the new set
whole, whatever stops the command, and no temporary directory is left (one left by a killed
process is removed by the next write beside it). DIR is moveplan's: :func:`check_output_set`
refuses a directory that holds anything its manifest does not list, the current directory and
a mount point.

New files get the usual mode, 0o666 minus the process umask. The umask is read once from
``/proc/self/status`` (``Umask:``); where that is not available it is measured once by creating a
scratch file with mode 0o777 in the temporary directory. The umask itself is never changed (that
would race with other threads).
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
import os
import re
import shutil
import stat
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from moveplan.errors import InputError

__all__ = ["MANIFEST", "atomic_path", "atomic_write", "check_output_set", "is_stdout",
           "output_set", "read_json", "savefig_labels", "write_json", "to_jsonable"]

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


def savefig_labels(fmt: str, robot_sha256: str) -> dict:
    """Keyword arguments of matplotlib's ``savefig`` that make a figure file in format ``fmt``
    say what it is: moveplan's version and the fingerprint of the robot it shows
    (:func:`moveplan.robots.fingerprint`), in the keys that format has (PNG text chunks
    ``Software`` and ``Robot sha256``; PDF ``Creator`` / ``Subject``; SVG ``Creator`` /
    ``Description``; PostScript ``Creator``; JPEG comment; TIFF description). Empty for webp,
    into which matplotlib and Pillow write no text."""
    from moveplan import __version__

    software = f"moveplan {__version__}"
    about = f"{software}, robot sha256 {robot_sha256}"
    svg = {"metadata": {"Creator": software, "Description": f"robot sha256 {robot_sha256}"}}
    return {"png": {"metadata": {"Software": software, "Robot sha256": robot_sha256}},
            "pdf": {"metadata": {"Creator": software, "Subject": f"robot sha256 {robot_sha256}"}},
            "svg": svg, "svgz": svg,
            "ps": {"metadata": {"Creator": about}}, "eps": {"metadata": {"Creator": about}},
            "jpg": {"pil_kwargs": {"comment": about}}, "jpeg": {"pil_kwargs": {"comment": about}},
            "tif": {"pil_kwargs": {"description": about}},
            "tiff": {"pil_kwargs": {"description": about}}}.get(fmt, {})


# ------------------------------------------------------------------- sets of output files
#: the file that names a set of output files (docs/design.md, section 5)
MANIFEST = "manifest.json"
_SET_FORMAT = "moveplan output set"
_SET_VERSION = 1


def _listed(directory: Path) -> set[str] | None:
    """The top-level names a moveplan manifest in ``directory`` lists (with the manifest), or
    None when there is no readable moveplan manifest."""
    try:
        with open(directory / MANIFEST, encoding="utf-8") as handle:
            manifest = json.load(handle)
        names = {Path(entry["name"]).parts[0] for entry in manifest["files"]}
    except (OSError, ValueError, TypeError, KeyError, IndexError, RecursionError):
        return None
    if not isinstance(manifest, dict) or manifest.get("format") != _SET_FORMAT:
        return None
    return names | {MANIFEST}


def check_output_set(path: str | os.PathLike) -> None:
    """Raise InputError unless ``path`` can receive a set of output files as a whole.

    It may be missing (it is created, with its parents), an empty directory, or a directory
    written as a set by moveplan before (its manifest lists everything in it); a link to one is
    followed. Anything else in it, a file at its place, the current directory (or one holding
    it), a mount point, and places where nothing can be created are refused, before any work.
    """
    text = os.fspath(path)
    target = Path(os.path.realpath(text))
    if not target.exists():
        ancestor = target.parent
        while not ancestor.exists() and ancestor != ancestor.parent:
            ancestor = ancestor.parent
        if not ancestor.is_dir():
            raise InputError(f"cannot create {text!r}: {str(ancestor)!r} is not a directory")
        _probe(ancestor, text)
        return
    if not target.is_dir():
        raise InputError(f"{text!r} exists and is not a directory; give a directory (it is "
                         "created when missing)")
    here = Path(os.path.realpath(os.getcwd()))
    if here == target or target in here.parents:
        raise InputError(f"{text!r} holds the current directory, and an output directory is "
                         "replaced as a whole; give a directory below it")
    if os.path.ismount(target):
        raise InputError(f"{text!r} is a mount point, and an output directory is replaced as "
                         "a whole; give a directory inside it")
    try:
        entries = sorted(os.listdir(target))
    except OSError as error:
        raise InputError(f"cannot read {text!r}: {error.strerror or error}") from None
    listed = _listed(target) if entries else set()
    foreign = [name for name in entries if listed is None or name not in listed]
    if foreign:
        shown = ", ".join(repr(n) for n in foreign[:3]) + (", ..." if len(foreign) > 3 else "")
        raise InputError(f"{text!r} holds files moveplan did not write ({shown}); the "
                         "directory is replaced as a whole, so give an empty or new one, or one "
                         "that moveplan wrote")
    _probe(target, text)  # its old files are removed
    _probe(target.parent, text)  # the new set is built beside it


def _probe(directory: Path, given: str) -> None:
    """InputError unless a file can be created in ``directory`` (tried, not guessed)."""
    try:
        with tempfile.TemporaryFile(dir=directory):
            pass
    except OSError as error:
        raise InputError(f"cannot write into {str(directory)!r} (for {given!r}): "
                         f"{error.strerror or error}") from None


def _building_name(name: str) -> re.Pattern:
    return re.compile(rf"^\.{re.escape(name)}\.moveplan-(\d+)-")


def _remove_stale(parent: Path, name: str) -> None:
    """Remove the temporary directories beside ``name`` that processes no longer running left
    (killed before they could clean up)."""
    pattern = _building_name(name)
    try:
        entries = os.listdir(parent)
    except OSError:
        return
    for entry in entries:
        match = pattern.match(entry)
        if match is None or int(match.group(1)) == os.getpid():
            continue
        try:
            os.kill(int(match.group(1)), 0)
        except ProcessLookupError:
            shutil.rmtree(parent / entry, ignore_errors=True)
        except OSError:  # alive (someone else's): leave it
            pass


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _exchange(first: Path, second: Path) -> bool:
    """Swap two directories in one step (Linux's renameat2 with RENAME_EXCHANGE); False where
    the system or the file system cannot."""
    import ctypes
    import errno

    try:
        renameat2 = ctypes.CDLL(None, use_errno=True).renameat2
    except (OSError, AttributeError):
        return False
    at_cwd, exchange = -100, 2
    if renameat2(at_cwd, os.fsencode(first), at_cwd, os.fsencode(second), exchange) == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.ENOSYS, errno.EINVAL, errno.EOPNOTSUPP, errno.ENOTSUP):
        return False
    raise OSError(code, os.strerror(code), os.fspath(second))


def _replace_directory(new: Path, target: Path) -> Path | None:
    """Put ``new`` at ``target`` in one step; returns where the old set now is (to remove)."""
    if not target.exists():
        os.rename(new, target)
        return None
    if _exchange(new, target):
        return new
    old = new.with_name(new.name + "-old")
    os.rename(target, old)
    try:
        os.rename(new, target)
    except OSError:
        os.rename(old, target)  # the old set goes back
        raise
    return old


@contextmanager
def output_set(path: str | os.PathLike, *, command: str, robot: dict | None = None,
               robot_sha256: str | None = None) -> Iterator[Path]:
    """Yield a new directory to write a set of output files into; when the block ends without
    an error the set, with its manifest, replaces ``path`` as a whole (see the module
    docstring). On any error or Ctrl-C, ``path`` keeps its old set and the new one is removed.

    ``command``, ``robot`` (its robot file) and ``robot_sha256`` (its fingerprint,
    :func:`moveplan.robots.fingerprint`) go into the manifest. Raises InputError when ``path``
    cannot receive the set (:func:`check_output_set`, checked again before the swap).
    """
    from moveplan import __version__
    from moveplan.core.processes import deferred_interrupt

    check_output_set(path)
    target = Path(os.path.realpath(os.fspath(path)))
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        _remove_stale(target.parent, target.name)
        building = Path(tempfile.mkdtemp(prefix=f".{target.name}.moveplan-{os.getpid()}-",
                                         dir=target.parent))
        os.chmod(building, 0o777 & ~_umask())  # mkdtemp makes 0700; give the usual mode
    except OSError as error:
        raise _cannot_write(path, error) from None
    old = None
    try:
        yield building
        files = [{"name": item.relative_to(building).as_posix(), "bytes": item.stat().st_size,
                  "sha256": _sha256(item)}
                 for item in sorted(building.rglob("*")) if item.is_file()]
        write_json(building / MANIFEST, {
            "format": _SET_FORMAT, "format_version": _SET_VERSION, "command": command,
            "moveplan": __version__, "robot_sha256": robot_sha256, "robot": robot,
            "files": files})
        with deferred_interrupt():  # the swap and the clean-up are not cut in two
            check_output_set(path)  # nothing foreign appeared there meanwhile
            try:
                if target.is_dir():  # the directory keeps its mode (a shared folder's, say)
                    os.chmod(building, stat.S_IMODE(os.stat(target).st_mode))
                _fsync_path(building, directory=True)
                old = _replace_directory(building, target)
                _fsync_path(target.parent, directory=True)
                if old is not None:
                    shutil.rmtree(old)
            except OSError as error:
                raise _cannot_write(path, error) from None
    finally:
        for leftover in (building, old):
            if leftover is not None and leftover != target and leftover.exists():
                shutil.rmtree(leftover, ignore_errors=True)
