"""Certify a Cartesian path: proven feasible in one chart, or the first violation located.

``path`` holds :func:`certify_path` and its results; ``search`` the proof search behind it.
"""

from moveplan.certify.path import (
    MAX_STEPS,
    REASONS,
    Certificate,
    ChartVerdict,
    Violation,
    certify_path,
    unwrap_path,
)

__all__ = ["Certificate", "ChartVerdict", "MAX_STEPS", "REASONS", "Violation", "certify_path",
           "unwrap_path"]
