"""certify_path's number arguments (issue 12): max_step is a finite positive real number (numpy
scalars too, not a bool or a text) of at least path length / MAX_STEPS, so that no value makes the
path astronomically many steps; tolerance and max_rounds likewise. Everything else is an
InputError that says what is allowed, never a TypeError, OverflowError or MemoryError."""

from __future__ import annotations

import numpy as np
import pytest

from moveplan.certify import MAX_STEPS, certify_path
from moveplan.errors import InputError
from moveplan.robots import load_robot

CD = np.array([[4.0, 6.0], [10.0, 4.0]])  # length sqrt(40) = 6.32


@pytest.fixture(scope="module")
def robot():
    return load_robot("fivebar")


@pytest.mark.parametrize("max_step", [5e-324, 2.220446049250313e-16, 1e-12, 1e-6])
def test_a_max_step_giving_too_many_steps_is_refused_with_the_allowed_range(robot, max_step):
    with pytest.raises(InputError, match=r"max_step must lie in \[6\.33e-06, inf\)") as info:
        certify_path(robot, CD, max_step=max_step)
    assert f"{MAX_STEPS:,} steps" in str(info.value)


def test_the_stated_lower_bound_is_accepted(robot, monkeypatch):
    import moveplan.certify.path

    monkeypatch.setattr(moveplan.certify.path, "MAX_STEPS", 1000)  # (a million steps take 4 GB)
    with pytest.raises(InputError, match=r"\[0\.00633, inf\)"):
        certify_path(robot, CD, max_step=0.0063, collisions=False)
    cert = certify_path(robot, CD, max_step=0.00633, collisions=False)
    steps = np.diff(cert.t) * cert.path_length
    assert cert.feasible and len(steps) == 1000  # ceil(6.3246 / 0.00633) equal steps
    assert steps.max() <= 0.00633 * (1 + 1e-12)


@pytest.mark.parametrize("max_step", ["0.1", True, np.True_, 10**400, -(10**400), 1 + 0j,
                                      [0.1], np.array(0.1)])
def test_texts_bools_huge_integers_and_arrays_are_input_errors(robot, max_step):
    with pytest.raises(InputError, match="max_step must be a"):
        certify_path(robot, CD, max_step=max_step)


@pytest.mark.parametrize("max_step", [np.float32(0.5), np.float64(0.5), np.int64(1), 2**64, 3])
def test_numpy_scalars_and_large_finite_numbers_are_accepted(robot, max_step):
    assert certify_path(robot, CD, max_step=max_step, collisions=False).feasible


@pytest.mark.parametrize("options", [{"tolerance": "1e-9"}, {"tolerance": True},
                                     {"tolerance": 10**400}, {"max_rounds": True},
                                     {"max_rounds": "60"}])
def test_tolerance_and_max_rounds_of_the_wrong_type_are_input_errors(robot, options):
    with pytest.raises(InputError):
        certify_path(robot, CD, **options)


def test_a_single_pose_takes_any_positive_max_step(robot):
    assert certify_path(robot, CD[:1], max_step=5e-324, collisions=False).feasible
