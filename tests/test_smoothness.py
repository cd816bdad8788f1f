"""The smoothness checks on synthetic commands: what rings, what does not, and the limits."""

import math

import numpy as np
import pytest

from pp_pin.actuators import DriveLimits
from pp_pin.drive_profiles import GENERIC
from pp_pin.simulation import smoothness
from pp_pin.simulation.smoothness import assess, reversals, window_share

PERIOD = 1e-3  # [s]
TIMES = np.arange(0.0, 2.0, PERIOD)


def limits(effort=10.0, rate=math.inf, action="clip", acceleration=math.inf, jerk=math.inf):
    def per_joint(value):
        return np.full(2, value, dtype=float)

    return DriveLimits(
        GENERIC,
        per_joint(effort),
        per_joint(rate),
        action,
        per_joint(math.inf),
        per_joint(acceleration),
        per_joint(jerk),
    )


def run(command, dq=None, **kwargs):
    dq = np.zeros_like(command) if dq is None else dq
    return assess(TIMES, command, dq, ("a", "b"), limits(**kwargs))


def smooth():
    """Half the effort limit at 1.5 Hz on joint a, a slow ramp on joint b [N m]."""
    return np.column_stack([5.0 * np.sin(2 * math.pi * 1.5 * TIMES), 0.5 * TIMES])


def test_a_smooth_command_never_reverses_even_at_its_extrema():
    command = smooth()  # steps of at most 0.05 N m per period, under 1 % of 10 N m
    assert not reversals(command, np.full(2, 0.1)).any()
    figures, failures = run(command)
    assert failures == [] and figures["max_reversal_share"] == [0.0, 0.0]


@pytest.mark.parametrize("frequency", [60.0, 125.0, 250.0])  # [Hz]
def test_a_limit_cycle_reverses_on_twice_its_frequency_over_the_sampling_rate(frequency):
    command = smooth()
    command[:, 1] += 1.0 * np.sign(np.sin(2 * math.pi * frequency * TIMES + 0.1))
    share = reversals(command, np.full(2, 0.1))[:, 1].mean()
    assert share == pytest.approx(2 * frequency * PERIOD, rel=0.05)  # a square wave
    figures, failures = run(command)
    (failure,) = failures
    assert failure.status == "ringing" and failure.joint == "b"
    assert failure.figure > smoothness.RINGING_SHARE
    # the first window over the threshold ends where the share first exceeds it
    assert failure.t == pytest.approx(
        smoothness.RINGING_SHARE / (2 * frequency * PERIOD) * 0.1, abs=0.02
    )
    assert "joint 'b' command rings" in failure.describe() and "threshold 10%" in failure.describe()


def test_chatter_below_the_reversal_step_does_not_ring_and_above_it_does():
    rng = np.random.default_rng(7)
    command = smooth()
    noise = rng.standard_normal(len(TIMES))
    command[:, 0] += 0.02 * noise  # steps of ~0.03 N m, below 1 % of 10 N m
    assert run(command)[1] == []
    command[:, 0] += 0.2 * noise  # steps of ~0.3 N m
    figures, (failure,) = run(command)
    assert failure.joint == "a" and failure.figure > smoothness.RINGING_SHARE
    assert figures["max_reversal_share"][0] > 0.5  # white noise: about 2/3 reverse


def test_a_burst_shorter_than_the_window_still_counts_as_it_would_at_length():
    command = smooth()
    burst = (TIMES > 1.0) & (TIMES < 1.0 + smoothness.RINGING_WINDOW)
    command[burst, 1] += np.where(np.arange(burst.sum()) % 2, 1.0, -1.0)
    (failure,) = run(command)[1]
    assert failure.status == "ringing" and 1.0 < failure.t < 1.0 + smoothness.RINGING_WINDOW


def test_the_share_is_that_of_a_full_window():
    flags = np.zeros((10, 1), bool)
    flags[[1, 2, 7]] = True
    np.testing.assert_allclose(
        window_share(flags, 4)[:, 0], [0, 0.25, 0.5, 0.5, 0.5, 0.25, 0, 0.25, 0.25, 0.25]
    )


def test_the_rate_fails_only_a_drive_that_stops_at_it():
    command = smooth()  # peak rate 5 x 2 pi x 1.5 = 47 N m/s
    figures, failures = run(command, rate=40.0, action="clip")
    assert failures == [] and figures["peak_rate"][0] == pytest.approx(47.1, rel=0.01)
    (failure,) = run(command, rate=40.0, action="stop")[1]
    assert failure.status == "torque_rate_exceeded" and failure.joint == "a"
    assert failure.threshold == 40.0 and failure.figure > 40.0
    assert "above its limit 40 N m/s at t = " in failure.describe()
    assert run(command, rate=50.0, action="stop")[1] == []


def test_acceleration_and_jerk_of_the_joints_at_the_samples():
    # θ̇ = sin(ω t): θ̈ peaks at ω, its jerk at ω² [rad/s^2, rad/s^3]
    omega = 2 * math.pi * 2.0
    dq = np.column_stack([np.sin(omega * TIMES), np.zeros_like(TIMES)])
    figures, failures = run(smooth(), dq)
    assert failures == []
    assert figures["peak_acceleration"][0] == pytest.approx(omega, rel=1e-3)
    assert figures["peak_jerk"][0] == pytest.approx(omega**2, rel=1e-2)
    statuses = {f.status: f for f in run(smooth(), dq, acceleration=10.0, jerk=100.0)[1]}
    assert set(statuses) == {"acceleration_limit_exceeded", "jerk_limit_exceeded"}
    assert statuses["acceleration_limit_exceeded"].figure > 10.0
    assert "rad/s^3" in statuses["jerk_limit_exceeded"].describe()
    assert run(smooth(), dq, acceleration=13.0, jerk=160.0)[1] == []


def test_the_first_samples_and_the_startup_window_are_not_checked():
    command = smooth()
    command[1, 0] += 3.0  # the controller's first command, a step from the drives' hold
    assert run(command, rate=100.0, action="stop")[1] == []
    late = limits(rate=100.0, action="stop")
    command[300, 0] += 3.0
    assert assess(TIMES, command, np.zeros_like(command), ("a", "b"), late, 0.5)[1] == []


def test_a_run_that_ended_early_is_checked_up_to_its_last_finite_command():
    command = smooth()
    command[1000, 1] += np.nan
    command[1001:, 1] += np.where(np.arange(len(TIMES) - 1001) % 2, 5.0, -5.0)
    figures, failures = run(command)
    assert failures == [] and figures["checked"]
