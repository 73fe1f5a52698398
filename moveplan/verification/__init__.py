"""Verify a box of poses: proven in one chart, refuted with a counterexample, or undecided.

``box`` holds :func:`verify`, :func:`largest_box` and their result :class:`Verification`;
``search`` the bisection behind them; ``tolerance`` the same questions for every design
of a box of designs (:func:`verify_designs`, :func:`largest_box_designs`). At six degrees
of freedom, where no global aspect map is built, this is how a workspace is proven free of
singularity, limits and collisions.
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
from moveplan.verification.tolerance import (
    DesignVerification,
    largest_box_designs,
    verify_designs,
)

__all__ = ["STATUSES", "ChartCheck", "Counterexample", "DesignVerification", "Verification",
           "check_box", "largest_box", "largest_box_designs", "verify", "verify_designs"]
