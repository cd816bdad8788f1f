import dataclasses
import math

import numpy as np
import pinocchio as pin
import pytest

from pp_pin.baselines import (
    GravityModel,
    ImpedanceController,
    ImpedanceGains,
    ParallelForcePositionController,
    PDPIGains,
)
from pp_pin.exceptions import InfeasibleSpecificationError, ScenarioError
from pp_pin.scenario import build, load_scenario

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
GAINS = PDPIGains(
    position_stiffness=700.0,
    position_damping=40.0,
    force_gain=3.0,
    force_integral_gain=50.0,
    normal_damping=20.0,
    joint_damping=0.7,
    integral_period=2e-3,
)


def _by_hand(robot, task, t, q, dq):
    """p, J_v by Pinocchio on the full model; errors and the gravity torque by hand."""
    model = robot.model
    data = model.createData()
    pin.forwardKinematics(model, data, q, dq)
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    frame = model.getFrameId(robot.tip_frame)
    p = data.oMf[frame].translation
    jv = pin.getFrameJacobian(model, data, frame, LWA)[:3]
    pd, dpd, _ = task.position.evaluate(t)
    basis, n = task.plane.basis, task.plane.normal
    e_p, de_p = basis.T @ (p - pd), basis.T @ (jv @ dq - dpd)
    g = pin.computeGeneralizedGravity(model, model.createData(), q)
    return jv, e_p, de_p, float(n @ jv @ dq), float(task.force.evaluate(t)[0][0]), g


@pytest.fixture()
def state(paper_setup, rng):
    q = np.array([np.pi / 4, 0.7849, np.pi / 2]) + rng.normal(scale=0.05, size=3)
    return q, rng.normal(scale=0.5, size=3), float(rng.uniform(1.0, 5.0))


def test_gravity_model_is_the_nominal_models_gravity(paper_robot, rng):
    gravity = GravityModel(paper_robot.model)
    for _ in range(5):
        q = rng.uniform(-np.pi, np.pi, size=3)
        expected = pin.computeGeneralizedGravity(
            paper_robot.model, paper_robot.model.createData(), q
        )
        np.testing.assert_allclose(gravity.torque(q), expected, rtol=0, atol=1e-12)
        assert np.abs(expected).max() > 0.1


def test_gravity_model_is_a_copy_and_refuses_the_plant(paper_setup):
    model = pin.Model(paper_setup.robot.model)
    gravity = GravityModel(model)
    q = np.array([0.3, 0.2, 0.1])
    before = gravity.torque(q)
    model.inertias[2] = pin.Inertia.Zero()
    np.testing.assert_array_equal(gravity.torque(q), before)
    with pytest.raises(TypeError, match="must be a pinocchio.Model .* got GroundTruthDynamics"):
        GravityModel(paper_setup.dynamics)


def test_pd_pi_torque_law_by_hand(paper_setup, state):
    robot, task = paper_setup.robot, paper_setup.task
    controller = ParallelForcePositionController(
        paper_setup.kinematics, task, GAINS, GravityModel(robot.model)
    )
    q, dq, f = state
    f0 = 3.0
    controller.reset(q, dq, f0, 1.0)
    h = GAINS.integral_period
    e0 = f0 - float(task.force.evaluate(0.0)[0][0])
    for t, integral in ((0.4 * h, 0.4 * h * e0), (2.5 * h, None)):
        jv, e_p, de_p, v_n, fd, g = _by_hand(robot, task, t, q, dq)
        e_f = f - fd
        if integral is None:  # knots at h and 2h sampled by this call: h e0 + h e_f + h/2 e_f
            integral = h * e0 + 1.5 * h * e_f
        normal = fd - GAINS.force_gain * e_f - GAINS.force_integral_gain * integral - 20.0 * v_n
        force = task.plane.basis @ (-700.0 * e_p - 40.0 * de_p) + task.plane.normal * normal
        expected = jv.T @ force + g - 0.7 * dq
        u = controller.torque(t, q, dq, f)
        np.testing.assert_allclose(u, expected, rtol=1e-12, atol=1e-10)
        assert controller.diagnostics()["force_integral"] == pytest.approx(50.0 * integral)


def test_pd_pi_integrator_keeps_its_samples_and_resets(paper_setup):
    task = paper_setup.task
    controller = ParallelForcePositionController(
        paper_setup.kinematics, task, GAINS, GravityModel(paper_setup.robot.model)
    )
    q, dq, h = np.array([np.pi / 4, 0.7849, np.pi / 2]), np.zeros(3), GAINS.integral_period
    with pytest.raises(RuntimeError, match="call reset"):
        controller.torque(0.0, q, dq, 3.0)
    fd = [float(task.force.evaluate(t)[0][0]) for t in (0.0, 2.5 * h)]
    controller.reset(q, dq, 3.0, 1.0)
    controller.torque(2.5 * h, q, dq, 4.0)
    first = controller.diagnostics()["force_integral"]
    # back in time (a rejected solver step): the knot of t = 0 holds e_f(0) = 3 - f_d(0)
    controller.torque(0.5 * h, q, dq, 9.0)
    assert controller.diagnostics()["force_integral"] == pytest.approx(50 * 0.5 * h * (3 - fd[0]))
    # forward again with another force: the knots sampled before are kept
    controller.torque(2.5 * h, q, dq, 9.0)
    assert controller.diagnostics()["force_integral"] == pytest.approx(first)
    assert first == pytest.approx(50 * (h * (3 - fd[0]) + 1.5 * h * (4 - fd[1])))
    controller.reset(q, dq, 1.5, 1.0)
    controller.torque(0.5 * h, q, dq, 9.0)
    assert controller.diagnostics()["force_integral"] == pytest.approx(50 * 0.5 * h * (1.5 - fd[0]))


def test_pd_pi_integrator_is_clamped(paper_setup):
    gains = dataclasses.replace(GAINS, integral_limit=0.1)
    controller = ParallelForcePositionController(
        paper_setup.kinematics, paper_setup.task, gains, GravityModel(paper_setup.robot.model)
    )
    q = np.array([np.pi / 4, 0.7849, np.pi / 2])
    controller.reset(q, np.zeros(3), 20.0, 1.0)
    controller.torque(0.5, q, np.zeros(3), 20.0)
    assert controller.diagnostics()["force_integral"] == pytest.approx(0.1, rel=1e-12)
    controller.reset(q, np.zeros(3), -20.0, 1.0)
    controller.torque(0.5, q, np.zeros(3), -20.0)
    assert controller.diagnostics()["force_integral"] == pytest.approx(-0.1, rel=1e-12)


def test_impedance_torque_law_by_hand(paper_setup, state):
    robot, task = paper_setup.robot, paper_setup.task
    gains = ImpedanceGains(stiffness=900.0, damping=35.0, normal_damping=12.0, joint_damping=0.4)
    controller = ImpedanceController(paper_setup.kinematics, task, gains, GravityModel(robot.model))
    q, dq, f = state
    t = 0.37
    jv, e_p, de_p, v_n, fd, g = _by_hand(robot, task, t, q, dq)
    force = task.plane.basis @ (-900.0 * e_p - 35.0 * de_p) + task.plane.normal * (fd - 12 * v_n)
    u = controller.torque(t, q, dq, f)
    np.testing.assert_allclose(u, jv.T @ force + g - 0.4 * dq, rtol=1e-12, atol=1e-10)
    np.testing.assert_array_equal(controller.torque(t, q, dq, 2 * f), u)  # f is not fed back


@pytest.mark.parametrize(
    ("cls", "change", "message"),
    [
        (
            PDPIGains,
            {"position_stiffness": -1.0},
            "pd_pi gain position_stiffness must be finite and > 0, got -1.0",
        ),
        (PDPIGains, {"force_gain": math.nan}, "pd_pi gain force_gain must be finite and >= 0"),
        (PDPIGains, {"integral_period": 0.0}, "pd_pi gain integral_period must be finite and > 0"),
        (PDPIGains, {"integral_limit": -math.inf}, "gain integral_limit must be a number and > 0"),
        (
            PDPIGains,
            {"joint_damping": True},
            "gain joint_damping must be finite and >= 0, got True",
        ),
        (ImpedanceGains, {"damping": 0.0}, "impedance gain damping must be finite and > 0, got 0"),
        (ImpedanceGains, {"normal_damping": -2.0}, "impedance gain normal_damping must be finite"),
    ],
)
def test_bad_gains_are_refused(cls, change, message):
    with pytest.raises(InfeasibleSpecificationError, match=message.replace("(", r"\(")):
        dataclasses.replace(cls.paper_arm(), **change)


def test_scenario_keys_of_the_baselines(paper_scenario):
    import tomllib

    from pp_pin._resources import scenario_dir
    from pp_pin.scenario import parse_scenario

    data = tomllib.loads((scenario_dir() / "paper.toml").read_text())
    data["controller"] = {"type": "pd_pi", "force_integral_gain": 7.0}
    scenario = parse_scenario(data)
    assert scenario.gains == dataclasses.replace(PDPIGains.paper_arm(), force_integral_gain=7.0)
    setup = build(scenario)
    assert isinstance(setup.controller, ParallelForcePositionController)
    assert setup.controller.gravity._model is not setup.dynamics.model
    assert setup.simulator.task is None  # not stopped by the PPC's envelopes
    data["controller"] = {"type": "impedance", "stiffnes": 1.0}
    unknown = r"controller.stiffnes: unknown key \(did you mean 'stiffness'\? valid here: "
    with pytest.raises(ScenarioError, match=unknown):
        parse_scenario(data)
    data["controller"] = {"type": "impedance", "damping": -3.0}
    with pytest.raises(ScenarioError, match=r"^controller.damping: must be > 0, got -3.0$"):
        parse_scenario(data)


def test_baselines_refuse_orientation_tasks():
    scenario = load_scenario("panda_tilted_circle")
    scenario = dataclasses.replace(
        scenario, controller="impedance", gains=ImpedanceGains.paper_arm()
    )
    with pytest.raises(ScenarioError, match=r"orientation components \['x', 'y'\]"):
        build(scenario)


@pytest.mark.parametrize("kind", ["pd_pi", "impedance"])
def test_baseline_holds_contact_on_the_paper_scenario(paper_scenario, kind):
    gains = {"pd_pi": PDPIGains, "impedance": ImpedanceGains}[kind].paper_arm()
    simulation = dataclasses.replace(paper_scenario.simulation, horizon=0.4)
    scenario = dataclasses.replace(
        paper_scenario, controller=kind, gains=gains, simulation=simulation
    )
    setup = build(scenario)
    result = setup.simulator.run(scenario.q0, scenario.dq0)
    m = result.metrics
    assert m["status"] == "finished" and m["t_end"] == pytest.approx(0.4)
    assert not m["contact_lost"] and m["min_normal_force"] > 0.5
    assert np.all(result["f"] > 0.5)
    # the tip has closed most of its initial 0.2 m error along the plane
    e = setup.task.errors(0.4, result["p"][-1], result["f"][-1])
    assert np.linalg.norm(e[:2]) < 0.01
