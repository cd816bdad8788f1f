"""Every bundled scenario other than the paper's (tests/test_paper_scenario.py) holds."""

import json
import subprocess
import sys

import numpy as np
import pytest
from result_files import ARRAYS, METRICS

from pp_pin.scenario import list_scenarios
from pp_pin.tuning.trial_run import RATE_LIMITED_SHARE

OTHERS = [name for name in list_scenarios() if name != "paper"]
RINGING = {  # sampled scenarios whose command rings (the verdict's smoothness check)
    "paper_sampled": "joint 'elbow_joint' command rings",  # its first 0.12 s: T_s λ 2.7
    "ur5_500hz": "joint 'shoulder_pan_joint' command rings",
    "xarm7_1khz": "joint 'joint2' command rings",
}
"""What rings, by the measure of docs/real_arms.md: these exit 1 with status ``ringing``
and hold otherwise (envelopes, contact, limits)."""


@pytest.fixture(scope="module", params=OTHERS)
def run(request, tmp_path_factory):
    out = tmp_path_factory.mktemp(request.param)
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "pp_pin.cli",
            "run",
            request.param,
            "--out",
            str(out),
            "--no-figures",
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == (1 if request.param in RINGING else 0), done.stderr
    with np.load(out / "result.npz") as data:
        arrays = {k: data[k] for k in data.files}
    return request.param, arrays, json.loads((out / "metrics.json").read_text())


def test_there_are_bundled_scenarios_beyond_the_paper():
    assert {"ur5_line", "panda_tilted_circle", "panda_1khz", "kinova_line"} <= set(OTHERS)


def test_finishes_inside_every_envelope_and_keeps_contact(run):
    name, arrays, metrics = run
    if name in RINGING:  # reached the horizon, the ringing its only failure
        assert metrics["status"] == "ringing" and RINGING[name] in metrics["message"]
        assert "; " not in metrics["message"]
    else:
        assert metrics["status"] == "finished", metrics["message"]
    assert metrics["t_end"] == pytest.approx(metrics["horizon"])
    assert metrics["inside_envelope"] is True and metrics["contact_lost"] is False
    assert np.all(arrays["lower"] < arrays["e"]) and np.all(arrays["e"] < arrays["upper"])
    xi_lower = arrays["lower"][0] / arrays["rho"][0]  # the limits of ξ, per error
    xi_upper = arrays["upper"][0] / arrays["rho"][0]
    assert np.all(xi_lower < arrays["step_xi"]) and np.all(arrays["step_xi"] < xi_upper)
    assert arrays["step_f"].min() > 0 and arrays["f"].min() > 0


def test_torques_stay_within_the_urdf_effort_limits(run):
    name, arrays, metrics = run
    assert metrics["over_effort_limit"] == [False] * len(metrics["effort_limit"])
    assert metrics["limit_crossings"] == []
    limit = np.array(metrics["effort_limit"])
    assert np.all(np.abs(arrays["consistent_u"]).max(axis=0) <= limit)  # the motor torque
    requested = arrays["u_command"] + arrays["u_drive"]  # what the drives were asked for
    assert np.all(np.abs(requested).max(axis=0) <= limit)
    if metrics.get("mode") == "sampled":
        assert metrics["n_effort_limited"] == 0 and not arrays["effort_limited"].any()


def test_joints_stay_inside_their_urdf_limits(run):
    name, arrays, metrics = run
    lower, upper = np.array(metrics["position_limits"], dtype=float).T  # null: no limit
    lower, upper = np.nan_to_num(lower, nan=-np.inf), np.nan_to_num(upper, nan=np.inf)
    assert np.all(arrays["step_q"] >= lower) and np.all(arrays["step_q"] <= upper)
    speed = np.array(metrics["velocity_limit"], dtype=float)
    assert np.all(np.abs(arrays["step_dq"]) <= np.nan_to_num(speed, nan=np.inf))


def test_panda_1khz_is_the_panda_as_it_is_run():
    """1 kHz, the drives' gravity compensation, a tool the drives do not know, D of tens."""
    from pp_pin.scenario import load_scenario

    scenario = load_scenario("panda_1khz")
    assert scenario.sampling.control_period == 1e-3
    assert scenario.actuators.gravity_compensation == "drive"
    assert scenario.actuators.effort_limit is None  # the URDF's: 87 and 12 N m
    assert scenario.plant.payload == 0.5
    assert scenario.sensors.force.noise_std > 0 and scenario.sensors.encoders.resolution > 0


@pytest.mark.parametrize(
    ("name", "period"), [("panda_1khz", 1e-3), ("ur5_500hz", 2e-3), ("xarm7_1khz", 1e-3)]
)
def test_the_tuned_arms_are_made_by_pp_pin_tune_as_they_are_run(name, period):
    """Each at its arm's loop rate, the drives' gravity compensation, an unknown payload."""
    from pp_pin._resources import scenario_dir
    from pp_pin.scenario import load_scenario

    made_by = (scenario_dir() / f"{name}.toml").read_text().splitlines()[1]  # after #:schema
    assert made_by.startswith(f"# Made by: pp-pin tune pp_pin/scenarios/untuned/{name}.toml ")
    scenario = load_scenario(name)
    assert scenario.sampling.control_period == period
    assert scenario.actuators.gravity_compensation == "drive"
    assert scenario.plant.payload > 0 and scenario.gains.force_rate_floor > 0


def test_the_tuned_arms_hold_with_the_margin(run):
    name, arrays, metrics = run
    if name not in {"panda_1khz", "ur5_500hz", "xarm7_1khz"}:
        pytest.skip("not made by pp-pin tune")
    worst = max(abs(v) for key in ("xi_max", "xi_min") for v in metrics[key].values())
    # a clipping rate limit (the Franka's) may act on the share of samples the tuner allows
    assert worst <= 0.8 and metrics["n_rate_limited"] <= RATE_LIMITED_SHARE * arrays["t"].size


def test_writes_the_same_result_files_as_the_paper(run):
    name, arrays, metrics = run
    for key in (*ARRAYS, "step_xi", "consistent_u"):
        assert key in arrays, key
    for key in METRICS:
        assert key in metrics, key


@pytest.mark.parametrize(
    ("robot", "model_name", "upper_arm"), [("ur10", "ur10", 0.6357), ("ur3_limited", "ur3", 0.2606)]
)
def test_an_arm_no_other_test_uses_runs_without_code_changes(robot, model_name, upper_arm):
    """The UR5 scenario on another example-robot-data arm: only the file changes.

    example-robot-data's ``ur3`` loads its UR5; ``ur3_limited`` is the UR3, whose elbow is
    0.261 m from its shoulder against the UR5's 0.442 m.
    """
    import copy

    import tomllib

    from pp_pin._resources import scenario_dir
    from pp_pin.scenario import build, parse_scenario, run_scenario

    data = tomllib.loads((scenario_dir() / "ur5_line.toml").read_text())
    data = copy.deepcopy(data)
    data["robot"]["urdf"] = robot  # the only change: the path is relative to the tip at q0
    data["simulation"]["horizon"] = 1.0
    scenario = parse_scenario(data, robot)
    model = build(scenario).robot.model
    assert model.name == model_name != "ur5"
    elbow = model.jointPlacements[model.getJointId("elbow_joint")].translation
    assert abs(np.linalg.norm(elbow) - upper_arm) < 1e-3  # shoulder to elbow [m]
    metrics = run_scenario(scenario).metrics
    assert metrics["status"] == "finished", metrics["message"]
    assert metrics["inside_envelope"] is True and metrics["contact_lost"] is False
