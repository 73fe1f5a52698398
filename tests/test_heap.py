"""moveplan.core.heap: freed memory stays in the heap while a map is built, and goes back after."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import threading

import pytest

from moveplan.core import heap

glibc = pytest.mark.skipif(heap._LIBC is None, reason="glibc's mallopt only")
# glibc's defaults, not thresholds a user set: the comparison below needs them
defaults = pytest.mark.skipif(
    any(k.startswith("MALLOC_") or k == "GLIBC_TUNABLES" for k in os.environ),
    reason="malloc settings in the environment")


@glibc
@defaults
def test_temporaries_do_not_fault_their_pages_in_again_inside_the_block():
    # a fresh process, so that glibc's own adaptive thresholds start where they always do:
    # three 320 kB temporaries per step, as one centred-form operation makes them
    script = textwrap.dedent("""
        import resource
        import numpy as np
        from moveplan.core.heap import retained_heap

        x = np.random.default_rng(0).standard_normal(40_000)

        def faults(steps=300):
            start = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
            for _ in range(steps):
                np.maximum(-x, x + 1.0) * x
            return resource.getrusage(resource.RUSAGE_SELF).ru_minflt - start

        outside = faults()
        with retained_heap():
            faults(5)  # the heap grows once
            inside = faults()
        print(outside, inside)
    """)
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         timeout=60, check=True).stdout.split()
    outside, inside = int(out[0]), int(out[1])
    assert outside > 1000  # (what the block is for: every step faults its pages in)
    assert inside < outside / 20


def test_the_block_nests_and_threads_share_it():
    errors = []

    def work():
        try:
            with heap.retained_heap(), heap.retained_heap():
                assert heap._depth >= 2 or heap._LIBC is None
        except AssertionError as error:  # pragma: no cover - reported below
            errors.append(error)

    threads = [threading.Thread(target=work) for _ in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert not errors
    assert heap._depth == 0


def test_an_error_inside_leaves_the_block():
    with pytest.raises(RuntimeError, match="inside"):
        with heap.retained_heap():
            raise RuntimeError("inside")
    assert heap._depth == 0
