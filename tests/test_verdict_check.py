"""`pp_pin.verdict_check` and ``pp-pin run --check-verdict``: a verdict against its reruns."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from pp_pin.scenario import load_scenario
from pp_pin.verdict_check import (
    PHYSICS_STEP_SCALE,
    SEED_BOUND,
    TOLERANCE_SCALE,
    VerdictCheck,
    check_verdict,
    figures,
    perturbations,
)


def pp_pin(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "pp_pin.cli", *args], capture_output=True, text=True, timeout=600
    )


def test_continuous_runs_scale_both_tolerances_within_the_documented_range():
    scenario = load_scenario("paper")
    drawn = perturbations(scenario, 200, seed=3)
    assert drawn == perturbations(scenario, 200, seed=3)  # seeded
    assert drawn != perturbations(scenario, 200, seed=4)
    rtol, atol = scenario.simulation.rtol, scenario.simulation.atol
    for key, nominal in (("simulation.rtol", rtol), ("simulation.atol", atol)):
        scales = [math.log(p[key] / nominal, TOLERANCE_SCALE) for p in drawn]
        assert all(-1 <= s <= 1 for s in scales)
        # log-uniform: both halves of the range are drawn, about equally often
        assert 70 < sum(s < 0 for s in scales) < 130
    assert all(set(p) == {"simulation.rtol", "simulation.atol"} for p in drawn)
    # independent factors
    assert (
        len({round(p["simulation.rtol"] / rtol / (p["simulation.atol"] / atol), 9) for p in drawn})
        > 190
    )


def test_sampled_runs_draw_sensor_seeds_and_a_shorter_physics_step():
    scenario = load_scenario("paper_sampled")
    drawn = perturbations(scenario, 100, seed=0, physics_dt=2e-4)
    keys = {"sensors.force.seed", "sensors.encoders.seed", "simulation.physics_dt"}
    assert all(set(p) == keys for p in drawn)
    assert all(PHYSICS_STEP_SCALE * 2e-4 <= p["simulation.physics_dt"] <= 2e-4 for p in drawn)
    seeds = [p["sensors.force.seed"] for p in drawn] + [p["sensors.encoders.seed"] for p in drawn]
    assert all(0 <= s < SEED_BOUND for s in seeds) and len(set(seeds)) == 200
    with pytest.raises(ValueError, match="physics_dt > 0 s, got None"):
        perturbations(scenario, 1)


def _check(nominal_status: str, statuses: list[str], torques: list[float]) -> VerdictCheck:
    nominal = {"status": nominal_status, "message": "", "t_end": 1.0, "peak_torque_late": 5.0}
    runs = [
        {"perturbation": {}, "status": s, "message": f"{s} at t = 0.5 s", "peak_torque_late": u}
        for s, u in zip(statuses, torques)
    ]
    return VerdictCheck(nominal, runs, seed=7)


def test_a_check_holds_only_when_the_nominal_run_holds_and_every_run_agrees():
    agreeing = _check("finished", ["finished"] * 3, [4.0, 5.0, 6.0])
    assert agreeing.holds and agreeing.agreeing == 3 and agreeing.disagreement() == ""
    assert agreeing.spread()["peak_torque_late"] == {"nominal": 5.0, "min": 4.0, "max": 6.0}
    failing = _check("effort_exceeded", ["effort_exceeded"] * 3, [4.0, 5.0, 6.0])
    assert not failing.holds and failing.agreeing == 3
    split = _check("finished", ["finished", "effort_exceeded", "finished", "diverged"], [1] * 4)
    assert not split.holds and split.agreeing == 2
    assert split.counts() == {"finished": 2, "effort_exceeded": 1, "diverged": 1}
    assert split.disagreement() == (
        "2 of 4 perturbed runs disagree with the nominal verdict finished: 1 effort_exceeded, "
        "1 diverged (e.g. effort_exceeded at t = 0.5 s)"
    )
    table = split.table()
    assert "2 of 4 perturbed runs agree with the nominal status finished (seed 7)" in table
    assert "| effort_exceeded | 1 |" in table and "| peak_torque_late [N m] | 5 | 1 | 1 |" in table
    data = split.to_dict()
    assert (data["runs"], data["agreeing"], data["holds"]) == (4, 2, False)
    assert data["perturbation"]["tolerance_scale"] == [0.5, 2.0]
    json.dumps(data, allow_nan=False)


def test_figures_of_a_run_without_torque_or_envelopes_are_none():
    assert figures({"t_end": 0.0, "peak_torque": {"all": None, "after_0.05s": None}}) == {
        "t_end": 0.0,
        "peak_torque": None,
        "peak_torque_late": None,
        "max_xi": None,
        "min_normal_force": None,
    }
    found = figures(
        {
            "t_end": 2.0,
            "peak_torque": {"all": [3.0, -7.0, 2.0], "after_0.05s": [1.0, 2.0]},
            "xi_max": {"x": 0.2, "f": 0.9},
            "xi_min": {"x": -0.95, "f": 0.1},
            "min_normal_force": 1.5,
        }
    )
    assert found == {
        "t_end": 2.0,
        "peak_torque": 3.0,
        "peak_torque_late": 2.0,
        "max_xi": 0.95,
        "min_normal_force": 1.5,
    }


@pytest.mark.parametrize(("runs", "workers"), [(0, None), (2, 0)])
def test_bad_counts_are_refused(runs, workers):
    with pytest.raises(ValueError, match=">= 1"):
        check_verdict("paper", runs, workers=workers)


def test_a_robust_verdict_agrees_in_every_run(tmp_path):
    """The paper's first 0.1 s: every rerun with other tolerances finishes too; exit 0."""
    out = tmp_path / "run"
    args = ("paper", "--horizon", "0.1", "--check-verdict", "3", "--workers", "2")
    done = pp_pin("run", *args, "--no-figures", "--out", str(out))
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout)
    assert summary["verdict_check"] == {"runs": 3, "agreeing": 3}
    assert "3 of 3 perturbed runs agree with the nominal status finished" in done.stderr
    check = json.loads((out / "verdict_check.json").read_text())
    assert (check["runs"], check["agreeing"], check["holds"]) == (3, 3, True)
    assert check["counts"] == {"finished": 3}
    assert [p["perturbation"] for p in check["perturbed"]] == perturbations(
        load_scenario("paper", {"simulation.horizon": 0.1}), 3
    )
    listed = json.loads((out / "manifest.json").read_text())["files"]
    assert "verdict_check.json" in listed and "metrics.json" in listed
    # a run without the check replaces the directory's old check: it no longer describes it
    done = pp_pin("run", "paper", "--horizon", "0.1", "--no-figures", "--out", str(out))
    assert done.returncode == 0, done.stderr
    assert not (out / "verdict_check.json").exists()
