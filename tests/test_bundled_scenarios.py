"""Every bundled scenario other than the paper's (tests/test_paper_scenario.py) holds."""

import json
import subprocess
import sys

import numpy as np
import pytest
from result_files import ARRAYS, METRICS

from pp_pin.scenario import list_scenarios

OTHERS = [name for name in list_scenarios() if name != "paper"]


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
    assert done.returncode == 0, done.stderr
    with np.load(out / "result.npz") as data:
        arrays = {k: data[k] for k in data.files}
    return request.param, arrays, json.loads((out / "metrics.json").read_text())


def test_there_are_bundled_scenarios_beyond_the_paper():
    assert {"ur5_line", "panda_tilted_circle"} <= set(OTHERS)


def test_finishes_inside_every_envelope_and_keeps_contact(run):
    name, arrays, metrics = run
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
    limit = np.array(metrics["effort_limit"])
    assert np.all(np.abs(arrays["consistent_u"]).max(axis=0) <= limit)  # the motion's torque
    assert np.all(np.abs(arrays["u"]).max(axis=0) <= limit)  # and the commanded one


def test_writes_the_same_result_files_as_the_paper(run):
    name, arrays, metrics = run
    for key in (*ARRAYS, "step_xi", "consistent_u"):
        assert key in arrays, key
    for key in METRICS:
        assert key in metrics, key


@pytest.mark.parametrize("robot", ["ur10", "ur3"])
def test_an_arm_no_other_test_uses_runs_without_code_changes(robot):
    """The UR5 scenario on another example-robot-data arm: only the file changes."""
    import copy

    import tomllib

    from pp_pin._resources import scenario_dir
    from pp_pin.scenario import parse_scenario, run_scenario

    data = tomllib.loads((scenario_dir() / "ur5_line.toml").read_text())
    data = copy.deepcopy(data)
    data["robot"]["urdf"] = robot  # the only change: the path is relative to the tip at q0
    data["simulation"]["horizon"] = 1.0
    metrics = run_scenario(parse_scenario(data, robot)).metrics
    assert metrics["status"] == "finished", metrics["message"]
    assert metrics["inside_envelope"] is True and metrics["contact_lost"] is False
