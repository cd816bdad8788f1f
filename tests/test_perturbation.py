"""Plant-only perturbations: the ground truth changes, the controller's view does not."""

import numpy as np
import pinocchio as pin
import pytest

from pp_pin import load_robot
from pp_pin.exceptions import InfeasibleSpecificationError, ScenarioError
from pp_pin.perturbation import PlantPerturbation
from pp_pin.scenario import build, load_scenario

Q = np.array([0.3, -0.7, 1.1])
G = 9.81  # [m/s^2], Pinocchio's default gravity


@pytest.fixture(scope="module")
def arm():
    return load_robot("paper_arm", "fingertip")


def mass_matrix(model, q):
    return pin.crba(model, model.createData(), q)


def gravity_torque(model, q):
    return pin.computeGeneralizedGravity(model, model.createData(), q)


def test_mass_scale_scales_the_mass_matrix_and_gravity(arm):
    scaled = PlantPerturbation(mass_scale=2.0).apply(arm)
    np.testing.assert_allclose(mass_matrix(scaled.model, Q), 2 * mass_matrix(arm.model, Q))
    np.testing.assert_allclose(gravity_torque(scaled.model, Q), 2 * gravity_torque(arm.model, Q))
    assert arm.model.inertias[2].mass == 0.5  # the original is left as it was


def test_payload_adds_m_g_times_the_lever_arm(arm):
    payload, offset = 0.3, np.array([0.0, 0.0, 0.05])
    heavy = PlantPerturbation(payload=payload, payload_offset=tuple(offset)).apply(arm)
    data = arm.model.createData()
    pin.forwardKinematics(arm.model, data, Q)
    tip = pin.updateFramePlacement(arm.model, data, arm.tip_frame_id)
    point = tip.act(offset)  # the payload, world [m]
    extra = gravity_torque(heavy.model, Q) - gravity_torque(arm.model, Q)
    # revolute joint i (world axis a_i through o_i) holds -(r × m g)·a_i, r = payload - o_i
    pin.computeJointJacobians(arm.model, data, Q)
    for i in range(1, arm.model.njoints):
        joint = data.oMi[i]
        axis = pin.getJointJacobian(arm.model, data, i, pin.ReferenceFrame.WORLD)[3:, i - 1]
        moment = np.cross(point - joint.translation, [0.0, 0.0, -payload * G])
        assert extra[i - 1] == pytest.approx(-moment @ axis, abs=1e-12)
    assert np.abs(extra).max() > 0.1  # the check above is not a trivial 0 == 0


def test_identity_perturbation_changes_nothing(arm):
    same = PlantPerturbation().apply(arm)
    assert PlantPerturbation().is_identity
    np.testing.assert_array_equal(mass_matrix(same.model, Q), mass_matrix(arm.model, Q))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (
            {"mass_scale": 0.0},
            "mass_scale must be a number from 0.001 to 1000 (a factor on every link's mass and "
            "inertia), got 0.0",
        ),
        ({"payload": -1.0}, "payload must be a finite number >= 0 kg, got -1.0"),
        (
            {"payload_offset": (0.0, 1.0)},
            "payload_offset must be 3 finite numbers [m], got (0.0, 1.0)",
        ),
    ],
)
def test_bad_perturbations_are_refused(kwargs, message):
    with pytest.raises(InfeasibleSpecificationError) as info:
        PlantPerturbation(**kwargs)
    assert str(info.value) == message


def test_scenario_plant_table_reaches_the_plant_only():
    plain = build(load_scenario("paper"))
    perturbed = build(load_scenario("paper", {"plant.mass_scale": 2.0, "plant.payload": 0.2}))
    q0, dq0 = load_scenario("paper").q0, np.zeros(3)
    m_plain = mass_matrix(plain.dynamics.model, q0)
    m_pert = mass_matrix(perturbed.dynamics.model, q0)
    assert not np.allclose(m_pert, 2 * m_plain)  # the payload is there as well
    assert np.all(np.diag(m_pert) > 2 * np.diag(m_plain))
    # the robot the controller's kinematics are made from is the URDF's arm
    np.testing.assert_array_equal(mass_matrix(perturbed.robot.model, q0), m_plain)
    # same measurements → same torques at t = 0: the controller never sees the perturbation
    states = [s.dynamics.contact_state(q0, dq0) for s in (plain, perturbed)]
    f0 = states[0].normal_force
    assert f0 == pytest.approx(3.0) and states[1].normal_force == f0
    torques = []
    for setup in (plain, perturbed):
        setup.controller.reset(q0, dq0, f0, 1.0)
        torques.append(setup.controller.torque(0.0, q0, dq0, f0))
    np.testing.assert_array_equal(torques[0], torques[1])
    # ... while the plant answers the same torque differently
    accelerations = [
        s.dynamics.acceleration(q0, dq0, torques[0], state)
        for s, state in zip((plain, perturbed), states)
    ]
    assert not np.allclose(accelerations[0], accelerations[1])


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"plant.mass_scale": 0}, "plant.mass_scale: must be > 0, got 0"),
        ({"plant.payload": -0.1}, "plant.payload: must be >= 0.0, got -0.1"),
        (
            {"plant.mass": 2.0},
            "plant.mass: unknown key (valid here: engine, friction_scale, mass_scale, mujoco, "
            "payload, payload_inertia, payload_offset)",
        ),
        ({"plant.payload_offset": [0, 0]}, "plant.payload_offset: expected 3 numbers, got 2"),
    ],
)
def test_plant_table_errors_name_the_key(overrides, message):
    with pytest.raises(ScenarioError) as info:
        load_scenario("paper", overrides)
    assert str(info.value) == message
