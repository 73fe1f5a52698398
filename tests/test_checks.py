"""The one argument-check module (moveplan.core.checks) and the one 2 pi wrapper of pose steps
(moveplan.core.angles.wrap_steps), each against what a caller relies on."""

from __future__ import annotations

import math

import numpy as np
import pytest

from moveplan.core.angles import unwrap_near, wrap_steps
from moveplan.core.checks import check_whole, is_whole, short, shown
from moveplan.errors import FileFormatError, InputError, RobotDefinitionError


@pytest.mark.parametrize("value", [0, 7, -3, np.int64(5), np.uint8(2), 2**80])
def test_whole_numbers_of_python_and_numpy_are_whole(value):
    assert is_whole(value)
    assert check_whole(value, "n") == int(value) and type(check_whole(value, "n")) is int


@pytest.mark.parametrize("value", [True, False, np.bool_(True), 2.0, np.float64(3.0), "3",
                                   None, [1], 1 + 0j])
def test_anything_else_is_not_a_whole_number(value):
    assert not is_whole(value)
    with pytest.raises(InputError, match=r"^depth must be a whole number; got "):
        check_whole(value, "depth")


def test_the_bounds_are_said_as_given_or_from_low_and_high():
    with pytest.raises(InputError, match=r"^jobs must be a whole number >= 1; got int 0$"):
        check_whole(0, "jobs", 1)
    with pytest.raises(InputError, match=r"^n must be a whole number <= 4; got int 5$"):
        check_whole(5, "n", high=4)
    with pytest.raises(InputError, match=r"^n must be a whole number in \[1, 4\]; got int 5$"):
        check_whole(5, "n", 1, 4)
    with pytest.raises(InputError, match=r"chart must be a whole number in \[0, 8\); got int 8"):
        check_whole(8, "chart", 0, 7, "in [0, 8)")
    assert check_whole(1, "n", 1, 4) == 1 and check_whole(4, "n", 1, 4) == 4


@pytest.mark.parametrize("error", [FileFormatError, RobotDefinitionError])
def test_a_file_s_value_raises_the_file_s_error(error):
    with pytest.raises(error, match=r"legs\[0\]\.sides must be a whole number"):
        check_whole("8", "legs[0].sides", error=error)


def test_a_long_value_is_quoted_short():
    assert short("x" * 100, 20) == repr("x" * 100)[:17] + "..."
    assert len(short(list(range(1000)))) == 60
    assert short(3) == "3"
    assert shown("fivebar") == "str 'fivebar'"
    with pytest.raises(InputError) as info:
        check_whole(list(range(1000)), "depth")
    assert len(str(info.value)) < 100


def test_wrapped_steps_take_the_short_way_on_periodic_columns_only():
    rng = np.random.default_rng(3)
    steps = rng.uniform(-40.0, 40.0, (2000, 3))
    periodic = np.array([True, False, True])
    wrapped = wrap_steps(steps, periodic)
    assert wrapped is not steps and np.array_equal(wrapped[:, 1], steps[:, 1])
    # independent: the periodic entries lie in [-pi, pi) and differ from the step by whole
    # turns (to a few ulps of the step: the remainder rounds)
    turns = (steps[:, periodic] - wrapped[:, periodic]) / (2 * math.pi)
    assert np.all((wrapped[:, periodic] >= -math.pi) & (wrapped[:, periodic] < math.pi))
    assert np.allclose(turns, np.round(turns), rtol=0, atol=1e-13)
    # a step already within half a turn comes back within the rounding of (x + pi) - pi
    small = rng.uniform(-3.0, 3.0, (100, 3))
    assert np.all(np.abs(wrap_steps(small, periodic) - small) <= 2 * np.spacing(2 * np.pi))


def test_the_certified_path_s_short_way_is_its_former_formula_bit_for_bit():
    """certify.path unwraps a path's periodic steps with unwrap_near(step, 0): the same floats
    as the step - 2 pi round(step / 2 pi) it wrote by hand before (the proofs do not move)."""
    rng = np.random.default_rng(4)
    step = np.concatenate([rng.uniform(-60.0, 60.0, 10000), np.arange(-9, 10) * np.pi,
                           [0.0, -0.0, np.nextafter(np.pi, 0.0), np.nextafter(-np.pi, 0.0)]])
    before = step - 2 * np.pi * np.round(step / (2 * np.pi))
    assert np.array_equal(unwrap_near(step, 0.0).view(np.int64), before.view(np.int64))
