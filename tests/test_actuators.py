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


def test_effort_limit_is_symmetric_and_per_joint():
    drive = Actuators(effort_limit=(10.0, 5.0, 2.0)).drive(np.full(3, 100.0), 1e-3)
    cases = [  # command, applied, limited
        ([-12.0, 3.0, 0.0], [-10.0, 3.0, 0.0], True),
        ([9.0, -6.0, 1.0], [9.0, -5.0, 1.0], True),
        ([0.0, 0.0, -2.5], [0.0, 0.0, -2.0], True),
        ([-10.0, 5.0, -2.0], [-10.0, 5.0, -2.0], False),  # at the limit is not beyond it
        ([-9.0, -4.0, 1.5], [-9.0, -4.0, 1.5], False),
    ]
    for command, applied, limited in cases:
        out = drive.apply(np.array(command))
        np.testing.assert_array_equal(out.torque, applied)
        assert out.effort_limited is limited and out.rate_limited is False, command


def test_rate_limit_is_symmetric_per_joint_and_relative_to_the_applied_torque():
    # 2000 N m/s at 1 ms: 2 N m per period on joint 1, unlimited on joint 2
    drive = Actuators(effort_limit=10.0, rate_limit=(2000.0, math.inf)).drive(np.ones(2), 1e-3)
    out = drive.apply(np.array([50.0, -50.0]))  # first sample: only the torque limit
    np.testing.assert_array_equal(out.torque, [10.0, -10.0])
    assert out.effort_limited and not out.rate_limited
    out = drive.apply(np.array([-50.0, 50.0]))  # from the applied 10, not the command 50
    np.testing.assert_array_equal(out.torque, [8.0, 10.0])
    assert out.rate_limited and out.effort_limited
    out = drive.apply(np.array([7.0, 3.0]))  # within 2 N m of 8: no limit active
    np.testing.assert_array_equal(out.torque, [7.0, 3.0])
    assert not out.rate_limited and not out.effort_limited
    out = drive.apply(np.array([3.0, 3.0]))
    np.testing.assert_array_equal(out.torque, [5.0, 3.0])
    assert out.rate_limited and not out.effort_limited


def test_a_non_finite_command_is_refused():
    drive = Actuators().drive(np.array([2.0, 3.0]), 1e-3)
    with pytest.raises(ValueError, match="must be finite"):
        drive.apply(np.array([np.nan, 0.0]))


@pytest.mark.parametrize("value", [0.0, -1.0, math.nan, (1.0, 0.0)])
def test_limits_must_be_positive(value):
    with pytest.raises(InfeasibleSpecificationError, match="must be > 0"):
        Actuators(effort_limit=value)
    with pytest.raises(InfeasibleSpecificationError, match="must be > 0"):
        Actuators(rate_limit=value)
