"""MuJoCo as the plant: the same arm as pp_pin's, the same sampled loop, the same controller.

Cross-checks between the engines: zero torque without contact (the trajectories agree to
MuJoCo's integration error), a static press (MuJoCo's force balances the torque and its
penetration is the contact mapping's), and the model-free proof (the controller turns the
same measurements into the same torques whichever engine produced them).
"""

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from pp_pin import GroundTruthDynamics, load_robot
from pp_pin._compiled import native
from pp_pin.mujoco_plant import MujocoPlant, MujocoSettings
from pp_pin.perturbation import PlantPerturbation
from pp_pin.scenario import build, load_scenario

pytest.importorskip("mujoco")

FINGERS = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}
Q0 = np.array([0.3, -0.4, 0.2, -2.2, 0.1, 1.9, 0.7])
# max |Δθ| [rad] over 0.5 s of free fall from Q0 (the arm swings by more than 1 rad), MuJoCo
# against pp_pin's RK4 at h = 1 ms. Measured on MuJoCo 3.17: rk4 1.2e-15 (the same ODE, the
# same integrator); euler and implicitfast 8.1e-3 (both first order in h, the joint damping
# implicit: the difference halves with h). See docs/mujoco.md.
RK4_AGREEMENT = 1e-12
FIRST_ORDER_AGREEMENT = 1e-2


def free_fall(physics, x0: np.ndarray, steps: int, h: float) -> np.ndarray:
    physics.reset(x0)
    x, u = x0.copy(), np.zeros(x0.size // 2)
    path = [x]
    for _ in range(steps):
        x = physics.step(x, u, h)
        path.append(x)
    return np.array(path)


def free_fall_difference(integrator: str, h: float) -> float:
    """max |Δθ| [rad] between the engines over 0.5 s of free fall from Q0 at step h [s]."""
    robot = load_robot("panda", "panda_hand", FINGERS)
    dynamics = GroundTruthDynamics(robot, None, joint_damping=0.5, joint_friction=0.0)
    steps = round(0.5 / h)
    x0 = np.concatenate([Q0, np.zeros(7)])
    mujoco_plant = MujocoPlant(robot, dynamics, None, 1.0, MujocoSettings(integrator))
    theirs = free_fall(mujoco_plant.physics(h, Q0, np.zeros(7)), x0, steps, h)
    ours = free_fall(native.RungeKuttaPhysics(dynamics.native), x0, steps, h)
    assert np.abs(ours[-1, :7] - Q0).max() > 1.0  # the arm falls: a real comparison
    return float(np.abs(theirs[:, :7] - ours[:, :7]).max())


def test_zero_torque_without_contact_on_mujocos_rk4_is_pp_pins_trajectory():
    assert free_fall_difference("rk4", 1e-3) < RK4_AGREEMENT


@pytest.mark.parametrize("integrator", ["euler", "implicitfast"])
def test_zero_torque_without_contact_agrees_to_the_first_order_integration_error(integrator):
    coarse, fine = free_fall_difference(integrator, 1e-3), free_fall_difference(integrator, 5e-4)
    assert coarse < FIRST_ORDER_AGREEMENT
    assert 1.8 < coarse / fine < 2.2  # MuJoCo's integration error: first order in h


def test_continuous_joints_map_to_one_angle():
    """The Kinova's continuous joints: Pinocchio's (cos, sin), θ and MuJoCo's hinge agree."""
    scenario = load_scenario("kinova_line", {"simulation.mode": "sampled"})
    robot = load_robot(scenario.robot, scenario.tip_frame, dict(scenario.locked_joints))
    assert robot.model.nq > robot.model.nv  # it has continuous joints
    dynamics = GroundTruthDynamics(robot, None, joint_damping=0.5, joint_friction=0.0)
    plant = MujocoPlant(robot, dynamics, None, 1.0, MujocoSettings("rk4"))
    x0 = np.concatenate([scenario.q0 + 3.0, np.zeros(robot.nv)])  # beyond ±π: one angle
    theirs = free_fall(plant.physics(1e-3, x0[: robot.nv], x0[robot.nv :]), x0, 300, 1e-3)
    ours = free_fall(native.RungeKuttaPhysics(dynamics.native), x0, 300, 1e-3)
    assert np.abs(theirs - ours).max() < 1e-7


def test_a_static_press_balances_the_torque_at_the_mapped_penetration():
    """Held by u = g(q0) + Jᵀ n f(0) at q0, the tip stays: MuJoCo's force is f(0), at χ0."""
    scenario = load_scenario("panda_1khz", {"plant.engine": "mujoco"})
    setup = build(scenario)
    engine, dynamics = setup.simulator.engine, setup.dynamics
    model = dynamics.robot.model  # the plant's: its payload included
    data = model.createData()
    q0 = scenario.q0
    frame = dynamics.robot.tip_frame_id
    pin.framesForwardKinematics(model, data, q0)
    jacobian = pin.computeFrameJacobian(model, data, q0, frame, pin.LOCAL_WORLD_ALIGNED)[:3]
    contact = dynamics.contact
    chi0 = contact.penetration(data.oMf[frame].translation)
    f0 = contact.normal_law.force(chi0)
    assert f0 == pytest.approx(3.0)  # the scenario's initial_force
    u = pin.computeGeneralizedGravity(model, data, q0) + jacobian.T @ contact.plane.normal * f0
    h = 1e-3
    physics = engine.physics(h, q0, np.zeros(7))
    x = np.concatenate([q0, np.zeros(7)])
    physics.reset(x)
    assert physics.normal_force == pytest.approx(f0, rel=1e-4)  # held at rest from the start
    for _ in range(500):
        x = physics.step(x, u, h)
    pin.framesForwardKinematics(model, data, x[:7])
    chi = contact.penetration(data.oMf[frame].translation)
    assert np.abs(x[:7] - q0).max() < 1e-6  # at rest where it started
    assert physics.normal_force == pytest.approx(f0, rel=1e-4)  # the force balance
    assert chi == pytest.approx(chi0, rel=1e-3)  # the mapping's stiffness: K = f(χ0)/χ0
    assert engine.mapping.operating_penetration == pytest.approx(chi0)


@pytest.fixture(scope="module")
def panda_runs():
    out = {}
    for engine in ("pinocchio", "mujoco"):
        scenario = load_scenario("panda_1khz", {"plant.engine": engine, "simulation.horizon": 0.3})
        setup = build(scenario)
        out[engine] = (scenario, setup, setup.simulator.run(scenario.q0, scenario.dq0))
    return out


def replay(setup, scenario, result) -> np.ndarray:
    """The controller of ``setup`` fed the measurements ``result`` recorded."""
    a = result.arrays
    controller = setup.controller
    controller.reset(a["q_measured"][0], a["dq_measured"][0], a["f_measured"][0], 0.3)
    return np.array(
        [
            controller.torque(t, q, dq, f)
            for t, q, dq, f in zip(a["t"], a["q_measured"], a["dq_measured"], a["f_measured"])
        ]
    )


def test_the_same_measurements_give_the_same_torques_whichever_engine(panda_runs):
    pin_scenario, pin_setup, pin_result = panda_runs["pinocchio"]
    mj_scenario, mj_setup, mj_result = panda_runs["mujoco"]
    assert pin_result.metrics["engine"] == "pinocchio" and mj_result.metrics["engine"] == "mujoco"
    # the two engines measured different worlds ...
    assert not np.array_equal(pin_result.arrays["f_measured"], mj_result.arrays["f_measured"])
    for result in (pin_result, mj_result):
        assert np.all(result.arrays["force_valid"] == 1)
        # ... and either engine's measurements give the recorded torques through either
        # engine's controller, bit for bit
        for setup, scenario in ((pin_setup, pin_scenario), (mj_setup, mj_scenario)):
            np.testing.assert_array_equal(replay(setup, scenario, result), result["u_command"])


def test_the_measured_force_is_mujocos(panda_runs):
    """The loop's f is MuJoCo's touch sensor, not pp_pin's law at the same state."""
    _, setup, result = panda_runs["mujoco"]
    contact = setup.dynamics.contact
    law = np.array([contact.normal_law.force(chi) for chi in result["penetration"]])
    assert np.abs(result["f"] - law).max() > 1e-3
    # at t = 0 MuJoCo's arm is held at rest in its initial contact: its force is f(0)
    assert result["f"][0] == pytest.approx(3.0, rel=1e-6)
    assert result.metrics["solver"]["engine"]["engine"] == "mujoco"
    assert result.metrics["solver"]["engine"]["contact"]["operating_force"] == pytest.approx(3.0)


def test_the_plant_perturbation_is_the_same_arm_on_both_engines():
    """mass_scale and a payload off the tip centre with its own inertia: MuJoCo's arm (the
    URDF's bodies scaled, a payload body welded to the tip's link) falls as pp_pin's does."""
    robot = load_robot("panda", "panda_hand", FINGERS)
    perturbation = PlantPerturbation(1.2, 0.8, (0.01, -0.02, 0.05), (2e-3, 3e-3, 4e-3))
    dynamics = GroundTruthDynamics(
        perturbation.apply(robot), None, joint_damping=0.5, joint_friction=0.0
    )
    plain = MujocoPlant(robot, dynamics, None, 1.0, MujocoSettings("rk4"))
    perturbed = MujocoPlant(robot, dynamics, perturbation, 1.0, MujocoSettings("rk4"))
    x0 = np.concatenate([Q0, np.zeros(7)])
    ours = free_fall(native.RungeKuttaPhysics(dynamics.native), x0, 300, 1e-3)
    theirs = free_fall(perturbed.physics(1e-3, Q0, np.zeros(7)), x0, 300, 1e-3)
    unperturbed = free_fall(plain.physics(1e-3, Q0, np.zeros(7)), x0, 300, 1e-3)
    assert np.abs(unperturbed - ours).max() > 1e-2  # the perturbation matters
    assert np.abs(theirs - ours).max() < 1e-10


@pytest.mark.skipif(not Path("/proc/self/maps").is_file(), reason="Linux's memory map")
def test_the_loop_calls_the_libmujoco_that_the_bindings_loaded():
    """The functions' addresses come from the same libmujoco file as the Python bindings':
    one copy is mapped, not a second one with its own state."""
    robot = load_robot("panda", "panda_hand", FINGERS)
    dynamics = GroundTruthDynamics(robot, None)
    MujocoPlant(robot, dynamics, None, 1.0).physics(1e-3, Q0, np.zeros(7))
    mapped = {
        line.split()[-1]
        for line in Path("/proc/self/maps").read_text().splitlines()
        if "libmujoco" in line.rsplit("/", 1)[-1]
    }
    assert len(mapped) == 1, mapped
