"""Progress on stderr for the steps that take more than a moment: tqdm bars, terminal only.

Every long step of the command line (building an aspect map, writing its GeoJSON and figures,
the benchmark's cells, the demo's steps) shows a bar through :func:`progress_bar` or
:func:`stage`. Both are silent when the caller turns progress off (``--quiet``) and whenever
stderr is not a terminal, so that redirected or captured runs print nothing unasked there.
"""

from __future__ import annotations

import contextlib
import sys
import threading
from collections.abc import Iterator

__all__ = ["progress_bar", "shows_progress", "stage"]

#: seconds between redraws of a bar that has no count (its elapsed time moves on)
TICK = 0.5


def shows_progress(enabled: bool = True) -> bool:
    """Whether a bar would show: progress is asked for and stderr is a terminal."""
    if not enabled:
        return False
    try:
        return bool(sys.stderr.isatty())
    except (AttributeError, ValueError):  # no stderr, or a closed one
        return False


def progress_bar(enabled: bool = True, *, desc: str, unit: str = "", total: int | None = None,
                 leave: bool = False, **options):
    """A tqdm bar on stderr, or None when progress is off or stderr is not a terminal.

    ``unit`` names what is counted ("cells", "evals"); ``total`` gives the bar its length and
    its ETA. The bar disappears when closed unless ``leave``.
    """
    if not shows_progress(enabled):
        return None
    from tqdm import tqdm

    return tqdm(desc=desc, unit=f" {unit}" if unit else "it", total=total, leave=leave,
                file=sys.stderr, dynamic_ncols=True, **options)


@contextlib.contextmanager
def stage(enabled: bool, desc: str) -> Iterator[None]:
    """Show ``desc`` and its running time while the ``with`` block runs (a step with nothing to
    count, such as drawing figures); nothing when progress is off or stderr is no terminal."""
    bar = progress_bar(enabled, desc=desc, bar_format="{desc} ({elapsed})")
    if bar is None:
        yield
        return
    done = threading.Event()

    def tick() -> None:
        while not done.wait(TICK):
            bar.refresh()

    ticker = threading.Thread(target=tick, name="moveplan-progress", daemon=True)
    ticker.start()
    try:
        yield
    finally:
        done.set()
        ticker.join()
        bar.close()
