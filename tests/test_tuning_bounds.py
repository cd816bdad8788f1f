"""The sampling-period bound against hand cases and the worst-case trajectory, the noise
floor's units and statistics, and the envelope fit."""

import math
from statistics import NormalDist

import numpy as np
import pytest

from pp_pin.performance.functions import transformation
from pp_pin.sensors import ForceSensor, JointEncoders, Sensors
from pp_pin.tuning.envelope_fit import fitted_rho_inf, side_scale
from pp_pin.tuning.noise_floor import filtered_std, gaussian_quantile, noise_floor
from pp_pin.tuning.sampling_bound import (
    invariance_bound,
    sampling_bound,
    transformation_ratio,
)


def worst_excursion(rate: float, drift: float, room: float, period: float) -> float:
    """max over one held period of |s| from the worst start |s_k| = room and worst drift."""
    t = np.linspace(0.0, period, 2001)
    return max(
        np.abs((1 - t * rate) * start + t * drift * sign).max()
        for start in (room, -room)
        for sign in (1.0, -1.0)
    )


def test_invariance_bound_hand_case_and_tightness():
    # lambda = 50 1/s, drift 20 rad/s^2, room 1 rad/s: T* = 2 / (50 + 20) s
    period = invariance_bound(50.0, 50.0, 20.0, 1.0)
    assert period == pytest.approx(2.0 / 70.0)
    assert worst_excursion(50.0, 20.0, 1.0, period * (1 - 1e-9)) <= 1.0 + 1e-9
    assert worst_excursion(50.0, 20.0, 1.0, period * 1.001) > 1.0  # the bound is tight here
    assert invariance_bound(50.0, 50.0, 60.0, 1.0) == 0.0  # drift beyond lambda_min x room
    assert invariance_bound(50.0, 50.0, 1.0, 0.0) == 0.0  # no room left


def test_transformation_ratio_is_the_papers_t_over_its_derivative():
    for target, overshoot in ((0.8, 1.0), (0.5, 1.0), (0.6, 0.3)):
        T, dT, _ = transformation(
            np.array([target]), np.array([-overshoot]), np.array([1.0]), np.array([0.1])
        )
        assert transformation_ratio(target, overshoot) == pytest.approx(T[0] / dT[0])


def test_sampling_bound_on_a_diagonal_two_joint_loop():
    mass = np.diag([2.0, 0.5])
    gain = np.diag([40.0, 20.0])  # M^-1 K = diag(20, 40) 1/s
    rows = np.array([[0.5, 0.0], [0.0, 0.2]])  # one motion row, the force row last
    rates = np.array([5.0, 5.0])
    rho = np.array([1e-2, 1.0])
    stiffness = 1000.0
    bound = sampling_bound(
        mass, gain, rows, rates, rho, np.zeros(2), np.array([0.05, 0.0]), 0.8, stiffness
    )
    ratio = transformation_ratio(0.8)
    reach = np.array([0.5 / math.sqrt(2.0), 0.2 / math.sqrt(0.5)])
    funnel = min(5.0 * 1e-2 * ratio / reach[0], 5.0 * 1.0 * ratio / stiffness / reach[1])
    drift = math.sqrt(2.0) * 0.05
    assert bound.funnel == pytest.approx(funnel)
    assert bound.drift == pytest.approx(drift)
    assert (bound.rate_min, bound.rate_max) == pytest.approx((20.0, 40.0))
    assert bound.period == pytest.approx(2.0 / (40.0 + drift / funnel))
    # a static residual eats the room: ||K^-1 r||_M
    residual = np.array([0.02, 0.0])
    offset = math.sqrt(2.0) * 0.02 / 40.0
    static = sampling_bound(mass, gain, rows, rates, rho, residual, np.zeros(2), 0.8, stiffness)
    assert static.offset == pytest.approx(offset)
    assert static.period == pytest.approx(2.0 / 40.0) and static.authority
    assert "T_s <= " in static.describe()
    too_much = sampling_bound(
        mass, gain, rows, rates, rho, residual * 100, np.zeros(2), 0.8, stiffness
    )
    assert too_much.period == 0.0 and not too_much.authority
    assert too_much.describe().startswith("no sampling period: the static torque residual")


def test_gaussian_quantile_union_bound():
    k = gaussian_quantile(4000, 0.01)
    assert 4000 * 2 * (1 - NormalDist().cdf(k)) == pytest.approx(0.01, rel=1e-9)


def test_filtered_force_noise_std_matches_the_channel():
    sensor = ForceSensor(noise_std=0.05, cutoff_frequency=40.0, seed=3)
    sensors = Sensors(sensor, JointEncoders.ideal())
    channel = sensor.channel(1e-3, 0.0)
    samples = np.array([channel.read(0.0).value for _ in range(200_000)])[1000:]
    assert samples.std() == pytest.approx(filtered_std(sensors, 1e-3), rel=0.02)
    assert filtered_std(Sensors(ForceSensor(noise_std=0.05)), 1e-3) == 0.05  # no filter


def test_noise_floor_units_and_bound():
    rows = np.array([[0.5, -0.2, 0.1], [0.0, 0.3, 0.3]])  # [m/rad]
    resolution = 1e-4  # [rad]
    sensors = Sensors(
        ForceSensor(noise_std=0.02, bias=0.05),
        JointEncoders(resolution=resolution, noise_std=1e-5, velocity_noise_std=0.0),
    )
    floor = noise_floor(rows, ("x", "y", "f"), sensors, 1e-3, 2.0, 0.8)
    k = gaussian_quantile(2000)
    expected = np.abs(rows).sum(axis=1) * resolution / 2 + k * 1e-5 * np.linalg.norm(rows, axis=1)
    np.testing.assert_allclose(floor.bound[:2], expected)  # [m]
    assert floor.bound[2] == pytest.approx(0.05 + k * 0.02)  # [N]: bias and noise
    np.testing.assert_allclose(floor.rho_inf, floor.bound / 0.2)
    # the quantisation part is a hard bound: no measured position error exceeds it
    rng = np.random.default_rng(0)
    q = rng.uniform(-1, 1, size=(5000, 3))
    measured = resolution * np.round(q / resolution)
    errors = np.abs((measured - q) @ rows.T)
    assert np.all(errors <= np.abs(rows).sum(axis=1) * resolution / 2 + 1e-15)


def test_fit_returns_the_envelope_a_trace_just_fills():
    t = np.linspace(0.0, 3.0, 3001)
    rho0, rho_inf, decay = 0.02, 3e-3, 2.0
    rho = (rho0 - rho_inf) * np.exp(-decay * t) + rho_inf
    error = 0.8 * rho * np.sin(7 * t) ** 2  # touches 0.8 rho(t) where sin^2 = 1
    error[0] = 0.0
    assert fitted_rho_inf(t, error, rho0, decay, 0.8) == pytest.approx(rho_inf, rel=1e-3)
    assert fitted_rho_inf(t, 0.5 * error, rho0, decay, 0.8) < rho_inf
    assert fitted_rho_inf(t, np.zeros_like(t), rho0, decay, 0.8) == 0.0
    start = error.copy()
    start[0] = 0.9 * rho0
    assert fitted_rho_inf(t, start, rho0, decay, 0.8) == math.inf  # the start already exceeds


def test_side_scale_charges_the_overshoot_side_by_m():
    error = np.array([0.1, -0.1])
    np.testing.assert_allclose(side_scale(error, True, 0.5), [0.1, 0.2])
    np.testing.assert_allclose(side_scale(error, False, 0.5), [0.2, 0.1])
    np.testing.assert_allclose(side_scale(error, True, 1.0), [0.1, 0.1])
