"""The envelope advisor: the tightest ρ∞ a sampled loop holds, found by bisection over runs.

The search for each envelope starts at the scenario's own ρ∞ and stays below its ρ0 (an
envelope needs ρ0 > ρ∞ > 0): when the scenario's ρ∞ holds it bisects towards the floor,
otherwise towards ρ0. A trial whose specification is infeasible before any run (ρ∞ ≥ ρ0,
a force envelope that lets contact go) is the *range's* failure, not the loop's, and the
table says so.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import os
import time
from collections.abc import Callable, Sequence
from typing import NamedTuple

from ._logs import quiet
from ._pool import Crash, imap_unordered
from ._units import parse_duration
from .exceptions import InfeasibleSpecificationError, PPPinError, ScenarioError, UsageError
from .scenario import Scenario, build, run_scenario, sampled
from .simulation import smoothness
from .simulation.verdict import holds
from .sweep.spec import MAX_RUNS

PERIODS = (1e-4, 5e-4, 1e-3, 2e-3, 4e-3)  # [s]
OVERSHOOTS = (0.0, 0.2)
POSITION_FLOOR = 1e-5  # [m] the lowest position ρ∞ searched (or ρ∞/100 if that is lower)
FORCE_FLOOR = 1e-2  # [N] the same for the force
BELOW_RHO0 = 1e-3  # the loosest ρ∞ tried is ρ0 (1 − this)


def parse_periods(text: str) -> list[float]:
    """Comma-separated control periods in seconds; ``1ms``, ``500us``, ``2e-3s`` also work.

    Raises:
        ValueError: A value that is not a finite period > 0, naming it.
    """
    periods = []
    for item in (v.strip() for v in text.split(",")):
        if not item:
            continue
        value = parse_duration(item)
        if not (math.isfinite(value) and value > 0):
            raise ValueError(
                f"expected control periods > 0 in seconds (e.g. 1e-3 or 1ms), got {item!r}"
            )
        periods.append(value)
    if not periods:
        raise ValueError(f"expected at least one control period, got {text!r}")
    return periods


class Trial(NamedTuple):
    """One run of the advisor.

    Attributes:
        position_rho_inf: ρ∞ of the position errors [m].
        force_rho_inf: ρ∞ of the force error [N].
        held: The run finished (`pp_pin.simulation.verdict`): every envelope held, contact
            was kept, the joints stayed inside their limits.
        failure: Why it did not hold: the first bound crossed (signal, side, time), or the
            status and message; "" when it held.
        infeasible: The envelopes were refused before any run (the range's fault, not the
            loop's).
    """

    position_rho_inf: float
    force_rho_inf: float
    held: bool
    failure: str
    infeasible: bool = False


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
        position_range: The (floor, loosest) ρ∞ searched [m].
        force_range: The same for the force [N].
        position_range_infeasible: Even the loosest position ρ∞ was refused before a run.
        force_range_infeasible: The same for the force.
    """

    control_period: float
    overshoot: float
    position_rho_inf: float | None
    force_rho_inf: float | None
    position_failure: str
    force_failure: str
    trials: tuple[Trial, ...]
    position_range: tuple[float, float] = (math.nan, math.nan)
    force_range: tuple[float, float] = (math.nan, math.nan)
    position_range_infeasible: bool = False
    force_range_infeasible: bool = False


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


def describe_failure(metrics: dict) -> str:
    """What failed first in a run that did not hold: a limit, a bound, contact, the domain."""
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
    if metrics["status"] in smoothness.STATUSES:  # the joint, the figure, its limit, when
        return metrics["message"]
    event = metrics.get("event") or {}
    if event.get("kind") == "measured_envelope":
        return f"measured {event['signal']} left the domain at {event['t']:.3g} s"
    return f"{metrics['status']} at {metrics['t_end']:.3g} s"


def trial(scenario: Scenario, position: float, force: float, overshoot: float) -> Trial:
    """Run the scenario with these ρ∞ [m, N] and overshoot M."""
    try:
        candidate = _with_envelopes(scenario, position, force, overshoot)
        with quiet():  # a trial's verdict is a cell of the table, not a warning line
            metrics = run_scenario(candidate).metrics
    except (InfeasibleSpecificationError, ScenarioError) as exc:
        return Trial(position, force, False, f"infeasible: {exc}", True)
    held = holds(metrics)
    return Trial(position, force, held, "" if held else describe_failure(metrics))


def search_range(envelope, floor: float) -> tuple[float, float, float]:
    """(floor, start, loosest) of the ρ∞ search of one envelope (`pp_pin.performance.Envelope`).

    The search starts at the envelope's own ρ∞; the loosest value is just below its ρ0
    (ρ0 (1 − `BELOW_RHO0`)); the floor is ``floor`` or ρ∞/100 if that is lower.
    """
    loosest = envelope.rho0 * (1.0 - BELOW_RHO0)
    low = min(floor, envelope.rho_inf / 100.0)
    return low, min(max(envelope.rho_inf, low), loosest), loosest


def _bisect(
    run: Callable[[float], Trial], low: float, best: float, iterations: int, failure: str = ""
):
    """Geometric bisection for the smallest value in [low, best] that holds (``best`` held).

    Returns (the smallest value that held, the failure just below it, the trials).
    """
    trials = []
    for _ in range(iterations):
        middle = math.sqrt(low * best)
        outcome = run(middle)
        trials.append(outcome)
        if outcome.held:
            best = middle
        else:
            low, failure = middle, outcome.failure
    return best, failure, trials


def _search(run: Callable[[float], Trial], low: float, start: float, high: float, iterations: int):
    """The tightest value that holds, searched from ``start`` within [low, high].

    If ``start`` holds, bisect below it; otherwise try ``high`` and, if that holds, bisect
    between the two. Returns (the tightest value or None, the failure just below it (or at
    ``high``), the trials, whether ``high`` was refused before a run: the range's fault).
    """
    first = run(start)
    if first.held:
        best, failure, more = _bisect(run, low, start, iterations)
        return best, failure, [first, *more], False
    if start >= high:
        return None, first.failure, [first], first.infeasible
    loosest = run(high)
    if not loosest.held:
        return None, loosest.failure, [first, loosest], loosest.infeasible
    best, failure, more = _bisect(run, start, high, iterations, first.failure)
    return best, failure, [first, loosest, *more], False


def advise(
    scenario: Scenario,
    control_period: float,
    overshoot: float,
    iterations: int = 6,
    position_range: tuple[float, float] | None = None,
    force_range: tuple[float, float] | None = None,
) -> Advice:
    """Search the position ρ∞ (force ρ∞ at its loosest), then the force ρ∞, for one T_s, M.

    Each search starts at the scenario's own ρ∞ and stays within (floor, ρ0) (see
    `search_range`); ``position_range`` or ``force_range`` ((floor, loosest) [m] or [N])
    replace that range, the search then starting at the scenario's ρ∞ clipped into it.
    """
    if scenario.task is None:
        raise PPPinError(f"scenario {scenario.name!r} has no task: nothing to advise")
    scenario = sampled(scenario, control_period)
    ranges = []
    for envelope, floor, given in (
        (scenario.task.position_envelopes[0], POSITION_FLOOR, position_range),
        (scenario.task.force_envelope, FORCE_FLOOR, force_range),
    ):
        low, start, high = search_range(envelope, floor)
        if given is not None:
            low, high = given
            start = min(max(envelope.rho_inf, low), high)
        ranges.append((low, start, high))
    runs: dict[tuple[float, float], Trial] = {}

    def run(position: float, force: float) -> Trial:
        if (position, force) not in runs:
            runs[position, force] = trial(scenario, position, force, overshoot)
        return runs[position, force]

    (p_low, p_start, p_high), (f_low, f_start, f_high) = ranges
    position, position_failure, _, position_infeasible = _search(
        lambda p: run(p, f_high), p_low, p_start, p_high, iterations
    )
    force, force_failure, force_infeasible = None, "", False
    if position is not None:
        force, force_failure, _, force_infeasible = _search(
            lambda f: run(position, f), f_low, f_start, f_high, iterations
        )
    return Advice(
        control_period,
        overshoot,
        position,
        force,
        position_failure,
        force_failure,
        tuple(runs.values()),
        (p_low, p_high),
        (f_low, f_high),
        position_infeasible,
        force_infeasible,
    )


def check_grid(periods: int, overshoots: int, iterations: int) -> None:
    """Refuse a table of more than `MAX_RUNS` runs (a sweep's bound).

    Each (T_s, M) case runs at most `runs_per_case` times.

    Raises:
        UsageError: The message names the options and the product.
    """
    runs = periods * overshoots * runs_per_case(iterations)
    if runs > MAX_RUNS:
        raise UsageError(
            f"advise: {periods} --periods x {overshoots} --overshoots x 2 (2 + --iterations "
            f"{iterations}) = {runs} runs; at most {MAX_RUNS} (fewer periods, overshoots or "
            "iterations)"
        )


def _advise_indexed(job: tuple) -> Advice:
    return advise(*job[1])


def runs_per_case(iterations: int) -> int:
    """The most runs `advise` makes for one (T_s, M): two searches of 2 + ``iterations``."""
    return 2 * (2 + iterations)


def _timed_probe(scenario: Scenario, short: float) -> float:
    """The wall time [s] of one run of ``scenario``, measured on a shorter one.

    Its build, and its loop timed over ``short`` simulated seconds (or until it stopped)
    and scaled to the horizon.
    """
    simulation = scenario.simulation
    short = min(short, simulation.horizon)
    horizon = simulation.horizon
    window = min(simulation.startup_window, short)  # a window beyond the horizon is refused
    probe = dataclasses.replace(
        scenario,
        simulation=dataclasses.replace(simulation, horizon=short, startup_window=window),
    )
    start = time.perf_counter()
    try:
        setup = build(probe)
        built = time.perf_counter()
        t_end = setup.simulator.run(probe.q0, probe.dq0).metrics["t_end"]
    except (InfeasibleSpecificationError, ScenarioError):
        return time.perf_counter() - start  # refused at the start: that is what it costs
    period = scenario.sampling.control_period
    return (built - start) + (time.perf_counter() - built) * horizon / max(t_end, period)


def expected_wall_time(
    scenario: Scenario,
    periods: Sequence[float],
    overshoots: Sequence[float],
    iterations: int,
    workers: int,
    samples: int = 50,
) -> tuple[float, str]:
    """An upper bound of `advise_table`'s wall time [s], measured here, and how it was made.

    Each period is timed once on a run of ``samples`` control periods (building the
    scenario included) and scaled to the horizon; every case is assumed to need
    `runs_per_case` full runs (runs that fail stop early, so the table is usually faster).
    """
    horizon = scenario.simulation.horizon
    per_run = []
    with quiet():  # the probes' verdicts are not the advice: no warning lines
        for ts in periods:
            per_run.append(_timed_probe(sampled(scenario, ts), samples * ts))
    cases = len(periods) * len(overshoots)
    parallel = max(1, min(workers, cases))
    total = sum(per_run) * len(overshoots) * runs_per_case(iterations) / parallel
    how = (
        f"{cases} cases x <= {runs_per_case(iterations)} runs of {horizon:g} s, "
        f"{min(per_run):.2g}-{max(per_run):.2g} s per run (timed on {samples}-period runs "
        f"here), {parallel} workers"
    )
    return total, how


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


def _range_note(infeasible: bool, failure: str) -> str:
    if infeasible:
        return f"the range, not the loop: {failure}"
    return failure or "—"


def markdown(advice: Sequence[Advice]) -> str:
    """The advisor's table (periods in seconds)."""

    def value(x: float | None, unit: str, infeasible: bool) -> str:
        if x is None:
            return "range infeasible" if infeasible else "none holds"
        return f"{x:.3g} {unit}"

    lines = [
        "| T_s [s] | M | tightest ρ_p∞ | first failure below it | tightest ρ_f∞ "
        "| first failure below it | runs |",
        "|---|---|---|---|---|---|---|",
    ]
    for a in advice:
        force = (
            "—"
            if a.position_rho_inf is None
            else value(a.force_rho_inf, "N", a.force_range_infeasible)
        )
        force_note = (
            "—"
            if a.position_rho_inf is None
            else _range_note(a.force_range_infeasible, a.force_failure)
        )
        lines.append(
            f"| {a.control_period:g} | {a.overshoot:g} | "
            f"{value(a.position_rho_inf, 'm', a.position_range_infeasible)} | "
            f"{_range_note(a.position_range_infeasible, a.position_failure)} | {force} | "
            f"{force_note} | {len(a.trials)} |"
        )
    return "\n".join(lines) + "\n"
