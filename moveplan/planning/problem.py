"""One configured OMPL problem: the (X, q) space of a chart, its checks, start, goal, planner.

:func:`moveplan.planning.plan` and the planner benchmark both build their OMPL problems with
:class:`PlanningProblem`, so the wiring is written once: the validity of a state is the validity
of its pose X (q follows from X in the chart's working mode), an edge is checked as the straight
segment in X in one batch (the closed-form projection keeps X), start and goal are single
states (anchored for atlas and tangent-bundle spaces), valid states are drawn from the aspect's
leaves and KPIECE's grid is over X (:mod:`moveplan.planning.sampler`, unless
``sampler="uniform"``), and exceptions raised in a callback are kept and re-raised in Python
instead of crossing into C++. This module also names OMPL's planners and seeds its random
number generator.

Callbacks catch ``Exception`` only: a KeyboardInterrupt (Ctrl-C) raised in a callback goes
through OMPL's ``solve()`` at once and ends the program.
"""

from __future__ import annotations

import functools
import math
import time as _time
import weakref

import numpy as np

from moveplan.core.checks import check_whole
from moveplan.errors import InputError, PlanningError
from moveplan.planning.space import ConstrainedProblem, ompl_modules

__all__ = ["MAX_TIME", "SEED_RANGE", "PlanningProblem", "check_sampler", "check_seed",
           "check_time", "planner_class", "planner_names", "seed_ompl"]

#: seeds OMPL takes: 32-bit, and 0 is ignored by ompl::RNG::setSeed
SEED_RANGE = (1, 2**32 - 1)
#: share of the aspect sampler's states drawn from the route's corridor when one is given
CORRIDOR_SHARE = 0.75


#: the longest time limit of one solve, in seconds (about 11.5 days): OMPL's timed termination
#: condition overflows on larger ones and stops at once, which would read as a timeout
MAX_TIME = 1e6


def check_time(value, what: str = "time") -> float:
    """``value`` as a float when it is a number of seconds in (0, MAX_TIME]; InputError
    otherwise (bools, text, NaN, inf and ints too large for a float included)."""
    ok = not isinstance(value, (bool, np.bool_)) and isinstance(
        value, (int, float, np.integer, np.floating))
    try:
        ok = ok and math.isfinite(float(value)) and 0 < value <= MAX_TIME
    except OverflowError:
        ok = False
    if not ok:
        shown = repr(value) if len(repr(value)) <= 40 else repr(value)[:37] + "..."
        raise InputError(f"{what} must be a number of seconds in (0, {MAX_TIME:g}]; got {shown}")
    return float(value)


def planner_names() -> list[str]:
    """Names of the geometric planners this OMPL offers."""
    import ompl

    _, og, _ = ompl_modules()
    base = ompl.base.Planner
    return sorted(name for name, cls in vars(og).items()
                  if isinstance(cls, type) and issubclass(cls, base) and name != "Planner"
                  and not name.startswith("_"))


def planner_class(name: str):
    """The ompl.geometric planner class called ``name``; PlanningError for any other name."""
    _, og, _ = ompl_modules()
    if isinstance(name, str) and name in planner_names():
        return getattr(og, name)
    raise PlanningError(f"unknown planner {name!r}; allowed: {', '.join(planner_names())}")


def check_seed(seed) -> int:
    """``seed`` as an int within :data:`SEED_RANGE`; InputError otherwise."""
    low, high = SEED_RANGE
    return check_whole(seed, "seed", low, high,
                       f"from {low} to {high} (OMPL's seeds are 32-bit; 0 is ignored)")


def seed_ompl(seed: int | None) -> bool:
    """Seed OMPL's RNG now (every planner made afterwards draws from it); returns whether a
    seed was given, i.e. whether what follows is reproducible.

    OMPL applies a new seed at any time, also after planners have run in this process
    (tests/test_process.py checks it); it logs an error saying otherwise, which is silenced.
    """
    if seed is None:
        return False
    seed = check_seed(seed)
    _, _, ou = ompl_modules()
    level = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_NONE)  # "Random number generation already started": not so here
    try:
        ou.RNG.setSeed(seed)
    finally:
        ou.setLogLevel(level)
    return True


@functools.cache
def _edge_validator_class():
    """The motion validator class, defined once (OMPL is imported on first use only)."""
    ob, _, _ = ompl_modules()

    class EdgeValidator(ob.MotionValidator):
        """Checks a whole edge as one batch: the straight segment in X (projection keeps X)."""

        def __init__(self, si, n: int, validity, errors: list) -> None:
            super().__init__(si)
            self.n = n
            self.validity = validity
            self.errors = errors

        def checkMotion(self, s1, s2, *rest):
            try:
                n = self.n
                a = np.array([s1[i] for i in range(n)])
                b = np.array([s2[i] for i in range(n)])
                return self.validity.segment(a, b)
            except Exception as error:  # an exception must not cross into C++
                self.errors.append(error.with_traceback(None))
                return False

    return EdgeValidator


def check_sampler(name) -> str:
    """``name`` when it is a sampler :class:`PlanningProblem` knows; PlanningError otherwise."""
    from moveplan.planning.sampler import SAMPLERS

    if not isinstance(name, str) or name not in SAMPLERS:
        raise PlanningError(f"unknown sampler {name!r}; allowed: {', '.join(SAMPLERS)}")
    return name


class PlanningProblem:
    """A configured OMPL problem inside one chart, ready to solve or to benchmark.

    Parameters
    ----------
    robot:
        The manipulator.
    working_mode:
        The chart's working mode (sign vector).
    validity:
        The chart's (or aspect's) validity: ``valid(X)`` -> (N,) bool for poses (N, n) and
        ``segment(a, b)`` -> bool for a straight segment of poses, e.g. an
        :class:`~moveplan.planning.validity.AspectValidity`.
    start, goal:
        Configurations (X, q) as 2n-vectors; q in ``working_mode``.
    space:
        ``projected`` (default), ``atlas`` or ``tangent``.
    planner:
        Name of an ``ompl.geometric`` planner, or None to set one later.
    name:
        Names the problem in error messages (and a benchmark experiment).
    sampler:
        ``"aspect"`` (default): the space information allocates
        :func:`~moveplan.planning.sampler.aspect_sampler` valid-state samplers (drawing from
        the leaves of ``validity``'s aspect, which must be an AspectValidity) and the space's
        default projection is the pose X with cells sized from the map's leaves. ``"uniform"``:
        OMPL's own valid-state sampler and default projection.
    corridor:
        Leaves of the map (e.g. a route's, :func:`~moveplan.planning.route.aspect_corridor`)
        from which the aspect sampler draws ``CORRIDOR_SHARE`` of its states.

    Attributes: ``setup`` (the ``og.SimpleSetup``), ``constrained`` (the
    :class:`~moveplan.planning.space.ConstrainedProblem`), ``si``. Every callback lives as long
    as this object: keep it while OMPL runs.
    """

    def __init__(self, robot, working_mode, validity, start, goal, space: str = "projected",
                 planner: str | None = None, name: str = "", sampler: str = "aspect",
                 corridor=None) -> None:
        _, og, _ = ompl_modules()
        self.robot = robot
        self.n = n = robot.dof
        self.name = name
        self.validity = validity
        self.constrained = ConstrainedProblem(robot, working_mode, space)
        self.errors: list[Exception] = []
        errors = self.errors

        # called once per state from C++: a pose as Python floats, no numpy on the way
        valid_pose = getattr(validity, "valid_pose", None) or (
            lambda x: bool(validity.valid(np.array([x]))[0]))
        indices = range(n)

        def is_valid(state) -> bool:
            try:
                return valid_pose([state[i] for i in indices])
            except Exception as error:  # an exception must not cross into C++
                errors.append(error.with_traceback(None))
                return False

        si = self.constrained.si
        self._is_valid = is_valid
        self._motion = _edge_validator_class()(si, n, validity, errors)
        si.setStateValidityChecker(is_valid)
        si.setMotionValidator(self._motion)
        self.sampler = check_sampler(sampler)
        self.samplers: list = []  # every sampler OMPL allocated, kept alive with the problem
        self.projection = None
        if sampler == "aspect":
            self._aspect_sampling(validity, np.asarray(start, float), np.asarray(goal, float),
                                  corridor)
        self.setup = og.SimpleSetup(si)
        self._start = self.constrained.state(start)
        self._goal = self.constrained.state(goal)
        self.constrained.anchor(self._start)
        self.constrained.anchor(self._goal)
        # one goal state: a goal region with several states makes PRM sample it from a second
        # thread, which deadlocks on the GIL held by solve()
        self.setup.setStartAndGoalStates(self._start, self._goal)
        if self.projection is not None:
            # a wrapper space's setup replaces its projections by a wrapper of the ambient
            # space's: set the space up first, then make the pose projection its default
            # (planners read it in their own setup)
            si.setup()
            self.constrained.space.registerDefaultProjection(self.projection)
        if planner is not None:
            self.set_planner(planner)

    def _aspect_sampling(self, validity, start: np.ndarray, goal: np.ndarray,
                         corridor) -> None:
        """Valid states drawn from the aspect's leaves, and KPIECE's grid over X."""
        from moveplan.planning.sampler import aspect_region, aspect_sampler, pose_projection

        ob, _, ou = ompl_modules()
        if getattr(validity, "map", None) is None or getattr(validity, "aspect", None) is None:
            raise PlanningError("sampler 'aspect' needs the validity of an aspect of a map (an "
                                "AspectValidity); use sampler='uniform' for any other validity")
        n = self.n
        region = aspect_region(validity.map, validity.aspect)
        space = self.constrained.space
        bounds = self.constrained.ambient.getBounds()
        low = [bounds.low[i] for i in range(n)]
        high = [bounds.high[i] for i in range(n)]
        self.projection = pose_projection(space, n, region.cell_sizes, low, high)
        if region.empty:  # no leaf to draw from: OMPL's own valid-state sampler stays
            return
        ends = np.stack([start[:n], goal[:n]])
        shift = region.lift_shift(start[:n], start[n:])
        seed = ou.RNG().uniformInt(1, 2**30)  # follows OMPL's seed
        errors = self.errors
        lane = None if corridor is None else region.corridor(corridor)
        # the space information keeps this allocator: a strong reference from it back to the
        # problem (which holds the space information) would be a cycle through C++ that
        # Python's collector cannot see, and nanobind reports it as leaked at exit
        owner = weakref.ref(self)

        def allocate(si):
            problem = owner()
            if problem is None:  # the problem is gone: OMPL's own sampler
                return ob.UniformValidStateSampler(si)
            samplers = problem.samplers
            try:
                sampler = aspect_sampler(si, region, validity, problem.constrained.write, ends,
                                         shift, seed + len(samplers), errors, lane,
                                         CORRIDOR_SHARE)
            except Exception as error:  # an exception must not cross into C++
                errors.append(error.with_traceback(None))
                # OMPL's uniform valid-state sampler (a ConstrainedValidStateSampler made in
                # Python aborts the process when OMPL uses it)
                sampler = ob.UniformValidStateSampler(si)
            samplers.append(sampler)
            return sampler

        self.si.setValidStateSamplerAllocator(allocate)

    @property
    def si(self):
        """The constrained space information."""
        return self.constrained.si

    def new_planner(self, name: str):
        """A new ``ompl.geometric`` planner called ``name`` on this problem's space."""
        return planner_class(name)(self.si)

    def set_planner(self, name: str) -> None:
        """Plan with a new planner called ``name`` from the next :meth:`solve` on."""
        self.setup.setPlanner(self.new_planner(name))

    def solve(self, time_limit: float) -> tuple[bool, float]:
        """Set up and run the planner for at most ``time_limit`` seconds.

        Returns (whether an exact solution was found, seconds spent in OMPL's solve). A failed
        callback raises PlanningError.
        """
        ob, _, _ = ompl_modules()
        self.setup.setup()
        t0 = _time.perf_counter()
        status = self.setup.solve(ob.timedPlannerTerminationCondition(float(time_limit)))
        elapsed = _time.perf_counter() - t0
        self.check_callbacks()
        return bool(status) and self.setup.haveExactSolutionPath(), elapsed

    def check_callbacks(self) -> None:
        """Raise PlanningError when a validity or constraint callback failed during a solve."""
        where = f" in {self.name}" if self.name else ""
        if self.errors:
            raise PlanningError(f"a validity callback failed{where}: {self.errors[0]!r}")
        if self.constrained.constraint.error is not None:
            raise PlanningError(f"the constraint callback failed{where}: "
                                f"{self.constrained.constraint.error!r}")

    def solution_path(self):
        """A copy of the solution path (``og.PathGeometric``), safe from the next solve."""
        _, og, _ = ompl_modules()
        return og.PathGeometric(self.setup.getSolutionPath())

    def path_array(self, path=None) -> np.ndarray:
        """(M, 2n) array of ``path`` (default: the solution path), copied out of OMPL."""
        path = self.solution_path() if path is None else path
        return self.constrained.to_numpy(path.getStates())
