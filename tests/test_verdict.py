"""The verdict: one status for a run, what makes it ``finished``, and the joint limits."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from pp_pin._resources import scenario_dir
from pp_pin.simulation.monitor import Violation
from pp_pin.simulation.verdict import (
    STATUSES,
    JointLimits,
    LimitCrossing,
    decide,
    exit_code,
    holds,
)

REPO = Path(__file__).resolve().parent.parent
NAMES = ("a", "b", "c")


def limits(**kwargs) -> JointLimits:
    values = {
        "lower": np.array([-1.0, -np.inf, 0.0]),
        "upper": np.array([1.0, np.inf, 2.0]),
        "velocity": np.array([2.0, 0.0, 3.0]),  # 0: the URDF gives none
        "effort": np.array([10.0, 20.0, np.inf]),
    }
    values.update(kwargs)
    return JointLimits(NAMES, **values)


def test_the_first_crossing_of_each_kind_is_kept():
    watch = limits()
    assert watch.check_state(0.0, np.array([0.5, 100.0, 1.0]), np.array([1.0, 50.0, 1.0])) is None
    crossing = watch.check_state(0.1, np.array([0.5, 0.0, -0.2]), np.zeros(3))
    assert crossing == LimitCrossing("position", 0.1, "c", -0.2, 0.0)
    assert crossing.describe() == (
        "joint 'c' position -0.2 rad below its lower limit 0 rad at t = 0.1 s"
    )
    assert watch.check_state(0.2, np.array([0.5, 0.0, -0.5]), np.zeros(3)) is None  # not again
    speed = watch.check_state(0.3, np.zeros(3), np.array([-2.5, 0.0, 0.0]))
    assert speed.status == "velocity_limit_exceeded" and speed.limit == 2.0
    assert sorted(watch.crossings) == ["position", "velocity"]


def test_the_torque_is_checked_after_the_startup_window_only():
    watch = limits(startup_window=0.05)
    assert watch.check_torque(0.01, np.array([100.0, 0.0, 0.0])) is None
    crossing = watch.check_torque(0.05, np.array([0.0, -20.5, 1e9]))
    assert crossing == LimitCrossing("effort", 0.05, "b", -20.5, 20.0)
    assert (
        crossing.describe() == "joint 'b' torque |-20.5| N m above its limit 20 N m at t = 0.05 s"
    )
    assert watch.metrics()["limit_crossings"] == [crossing._asdict()]


def test_a_joint_at_its_limit_is_not_beyond_it():
    """The limits are closed: a position, speed or torque equal to its limit (either side)
    crosses nothing; the next representable value beyond it does."""
    watch = limits()
    at = watch.check_state(0.1, np.array([-1.0, 0.0, 2.0]), np.array([2.0, 0.0, -3.0]))
    assert at is None and watch.check_torque(0.1, np.array([-10.0, 20.0, 0.0])) is None
    assert watch.check_state(0.2, np.array([1.0, 0.0, 0.0]), np.array([-2.0, 0.0, 3.0])) is None
    assert watch.check_torque(0.2, np.array([10.0, -20.0, 0.0])) is None
    beyond = watch.check_state(0.3, np.array([np.nextafter(-1.0, -2.0), 0.0, 1.0]), np.zeros(3))
    assert beyond == LimitCrossing("position", 0.3, "a", np.nextafter(-1.0, -2.0), -1.0)
    fast = watch.check_state(0.4, np.zeros(3), np.array([0.0, 0.0, np.nextafter(3.0, 4.0)]))
    assert fast.kind == "velocity" and fast.joint == "c"
    strong = watch.check_torque(0.5, np.array([0.0, np.nextafter(-20.0, -21.0), 0.0]))
    assert strong.kind == "effort" and strong.joint == "b"


def test_decide_names_every_failure_and_the_first_is_the_status(caplog):
    torque = LimitCrossing("effort", 0.3, "b", 25.0, 20.0)
    violation = Violation(0.5, "f", 1.01, 0.0, 1.0)
    status, message = decide(None, violation, 0.7, [torque])
    assert status == "effort_exceeded"
    assert message == (
        "reached the horizon, but joint 'b' torque |25| N m above its limit 20 N m at "
        "t = 0.3 s; xi_f = 1.01 crossed its upper bound (0, 1) at t = 0.5 s; contact lost at "
        "t = 0.7 s"
    )
    assert [r.getMessage() for r in caplog.records] == [f"{status}: {message}"]
    # a run that ended early keeps why it ended, and says what came before
    status, message = decide(("diverged", "state diverged at t = 0.9 s"), None, None, [torque])
    assert status == "diverged" and message.endswith("; before that: " + torque.describe())
    assert decide(None, None, None, []) == ("finished", "")
    assert holds({"status": "finished"}) and exit_code({"status": "finished"}) == 0
    assert not holds({"status": "contact_lost"}) and exit_code({"status": "contact_lost"}) == 1


def _pp_pin(*args):
    return subprocess.run(
        [sys.executable, "-m", "pp_pin.cli", *args], capture_output=True, text=True, timeout=600
    )


def test_torques_past_the_urdf_limits_do_not_exit_0(tmp_path):
    """The UR5 with the paper's D = 5 and nothing compensating its weight: every envelope
    holds, but the motor torque passes the URDF's limits; the run says which joint, when."""
    out = tmp_path / "ur5"
    done = _pp_pin(
        "run", "ur5_line", "--out", str(out), "--no-figures", "--set", "controller.damping=5.0"
    )
    assert done.returncode == 1, done.stderr
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["status"] == "effort_exceeded"
    crossing = metrics["limit_crossings"][0]
    assert abs(crossing["value"]) > crossing["limit"] and crossing["limit"] in (150.0, 28.0)
    assert metrics["inside_envelope"] is True  # what failed is the torque alone
    line = f"warning: effort_exceeded: joint {crossing['joint']!r} torque |"
    assert line in done.stderr and f"at t = {crossing['t']:.6g} s" in done.stderr
    # every line on stderr is a warning, prefixed as such, or the files written
    for text in done.stderr.splitlines():
        assert text.startswith(("warning: ", "wrote ")), text
    for name in ("result.npz", "metrics.json", "scenario.toml"):
        assert (out / name).is_file()  # every array kept


def test_a_joint_that_leaves_its_limits_does_not_exit_0(tmp_path):
    """The paper arm with its elbow limited to [1.5698, 1.5718] rad around q0."""
    text = (REPO / "urdf" / "paper_arm.urdf").read_text()
    start = text.index('<joint name="elbow_joint"')
    limit = text.index("<limit", start)
    end = text.index("/>", limit) + 2
    urdf = tmp_path / "tight_elbow.urdf"
    urdf.write_text(
        text[:limit]
        + '<limit effort="1000.0" velocity="10.0" lower="1.5698" upper="1.5718" />'
        + text[end:]
    )
    scenario = (scenario_dir() / "paper.toml").read_text()
    scenario = scenario.replace('urdf = "paper_arm"', f'urdf = "{urdf}"')
    path = tmp_path / "tight.toml"
    path.write_text(scenario)
    out = tmp_path / "run"
    done = _pp_pin("run", str(path), "--out", str(out), "--no-figures", "--horizon", "0.5")
    assert done.returncode == 1, done.stderr
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["status"] == "joint_limit_exceeded"
    crossing = metrics["limit_crossings"][0]
    assert crossing["joint"] == "elbow_joint" and crossing["limit"] in (1.5698, 1.5718)
    assert metrics["t_end"] == pytest.approx(crossing["t"])  # limits = "stop"
    assert metrics["message"].startswith("joint 'elbow_joint' position ")
    assert "warning: joint_limit_exceeded: joint 'elbow_joint' position" in done.stderr


def test_the_real_arms_page_names_every_status():
    page = (REPO / "docs" / "real_arms.md").read_text()
    assert [s for s in STATUSES if f"`{s}`" not in page] == []


def test_a_negative_torque_past_its_limit_is_the_runs_effort_crossing():
    """End to end: at t = 0 the sampled paper arm asks about −148 N m of its third joint; with
    a 100 N m limit on it the run reports that negative torque, by its value and time, as its
    effort crossing (a check of u > limit alone would name a later positive one)."""
    import dataclasses

    from pp_pin.actuators import Actuators
    from pp_pin.scenario import build, load_scenario

    sampled = load_scenario("paper_sampled")
    scenario = dataclasses.replace(
        sampled,
        simulation=dataclasses.replace(sampled.simulation, horizon=0.05, limits="report"),
        actuators=Actuators(effort_limit=(1000.0, 1000.0, 100.0)),
    )
    result = build(scenario).simulator.run(scenario.q0, scenario.dq0)
    crossing = result.metrics["limit_crossings"][0]
    assert result.metrics["status"] == "effort_exceeded"
    assert crossing["kind"] == "effort" and crossing["t"] == 0.0 and crossing["limit"] == 100.0
    assert crossing["value"] == pytest.approx(-148.2, abs=0.1)
    assert result.arrays["u"][0, 2] == -100.0  # the drive clipped it, symmetrically
