"""The compiled plant (pp_pin.dynamics.GroundTruthDynamics) against Pinocchio's own algorithms.

The closed-loop tests (test_actuators, test_reference_outputs) see the plant only through a
whole run; these pin two of its terms one evaluation at a time.
"""

import numpy as np
import pinocchio as pin
import pytest

from pp_pin import GroundTruthDynamics, load_robot
from pp_pin.joint_coordinates import JointCoordinates


@pytest.mark.parametrize("speed", [-0.3, -0.02, 0.02, 0.3])
def test_joint_friction_opposes_the_joint_velocity(paper_robot, rng, speed):
    """Eq. (9): F_c tanh(q̇/v) on the left-hand side, so the torque that holds an
    acceleration grows by it in the direction of motion, and with no torque the friction
    decelerates: M Δq̈ = −F_c tanh(q̇/v), of the sign opposite to q̇."""
    friction, velocity = np.array([0.7, 0.4, 0.2]), 0.05
    rubbing = GroundTruthDynamics(paper_robot, None, 0.0, friction, velocity)
    free = GroundTruthDynamics(paper_robot, None, 0.0, 0.0, velocity)
    q, dq, ddq = rng.uniform(-1, 1, 3), np.full(3, speed), rng.normal(size=3)
    loss = friction * np.tanh(dq / velocity)
    assert np.all(np.sign(loss) == np.sign(speed))
    np.testing.assert_allclose(
        rubbing.inverse_dynamics(q, dq, ddq) - free.inverse_dynamics(q, dq, ddq), loss, atol=1e-12
    )
    u = np.zeros(3)
    rubbing.contact_state(q, dq)
    free.contact_state(q, dq)
    change = rubbing.acceleration(q, dq, u, None) - free.acceleration(q, dq, u, None)
    np.testing.assert_allclose(free.mass_matrix(q) @ change, -loss, atol=1e-10)


@pytest.mark.parametrize("term", ["damping", "friction"])
def test_a_small_joint_damping_or_friction_is_not_dropped(paper_robot, rng, term):
    """B q̇ and F_c tanh(q̇/v) with coefficients well below 1 (a light wrist's): the plant
    takes each as given, whatever its size."""
    coefficients, velocity = np.array([0.3, 0.05, 1e-3]), 0.05
    kwargs = {"joint_damping": 0.0, "joint_friction": 0.0}
    kwargs["joint_" + term] = coefficients
    lossy = GroundTruthDynamics(paper_robot, None, friction_velocity=velocity, **kwargs)
    free = GroundTruthDynamics(paper_robot, None, 0.0, 0.0, velocity)
    q, dq, ddq = rng.uniform(-1, 1, 3), np.array([0.2, -0.01, 0.04]), rng.normal(size=3)
    loss = coefficients * (dq if term == "damping" else np.tanh(dq / velocity))
    np.testing.assert_allclose(
        lossy.inverse_dynamics(q, dq, ddq) - free.inverse_dynamics(q, dq, ddq), loss, atol=1e-13
    )
    lossy.contact_state(q, dq)
    free.contact_state(q, dq)
    change = lossy.acceleration(q, dq, ddq, None) - free.acceleration(q, dq, ddq, None)
    np.testing.assert_allclose(free.mass_matrix(q) @ change, -loss, atol=1e-12)


def test_the_compiled_plant_stores_a_continuous_joint_angle_as_cos_sin(rng):
    """The kinova's joints 1, 4 and 6 are continuous: the compiled plant takes θ (one angle
    per joint) and evaluates Pinocchio at q = (cos θ, sin θ) for them, so its tip and its
    forward dynamics equal Pinocchio's at that q, for angles past ±π too."""
    robot = load_robot("kinova", "j2s6s200_end_effector")
    plant = GroundTruthDynamics(robot, None, 0.0, 0.0)
    coordinates = JointCoordinates(robot.model)
    data = robot.model.createData()
    for theta in (rng.uniform(-3.0, 3.0, 6), np.array([4.0, 2.0, 2.0, -4.0, 1.0, 7.0])):
        q = coordinates.configuration(theta)
        np.testing.assert_allclose(q[[0, 1]], [np.cos(theta[0]), np.sin(theta[0])], atol=1e-15)
        dq, u = rng.normal(size=6), rng.normal(size=6)
        plant.contact_state(theta, dq)
        pin.framesForwardKinematics(robot.model, data, q)
        np.testing.assert_allclose(
            plant.tip_position(), data.oMf[robot.tip_frame_id].translation, atol=1e-14
        )
        np.testing.assert_allclose(
            plant.acceleration(theta, dq, u, None),
            pin.aba(robot.model, data, q, dq, u),
            rtol=1e-9,
            atol=1e-9,
        )
