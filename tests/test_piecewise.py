"""The piecewise reference: breakpoints joined by minimum-jerk ramps, C² everywhere."""

import numpy as np
import pytest

from pp_pin.trajectories import Piecewise

H = 1e-6  # finite-difference step [s]
FORCE = Piecewise([0.5, 1.0, 1.6, 2.0, 3.5], [3.0, 6.0, 6.0, 2.0, 4.5])  # [N]
PATH = Piecewise(
    [0.0, 0.8, 2.0, 2.3],
    [[0.8, 0.8, 0.0], [0.7, 0.9, 0.0], [0.7, 0.9, 0.0], [0.75, 0.85, -0.01]],
)  # [m]
PROFILES = [FORCE, PATH]


@pytest.mark.parametrize("profile", PROFILES, ids=repr)
def test_derivatives_match_finite_differences_inside_each_interval(profile, rng):
    times = profile.times
    for start, end in zip(times, times[1:]):
        # the stencil t ± H stays inside the interval: the jerk jumps at the breakpoints
        for t in rng.uniform(start + 3 * H, end - 3 * H, 8):
            value, rate, acceleration = profile.evaluate(t)
            assert value.shape == rate.shape == acceleration.shape == (profile.dim,)
            plus, minus = profile.evaluate(t + H), profile.evaluate(t - H)
            scale = np.abs(np.diff(profile.values, axis=0)).max()
            np.testing.assert_allclose(
                rate, (plus[0] - minus[0]) / (2 * H), atol=1e-8 * scale, err_msg=f"t={t}"
            )
            np.testing.assert_allclose(
                acceleration, (plus[1] - minus[1]) / (2 * H), atol=1e-6 * scale, err_msg=f"t={t}"
            )


@pytest.mark.parametrize("profile", PROFILES, ids=repr)
def test_it_rests_at_every_breakpoint_and_is_c2_across_it(profile):
    zeros = np.zeros((2, profile.dim))
    for t, value in zip(profile.times, profile.values):
        np.testing.assert_array_equal(profile.evaluate(t), np.vstack([value, zeros]))
    for eps in (1e-3, 1e-5, 1e-7):
        for k, t in enumerate(profile.times):
            # each side leaves the breakpoint like a minimum-jerk ramp: gaps of order
            # 10 ε³/T³, 30 ε²/T³, 60 ε/T³ times the jump of the neighbouring interval
            steps = np.diff(profile.times)
            shortest = steps[max(k - 1, 0) : k + 1].min()
            jump = np.abs(np.diff(profile.values, axis=0)).max()
            gap = np.abs(profile.evaluate(t + eps) - profile.evaluate(t - eps)).max(axis=1)
            leading = np.array((10 * eps**3, 30 * eps**2, 60 * eps)) / shortest**3
            assert np.all(gap <= 2 * leading * jump * 1.01 + 1e-14), (t, eps, gap)


def test_it_holds_its_end_values_outside_the_breakpoints():
    zeros = np.zeros((2, 1))
    for t in (-10.0, 0.0, 0.5 - 1e-9):
        np.testing.assert_array_equal(FORCE.evaluate(t), np.vstack([[3.0], zeros]))
    for t in (3.5, 3.5 + 1e-9, 100.0):
        np.testing.assert_array_equal(FORCE.evaluate(t), np.vstack([[4.5], zeros]))
    np.testing.assert_array_equal(FORCE.evaluate(1.3), np.vstack([[6.0], zeros]))  # a hold


def test_each_interval_is_a_minimum_jerk_ramp_between_its_breakpoints():
    times = np.linspace(-1.0, 4.0, 2001)
    values = FORCE.sample(times).ravel()
    for (start, end), (a, b) in zip(
        zip(FORCE.times, FORCE.times[1:]), zip(FORCE.values, FORCE.values[1:])
    ):
        inside = (times >= start) & (times <= end)
        low, high = min(a[0], b[0]), max(a[0], b[0])
        # never overshoots its breakpoints: a positive force profile stays positive
        assert np.all((values[inside] >= low) & (values[inside] <= high))
        # monotone between them
        steps = np.diff(values[inside]) * np.sign(b[0] - a[0])
        assert np.all(steps >= 0)
        # halfway in time, halfway in value, at the peak rate 15/8 Δr/T
        value, rate, _ = FORCE.evaluate((start + end) / 2)
        assert value[0] == pytest.approx((a[0] + b[0]) / 2, abs=1e-14)
        assert rate[0] == pytest.approx(15 / 8 * (b[0] - a[0]) / (end - start), abs=1e-12)


def test_a_vector_profile_and_its_repr():
    assert PATH.dim == 3 and FORCE.dim == 1
    np.testing.assert_allclose(PATH.evaluate(0.4)[0], [0.75, 0.85, 0.0], atol=1e-15)
    assert repr(Piecewise([0, 1], [1, 2])) == "Piecewise(times=[0.0, 1.0], values=[1.0, 2.0])"
    assert repr(Piecewise([0, 1], [[1, 2], [3, 4]])) == (
        "Piecewise(times=[0.0, 1.0], values=[[1.0, 2.0], [3.0, 4.0]])"
    )


@pytest.mark.parametrize(
    ("times", "values", "message"),
    [
        ([0.0], [1.0], "piecewise needs at least 2 breakpoint times, got 1"),
        ([0.0, float("inf")], [1.0, 2.0], "piecewise times must be finite [s], got [0.0, inf]"),
        (
            [0.0, 1.0, 1.0],
            [1.0, 2.0, 3.0],
            "piecewise times must be strictly increasing, got times[1] = 1.0 s and "
            "times[2] = 1.0 s",
        ),
        ([0.0, 1.0], [1.0, 2.0, 3.0], "piecewise needs one value per breakpoint time (2), got 3"),
        (
            [0.0, 1.0],
            [[1.0, 2.0], [3.0]],
            "piecewise values must be numbers or vectors of the same size, got [[1.0, 2.0], [3.0]]",
        ),
        ([0.0, 1.0], [1.0, float("nan")], "piecewise values must be finite, got [[1.0], [nan]]"),
    ],
    ids=lambda m: m if isinstance(m, str) else "",
)
def test_arguments_are_validated(times, values, message):
    with pytest.raises(ValueError) as info:
        Piecewise(times, values)
    assert str(info.value) == message
