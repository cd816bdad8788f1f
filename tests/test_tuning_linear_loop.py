"""The linearised sampled loop: ZOH, assembly with sensors, eigenvalues against a direct
simulation of the same linear loop, gain margin, steady state and noise against hand cases."""

import numpy as np
import pinocchio as pin
import pytest
import scipy.integrate
import scipy.signal

from pp_pin.dynamics import GroundTruthDynamics
from pp_pin.robot import load_robot
from pp_pin.sensors import ForceSensor, JointEncoders, Sensors
from pp_pin.tuning.linear_loop import (
    FeedbackJacobians,
    PlantJacobians,
    feedback_jacobians,
    gain_margin,
    loop_model,
    noise_covariance,
    plant_jacobians,
    spectral_radius,
    steady_state,
    velocity_loop_gain,
    zero_order_hold,
)


def test_zero_order_hold_matches_scipy():
    rng = np.random.default_rng(0)
    A, B = rng.normal(size=(4, 4)), rng.normal(size=(4, 2))
    Phi, Gamma = zero_order_hold(A, B, 0.01)
    reference = scipy.signal.cont2discrete((A, B, np.eye(4), np.zeros((4, 2))), 0.01, "zoh")
    np.testing.assert_allclose(Phi, reference[0], rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(Gamma, reference[1], rtol=1e-12, atol=1e-14)


def two_joint_loop(latency: int, cutoff: float, velocity: str):
    """A 2-joint linear plant with a force row, a feedback law, and sensors."""
    mass = np.array([[2.0, 0.3], [0.3, 0.5]])
    stiffness = np.array([[40.0, 5.0], [5.0, 20.0]])
    damping = np.diag([1.0, 0.5])
    inverse = np.linalg.inv(mass)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-inverse @ stiffness, -inverse @ damping]])
    B = np.vstack([np.zeros((2, 2)), inverse])
    force_row = np.array([300.0, 100.0, 2.0, 1.0])
    plant = PlantJacobians(A, B, mass, force_row, np.zeros(4))
    law = FeedbackJacobians(
        np.array([[-30.0, 2.0], [1.0, -15.0]]),
        np.array([[-6.0, 0.5], [0.2, -3.0]]),
        np.array([0.05, -0.02]),
        np.zeros(2),
    )
    sensors = Sensors(
        ForceSensor(noise_std=0.0, cutoff_frequency=cutoff, latency=latency),
        JointEncoders(resolution=0.0, velocity_noise_std=0.0, velocity=velocity),
    )
    return plant, law, sensors


@pytest.mark.parametrize(
    ("latency", "cutoff", "velocity"),
    [(0, np.inf, "measured"), (2, 30.0, "measured"), (1, 50.0, "difference")],
)
def test_the_model_reproduces_a_direct_simulation_of_the_linear_loop(latency, cutoff, velocity):
    plant, law, sensors = two_joint_loop(latency, cutoff, velocity)
    period = 5e-3
    model = loop_model(plant, law, None, period, sensors)
    closed = model.plant + model.feedback
    # the same loop, simulated: the continuous plant between samples, the torque held,
    # the force filtered and delayed as ForceChannel does, the velocity measured or differenced
    a = 1.0 if np.isinf(cutoff) else -np.expm1(-2 * np.pi * cutoff * period)
    x = np.array([0.01, -0.02, 0.1, 0.05])
    filtered, delay, previous = 0.0, [0.0] * (latency + 1), x[:2].copy()
    head = 0
    states = []
    for _ in range(60):
        states.append(x.copy())
        f = plant.force_row @ x
        filtered += a * (f - filtered)
        delay[head] = filtered
        head = (head + 1) % len(delay)
        delivered = delay[head]
        dq_m = x[2:] if velocity == "measured" else (x[:2] - previous) / period
        previous = x[:2].copy()
        u = law.K_q @ x[:2] + law.K_dq @ dq_m + law.K_f * delivered
        x = scipy.integrate.solve_ivp(
            lambda t, y, u=u: plant.A @ y + plant.B @ u, (0, period), x, rtol=1e-11, atol=1e-13
        ).y[:, -1]
    z = np.zeros(closed.shape[0])
    z[:4] = states[0]
    if velocity == "difference":
        z[-2:] = states[0][:2]  # the previous position = the first one (dq_m(0) = 0)
    for k in range(1, 60):
        z = closed @ z
        np.testing.assert_allclose(z[:4], states[k], rtol=1e-7, atol=1e-9)
    # and the eigenvalues say what the simulation does over many periods
    radius = spectral_radius(closed)
    growth = np.linalg.norm(np.linalg.matrix_power(closed, 400), 2) ** (1 / 400)
    assert growth == pytest.approx(radius, rel=0.05)


def test_gain_margin_of_a_sampled_velocity_loop():
    # m q'' = u, u = -k q'_m: z = 1 - T k/m per period, unstable beyond kappa = 2 m/(T k)
    m, k, T = 0.5, 20.0, 1e-2
    plant = PlantJacobians(
        np.array([[0.0, 1.0], [0.0, 0.0]]),
        np.array([[0.0], [1 / m]]),
        np.array([[m]]),
        np.zeros(2),
        np.zeros(2),
    )
    law = FeedbackJacobians(np.zeros((1, 1)), np.array([[-k]]), np.zeros(1), np.zeros(1))
    model = loop_model(plant, law, None, T, Sensors.ideal())
    assert gain_margin(model) == pytest.approx(2 * m / (T * k), rel=0.02)  # 64^(1/2^8)
    assert velocity_loop_gain(np.array([[m]]), law.K_dq, T) == pytest.approx(T * k / m)
    unstable = loop_model(plant, law._replace(K_dq=np.array([[-6 * k]])), None, T, Sensors.ideal())
    assert gain_margin(unstable) == 0.0


def test_feedback_jacobians_recover_a_linear_law():
    K_q, K_dq, K_f = np.array([[1.0, 2.0], [3.0, 4.0]]), np.eye(2) * -5.0, np.array([0.5, -0.1])
    jacobians = feedback_jacobians(
        lambda q, dq, f: K_q @ q + K_dq @ dq + K_f * f, np.ones(2), np.zeros(2), 3.0, 1e-3
    )
    np.testing.assert_allclose(jacobians.K_q, K_q, rtol=1e-7)
    np.testing.assert_allclose(jacobians.K_dq, K_dq, rtol=1e-7)
    np.testing.assert_allclose(jacobians.K_f, K_f, rtol=1e-7)


def test_plant_jacobians_against_pinocchios_gravity_derivative():
    robot = load_robot("paper_arm", "fingertip")
    dynamics = GroundTruthDynamics(robot, joint_damping=0.7)
    q = np.array([0.3, 0.8, 1.2])
    gravity = pin.computeGeneralizedGravity(robot.model, robot.model.createData(), q)
    jacobians = plant_jacobians(dynamics, q, np.zeros(3), gravity)  # held: q'' = 0 there
    mass = dynamics.mass_matrix(q)
    dg = pin.computeGeneralizedGravityDerivatives(robot.model, robot.model.createData(), q)
    np.testing.assert_allclose(jacobians.A[3:, :3], -np.linalg.solve(mass, dg), atol=1e-6)
    np.testing.assert_allclose(
        jacobians.A[3:, 3:], -np.linalg.solve(mass, 0.7 * np.eye(3)), atol=1e-6
    )
    np.testing.assert_allclose(jacobians.B[3:], np.linalg.inv(mass), rtol=1e-12)
    np.testing.assert_allclose(jacobians.drift[3:], 0.0, atol=1e-9)


def test_steady_state_and_noise_of_a_scalar_loop():
    # x_{k+1} = a x_k + w: the offset w/(1 - a), the stationary variance sigma^2/(1 - a^2)
    a, w, sigma = 0.9, 0.2, 0.3
    plant = PlantJacobians(np.zeros((2, 2)), np.zeros((2, 1)), np.eye(1), np.zeros(2), np.zeros(2))
    model = loop_model(
        plant,
        FeedbackJacobians(np.zeros((1, 1)), np.zeros((1, 1)), np.zeros(1), np.zeros(1)),
        None,
        1.0,
        Sensors.ideal(),
    )
    n = model.plant.shape[0]
    transition = np.eye(n) * 0.0
    transition[0, 0] = a
    model = model._replace(plant=transition, feedback=np.zeros((n, n)))
    offset = steady_state(model, np.array([w, 0.0]), np.eye(2))
    assert offset[0] == pytest.approx(w / (1 - a))
    noise = np.zeros((n, 3))
    noise[0, 0] = 1.0
    covariance = noise_covariance(model._replace(noise=noise), np.array([sigma, 0.0, 0.0]), 4096)
    assert covariance[0, 0] == pytest.approx(sigma**2 / (1 - a**2), rel=1e-9)
