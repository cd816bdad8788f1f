"""The envelope advisor: the tightest ρ∞ a sampled loop holds, found by bisection over runs."""

from __future__ import annotations

import contextlib
import dataclasses
import math
import os
from collections.abc import Callable, Sequence
from typing import NamedTuple

from ._pool import Crash, imap_unordered
from .exceptions import InfeasibleSpecificationError, PPPinError, ScenarioError, UsageError
from .scenario import Scenario, run_scenario
from .sensors import Sensors
from .simulation import SamplingOptions
from .simulation.verdict import holds
from .sweep.spec import MAX_RUNS

PERIODS = (1e-4, 5e-4, 1e-3, 2e-3, 4e-3)  # [s]
OVERSHOOTS = (0.0, 0.2)
POSITION_RANGE = (1e-5, 3e-2)  # [m]
FORCE_RANGE = (1e-2, 2.0)  # [N]


class Trial(NamedTuple):
    """One run of the advisor.

    Attributes:
        position_rho_inf: ρ∞ of the position errors [m].
        force_rho_inf: ρ∞ of the force error [N].
        held: The run finished (`pp_pin.simulation.verdict`): every envelope held, contact
            was kept, the joints stayed inside their limits.
        failure: Why it did not hold: the first bound crossed (signal, side, time), or the
            status and message; "" when it held.
    """

    position_rho_inf: float
    force_rho_inf: float
    held: bool
    failure: str


class Advice(NamedTuple):
    """The tightest envelopes found for one control period and overshoot.

    Attributes:
        control_period: T_s [s].
        overshoot: M of every envelope.
        position_rho_inf: Tightest position ρ∞ that held [m] (None: not even the loosest).
        force_rho_inf: Tightest force ρ∞ that held with that position ρ∞ [N] (None: none).
        position_failure: What failed first just below the tightest position ρ∞ (or at the
            loosest one); "" if every trial held.
        force_failure: The same for the force ρ∞.
        trials: Every run, in order.
    """

    control_period: float
    overshoot: float
    position_rho_inf: float | None
    force_rho_inf: float | None
    position_failure: str
    force_failure: str
    trials: tuple[Trial, ...]


def _with_envelopes(scenario: Scenario, position: float, force: float, overshoot: float):
    task = scenario.task
    envelopes = tuple(
        dataclasses.replace(e, rho_inf=position, overshoot=overshoot)
        for e in task.position_envelopes
    )
    force_envelope = dataclasses.replace(task.force_envelope, rho_inf=force, overshoot=overshoot)
    task = dataclasses.replace(task, position_envelopes=envelopes, force_envelope=force_envelope)
    return dataclasses.replace(scenario, task=task)


_LIMITS = {"position": "position limit", "velocity": "speed limit", "effort": "torque limit"}


def _describe_failure(metrics: dict) -> str:
    crossings = metrics.get("limit_crossings") or []
    violation = metrics.get("first_violation")
    if crossings and (violation is None or crossings[0]["t"] <= violation["t"]):
        c = crossings[0]
        return f"{c['joint']} {_LIMITS[c['kind']]} at {c['t']:.3g} s"
    if violation is not None:
        side = "lower" if violation["xi"] <= violation["lower"] else "upper"
        return f"{violation['signal']} {side} bound at {violation['t']:.3g} s"
    if metrics.get("contact_lost"):
        return f"contact lost at {metrics['contact_lost_at']:.3g} s"
    event = metrics.get("event") or {}
    if event.get("kind") == "measured_envelope":
        return f"measured {event['signal']} left the domain at {event['t']:.3g} s"
    return f"{metrics['status']} at {metrics['t_end']:.3g} s"


def trial(scenario: Scenario, position: float, force: float, overshoot: float) -> Trial:
    """Run the scenario with these ρ∞ [m, N] and overshoot M."""
    try:
        candidate = _with_envelopes(scenario, position, force, overshoot)
        metrics = run_scenario(candidate).metrics
    except (InfeasibleSpecificationError, ScenarioError) as exc:
        return Trial(position, force, False, f"infeasible: {exc}")
    held = holds(metrics)
    return Trial(position, force, held, "" if held else _describe_failure(metrics))


def _bisect(run: Callable[[float], Trial], low: float, high: float, iterations: int):
    """Geometric bisection for the smallest value in [low, high] that holds (high first).

    Returns (the smallest value that held or None, the failure just below it, the trials).
    """
    trials = [run(high)]
    if not trials[0].held:
        return None, trials[0].failure, trials
    best, failure = high, ""
    for _ in range(iterations):
        middle = math.sqrt(low * best)
        outcome = run(middle)
        trials.append(outcome)
        if outcome.held:
            best = middle
        else:
            low, failure = middle, outcome.failure
    return best, failure, trials


def advise(
    scenario: Scenario,
    control_period: float,
    overshoot: float,
    iterations: int = 6,
    position_range: tuple[float, float] = POSITION_RANGE,
    force_range: tuple[float, float] = FORCE_RANGE,
) -> Advice:
    """Bisect the position ρ∞ (force ρ∞ at its loosest), then the force ρ∞, for one T_s, M."""
    if scenario.task is None:
        raise PPPinError(f"scenario {scenario.name!r} has no task: nothing to advise")
    sampling = scenario.sampling or SamplingOptions()
    scenario = dataclasses.replace(
        scenario,
        sampling=dataclasses.replace(sampling, control_period=control_period),
        sensors=scenario.sensors or Sensors(),
    )
    runs: dict[tuple[float, float], Trial] = {}

    def run(position: float, force: float) -> Trial:
        if (position, force) not in runs:
            runs[position, force] = trial(scenario, position, force, overshoot)
        return runs[position, force]

    position, position_failure, _ = _bisect(
        lambda p: run(p, force_range[1]), *position_range, iterations
    )
    force, force_failure = None, ""
    if position is not None:
        force, force_failure, _ = _bisect(lambda f: run(position, f), *force_range, iterations)
    trials = list(runs.values())
    return Advice(
        control_period, overshoot, position, force, position_failure, force_failure, tuple(trials)
    )


def check_grid(periods: int, overshoots: int, iterations: int) -> None:
    """Refuse a table of more than `MAX_RUNS` runs (a sweep's bound).

    Each (T_s, M) case runs at most 2 (iterations + 1) times (two bisections).

    Raises:
        UsageError: The message names the options and the product.
    """
    runs = periods * overshoots * 2 * (iterations + 1)
    if runs > MAX_RUNS:
        raise UsageError(
            f"advise: {periods} --periods x {overshoots} --overshoots x 2 (--iterations "
            f"{iterations} + 1) = {runs} runs; at most {MAX_RUNS} (fewer periods, overshoots "
            "or iterations)"
        )


def _advise_indexed(job: tuple) -> Advice:
    return advise(*job[1])


def advise_table(
    scenario: Scenario,
    periods: Sequence[float] = PERIODS,
    overshoots: Sequence[float] = OVERSHOOTS,
    iterations: int = 6,
    workers: int | None = None,
    progress: Callable[[Advice], None] | None = None,
) -> list[Advice]:
    """`advise` for every (T_s, M), in parallel over processes (``workers``: default all cores).

    The worker processes are those of `pp_pin._pool`: a Ctrl-C or SIGTERM stops them all.

    Raises:
        PPPinError: A worker process died (e.g. a crash in a native library).
    """
    check_grid(len(periods), len(overshoots), iterations)
    jobs = [(scenario, ts, m, iterations) for ts in periods for m in overshoots]
    if workers == 1:
        results = []
        for job in jobs:
            results.append(advise(*job))
            if progress is not None:
                progress(results[-1])
        return results
    done: dict[int, Advice] = {}
    processes = workers or os.cpu_count() or 1
    outcomes = imap_unordered(_advise_indexed, list(enumerate(jobs)), processes)
    with contextlib.closing(outcomes):
        for (index, (_, ts, m, _)), advice in outcomes:
            if isinstance(advice, Crash):
                raise PPPinError(f"advise T_s = {ts:g} s, M = {m:g}: {advice.describe()}")
            done[index] = advice
            if progress is not None:
                progress(advice)
    return [done[i] for i in range(len(jobs))]


def markdown(advice: Sequence[Advice]) -> str:
    """The advisor's table."""

    def value(x: float | None, unit: str) -> str:
        return "none holds" if x is None else f"{x:.3g} {unit}"

    lines = [
        "| T_s [ms] | M | tightest ρ_p∞ | first failure below it | tightest ρ_f∞ "
        "| first failure below it | runs |",
        "|---|---|---|---|---|---|---|",
    ]
    for a in advice:
        force = "—" if a.position_rho_inf is None else value(a.force_rho_inf, "N")
        lines.append(
            f"| {a.control_period * 1e3:g} | {a.overshoot:g} | "
            f"{value(a.position_rho_inf, 'm')} | {a.position_failure or '—'} | {force} | "
            f"{a.force_failure or '—'} | {len(a.trials)} |"
        )
    return "\n".join(lines) + "\n"
