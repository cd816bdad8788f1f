"""Torque and torque-rate limits: clipped and flagged."""

import math

import numpy as np
import pytest

from pp_pin.actuators import Actuators
from pp_pin.exceptions import InfeasibleSpecificationError


def drives_of(actuators: Actuators, urdf_effort: np.ndarray, period: float = 1e-3):
    """The drives of an arm no profile describes (the generic one), with these URDF limits."""
    speeds = np.full(urdf_effort.size, math.inf)
    return actuators.drive(actuators.limits("test arm", urdf_effort, speeds), period)


def test_effort_limit_clips_and_flags():
    drive = drives_of(Actuators(effort_limit=(10.0, 5.0)), np.array([100.0, 100.0]))
    out = drive.apply(np.array([12.0, -3.0]))
    np.testing.assert_array_equal(out.torque, [10.0, -3.0])
    assert out.effort_limited and not out.rate_limited
    out = drive.apply(np.array([1.0, -3.0]))
    assert not out.effort_limited


def test_default_is_the_urdf_limit():
    drive = drives_of(Actuators(), np.array([2.0, 3.0]))
    out = drive.apply(np.array([-5.0, 5.0]))
    np.testing.assert_array_equal(out.torque, [-2.0, 3.0])


def test_rate_limit_bounds_the_change_per_period_but_not_the_first_sample():
    drive = drives_of(Actuators(effort_limit=math.inf, rate_limit=1000.0), np.zeros(1))
    first = drive.apply(np.array([50.0]))
    assert first.torque[0] == 50.0 and not first.rate_limited
    steps = [drive.apply(np.array([60.0])) for _ in range(12)]
    np.testing.assert_allclose([s.torque[0] for s in steps], np.minimum(51.0 + np.arange(12), 60.0))
    assert [s.rate_limited for s in steps] == [True] * 9 + [False] * 3


def test_zero_urdf_limit_needs_an_explicit_limit():
    with pytest.raises(
        InfeasibleSpecificationError, match="include a zero: set actuator effort_limit"
    ):
        drives_of(Actuators(), np.array([1.0, 0.0]))


def test_wrong_size_is_named():
    with pytest.raises(InfeasibleSpecificationError) as info:
        drives_of(Actuators(effort_limit=(1.0, 2.0)), np.ones(3))
    assert str(info.value) == "actuator effort_limit: expected a scalar or 3 values, got (1.0, 2.0)"


# --- the drives' compensation --------------------------------------------------------------

import dataclasses  # noqa: E402

import pinocchio as pin  # noqa: E402

from pp_pin.scenario import build, load_scenario, with_overrides  # noqa: E402


def _free_arm(horizon: float, **tables):
    """The paper arm without contact or task, passive, from q0 at rest."""
    data = {
        "robot": {"urdf": "paper_arm", "tip_frame": "fingertip", "q0": [0.3, 0.8, 0.9]},
        "controller": {"type": "passive"},
        "simulation": {"horizon": horizon, "output_dt": 1e-3},
        **tables,
    }
    from pp_pin.scenario import parse_scenario

    scenario = parse_scenario(data, "free")
    return scenario, build(scenario)


def test_the_drives_gravity_holds_an_arm_whose_model_is_exact():
    """Passive controller, u = 0: with the drives' gravity the arm stays where it is; with
    a tool the drives do not know, it sags by exactly that residual."""
    scenario, setup = _free_arm(0.2, actuators={"gravity_compensation": "drive"})
    result = setup.simulator.run(scenario.q0)
    np.testing.assert_allclose(result["q"], np.tile(scenario.q0, (result["t"].size, 1)), atol=1e-9)
    model = setup.robot.model
    gravity = pin.computeGeneralizedGravity(model, model.createData(), scenario.q0)
    np.testing.assert_allclose(result["u_drive"][0], gravity, rtol=1e-12)
    np.testing.assert_allclose(result["u"][5], gravity, rtol=1e-6)  # the motor torque
    assert np.abs(result["u_command"]).max() < 1e-6 * np.abs(gravity).max()
    assert result.metrics["peak_drive"]["all"] == pytest.approx(np.abs(gravity), rel=1e-6)
    loaded, setup = _free_arm(
        0.2, actuators={"gravity_compensation": "drive"}, plant={"payload": 0.2}
    )
    sagged = setup.simulator.run(loaded.q0)
    assert np.abs(sagged["q"][-1] - loaded.q0).max() > 1e-2


def test_friction_compensation_cancels_the_plants_joint_friction(tmp_path):
    """The plant's Coulomb friction (the URDF's) is what the drives add back."""
    from pathlib import Path

    text = (Path(__file__).parents[1] / "urdf" / "paper_arm.urdf").read_text()
    urdf = tmp_path / "rubbing.urdf"
    urdf.write_text(text.replace('friction="0.0"', 'friction="0.8"'))
    robot = {"urdf": str(urdf), "tip_frame": "fingertip", "q0": [0.3, 0.8, 0.9]}
    robot["dq0"] = [0.5, -0.3, 0.2]
    runs = {}
    for compensate in (False, True):
        scenario, setup = _free_arm(
            0.1,
            robot=robot,
            actuators={"gravity_compensation": "drive", "friction_compensation": compensate},
        )
        runs[compensate] = setup.simulator.run(scenario.q0, scenario.dq0)
    # compensated, the arm coasts (gravity and friction both cancelled): its kinetic energy
    # is conserved; uncompensated, friction takes energy out
    model = load_robot_model(urdf)
    data = model.createData()

    def kinetic(run, i):
        return pin.computeKineticEnergy(model, data, run["q"][i], run["dq"][i])

    start = kinetic(runs[True], 0)
    assert kinetic(runs[True], -1) == pytest.approx(start, rel=1e-6)
    assert kinetic(runs[False], -1) < 0.9 * start
    run = runs[True]
    gravity = [pin.computeGeneralizedGravity(model, data, q) for q in run["q"]]
    friction = run["u_drive"] - np.array(gravity)
    np.testing.assert_allclose(friction, 0.8 * np.tanh(run["dq"] / 0.01), atol=1e-12)


def load_robot_model(urdf):
    from pp_pin import load_robot

    return load_robot(urdf, "fingertip").model


def test_the_sampled_drives_compensate_at_the_encoders_reading_and_hold_it():
    sampled = with_overrides(load_scenario("panda_1khz"), {"simulation.horizon": 0.01})
    setup = build(sampled)
    result = setup.simulator.run(sampled.q0, sampled.dq0)
    a = result.arrays
    model = setup.robot.model  # the drives' model: the URDF as loaded, no payload
    data = model.createData()
    encoders = dataclasses.replace(sampled.sensors.encoders).channel(1e-3)
    for k in range(a["t"].size):
        q_m, _ = encoders.read(a["q"][k], a["dq"][k])
        gravity = pin.computeGeneralizedGravity(model, data, q_m)
        np.testing.assert_allclose(a["u_drive"][k], gravity, rtol=1e-12, atol=1e-12)
    # held with the command, through the limits (none active): u = u_command + u_drive
    np.testing.assert_allclose(a["u"], a["u_command"] + a["u_drive"], rtol=0, atol=1e-12)
    assert result.metrics["gravity_compensation"] == "drive"


def test_gravity_compensation_values_are_checked():
    with pytest.raises(InfeasibleSpecificationError, match="gravity_compensation must be one of"):
        Actuators(gravity_compensation="robot")


def test_actuators_in_continuous_time_have_no_rate_limit():
    from pp_pin.exceptions import ScenarioError

    with pytest.raises(ScenarioError) as info:
        load_scenario("paper", {"actuators.rate_limit": 1000.0})
    assert str(info.value) == (
        'actuators.rate_limit: only for a sampled loop; add mode = "sampled" to [simulation] '
        "(in continuous time the torque is checked, not limited)"
    )
    scenario = load_scenario("paper", {"actuators.gravity_compensation": "drive"})
    assert build(scenario).simulator.compensation is not None  # allowed in continuous time


def test_effort_limit_is_symmetric_and_per_joint():
    drive = drives_of(Actuators(effort_limit=(10.0, 5.0, 2.0)), np.full(3, 100.0))
    cases = [  # command, applied, limited
        ([-12.0, 3.0, 0.0], [-10.0, 3.0, 0.0], True),
        ([9.0, -6.0, 1.0], [9.0, -5.0, 1.0], True),
        ([0.0, 0.0, -2.5], [0.0, 0.0, -2.0], True),
        ([-10.0, 5.0, -2.0], [-10.0, 5.0, -2.0], False),  # at the limit is not beyond it
        ([-9.0, -4.0, 1.5], [-9.0, -4.0, 1.5], False),
    ]
    for command, applied, limited in cases:
        out = drive.apply(np.array(command))
        np.testing.assert_array_equal(out.torque, applied)
        assert out.effort_limited is limited and out.rate_limited is False, command


def test_rate_limit_is_symmetric_per_joint_and_relative_to_the_applied_torque():
    # 2000 N m/s at 1 ms: 2 N m per period on joint 1, unlimited on joint 2
    drive = drives_of(Actuators(effort_limit=10.0, rate_limit=(2000.0, math.inf)), np.ones(2))
    out = drive.apply(np.array([50.0, -50.0]))  # first sample: only the torque limit
    np.testing.assert_array_equal(out.torque, [10.0, -10.0])
    assert out.effort_limited and not out.rate_limited
    out = drive.apply(np.array([-50.0, 50.0]))  # from the applied 10, not the command 50
    np.testing.assert_array_equal(out.torque, [8.0, 10.0])
    assert out.rate_limited and out.effort_limited
    out = drive.apply(np.array([7.0, 3.0]))  # within 2 N m of 8: no limit active
    np.testing.assert_array_equal(out.torque, [7.0, 3.0])
    assert not out.rate_limited and not out.effort_limited
    out = drive.apply(np.array([3.0, 3.0]))
    np.testing.assert_array_equal(out.torque, [5.0, 3.0])
    assert out.rate_limited and not out.effort_limited


def test_a_non_finite_command_is_refused():
    drive = drives_of(Actuators(), np.array([2.0, 3.0]))
    with pytest.raises(ValueError, match="must be finite"):
        drive.apply(np.array([np.nan, 0.0]))


@pytest.mark.parametrize("value", [0.0, -1.0, math.nan, (1.0, 0.0)])
def test_limits_must_be_positive(value):
    with pytest.raises(InfeasibleSpecificationError, match="must be > 0"):
        Actuators(effort_limit=value)
    with pytest.raises(InfeasibleSpecificationError, match="must be > 0"):
        Actuators(rate_limit=value)
