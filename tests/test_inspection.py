"""`pp_pin.inspection` and the commands on it: ``pp-pin robot`` and ``pp-pin check``."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from pp_pin.cli import main
from pp_pin.exceptions import FrameNotFoundError, UsageError
from pp_pin.inspection import (
    TOOL_AXES,
    check_scenario,
    check_text,
    inspect_robot,
    resolved_data,
    robot_text,
)
from pp_pin.scenario import load_scenario, with_overrides


@pytest.fixture(scope="module")
def ur10():
    return inspect_robot("ur10", suggest=True)


def test_the_robot_report_lists_joints_limits_and_frames(ur10):
    assert [j.name for j in ur10.joints][:2] == ["shoulder_pan_joint", "shoulder_lift_joint"]
    elbow = ur10.joints[2]
    assert elbow.type == "revolute"
    assert (elbow.lower, elbow.upper) == pytest.approx((-math.pi, math.pi))
    assert elbow.effort == 150 and elbow.velocity == pytest.approx(3.15)
    assert ur10.tip_frame == "tool0"  # the last frame of the last joint
    assert ("tool0", "wrist_3_joint") in ur10.frames
    assert "elbow_joint" not in {f.name for f in ur10.frames}  # joints' own frames left out
    assert ur10.mass == pytest.approx(28.7, abs=0.1)


def test_the_tip_pose_is_pinocchios():
    import pinocchio as pin

    from pp_pin.robot import load_robot

    q0 = [0.1, -1.0, 1.2, -0.3, 0.4, 0.5]
    report = inspect_robot("ur10", "tool0", q0)
    robot = load_robot("ur10", "tool0")
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, np.array(q0))
    placement = data.oMf[robot.tip_frame_id]
    np.testing.assert_allclose(report.tip_position, placement.translation, atol=1e-12)
    np.testing.assert_allclose(report.tip_rotation, placement.rotation, atol=1e-12)


def test_the_suggested_q0_points_the_tool_down_inside_the_limits(ur10):
    from pp_pin.robot import load_robot

    s = ur10.suggestion
    assert s.axis_error_deg < 1.0 and s.tip_position[2] > 0 and s.min_singular_value > 0.05
    robot = load_robot("ur10", "tool0")
    lower, upper = robot.position_limits
    assert np.all(lower <= s.q0) and np.all(np.array(s.q0) <= upper)
    rotation = inspect_robot("ur10", "tool0", s.q0).tip_rotation
    np.testing.assert_allclose(np.array(rotation)[:, 2], [0, 0, -1], atol=1e-3)


def test_the_suggestion_is_seeded():
    first = inspect_robot("paper_arm", suggest=True, seed=3).suggestion
    assert first == inspect_robot("paper_arm", suggest=True, seed=3).suggestion


def test_a_continuous_joint_has_no_limits():
    report = inspect_robot("kinova", "j2s6s200_end_effector")
    continuous = [j for j in report.joints if j.type == "continuous"]
    assert len(continuous) == 3
    assert all(j.lower == -math.inf and j.upper == math.inf for j in continuous)
    assert "| none |" in robot_text(report)


def test_bad_robot_input_is_refused_with_what_is_valid():
    with pytest.raises(UsageError, match=r"q0 must have 3 values, one per joint \(turret_joint"):
        inspect_robot("paper_arm", q0=[0.0])
    with pytest.raises(UsageError, match="tool axis must be one of x, y, z, -x, -y, -z, got 'w'"):
        inspect_robot("paper_arm", tool_axis="w")
    with pytest.raises(FrameNotFoundError, match="fingertip"):
        inspect_robot("paper_arm", "nope")
    assert TOOL_AXES == ("x", "y", "z", "-x", "-y", "-z")


def test_robot_command_prints_the_report_and_json(capsys):
    assert main(["robot", "paper_arm", "--q0", "0.1,0.2,0.3"]) == 0
    text = capsys.readouterr().out
    assert "| turret_joint | revolute |" in text
    assert "tip frame 'fingertip' at q0 = [0.1, 0.2, 0.3]" in text
    assert main(["robot", "paper_arm", "--json", "--suggest-q0"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["tip_frame"] == "fingertip" and len(data["suggestion"]["q0"]) == 3
    assert [j["name"] for j in data["joints"]][0] == "turret_joint"


def test_robot_command_locks_joints(capsys):
    assert main(["robot", "panda", "--lock", "panda_finger_joint1=0", "--lock",
                 "panda_finger_joint2=0"]) == 0  # fmt: skip
    text = capsys.readouterr().out
    assert "7 joints" in text and "locked: panda_finger_joint1 = 0" in text


def test_robot_command_bad_input_exits_2(capsys):
    assert main(["robot", "paper_arm", "--tool-axis", "w"]) == 2
    assert "tool axis must be one of" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exited:
        main(["robot", "paper_arm", "--lock", "turret_joint"])
    assert exited.value.code == 2
    assert "expected JOINT=VALUE" in capsys.readouterr().err


# --- check ---------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def paper_check():
    return check_scenario(load_scenario("paper"))


def test_check_places_the_plane_and_the_penetration(paper_check):
    c = paper_check
    assert c.mode == "continuous" and c.physics_step is None and c.loop_gain is None
    assert c.plane_normal == (0.0, 0.0, -1.0)
    assert c.plane_point[2] == pytest.approx(-0.0423226, abs=1e-6)  # f(0) = 3 N
    assert c.initial_force == pytest.approx(3.0)
    assert c.peak_desired_force == pytest.approx(5.0)  # 3 - 2 cos t
    assert c.peak_penetration == pytest.approx((5.0 / 5000.0) ** (1 / 1.5))  # Hertz
    assert c.tip_radius == 0.05
    assert c.velocity_gain_rate > 0 and c.expected_run_time > 0


def test_check_fills_in_the_defaults(paper_check):
    resolved = paper_check.resolved
    assert "startup_window" in resolved["simulation"]
    assert "source" not in resolved  # only TOML keys
    assert resolved["robot"]["tip_frame"] == "fingertip"


def test_check_of_a_sampled_loop_names_the_step_and_its_key():
    scenario = load_scenario("tests/scenarios/z1_line.toml")
    c = check_scenario(scenario, probe_periods=20)
    assert c.mode == "sampled" and c.control_period == 2e-3
    step = c.physics_step
    assert "joint friction's slope" in step.limited_by and "robot.friction_velocity" in step.relax
    assert step.substeps == math.ceil(2e-3 / step.step - 1e-9)
    assert c.loop_gain == pytest.approx(c.velocity_gain_rate * 2e-3)
    relaxed = with_overrides(scenario, {"robot.friction_velocity": 10.0})
    assert check_scenario(relaxed, probe_periods=20).physics_step.step > step.step
    text = check_text(c)
    assert "to lengthen it: raise robot.friction_velocity" in text
    assert "loop gain at q0: T_s lambda_max(M^-1 K) = " in text


def test_check_runs_no_full_simulation(monkeypatch):
    """The probe is the only run, and it is short."""
    from pp_pin.simulation import SampledSimulator

    horizons = []
    original = SampledSimulator.run

    def run(self, *args, **kwargs):
        horizons.append(self.options.horizon)
        return original(self, *args, **kwargs)

    monkeypatch.setattr(SampledSimulator, "run", run)
    check_scenario(load_scenario("paper_sampled"), probe_periods=10)
    assert horizons == [pytest.approx(0.01)]


def test_check_command(capsys, tmp_path):
    assert main(["check", "paper"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("# the scenario as resolved")
    assert "static penetration at the peak desired force 5 N: 0.01 m, 20.0% of the tip" in out
    assert main(["check", "paper_sampled", "--json", "--set", "simulation.horizon=0.05"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["mode"] == "sampled" and data["horizon"] == 0.05
    assert data["physics_step"]["relax"]
    assert main(["check", "paper", "--set", "contact.tip_radius=-1"]) == 2
    assert "contact.tip_radius" in capsys.readouterr().err


def test_resolved_data_reparses_to_the_same_scenario():
    from pp_pin.scenario import parse_scenario

    scenario = load_scenario("panda_1khz")
    again = parse_scenario(resolved_data(scenario), "panda_1khz")
    np.testing.assert_array_equal(again.q0, scenario.q0)
    assert again.simulation == scenario.simulation
