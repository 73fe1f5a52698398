"""Verify a box of poses: proven in one chart, refuted with a counterexample, or undecided.

``box`` holds :func:`verify`, :func:`largest_box` and their result :class:`Verification`;
``search`` the bisection behind them. At six degrees of freedom, where no global aspect map is
built, this is how a workspace is proven free of singularity, limits and collisions.
"""

from moveplan.verification.box import (
    STATUSES,
    ChartCheck,
    Counterexample,
    Verification,
    check_box,
    largest_box,
    verify,
)

__all__ = ["STATUSES", "ChartCheck", "Counterexample", "Verification", "check_box",
           "largest_box", "verify"]
