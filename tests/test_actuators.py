"""Torque and torque-rate limits: clipped and flagged."""

import math

import numpy as np
import pytest

from pp_pin.actuators import Actuators
from pp_pin.exceptions import InfeasibleSpecificationError


def test_effort_limit_clips_and_flags():
    drive = Actuators(effort_limit=(10.0, 5.0)).drive(np.array([100.0, 100.0]), 1e-3)
    out = drive.apply(np.array([12.0, -3.0]))
    np.testing.assert_array_equal(out.torque, [10.0, -3.0])
    assert out.effort_limited and not out.rate_limited
    out = drive.apply(np.array([1.0, -3.0]))
    assert not out.effort_limited


def test_default_is_the_urdf_limit():
    drive = Actuators().drive(np.array([2.0, 3.0]), 1e-3)
    out = drive.apply(np.array([-5.0, 5.0]))
    np.testing.assert_array_equal(out.torque, [-2.0, 3.0])


def test_rate_limit_bounds_the_change_per_period_but_not_the_first_sample():
    drive = Actuators(effort_limit=math.inf, rate_limit=1000.0).drive(np.zeros(1), 1e-3)
    first = drive.apply(np.array([50.0]))
    assert first.torque[0] == 50.0 and not first.rate_limited
    steps = [drive.apply(np.array([60.0])) for _ in range(12)]
    np.testing.assert_allclose([s.torque[0] for s in steps], np.minimum(51.0 + np.arange(12), 60.0))
    assert [s.rate_limited for s in steps] == [True] * 9 + [False] * 3


def test_zero_urdf_limit_needs_an_explicit_limit():
    with pytest.raises(
        InfeasibleSpecificationError, match="include a zero: set actuator effort_limit"
    ):
        Actuators().drive(np.array([1.0, 0.0]), 1e-3)


def test_wrong_size_is_named():
    with pytest.raises(InfeasibleSpecificationError) as info:
        Actuators(effort_limit=(1.0, 2.0)).drive(np.ones(3), 1e-3)
    assert str(info.value) == "actuator effort_limit: expected a scalar or 3 values, got (1.0, 2.0)"
