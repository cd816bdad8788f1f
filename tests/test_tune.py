"""`pp-pin tune` end to end on an arm no bundled scenario uses (the Unitree Z1, 500 Hz)."""

import json
import subprocess
import sys

import pytest
import tomllib

from pp_pin import PPPinError, TuneOptions
from pp_pin.simulation.smoothness import RINGING_SHARE
from pp_pin.tuning.preparation import prepare
from pp_pin.tuning.trial_run import RATE_LIMITED_SHARE

Z1 = "tests/scenarios/z1_line.toml"


def pp_pin(*args: str, timeout: float = 900) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "pp_pin.cli", *args], capture_output=True, text=True, timeout=timeout
    )


PANDA = "pp_pin/scenarios/untuned/panda_1khz.toml"


@pytest.mark.slow
def test_tune_writes_a_scenario_that_run_finishes_smooth_with_no_limit_active(tmp_path):
    """The Panda at 1 kHz under its drive profile (1000 N m/s, clipped): the tuned
    scenario finishes, smooth, inside the margin, its rate limit on at most the share of
    samples the tuner tolerates."""
    out = tmp_path / "tuned"
    done = pp_pin("tune", PANDA, "--out", str(out), "--workers", "2", "--rounds", "4")
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("tune wall time ")
    text = (out / "tuned.toml").read_text()
    assert text.startswith(f"# Made by: pp-pin tune {PANDA} --out {out} --workers 2")
    tuned = tomllib.loads(text)
    simulation = tuned["simulation"]
    assert simulation["mode"] == "sampled" and simulation["control_period"] == 1e-3
    report = (out / "report.md").read_text()
    for heading in ("## Verdict", "## What this mode uses", "## Noise floor", "## Screen"):
        assert heading in report
    assert "**Held** on every plant corner (plant, nominal)" in report
    assert "## Sampling-period bound" in report
    assert (out / "verification" / "fig5_errors.png").is_file()
    run = pp_pin("run", str(out / "tuned.toml"), "--out", str(tmp_path / "run"), "--no-figures")
    assert run.returncode == 0, run.stderr
    metrics = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert metrics["status"] == "finished"
    samples = round(metrics["horizon"] / simulation["control_period"])
    assert metrics["n_effort_limited"] == 0
    assert metrics["n_rate_limited"] <= RATE_LIMITED_SHARE * samples
    worst = max(abs(v) for k in ("xi_max", "xi_min") for v in metrics[k].values())
    assert worst <= 0.8
    assert max(metrics["smoothness"]["max_reversal_share"]) <= RINGING_SHARE
    assert "## Trade-off: tightness against robustness" in report


def test_model_free_tune_lowers_the_d_of_a_joint_that_rings_and_holds(tmp_path):
    # the datasheet ladder's D is too large for the Z1's light last joint at 2 ms (its loop
    # rings past the velocity limit); no envelope cures that: the search lowers that D
    out = tmp_path / "tuned"
    done = pp_pin("tune", Z1, "--mode", "model-free", "--out", str(out), "--workers", "2")
    assert done.returncode == 0, done.stderr
    report = (out / "report.md").read_text()
    assert "The **model-free** mode" in report and "velocity_limit_exceeded: joint6" in report
    tuned = tomllib.loads((out / "tuned.toml").read_text())
    damping = tuned["controller"]["damping"]
    assert damping[5] < min(damping[:5])  # the ladder's D is uniform on joints 1, 3-6
    run = pp_pin("run", str(out / "tuned.toml"), "--out", str(tmp_path / "run"), "--no-figures")
    assert run.returncode == 0, run.stderr
    metrics = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert metrics["status"] == "finished" and metrics["n_effort_limited"] == 0


def test_tune_says_which_check_failed_when_nothing_can_hold(tmp_path):
    # a force sensor this noisy leaves no force envelope below rho0 = 2 N
    done = pp_pin(
        "tune", Z1, "--out", str(tmp_path), "--workers", "1", "--period", "2ms", "--json",
        "--set", "sensors.force.noise_std=1",
    )  # fmt: skip
    assert done.returncode == 1
    # --json: the result on stdout; stderr's first line says what bounds the tune's time
    summary = json.loads(done.stdout)
    assert summary["held"] is False and summary["failure"].startswith("No candidate passed")
    assert summary["scenario"].endswith("best_tried.toml") and "total" in summary["timings_s"]
    first = done.stderr.splitlines()[0]
    assert first.startswith("tune z1_line: each run is 1.5 s at T_s 0.002 s with a physics step")
    assert "joint friction's slope" in first and "raise robot.friction_velocity" in first
    message = done.stderr.splitlines()[-1]
    assert message.startswith("pp-pin: tuning did not hold: No candidate passed the screen")
    assert "failed the noise floor check: rho_f inf " in message
    assert "the sensors' error bound" in message
    assert (tmp_path / "best_tried.toml").read_text().splitlines()[1] == (
        "# NOT verified: see report.md for what failed."
    )
    assert "**Not held.**" in (tmp_path / "report.md").read_text()


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"mode": "guess"}, "tune --mode must be one of twin, model-free, got 'guess'"),
        ({"target": 1.0}, "tune --target must be in (0, 1), got 1.0"),
        ({"period": -1e-3}, "tune --period must be a finite number > 0 s, got -0.001"),
        ({"rounds": 0}, "tune rounds must be >= 1, got 0"),
    ],
)
def test_bad_options_are_refused(options, message):
    with pytest.raises(PPPinError, match=message.replace("(", r"\(").replace(")", r"\)")):
        TuneOptions(**options)


def test_prepare_samples_a_continuous_scenario_with_typical_sensors():
    from pp_pin.scenario import load_scenario

    data, period, horizon = prepare(load_scenario("ur5_line"), TuneOptions(period=2e-3))
    assert (period, horizon) == (2e-3, 3.0)
    assert data["simulation"]["mode"] == "sampled" and "rtol" not in data["simulation"]
    assert data["sensors"] == {"force": {}, "encoders": {}}


def test_tune_needs_a_ppc_scenario():
    from pp_pin.scenario import load_scenario
    from pp_pin.tuning import tune

    scenario = load_scenario("paper", {"controller": {"type": "pd_pi"}})
    with pytest.raises(PPPinError, match="tune needs \\[controller\\] type = 'ppc'"):
        tune(scenario)


def test_a_trial_that_cannot_start_is_an_error_row_naming_why():
    from pp_pin.scenario import load_scenario
    from pp_pin.tuning.candidate import EnvelopeChoice
    from pp_pin.tuning.trial_run import run_trial

    scenario = load_scenario(Z1)
    data, _, _ = prepare(scenario, TuneOptions())
    g = scenario.gains
    candidate = __import__("pp_pin").tuning.Candidate(
        (1.0,) * 6, g.zeta_r, g.zeta_f, g.alpha, g.beta, 2.0,
        (("position", EnvelopeChoice(5e-3, 3.0, 1.0)), ("force", EnvelopeChoice(3.0, 2.0, 1.0))),
    )  # fmt: skip
    trial = run_trial((data, "z1", candidate, "plant", 0.8, None))
    assert trial.status == "error" and not trial.accepted
    assert "rho0 > rho_inf > 0" in trial.failure and trial.failing == ("position", "force")


def test_a_joint_that_rang_gets_the_larger_part_of_its_velocity_gain_lowered():
    from pp_pin.tuning.candidate import Candidate
    from pp_pin.tuning.damping import SLOWER, slower
    from pp_pin.tuning.trial_run import Trial

    candidate = Candidate((100.0, 2.0, 0.5), 0.01, 0.5, 5.0, 5.0, 2.0, ())
    names = ("shoulder", "elbow", "wrist")

    def rang(robust_gain: float) -> Trial:
        return Trial(candidate, "plant", "velocity_limit_exceeded", "fast", False, {}, {}, {},
                     ("position",), 1.0, 0.1, ("wrist",), robust_gain)  # fmt: skip

    # r (the same on every joint) outgrew the wrist's D: ζ_r is lowered, D kept
    lowered = slower(candidate, rang(0.6), names)
    assert lowered.zeta_r == 0.01 / SLOWER and lowered.damping == candidate.damping
    # D dominated the wrist's gain: only the wrist's D is lowered
    lowered = slower(candidate, rang(0.1), names)
    assert lowered.damping == (100.0, 2.0, 0.5 / SLOWER) and lowered.zeta_r == 0.01


def test_tune_reports_progress_while_runs_go_on(monkeypatch):
    import time

    from pp_pin.tuning import tuner

    monkeypatch.setattr(tuner, "PROGRESS_EVERY", 0.05)
    seen = []  # time.sleep: a "run" of that many seconds, in worker processes too
    assert tuner._map([1.0, 1.0], 2, seen.append, time.sleep) == [None, None]
    assert seen and seen[0] == 0
    seen.clear()
    assert tuner._map([0.1, 0.1, 0.1], 1, seen.append, time.sleep) == [None] * 3
    assert seen == [1, 2]  # one process: after each run but the last
