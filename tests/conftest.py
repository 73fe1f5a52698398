"""Shared test configuration."""

from __future__ import annotations

import os
import sys

import matplotlib

matplotlib.use("Agg")

_STATUS: list[int] = [0]


def pytest_sessionfinish(session, exitstatus):
    _STATUS[0] = int(exitstatus)


def pytest_unconfigure(config):
    # OMPL's nanobind bindings print "leaked instances" reports at interpreter shutdown: noise
    # that would bury pytest's closing line. Once the summary is printed, leave without it.
    if "ompl" in sys.modules:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(_STATUS[0])
