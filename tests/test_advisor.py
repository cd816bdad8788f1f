"""The envelope advisor: bisection on a known threshold, and `pp-pin advise` end to end."""

import json
import math
import subprocess
import sys

import pytest

from pp_pin import advisor
from pp_pin.advisor import Advice, Trial, _bisect, _search, markdown, parse_periods, search_range
from pp_pin.performance import Envelope


def threshold_run(threshold: float, log: list):
    def run(value: float) -> Trial:
        log.append(value)
        held = value >= threshold
        return Trial(value, 1.0, held, "" if held else f"x lower bound at {value:g} s")

    return run


def test_bisection_brackets_the_threshold_geometrically():
    log = []
    best, failure, trials = _bisect(threshold_run(3e-4, log), 1e-5, 3e-2, 8)
    assert len(trials) == 8 and 3e-2 not in log  # the upper end is known to hold
    ratio = (3e-2 / 1e-5) ** (1 / 2**8)  # the bracket's final width, as a factor
    assert 3e-4 <= best <= 3e-4 * ratio
    below = max(v for v in log if v < 3e-4)
    assert failure == f"x lower bound at {below:g} s"


def test_search_starts_at_the_scenario_value_and_bisects_below_it_when_it_holds():
    log = []
    best, failure, trials, infeasible = _search(threshold_run(3e-4, log), 1e-5, 3e-3, 0.02, 6)
    assert log[0] == 3e-3 and max(log) == 3e-3  # never looser than the scenario's own
    assert 3e-4 <= best < 3e-3 and not infeasible and len(trials) == 7


def test_search_goes_up_towards_rho0_when_the_scenario_value_fails():
    log = []
    best, failure, trials, infeasible = _search(threshold_run(8e-3, log), 1e-5, 3e-3, 0.02, 6)
    assert log[:2] == [3e-3, 0.02] and min(log) == 3e-3  # never tighter than the failed one
    assert 8e-3 <= best <= 0.02 and failure.startswith("x lower bound at")
    assert not infeasible


def test_search_reports_when_even_the_loosest_fails():
    best, failure, trials, infeasible = _search(threshold_run(1.0, []), 1e-5, 3e-3, 0.02, 8)
    assert best is None and len(trials) == 2 and failure == "x lower bound at 0.02 s"
    assert not infeasible


def test_search_range_lies_below_rho0_and_starts_at_rho_inf():
    # the user's xarm7 case: rho0 = 0.02 m, the old fixed range went up to 0.03 m
    low, start, high = search_range(Envelope(0.02, 3e-3, 3.0, 1.0), 1e-5)
    assert start == 3e-3 and low == 1e-5 and 0.0199 < high < 0.02
    low, start, high = search_range(Envelope(2.0, 1e-4, 1.0, 1.0), 1e-2)
    assert low == pytest.approx(1e-6) and start == 1e-4  # a floor below a tight rho_inf


def test_advise_never_tries_a_rho_inf_at_or_above_rho0(monkeypatch):
    from pp_pin.scenario import load_scenario

    tried = []

    def fake_trial(scenario, position, force, overshoot):
        tried.append((position, force))
        held = position >= 5e-3 and force >= 0.5
        return Trial(position, force, held, "" if held else "x upper bound at 1 s")

    monkeypatch.setattr(advisor, "trial", fake_trial)
    # rho0 0.02 m and 2 N, rho_inf 3e-3 m and 1 N (the bundled one's input to pp-pin tune)
    scenario = load_scenario("pp_pin/scenarios/untuned/panda_1khz.toml")
    advice = advisor.advise(scenario, 1e-3, 1.0, iterations=4)
    assert tried[0] == (3e-3, pytest.approx(2.0 * (1 - advisor.BELOW_RHO0)))
    assert all(p < 0.02 and f < 2.0 for p, f in tried)
    assert 5e-3 <= advice.position_rho_inf < 0.02 and 0.5 <= advice.force_rho_inf <= 1.0
    assert advice.position_range[1] < 0.02 and advice.force_range[1] < 2.0


def test_an_infeasible_envelope_is_the_ranges_failure_not_the_loops():
    from pp_pin.scenario import load_scenario

    scenario = load_scenario("paper_sampled", {"simulation.horizon": 0.01})
    # M_f rho_f(0) = 1 x 4 N is not below f_d(0) = 1 N: contact is not guaranteed
    outcome = advisor.trial(scenario, 3e-3, 1.0, 1.0)
    assert not outcome.held and outcome.infeasible
    assert outcome.failure.startswith("infeasible: task.envelope.force: ")
    held = advisor.trial(scenario, 3e-3, 1.0, 0.0)
    assert held.held and not held.infeasible


def test_markdown_says_when_the_range_is_infeasible():
    rows = [
        Advice(1e-3, 1.0, None, None, "infeasible: contact", "", (), position_range_infeasible=True)
    ]
    text = markdown(rows)
    assert "| 0.001 | 1 | range infeasible | the range, not the loop: infeasible: contact |" in text


@pytest.mark.parametrize(
    ("text", "periods"),
    [("1e-3,2e-3", [1e-3, 2e-3]), ("1ms, 500us,0.004s", [1e-3, 5e-4, 4e-3]), ("2ms", [2e-3])],
)
def test_periods_are_seconds_with_optional_units(text, periods):
    assert parse_periods(text) == pytest.approx(periods)


@pytest.mark.parametrize("text", ["0", "-1ms", "1 h", "x", ""])
def test_bad_periods_are_refused(text):
    with pytest.raises(ValueError, match="expected"):
        parse_periods(text)


def test_advise_command(tmp_path):
    out = tmp_path / "advice.md"
    done = subprocess.run(
        [sys.executable, "-m", "pp_pin.cli", "advise", "paper_sampled", "--periods", "1e-3,4ms",
         "--overshoots", "0", "--iterations", "3", "--horizon", "0.3", "--workers", "1",
         "--out", str(out)],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0].startswith("step-size advice at q0, for the peak force of the run: physics")
    assert lines[1].startswith("| T_s [s] | M | tightest ρ_p∞")
    errors = done.stderr.splitlines()
    expected = next(i for i, line in enumerate(errors) if line.startswith("expected run time <= "))
    assert all("the advice says little" in line for line in errors[:expected])  # before any run
    assert "2 cases x <= 10 runs of 0.3 s" in errors[expected]
    assert out.read_text() == "\n".join(lines[1:]) + "\n"
    cases = json.loads(out.with_suffix(".json").read_text())
    assert [c["control_period"] for c in cases] == [1e-3, 4e-3]
    slow = cases[1]  # 4 ms: even the loosest envelopes break (the loop-gain condition)
    # the scenario's own rho_inf, then the loosest below rho0: both fail
    assert slow["position_rho_inf"] is None and len(slow["trials"]) == 2
    assert [t["position_rho_inf"] for t in slow["trials"]][0] == 3e-3
    assert not slow["position_range_infeasible"]
    # the loop diverges: a joint limit (torque, speed) is crossed before any envelope
    failure = slow["position_failure"]
    assert failure.startswith("f ") or " limit at " in failure, failure
    fast = cases[0]
    position, force = fast["position_rho_inf"], fast["force_rho_inf"]
    assert position is not None and force is not None
    same_position = [t for t in fast["trials"] if math.isclose(t["position_rho_inf"], position)]
    # the answer held, and every tighter force bound tried with it failed (there were some)
    assert any(math.isclose(t["force_rho_inf"], force) and t["held"] for t in same_position)
    tighter = [t for t in same_position if t["force_rho_inf"] < force]
    assert tighter and not any(t["held"] for t in tighter)
    assert fast["force_failure"] in {t["failure"] for t in tighter}


def test_advise_warns_when_the_horizon_is_too_short_for_rho_inf():
    done = subprocess.run(
        [sys.executable, "-m", "pp_pin.cli", "advise", "paper_sampled", "--periods", "1e-3",
         "--overshoots", "0", "--iterations", "1", "--horizon", "0.1", "--workers", "1"],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert (
        "warning: at the horizon 0.1 s the position envelope is still 61% of the way "
        "from rho0 to rho_inf (decay 5 1/s): the advice says little about rho_inf"
    ) in done.stderr


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ["--periods", "1e-3,x"],
            "expected control periods > 0 in seconds (e.g. 1e-3 or 1ms), got 'x'",
        ),
        (["--periods", ",".join(["1e-3"] * 101)], "101 values; at most 100 are taken"),
        (["--overshoots", "-1"], "in '-1': expected a finite number >= 0 and <= 1, got -1"),
    ],
)
def test_advise_rejects_bad_lists(args, message):
    done = subprocess.run(
        [sys.executable, "-m", "pp_pin.cli", "advise", "paper_sampled", *args],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert done.returncode == 2 and message in done.stderr


def test_markdown_table_has_one_row_per_case():
    rows = [
        Advice(1e-3, 0.0, 3e-3, 1.0, "", "f upper bound at 0.1 s", ()),
        Advice(4e-3, 0.2, None, None, "x lower bound at 0.01 s", "", ()),
    ]
    text = markdown(rows)
    assert "| 0.001 | 0 | 0.003 m | — | 1 N | f upper bound at 0.1 s | 0 |" in text
    assert "| 0.004 | 0.2 | none holds | x lower bound at 0.01 s | — | — | 0 |" in text


def test_a_tiny_physics_step_says_which_term_and_how_to_relax_it():
    done = subprocess.run(
        [sys.executable, "-m", "pp_pin.cli", "advise", "paper_sampled", "--periods", "1e-3",
         "--overshoots", "0", "--iterations", "0", "--horizon", "0.002", "--workers", "1",
         "--set", "robot.joint_damping=5000"],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    warning = next(line for line in done.stderr.splitlines() if "physics step" in line)
    assert warning.startswith("warning: the physics step ")
    assert "RK4 steps per 0.001 s control period" in warning
    assert "joint damping rate" in warning and "joint damping B = 5000 N m s/rad" in warning
    assert "lower robot.joint_damping" in warning
