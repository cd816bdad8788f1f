"""Drive profiles: chosen by the robot's name, refused when they do not fit, what they limit."""

import numpy as np
import pytest

from pp_pin.actuators import Actuators
from pp_pin.drive_profiles import GENERIC, PROFILES, profile_for, resolve
from pp_pin.exceptions import InfeasibleSpecificationError, ScenarioError
from pp_pin.scenario import build, load_scenario, run_scenario


@pytest.mark.parametrize(
    ("robot", "nv", "profile"),
    [
        ("panda", 7, "franka_panda"),
        ("fr3", 7, "franka_fr3"),
        ("ur5", 6, "ur5"),
        ("UR10e", 6, "ur10"),
        ("j2s6s200", 6, "kinova_jaco2"),
        ("GEN3_URDF_V12", 7, "kinova_gen3"),
        ("xarm7", 7, "ufactory_xarm7"),
        ("paper_arm", 3, "generic"),
        ("iiwa14", 7, "generic"),
    ],
)
def test_auto_picks_the_profile_from_the_urdf_robot_name(robot, nv, profile):
    assert resolve("auto", robot, nv).name == profile


def test_a_profile_for_another_joint_count_falls_back_or_is_refused(caplog):
    assert profile_for("panda", 6) is GENERIC  # a Panda with a joint locked
    assert "describes 7 joints" in caplog.text
    with pytest.raises(InfeasibleSpecificationError, match="actuators.profile.*7 joints.*has 6"):
        resolve("franka_panda", "panda", 6)
    with pytest.raises(
        InfeasibleSpecificationError, match="unknown drive profile 'kuka'.*franka_fr3"
    ):
        resolve("kuka", "panda", 7)


def test_every_profile_states_its_source_and_is_consistent():
    for profile in PROFILES.values():
        assert profile.source and profile.arm
        assert profile.rate_action in ("clip", "stop")
        for values in (profile.velocity, profile.acceleration, profile.jerk):
            assert values is None or all(v > 0 for v in values)


def test_the_scenario_value_overrides_the_profile_and_urdf_speeds_give_way():
    effort, velocity = np.full(7, 87.0), np.full(7, 10.0)
    franka = Actuators().limits("panda", effort, velocity)
    assert franka.profile.name == "franka_panda" and franka.rate_action == "clip"
    np.testing.assert_array_equal(franka.torque_rate, 1000.0)
    np.testing.assert_array_equal(franka.velocity, [2.175] * 4 + [2.61] * 3)
    own = Actuators(rate_limit=500.0, rate_action="stop", jerk_limit=1.0).limits(
        "panda", effort, velocity
    )
    np.testing.assert_array_equal(own.torque_rate, 500.0)
    assert own.rate_action == "stop" and own.jerk.tolist() == [1.0] * 7
    generic = Actuators(profile="generic").limits("panda", effort, velocity)
    assert np.isinf(generic.torque_rate).all() and generic.velocity.tolist() == [10.0] * 7


def test_a_clipping_drive_limits_the_command_not_the_compensation():
    limits = Actuators(rate_limit=1000.0).limits("arm", np.full(1, 50.0), np.zeros(1))
    drive = Actuators().drive(limits, 1e-3)
    drive.apply(np.array([0.0]), np.array([10.0]))
    out = drive.apply(np.array([5.0]), np.array([20.0]))  # the command may move 1 N m
    np.testing.assert_array_equal(out.torque, [21.0])
    assert out.rate_limited
    stopping = Actuators(rate_limit=1000.0, rate_action="stop").limits(
        "arm", np.full(1, 50.0), np.zeros(1)
    )
    drive = Actuators().drive(stopping, 1e-3)
    drive.apply(np.array([0.0]))
    unclipped = drive.apply(np.array([5.0])).torque
    assert unclipped.tolist() == [5.0]  # not clipped: the verdict stops it


def test_a_named_profile_that_does_not_fit_the_arm_names_the_key():
    with pytest.raises(ScenarioError, match="actuators.profile.*describes 7 joints.*has 3"):
        build(load_scenario("paper_sampled", {"actuators.profile": "franka_panda"}))


def test_the_static_penetration_at_the_peak_force_is_refused_before_any_run():
    # 5000 N/m^1.5 at 6 N: chi = (6 / 5000)^(2/3) = 1.13 cm, past the tip radius
    overrides = {"contact.tip_radius": 0.01, "task.force.offset": 6.0, "task.force.amplitude": 0.0}
    with pytest.raises(ScenarioError, match="task.force and contact.tip_radius.*6 N.*0.01 m"):
        build(load_scenario("panda_1khz", overrides))


# paper_sampled past its ringing start (tests/test_sampled.py): a smooth run whose peak
# command rate, acceleration and jerk each check then finds, by the drive limits set
SMOOTH = {"simulation.horizon": 0.5, "simulation.startup_window": 0.15}


def smooth_run(**actuators) -> dict:
    keys = {f"actuators.{k}": v for k, v in actuators.items()}
    return run_scenario(load_scenario("paper_sampled", {**SMOOTH, **keys})).metrics


@pytest.mark.parametrize(
    ("key", "figure", "status"),
    [
        ("rate_limit", "peak_rate", "torque_rate_exceeded"),
        ("acceleration_limit", "peak_acceleration", "acceleration_limit_exceeded"),
        ("jerk_limit", "peak_jerk", "jerk_limit_exceeded"),
    ],
)
def test_each_drive_limit_fails_a_run_just_past_it_and_passes_one_just_above(key, figure, status):
    """The run's own peak sets the limit: 1 % under it fails with the joint named, 1 % over
    it passes (the rate limit with rate_action = "stop": a clipping drive is not a failure)."""
    stop = {"rate_action": "stop"} if key == "rate_limit" else {}
    nominal = smooth_run()
    assert nominal["status"] == "finished"
    peaks = np.array(nominal["smoothness"][figure])
    joint = int(peaks.argmax())
    m = smooth_run(**{key: float(peaks.max() * 1.01)}, **stop)
    assert m["status"] == "finished", m["message"]
    m = smooth_run(**{key: float(peaks.max() * 0.99)}, **stop)
    name = nominal["smoothness"]["joints"][joint]
    assert m["status"] == status and f"joint {name!r}" in m["message"]
    assert "above its limit" in m["message"] and " at t = " in m["message"]


def test_a_clipping_rate_limit_changes_the_loop_and_the_verdict_does_not_fail_it():
    unlimited = smooth_run()
    assert unlimited["drive_profile"] == "generic"  # the paper's arm: no vendor's profile
    peak = max(unlimited["smoothness"]["peak_rate"])
    m = smooth_run(rate_limit=peak / 2)  # the profile's action: clip
    assert m["n_rate_limited"] > 0 and m["status"] != "torque_rate_exceeded"


def test_the_bundled_panda_is_delivered_no_faster_than_the_franka_accepts():
    """panda_1khz on the franka_panda profile: what the drives deliver changes by at most
    1000 N m/s per joint (libfranka's kMaxTorqueRate, clipped), and the run is smooth."""
    m = run_scenario(load_scenario("panda_1khz")).metrics
    figures = m["smoothness"]
    assert m["status"] == "finished" and figures["torque_rate_limit"] == [1000.0] * 7
    assert m["drive_profile"] == "franka_panda"  # the metrics say which limits applied
    assert max(figures["peak_delivered_rate"]) <= 1000.0 * (1 + 1e-9)
    assert max(figures["max_reversal_share"]) <= figures["ringing_share"]
