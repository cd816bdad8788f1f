"""The parts of ``pp-pin deploy`` that need no robot: the rate limit, the checks, the force."""

from __future__ import annotations

import sys
from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest

from pp_pin.deployment import DeployOptions, NormalForce, RobotForceEstimate, check_scenario
from pp_pin.deployment.franka import check_robot, pylibfranka
from pp_pin.deployment.options import is_loopback
from pp_pin.deployment.rate_limit import DELTA_T, MAX_TORQUE_RATE, limit_rate
from pp_pin.exceptions import RobotConnectionError, ScenarioError, UsageError
from pp_pin.robot import load_robot
from pp_pin.scenario import load_scenario
from pp_pin.sensors import ForceSensor


def _libfranka_limit_rate(max_derivatives, commanded, last):
    """libfranka 0.21's ``limitRate`` (src/rate_limiting.cpp), joint by joint."""
    out = []
    for i in range(7):
        derivative = (commanded[i] - last[i]) / 1e-3
        out.append(last[i] + max(min(derivative, max_derivatives[i]), -max_derivatives[i]) * 1e-3)
    return np.array(out)


def test_the_rate_limit_is_libfrankas_formula(rng):
    for _ in range(200):
        last = rng.uniform(-80, 80, 7)
        commanded = last + rng.normal(0, 2.0, 7)  # some steps inside 1 N m, some beyond
        limited = limit_rate(MAX_TORQUE_RATE, commanded, last)
        assert np.array_equal(limited, _libfranka_limit_rate(MAX_TORQUE_RATE, commanded, last))
        assert np.all(np.abs(limited - last) / DELTA_T <= MAX_TORQUE_RATE + 1e-9)
        inside = np.abs(commanded - last) / DELTA_T <= MAX_TORQUE_RATE
        assert np.array_equal(limited[inside], commanded[inside])


def test_the_rate_limit_is_libfrankas_constant():
    assert np.all(MAX_TORQUE_RATE == 1000.0 - 1e-3)  # kMaxTorqueRate: 1000 - kLimitEps


def test_the_rate_limit_refuses_a_torque_that_is_not_finite():
    with pytest.raises(ValueError, match="infinite or NaN"):
        limit_rate(MAX_TORQUE_RATE, np.array([0, 0, np.nan, 0, 0, 0, 0.0]), np.zeros(7))


def test_a_scenario_that_cannot_run_on_a_franka_names_its_key():
    with pytest.raises(ScenarioError, match="simulation.control_period"):
        check_scenario(load_scenario("paper"))  # continuous time
    drive = {"actuators.gravity_compensation": "none"}
    with pytest.raises(ScenarioError, match='actuators.gravity_compensation: .* "drive"'):
        check_scenario(load_scenario("panda_1khz", drive))
    check_scenario(load_scenario("panda_1khz"))  # 1 kHz, drive: it can


@pytest.mark.parametrize(
    "field, value, message",
    [
        ("approach_speed", 0.2, "approach_speed must be a number > 0 and at most 0.05"),
        ("approach_reach", 0.0, "approach_reach must be a number > 0"),
        ("realtime", "sometimes", "realtime must be one of auto, enforce, ignore"),
        ("joint_stiffness", (1.0,) * 6, "joint_stiffness must be 7 numbers > 0"),
    ],
)
def test_deploy_options_say_what_is_valid(field, value, message):
    with pytest.raises(UsageError, match=message):
        DeployOptions(**{field: value})


def test_real_time_is_enforced_except_on_loopback():
    assert is_loopback("127.0.0.1") and is_loopback("127.0.23.1") and is_loopback("localhost")
    assert not is_loopback("172.16.0.2") and not is_loopback("robot.lab")
    assert DeployOptions().realtime_enforced("172.16.0.2")
    assert not DeployOptions().realtime_enforced("127.0.0.1")
    assert DeployOptions(realtime="enforce").realtime_enforced("127.0.0.1")


def test_without_pylibfranka_deploy_says_what_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "pylibfranka", None)  # import fails
    with pytest.raises(UsageError, match=r"pip install 'pp-pin\[franka\]'"):
        pylibfranka()


def test_the_normal_force_is_the_estimate_on_the_normal_filtered_as_the_sensor():
    normal = np.array([0.0, 0.0, -1.0])  # a table: into the surface is down
    sensor = ForceSensor(noise_std=0.5, bias=3.0, cutoff_frequency=50.0, dropout_probability=0.1)
    force = NormalForce(RobotForceEstimate(), normal, sensor, DELTA_T)
    pressing = SimpleNamespace(O_F_ext_hat_K=[1.0, 2.0, -4.0, 0.1, 0.2, 0.3])
    raw, filtered = force.read(pressing)
    assert raw == 4.0 and filtered == 4.0  # the filter settles at the first value
    step = SimpleNamespace(O_F_ext_hat_K=[0.0, 0.0, -6.0, 0.0, 0.0, 0.0])
    raw, filtered = force.read(step)
    gain = -np.expm1(-2 * np.pi * 50.0 * DELTA_T)  # the sensor's first-order low-pass
    assert raw == 6.0 and filtered == pytest.approx(4.0 + gain * 2.0)  # no noise, no bias
    flipped = NormalForce(RobotForceEstimate(sign=-1.0), normal, None, DELTA_T)
    assert flipped.read(pressing) == (-4.0, -4.0)


def _franka_state(model: pin.Model, q: np.ndarray, flange: str, shift=(0.0, 0.0, 0.0)):
    """A robot state whose O_T_EE is ``flange`` at q (F_T_EE: 10 cm along z), moved by shift."""
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    o_t_f = data.oMf[model.getFrameId(flange)].homogeneous.copy()
    o_t_f[:3, 3] += shift
    f_t_ee = np.eye(4)
    f_t_ee[2, 3] = 0.1
    as_column_major = lambda m: tuple(m.flatten(order="F"))  # noqa: E731
    return SimpleNamespace(
        q=tuple(q), O_T_EE=as_column_major(o_t_f @ f_t_ee), F_T_EE=as_column_major(f_t_ee)
    )


@pytest.fixture(scope="module")
def panda():
    locked = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}
    return load_robot("panda", "panda_hand", locked_joints=locked)


def test_the_robot_check_accepts_the_urdf_of_the_robot(panda):
    q = np.array([0.0, -0.4, 0.0, -2.3, 0.0, 2.2, 0.8])
    check_robot(panda, _franka_state(panda.model, q, "panda_link8"), "sim")


def test_the_robot_check_refuses_a_flange_elsewhere(panda):
    q = np.array([0.0, -0.4, 0.0, -2.3, 0.0, 2.2, 0.8])
    state = _franka_state(panda.model, q, "panda_link8", shift=(0.0, 0.02, 0.0))
    with pytest.raises(RobotConnectionError, match=r"20 mm from the flange .* not this robot"):
        check_robot(panda, state, "sim")


def test_the_robot_check_refuses_joints_outside_the_urdfs_limits(panda):
    q = np.array([0.0, -0.4, 0.0, -2.3, 0.0, 2.2, 0.8])
    state = _franka_state(panda.model, q, "panda_link8")
    state.q = (0.0, -0.4, 0.0, 0.5, 0.0, 2.2, 0.8)  # joint 4 above the Panda's -0.0698
    with pytest.raises(RobotConnectionError, match="joint 4 at 0.5 rad, outside"):
        check_robot(panda, state, "sim")


def test_the_robot_check_refuses_an_arm_with_other_joints():
    ur5 = load_robot("ur5", "tool0")
    state = SimpleNamespace(
        q=(0.0,) * 7, O_T_EE=tuple(np.eye(4).flat), F_T_EE=tuple(np.eye(4).flat)
    )
    with pytest.raises(RobotConnectionError, match="has 6 joints .* reports 7"):
        check_robot(ur5, state, "sim")


@pytest.mark.parametrize("missing", [("pylibfranka",), ("pylibfranka", "franky_sim")])
def test_without_the_extra_pp_pin_deploy_says_what_to_install(monkeypatch, capsys, missing):
    from pp_pin.cli import main

    for name in missing:  # the import fails (franky_sim also ships the FR3's URDF)
        monkeypatch.setitem(sys.modules, name, None)
    assert main(["deploy", "fr3_table", "--robot", "127.0.0.1"]) == 2
    assert "pip install 'pp-pin[franka]'" in capsys.readouterr().err


class _ReflexRobot:
    """A Franka whose torque motion a reflex aborts after ``cycles`` cycles."""

    def __init__(self, module, state, cycles: int):
        self.module, self.state, self.cycles = module, state, cycles
        self.sent: list[tuple[list[float], bool]] = []
        self.recoveries = 0

    def read_once(self):
        return self.state

    def set_collision_behavior(self, *thresholds):
        self.thresholds = thresholds

    def start_torque_control(self):
        return self

    def readOnce(self):
        if len(self.sent) >= self.cycles:
            raise self.module.ControlException("motion aborted by reflex! [cartesian_reflex]")
        return self.state, SimpleNamespace(to_sec=lambda: DELTA_T)

    def writeOnce(self, torques):
        self.sent.append((list(torques.tau_J), torques.motion_finished))

    def automatic_error_recovery(self):
        self.recoveries += 1


@pytest.mark.parametrize("recovery", [False, True])
def test_a_reflex_ends_the_run_with_its_message_and_recovers_only_when_asked(recovery):
    module = pylibfranka()  # the franka extra: .[dev] installs it
    from pp_pin.deployment import deploy
    from pp_pin.scenario import build

    scenario = load_scenario("fr3_table")
    model = build(scenario).robot.model
    state = _franka_state(model, scenario.q0, "fr3_link8")
    state.dq, state.O_F_ext_hat_K = (0.0,) * 7, (0.0,) * 6
    robot = _ReflexRobot(module, state, cycles=20)
    run = deploy(scenario, "sim", options=DeployOptions(error_recovery=recovery), robot=robot)
    metrics = run.result.metrics
    assert metrics["status"] == "robot_error"
    assert metrics["message"].startswith("the robot stopped the motion during the approach: ")
    assert "cartesian_reflex" in metrics["message"]
    assert robot.recoveries == int(recovery) and metrics["error_recovery"] is (recovery or None)
    assert metrics["drive_profile"] == "franka_fr3"
    assert len(run.result["t"]) == 20 and not any(finished for _, finished in robot.sent)
    assert robot.thresholds[1] == list(DeployOptions().upper_torque_thresholds)


def test_an_external_force_sensor_replaces_the_robots_estimate():
    module = pylibfranka()
    from pp_pin.deployment import deploy
    from pp_pin.scenario import build

    scenario = load_scenario("fr3_table")
    state = _franka_state(build(scenario).robot.model, scenario.q0, "fr3_link8")
    state.dq, state.O_F_ext_hat_K = (0.0,) * 7, (0.0,) * 6  # the estimate: no contact
    sensor = lambda state: np.array([0.0, 0.0, -3.5])  # noqa: E731 [N] pressing down, base frame
    robot = _ReflexRobot(module, state, cycles=5)
    run = deploy(scenario, "sim", options=DeployOptions(force_source=sensor), robot=robot)
    # the sensor's 3.5 N on the table's normal is the contact at once: the task had begun
    assert run.result.metrics["message"].startswith("the robot stopped the motion during the task")
    assert np.all(run.result["f_raw"] == 3.5) and run.result.metrics["plane_point"] is not None


@pytest.mark.parametrize("where", ["approach", "contact"])
def test_a_stop_half_way_through_a_cycle_leaves_no_half_written_row(where, monkeypatch, tmp_path):
    module = pylibfranka()
    from pp_pin.control import PrescribedPerformanceController
    from pp_pin.deployment import deploy
    from pp_pin.deployment.guarded_move import GuardedMove
    from pp_pin.scenario import build
    from pp_pin.simulation import SimulationResult

    scenario = load_scenario("fr3_table")
    state = _franka_state(build(scenario).robot.model, scenario.q0, "fr3_link8")
    state.dq, state.O_F_ext_hat_K = (0.0,) * 7, (0.0,) * 6
    calls = []

    def sensor(state):  # [N] the contact from the 6th cycle on, in the "contact" case
        calls.append(None)
        return np.array([0.0, 0.0, -3.5 if where == "contact" and len(calls) > 5 else 0.0])

    def interrupted(self, *args):  # a Ctrl-C after the cycle's state was recorded
        raise KeyboardInterrupt

    def approach(self, *args):
        return (interrupted if len(calls) > 5 else approach_torque)(self, *args)

    approach_torque = GuardedMove.torque
    monkeypatch.setattr(GuardedMove, "torque", approach)
    monkeypatch.setattr(PrescribedPerformanceController, "torque", interrupted)
    robot = _ReflexRobot(module, state, cycles=1000)
    options = DeployOptions(force_source=sensor)
    run = deploy(scenario, "sim", tmp_path / "out", options, robot=robot, reraise=False)
    assert isinstance(run.stop, KeyboardInterrupt)
    result = SimulationResult.load(tmp_path / "out")  # checks that every array is finite
    assert robot.sent[-1][1]  # the motion was finished with the last torque sent
    assert len(result["t"]) == len(robot.sent) - 1 == len(calls) - 1 >= 5
    assert result.metrics["message"] == "stopped by SIGINT during the approach"
    assert result.metrics["plane_point"] is None  # the contact's cycle was never recorded
