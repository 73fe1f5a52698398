"""Keep freed memory in the process heap while a batch computation runs (glibc only).

The interval enclosures of :mod:`moveplan.geometry.charts` work on (rows,) arrays of a few hundred
kB that live for one operation each. With glibc's defaults, freeing them leaves more than the trim
threshold free at the top of the heap, which glibc hands back to the kernel, so that the next
operation's arrays fault their pages in again: on the certified five-bar map that was about
60,000 page faults per build and 10-15 % of its time (``benchmarks/certified.py``).

:func:`retained_heap` raises the trim threshold (and fixes the mmap threshold at 32 MB, the
ceiling glibc's own adaptive threshold reaches) for as long as it is entered, then hands the
free memory back with ``malloc_trim(0)`` and leaves the trim threshold at 64 MB: the state
glibc's adaptive scheme reaches by itself once a 32 MB array has been freed. Peak memory grows
a little, since blocks under 32 MB now come from the heap, where they fragment more than mapped
ones: 263 MiB instead of 242 MiB for the five-bar demo map, 1.67 GB instead of 1.64 GB for the
3-RPR's at depth 8. Elsewhere than glibc (macOS, musl) it does nothing.
"""

from __future__ import annotations

import contextlib
import ctypes
import sys
import threading
from collections.abc import Iterator

__all__ = ["retained_heap"]

_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3  # glibc's mallopt parameters
_MMAP = 32 << 20  # arrays below this come from the heap (glibc's adaptive ceiling)
_TRIM_DURING = 1 << 30  # free memory kept at the heap top while entered
_TRIM_AFTER = 2 * _MMAP  # glibc's own trim threshold at that mmap threshold


def _glibc():
    if not sys.platform.startswith("linux"):
        return None
    try:
        libc = ctypes.CDLL(None)
        mallopt, trim = libc.mallopt, libc.malloc_trim
        libc.gnu_get_libc_version  # noqa: B018 (glibc only: musl's mallopt is a stub)
    except (OSError, AttributeError):
        return None
    mallopt.argtypes, mallopt.restype = [ctypes.c_int, ctypes.c_int], ctypes.c_int
    trim.argtypes, trim.restype = [ctypes.c_size_t], ctypes.c_int
    return mallopt, trim


_LIBC = _glibc()
_lock = threading.Lock()
_depth = 0


@contextlib.contextmanager
def retained_heap() -> Iterator[None]:
    """Within the block, freed memory stays in the heap for the next allocation; on leaving
    the outermost block it is returned to the system. Reentrant and thread-safe (the setting
    is process-wide: it lasts while any thread is inside)."""
    global _depth
    if _LIBC is None:
        yield
        return
    mallopt, trim = _LIBC
    with _lock:
        _depth += 1
        if _depth == 1:
            mallopt(_M_MMAP_THRESHOLD, _MMAP)
            mallopt(_M_TRIM_THRESHOLD, _TRIM_DURING)
    try:
        yield
    finally:
        with _lock:
            _depth -= 1
            if _depth == 0:
                mallopt(_M_TRIM_THRESHOLD, _TRIM_AFTER)
                trim(0)
