"""Whether a run's verdict is the loop's or the numerics': the scenario again, perturbed.

A verdict near an instability can hang on a numerical choice that means nothing physical:
a relative tolerance changed by 1e-9 lets Radau step over a short unstable window or be
caught in it. `check_verdict` reruns a scenario N times with the choices that are
legitimately arbitrary drawn anew (seeded), and counts how many runs reach the nominal
run's status:

- continuous time: ``simulation.rtol`` and ``simulation.atol``, each scaled by its own
  log-uniform factor in [`TOLERANCE_SCALE`⁻¹, `TOLERANCE_SCALE`] = [0.5, 2];
- a sampled loop: the seeds of the sensors' noise and dropout draws
  (``sensors.force.seed``, ``sensors.encoders.seed``, uniform in [0, 2³¹)), and the plant's
  RK4 step ``simulation.physics_dt``, the nominal one scaled by a log-uniform factor in
  [`PHYSICS_STEP_SCALE`, 1] = [0.5, 1] (shorter only: the nominal step is already a
  fraction of RK4's stability limit; the control period, the physics, is never changed).

The perturbations are drawn from ``numpy.random.default_rng(seed)``, the same draws for
every mode, so a check is reproducible.
"""

from __future__ import annotations

import contextlib
import logging
import math
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

logger = logging.getLogger(__name__)

TOLERANCE_SCALE = 2.0
"""rtol and atol are scaled by log-uniform factors in [1 / this, this]."""
PHYSICS_STEP_SCALE = 0.5
"""A sampled loop's physics step is scaled by a log-uniform factor in [this, 1]."""
SEED_BOUND = 2**31
"""Sensor seeds are drawn uniformly from [0, this)."""
VERDICT_CHECK_FILE = "verdict_check.json"
"""The check's JSON beside metrics.json in a run's directory."""
FIGURES = ("t_end", "peak_torque", "peak_torque_late", "max_xi", "min_normal_force")
"""The figures of each run whose spread the check reports (see `figures`)."""
_UNITS = {
    "t_end": "s",
    "peak_torque": "N m",
    "peak_torque_late": "N m",
    "max_xi": "",
    "min_normal_force": "N",
}


def figures(metrics: dict) -> dict:
    """The key figures of a run's metrics (None where the run has none).

    ``t_end`` [s]; ``peak_torque`` and ``peak_torque_late``: the largest motor torque over
    the joints [N m], over the run and after the first 50 ms; ``max_xi``: the largest |ξ|
    over the errors; ``min_normal_force`` [N].
    """
    peaks = metrics.get("peak_torque") or {}
    late = next((v for k, v in peaks.items() if k.startswith("after_")), None)
    xi = [abs(v) for key in ("xi_max", "xi_min") for v in (metrics.get(key) or {}).values()]
    return {
        "t_end": metrics.get("t_end"),
        "peak_torque": max(peaks["all"]) if peaks.get("all") else None,
        "peak_torque_late": max(late) if late else None,
        "max_xi": max(xi) if xi else None,
        "min_normal_force": metrics.get("min_normal_force"),
    }


def perturbations(scenario, runs: int, seed: int = 0, physics_dt: float | None = None) -> list:
    """The overrides (dotted scenario keys) of each perturbed run of ``scenario``.

    Args:
        scenario: The loaded nominal scenario (`pp_pin.scenario.Scenario`).
        runs: How many.
        seed: Seed of the draws.
        physics_dt: A sampled loop's nominal physics step [s] (its run's
            ``metrics["solver"]["physics_dt"]``); required in sampled mode.
    """
    rng = np.random.default_rng(seed)
    sampled = scenario.sampling is not None
    if sampled and not (physics_dt is not None and physics_dt > 0):
        raise ValueError(f"a sampled loop's check needs its physics_dt > 0 s, got {physics_dt!r}")
    found = []
    for _ in range(runs):
        rtol_scale, atol_scale = np.exp(rng.uniform(-1, 1, 2) * math.log(TOLERANCE_SCALE))
        force_seed, encoder_seed = (int(s) for s in rng.integers(0, SEED_BOUND, 2))
        step_scale = math.exp(rng.uniform(math.log(PHYSICS_STEP_SCALE), 0))
        if sampled:
            found.append(
                {
                    "sensors.force.seed": force_seed,
                    "sensors.encoders.seed": encoder_seed,
                    "simulation.physics_dt": physics_dt * step_scale,
                }
            )
        else:
            options = scenario.simulation
            found.append(
                {
                    "simulation.rtol": min(options.rtol * float(rtol_scale), 1.0),
                    "simulation.atol": options.atol * float(atol_scale),
                }
            )
    return found


def _perturbed_run(task: tuple) -> dict:
    """One perturbed run in a worker: (source, overrides, perturbation) → its outcome."""
    from ._logs import quiet
    from .scenario import load_scenario, run_scenario

    source, overrides, perturbation = task
    try:
        with quiet():  # the nominal run's warning says what a failure is; the table counts
            metrics = run_scenario(load_scenario(source, {**overrides, **perturbation})).metrics
    except Exception as exc:  # a run that cannot be made counts as disagreeing, named
        return {"status": "error", "message": f"{type(exc).__name__}: {exc}"}
    return {
        "status": metrics["status"],
        "message": metrics.get("message") or "",
        **figures(metrics),
    }


@dataclass
class VerdictCheck:
    """The nominal run's verdict and the perturbed runs' (see the module).

    Attributes:
        nominal: The nominal run's ``status``, ``message`` and `figures`.
        runs: Each perturbed run's ``perturbation`` (the overrides), ``status``,
            ``message`` and `figures`, in the order drawn.
        seed: The seed of the draws.
    """

    nominal: dict
    runs: list[dict] = field(default_factory=list)
    seed: int = 0

    @property
    def agreeing(self) -> int:
        """How many perturbed runs ended with the nominal run's status."""
        return sum(run["status"] == self.nominal["status"] for run in self.runs)

    @property
    def holds(self) -> bool:
        """The nominal run finished (every check held) and every perturbed run agrees."""
        return self.nominal["status"] == "finished" and self.agreeing == len(self.runs)

    def counts(self) -> dict[str, int]:
        """Status → how many perturbed runs ended with it."""
        return dict(Counter(run["status"] for run in self.runs).most_common())

    def spread(self) -> dict[str, dict]:
        """Each figure's nominal value and its min and max over the perturbed runs."""
        found = {}
        for name in FIGURES:
            values = [run[name] for run in self.runs if run.get(name) is not None]
            found[name] = {
                "nominal": self.nominal.get(name),
                "min": min(values) if values else None,
                "max": max(values) if values else None,
            }
        return found

    def disagreement(self) -> str:
        """One line: how many runs disagreed and how; empty when all agree."""
        n, agreeing = len(self.runs), self.agreeing
        if agreeing == n:
            return ""
        others = {k: v for k, v in self.counts().items() if k != self.nominal["status"]}
        ended = ", ".join(f"{count} {status}" for status, count in others.items())
        first = next(r for r in self.runs if r["status"] != self.nominal["status"])
        return (
            f"{n - agreeing} of {n} perturbed runs disagree with the nominal verdict "
            f"{self.nominal['status']}: {ended} (e.g. {first['message'] or first['status']})"
        )

    def table(self) -> str:
        """The check for humans: status → count, then each figure's spread."""
        n = len(self.runs)
        lines = [
            f"verdict check: {self.agreeing} of {n} perturbed runs agree with the nominal "
            f"status {self.nominal['status']} (seed {self.seed})",
            "| status | runs |",
            "|---|---|",
            *(f"| {status} | {count} |" for status, count in self.counts().items()),
            "",
            "| figure | nominal | min | max |",
            "|---|---|---|---|",
        ]
        for name, values in self.spread().items():
            unit = f" [{_UNITS[name]}]" if _UNITS[name] else ""
            cells = ("—" if v is None else f"{v:.4g}" for v in values.values())
            lines.append(f"| {name}{unit} | " + " | ".join(cells) + " |")
        return "\n".join(lines)

    def to_dict(self) -> dict:
        """The check as JSON data (`VERDICT_CHECK_FILE`)."""
        return {
            "runs": len(self.runs),
            "agreeing": self.agreeing,
            "holds": self.holds,
            "seed": self.seed,
            "perturbation": {
                "tolerance_scale": [1 / TOLERANCE_SCALE, TOLERANCE_SCALE],
                "physics_step_scale": [PHYSICS_STEP_SCALE, 1.0],
                "seed_bound": SEED_BOUND,
            },
            "nominal": self.nominal,
            "counts": self.counts(),
            "spread": self.spread(),
            "perturbed": self.runs,
        }


def check_verdict(
    source: str | Path,
    runs: int,
    overrides: dict | None = None,
    *,
    seed: int = 0,
    workers: int | None = None,
    nominal=None,
    progress: Callable[[int, int], None] | None = None,
) -> VerdictCheck:
    """Rerun a scenario ``runs`` times, perturbed (see the module), against its nominal run.

    Args:
        source: A bundled scenario's name or a TOML file.
        runs: Perturbed runs (>= 1).
        overrides: Dotted scenario keys applied to every run (``pp-pin run --set``).
        seed: Seed of the perturbations.
        workers: Processes for the perturbed runs (default: all cores, at most ``runs``).
        nominal: The nominal run's `SimulationResult` when the caller has made it (else it
            is run here).
        progress: Called with (done, runs) after each perturbed run.

    Raises:
        ValueError: ``runs`` < 1 or ``workers`` < 1.
        ScenarioError: The scenario (or an override) is invalid.
    """
    import os

    from ._pool import Crash, imap_unordered
    from .scenario import load_scenario, run_scenario
    from .sweep.runner import one_blas_thread, warm_worker

    if not (isinstance(runs, int) and runs >= 1):
        raise ValueError(f"a verdict check needs runs >= 1 perturbed runs, got {runs!r}")
    if workers is not None and not (isinstance(workers, int) and workers >= 1):
        raise ValueError(f"workers must be a whole number >= 1, got {workers!r}")
    overrides = dict(overrides or {})
    scenario = load_scenario(source, overrides)
    if nominal is None:
        nominal = run_scenario(scenario)
    m = nominal.metrics
    physics_dt = (m.get("solver") or {}).get("physics_dt")
    drawn = perturbations(scenario, runs, seed, physics_dt)
    check = VerdictCheck({"status": m["status"], "message": m.get("message") or ""}, [], seed)
    check.nominal.update(figures(m))
    outcomes: list = [None] * runs
    tasks = [(i, (str(source), overrides, p)) for i, p in enumerate(drawn)]
    with one_blas_thread():
        found = imap_unordered(_numbered, tasks, workers or os.cpu_count() or 1, warm_worker)
        with contextlib.closing(found):
            for done, ((i, _), outcome) in enumerate(found, start=1):
                if isinstance(outcome, Crash):
                    outcome = {"status": "crashed", "message": outcome.describe()}
                outcomes[i] = {"perturbation": drawn[i], **outcome}
                if progress is not None:
                    progress(done, runs)
    check.runs = outcomes
    if check.disagreement():  # a failing nominal run has said why in its own warning
        logger.warning("verdict check: %s", check.disagreement())
    return check


def _numbered(task: tuple) -> dict:
    """`_perturbed_run` of a numbered task (the pool returns the task with its outcome)."""
    return _perturbed_run(task[1])
