"""The tuner's screen: each check rejects with its reason, and the model-free screen reads no
dynamic model."""

import dataclasses

import numpy as np
import pytest

from pp_pin.dynamics import GroundTruthDynamics
from pp_pin.scenario import load_scenario, parse_scenario
from pp_pin.tuning import TuneOptions
from pp_pin.tuning.candidate import EnvelopeChoice, envelope_choices
from pp_pin.tuning.preparation import own_candidate, prepare
from pp_pin.tuning.screen import REQUIRED_GAIN_MARGIN, Screen

Z1 = "tests/scenarios/z1_line.toml"


def prepared(source: str):
    scenario = load_scenario(source)
    data, _, _ = prepare(scenario, TuneOptions())
    return parse_scenario(data, scenario.name)


@pytest.fixture(scope="module")
def twin():
    return Screen(prepared(Z1), "twin", 0.8)


def candidate(screen, **changes):
    own = own_candidate(screen.scenario, screen, envelope_choices(screen.setup.task))
    envelopes = changes.pop("envelopes", None)
    if envelopes is not None:
        own = own.with_envelopes({**dict(own.envelopes), **envelopes})
    return dataclasses.replace(own, **changes)


def test_range_noise_floor_and_start_reasons(twin):
    too_loose = candidate(twin, envelopes={"position": EnvelopeChoice(0.03, 3.0, 1.0)})
    result = twin.screen(too_loose)
    assert result.kind == "range" and result.reason.startswith("position rho_inf 0.03 is not in")
    noisy = candidate(twin, envelopes={"force": EnvelopeChoice(0.1, 2.0, 1.0)})
    result = twin.screen(noisy)
    assert result.kind == "noise floor"
    assert result.reason.startswith("rho_f inf 0.1 < 0.435: the sensors' error bound 0.0871")
    # e_f(0) = 0 with M_f = 0: the start lies on the force bound
    lifted = candidate(twin, envelopes={"force": EnvelopeChoice(1.0, 2.0, 0.0)})
    result = twin.screen(lifted)
    assert result.kind == "start" and "cannot start" in result.reason and "f" in result.reason


def test_torque_and_loop_gain_reasons(twin):
    heavy = candidate(twin, damping=(1e4,) * 6)
    result = twin.screen(heavy)
    assert result.kind == "torque limit"
    assert "noise 4.4 x 10 N m > 90% of its limit 30 N m" in result.reason
    fast = candidate(twin, damping=(5.0,) * 6)  # T_s D / M_66 = 13 on the Z1's wrist
    result = twin.screen(fast)
    assert result.kind == "loop gain" and result.gain_margin < REQUIRED_GAIN_MARGIN
    assert result.reason.startswith("the sampled velocity loop along the path has a gain margin")
    assert result.loop_gain > 2.0


def test_a_candidate_that_passes_carries_its_numbers(twin):
    shape = np.diag(twin.plant.mass) / twin.period
    calm = candidate(twin, damping=tuple(0.05 * shape))
    result = twin.screen(calm)
    assert result.passed, result.reason
    assert result.gain_margin >= REQUIRED_GAIN_MARGIN and 0 < result.loop_gain < 1
    assert len(result.predicted) == len(twin.names)
    assert np.all(np.array(result.predicted) >= twin.floor.rho_inf * (1 - 1e-12))
    assert result.bound is not None and result.bound.rate_max > 0


def test_the_model_free_screen_reads_no_dynamic_model(monkeypatch):
    screen_scenario = prepared(Z1)

    def forbidden(*args, **kwargs):
        raise AssertionError("the model-free screen read the dynamic model")

    for name in ("mass_matrix", "acceleration", "inverse_dynamics"):
        monkeypatch.setattr(GroundTruthDynamics, name, forbidden)
    screen = Screen(screen_scenario, "model-free", 0.8)
    result = screen.screen(candidate(screen, damping=(0.5,) * 6))
    assert result.passed, result.reason
    assert np.isnan(result.loop_gain) and result.bound is None
    heavy = screen.screen(candidate(screen, damping=(1e4,) * 6))
    assert heavy.kind == "torque limit" and "50% of its limit" in heavy.reason


def test_the_task_rows_are_the_analytic_jacobian_rows(twin):
    # position rows: Eᵀ J_v, by central differences of the task's errors; force row: nᵀ J_v
    tip = twin.setup.kinematics.evaluate(twin.q0, twin.dq0)
    plane = twin.setup.task.plane
    np.testing.assert_allclose(twin.rows[:2], plane.basis.T @ tip.jacobian[:3], atol=1e-7)
    np.testing.assert_allclose(twin.rows[-1], plane.normal @ tip.jacobian[:3], atol=1e-12)


def test_the_rollout_follows_the_task_path(twin):
    # the joint path integrated from q̇_r: the tip follows p_d to the envelope's accuracy
    task = twin.setup.task
    for t, q, _ in twin.path[:: len(twin.path) // 10]:
        tip = twin.setup.kinematics.evaluate(q, np.zeros_like(q))
        error = task.plane.basis.T @ (tip.position - task.position.evaluate(t)[0])
        assert np.all(np.abs(error) < task.position_envelopes[0].rho_inf), (t, error)


def test_a_candidate_whose_noise_would_chatter_is_refused_before_a_run(twin):
    """D = 300 on every joint: the encoders' velocity noise (1e-3 rad/s) moves the command
    by 2 √2 × 0.3 N m per sample, past the ringing measure's 1 % of the wrist's 30 N m."""
    noisy = candidate(twin, damping=(300.0,) * 6)
    result = twin.screen(noisy)
    assert result.kind == "chatter", result.reason
    assert "the sensors' noise moves the command" in result.reason
    assert "> 1% of its limit" in result.reason and result.reason.endswith("it would chatter")


def test_a_trial_that_rings_is_not_accepted_and_calms_the_force_loop(twin):
    """The tuner accepts only smooth runs: a ringing trial fails like an envelope (its
    envelopes back off) and halves ζ_f, the gain of the force loop that rang."""
    from pp_pin.tuning.preparation import BELOW_RHO0
    from pp_pin.tuning.search import LOOSEN, Chain
    from pp_pin.tuning.trial_run import Trial

    start = candidate(twin)
    families = tuple(k for k, _ in start.envelopes)
    trial = Trial(start, "plant", "ringing", "ringing: joint2", False, {}, {}, {}, families,
                  1.5, 1.0, rang=True)  # fmt: skip
    chain = Chain(start, twin, {k: 0.0 for k in families})
    chain.update(trial)
    assert chain.current.zeta_f == start.zeta_f / 2 and "ζ_f/2" in chain.current.label
    for kind, envelope in chain.current.envelopes:
        loosened = min(LOOSEN * start.envelope(kind).rho_inf, BELOW_RHO0 * twin.rho0(kind))
        assert envelope.rho_inf == pytest.approx(loosened)
    assert not chain.done


def test_a_reason_with_a_bar_stays_one_cell_of_the_report(twin):
    """A reason's "max |z|" is escaped in the report's Markdown table, not mangled."""
    from types import SimpleNamespace

    from pp_pin.tuning.report import _screen_table
    from pp_pin.tuning.screen import ScreenResult

    reason = "linearised sampled loop unstable: max |z| 1.01 > 1"
    row = ScreenResult(candidate(twin), "loop gain", reason)
    lines = _screen_table(SimpleNamespace(screened=[row]))
    header, line = lines[4], lines[-2]
    assert line.endswith("| linearised sampled loop unstable: max \\|z\\| 1.01 > 1 |")
    assert "/z/" not in line
    assert line.replace("\\|", "").count("|") == header.count("|")  # one cell each
