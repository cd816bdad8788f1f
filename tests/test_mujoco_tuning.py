"""`pp-pin tune --corners` with the other engine: the corner's keys, the option, a trial."""

import argparse

import numpy as np
import pytest

from pp_pin.cli.tune import _corners
from pp_pin.scenario import build, load_scenario
from pp_pin.tuning.candidate import Candidate, envelope_choices
from pp_pin.tuning.trial_run import corner_overrides, run_trial

MUJOCO_PLANT = {"engine": "mujoco", "mujoco": {"integrator": "rk4"}, "mass_scale": 1.1}


def test_the_engine_corners_switch_the_engine_and_nothing_else():
    data = {"plant": MUJOCO_PLANT}
    assert corner_overrides("mujoco", {"plant": {"mass_scale": 1.1}}) == {"plant.engine": "mujoco"}
    assert corner_overrides("pinocchio", data) == {"plant": {"mass_scale": 1.1}}
    # without the perturbation, on the scenario's engine
    assert corner_overrides("nominal", data) == {
        "plant": {"engine": "mujoco", "mujoco": {"integrator": "rk4"}}
    }


def test_tune_corners_take_the_engines_by_name():
    assert _corners("nominal,mujoco,0.5") == ["nominal", "mujoco", "stiffness x0.5"]
    assert _corners("pinocchio") == ["pinocchio"]
    with pytest.raises(argparse.ArgumentTypeError, match="'mujoco', 'pinocchio'"):
        _corners("bullet")


def test_a_trial_on_the_mujoco_corner_runs_the_scenario_on_mujoco():
    pytest.importorskip("mujoco")
    scenario = load_scenario("panda_1khz", {"simulation.horizon": 0.5})
    g = scenario.gains
    damping = np.broadcast_to(np.atleast_1d(g.damping), scenario.q0.shape)
    candidate = Candidate(
        tuple(float(v) for v in damping),
        g.zeta_r,
        g.zeta_f,
        g.alpha,
        g.beta,
        g.force_rate_floor,
        tuple(envelope_choices(build(scenario).task).items()),
    )
    trials = {
        corner: run_trial((scenario.source, "panda_1khz", candidate, corner, 0.8, None))
        for corner in ("plant", "mujoco")
    }
    assert [t.status for t in trials.values()] == ["finished", "finished"]
    assert trials["mujoco"].corner == "mujoco"
    # another world: the same gains use their envelopes differently
    assert trials["mujoco"].usage != pytest.approx(trials["plant"].usage, rel=1e-6)
