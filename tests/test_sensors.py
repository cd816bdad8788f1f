"""The measurement models, with seeded noise: statistics, filter, latency, range, dropouts."""

import dataclasses
import math

import numpy as np
import pytest

from pp_pin.exceptions import InfeasibleSpecificationError
from pp_pin.sensors import ForceSensor, JointEncoders

PERIOD = 1e-3


def readings(sensor: ForceSensor, signal) -> list:
    channel = sensor.channel(PERIOD, float(signal[0]))
    return [channel.read(float(f)) for f in signal]


def test_white_noise_has_the_set_deviation_and_bias():
    sensor = ForceSensor(noise_std=0.05, bias=0.3, seed=3)
    values = np.array([r.value for r in readings(sensor, np.full(20000, 2.0))])
    assert values.mean() == pytest.approx(2.3, abs=3 * 0.05 / math.sqrt(20000))
    assert values.std() == pytest.approx(0.05, rel=0.02)


def test_low_pass_noise_variance_is_that_of_a_first_order_filter():
    cutoff, sigma = 50.0, 0.1
    a = -math.expm1(-2 * math.pi * cutoff * PERIOD)
    sensor = ForceSensor(noise_std=sigma, cutoff_frequency=cutoff, seed=11)
    values = np.array([r.value for r in readings(sensor, np.full(40000, 1.0))])[200:]
    expected = sigma**2 * a / (2 - a)  # stationary variance of y_k = y_k-1 + a (x_k - y_k-1)
    assert values.var() == pytest.approx(expected, rel=0.05)
    assert values.var() < 0.2 * sigma**2


def test_low_pass_step_response_is_exponential():
    cutoff = 20.0
    sensor = ForceSensor(noise_std=0.0, cutoff_frequency=cutoff)
    signal = np.r_[0.0, np.ones(50)]
    values = np.array([r.value for r in readings(sensor, signal)])
    a = -math.expm1(-2 * math.pi * cutoff * PERIOD)
    k = np.arange(1, 51)
    np.testing.assert_allclose(values[1:], 1 - (1 - a) ** k, rtol=1e-12)


@pytest.mark.parametrize("latency", [1, 3])
def test_latency_shifts_the_signal_by_k_samples(latency):
    signal = np.sin(np.arange(100) * 0.1) + 2.0
    values = np.array([r.value for r in readings(ForceSensor(0.0, latency=latency), signal)])
    np.testing.assert_array_equal(values[latency:], signal[:-latency])
    np.testing.assert_array_equal(values[:latency], signal[0])  # the sensor starts settled


def test_saturation_clips_and_flags():
    signal = np.array([1.0, 4.0, 6.0, 4.9, -7.0])
    out = readings(ForceSensor(0.0, range=5.0), signal)
    assert [r.value for r in out] == [1.0, 4.0, 5.0, 4.9, -5.0]
    assert [r.saturated for r in out] == [False, False, True, False, True]


def test_dropouts_hold_the_last_delivered_value_and_are_reported():
    signal = np.arange(2000, dtype=float)
    sensor = ForceSensor(0.0, dropout_probability=0.2, seed=5)
    out = readings(sensor, signal)
    valid = np.array([r.valid for r in out])
    assert 0.17 < 1 - valid.mean() < 0.23
    values = np.array([r.value for r in out])
    last = 0.0
    for value, ok, true in zip(values, valid, signal):
        assert value == (true if ok else last)
        last = value
    again = readings(sensor, signal)  # seeded: the same samples drop
    assert [r.valid for r in again] == valid.tolist()


def test_encoders_quantise_and_differentiate():
    resolution = 1e-3
    encoders = JointEncoders(resolution=resolution, velocity="difference", seed=0)
    channel = encoders.channel(PERIOD)
    q0 = np.array([0.10004, -0.2])
    q_m, dq_m = channel.read(q0, np.array([0.5, 0.0]))
    np.testing.assert_allclose(q_m, [0.1, -0.2])
    np.testing.assert_array_equal(dq_m, [0.5, 0.0])  # the first sample reports q̇(0)
    q_m, dq_m = channel.read(q0 + [0.0021, 0.0], np.zeros(2))
    np.testing.assert_allclose(q_m, [0.102, -0.2])
    np.testing.assert_allclose(dq_m, [2.0, 0.0])  # 2 counts in 1 ms


def test_encoder_velocity_noise_is_seeded():
    encoders = JointEncoders(resolution=0.0, velocity_noise_std=0.01, seed=4)
    draws = [encoders.channel(PERIOD).read(np.zeros(3), np.ones(3))[1] for _ in range(2)]
    np.testing.assert_array_equal(draws[0], draws[1])
    assert not np.array_equal(draws[0], np.ones(3))
    other = JointEncoders(resolution=0.0, velocity_noise_std=0.01, seed=5)
    assert not np.array_equal(other.channel(PERIOD).read(np.zeros(3), np.ones(3))[1], draws[0])


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"noise_std": -1.0}, "force sensor noise_std must be a finite number >= 0, got -1.0"),
        ({"latency": 1.5}, "force sensor latency must be a whole number of samples >= 0, got 1.5"),
        (
            {"dropout_probability": 1.0},
            "force sensor dropout_probability must be in [0, 1), got 1.0",
        ),
        (
            {"dropout_policy": "guess"},
            "force sensor dropout_policy must be one of hold, skip, stop, got 'guess'",
        ),
        ({"range": 0.0}, "force sensor range must be a number > 0, got 0.0"),
        ({"bias": math.inf}, "force sensor bias must be a finite number [N], got inf"),
        ({"bias": "1"}, "force sensor bias must be a finite number [N], got '1'"),
        ({"cutoff_frequency": -1.0}, "force sensor cutoff_frequency must be a number > 0"),
    ],
)
def test_bad_sensor_settings_are_named(kwargs, message):
    with pytest.raises(InfeasibleSpecificationError) as info:
        ForceSensor(**kwargs)
    assert str(info.value).startswith(message)


def test_the_first_sample_is_never_dropped():
    sensor = ForceSensor(0.0, dropout_probability=0.9, seed=1)
    for seed in range(20):
        reading = dataclasses.replace(sensor, seed=seed).channel(PERIOD, 2.0).read(2.0)
        assert reading.valid and reading.value == 2.0


def test_the_range_flag_travels_with_its_delayed_value():
    out = readings(ForceSensor(0.0, range=5.0, latency=2), np.array([1.0, 6.0, 1.0, 1.0, 1.0]))
    assert [(r.value, r.saturated) for r in out] == [
        (1.0, False),
        (1.0, False),
        (1.0, False),
        (5.0, True),
        (1.0, False),
    ]


def test_latency_and_dropouts_together():
    signal = np.arange(1.0, 301.0)
    out = readings(ForceSensor(0.0, latency=2, dropout_probability=0.2, seed=3), signal)
    last = None
    for k, r in enumerate(out):
        if r.valid:
            assert r.value == signal[max(k - 2, 0)]  # delivered: 2 samples old
            last = r.value
        else:
            assert r.value == last  # held


@pytest.mark.parametrize("latency", [0, 2])
def test_the_channel_starts_settled_on_the_biased_true_force(latency):
    """Filter and delay line start at f(0) + bias: a constant force reads f + bias at once."""
    sensor = ForceSensor(0.0, bias=0.5, cutoff_frequency=10.0, latency=latency, range=10.0)
    channel = sensor.channel(PERIOD, 3.0)
    assert [channel.read(3.0).value for _ in range(4)] == [3.5] * 4
    clipped = dataclasses.replace(sensor, range=3.2).channel(PERIOD, 3.0)
    assert clipped.read(3.0).value == 3.2  # the start is clipped to the range too


def test_ideal_sensors_are_exact(rng):
    force = ForceSensor.ideal().channel(PERIOD, 2.0)
    encoders = JointEncoders.ideal().channel(PERIOD)
    for _ in range(5):
        f, q, dq = rng.uniform(0, 9), rng.normal(size=4), rng.normal(size=4)
        assert force.read(f) == (f, True, False)
        q_m, dq_m = encoders.read(q, dq)
        np.testing.assert_array_equal(q_m, q)
        np.testing.assert_array_equal(dq_m, dq)


def test_the_compiled_encoder_channel_refuses_too_few_noise_draws():
    """The settings and the draws handed to the compiled channel must agree: too few draws
    are an error that says how many it needs, never a read past their end."""
    from pp_pin._compiled import native

    encoders = JointEncoders(resolution=0.0, noise_std=1e-4, velocity_noise_std=1e-3)
    channel = native.EncoderChannel(encoders.settings(), 1e-3)
    q, dq = np.zeros(3), np.zeros(3)
    with pytest.raises(ValueError, match="needs 6 noise draws, got 3"):
        channel.read(q, dq, np.zeros(3))
    q_m, dq_m = channel.read(q, dq, np.ones(6))
    np.testing.assert_allclose(q_m, 1e-4, rtol=1e-15)
    np.testing.assert_allclose(dq_m, 1e-3, rtol=1e-15)


def test_encoder_quantisation_rounds_half_to_even_and_counts_the_noisy_angle():
    """q_m = r · round((q + noise)/r), numpy's rounding (half to even, as documented): the
    halves 0.5, 1.5 and −2.5 counts go to 0, 2 and −2 counts; with noise every reading is a
    whole number of counts and the noise is quantised, not lost (the true angle is 0)."""
    exact = JointEncoders(resolution=0.5, seed=0).channel(PERIOD)
    q_m, _ = exact.read(np.array([0.25, 0.75, -1.25]), np.zeros(3))
    np.testing.assert_array_equal(q_m, [0.0, 1.0, -1.0])
    noisy = JointEncoders(resolution=1e-3, noise_std=5e-3, seed=3).channel(PERIOD)
    counts = np.array([noisy.read(np.zeros(2), np.zeros(2))[0] for _ in range(400)]) / 1e-3
    np.testing.assert_allclose(counts, np.round(counts), rtol=0, atol=1e-9)
    assert len(np.unique(counts)) > 10 and counts.std() == pytest.approx(5.0, rel=0.15)
