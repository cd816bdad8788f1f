"""`tune`: from an arm, a task and a loop to gains and envelopes that hold with a margin.

1. **Prepare** the scenario as the arm runs: sampled at T_s, its sensors (typical ones if
   it has none), its drives and limits, its plant perturbation.
2. **Generate and screen** gain candidates (`screen`): in stages, D and ζ_r, then α and β,
   then ζ_f and c, each stage keeping the best few survivors. The twin ranks survivors by
   the ρ∞ its linearised loop predicts; the model-free mode has no model to rank by and
   tries a datasheet ladder of D with the paper's other gains.
3. **Search the envelopes by simulation** (`trial_run`), in parallel: each of the best
   gain sets starts at the scenario's own envelopes (never below the noise floor) and
   runs over the full horizon on every plant corner (the scenario's plant, the nominal
   one without its perturbation, the stiffness range); each round moves its envelopes to
   the tightest ρ∞ every corner's errors fit with the margin (or back towards the last
   that held on every corner, after a failure; after a joint crossed its velocity
   limit, the loop of that joint rang: its velocity gain is lowered instead, `slower`).
4. **Choose** the tightest that held on every corner: its runs are the verification;
   write ``tuned.toml``, ``report.md`` and the verification run's figures.
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import NamedTuple

import numpy as np

from .._pool import Crash, imap_unordered
from ..scenario import Scenario, apply_overrides, load_scenario, parse_scenario
from .candidate import Candidate, envelope_choices
from .generation import distinct, generate
from .options import TuneOptions
from .preparation import (
    as_written,
    corners_of,
    largest_per_family,
    own_candidate,
    prepare,
    start_envelopes,
)
from .screen import Screen, ScreenResult
from .search import Chain, tightness
from .trial_run import Trial, combined, crashed_trial, run_trial


class TuneResult(NamedTuple):
    """What `tune` found.

    Attributes:
        held: The tuned scenario was verified on every corner.
        candidate: The chosen gains and envelopes (the best tried, if none held).
        data: The tuned scenario's TOML data.
        command: The command line that reproduces it (for the TOML's header).
        screened: Every screened candidate.
        trials: Every simulated run (one per candidate and plant corner), in order.
        verification: The chosen candidate's runs, one per plant corner (() if none held).
        floor: The noise floor of each task error (`NoiseFloor`).
        bound: The sampling-period bound of the chosen candidate (twin), or None.
        timings: Wall times [s]: "screen", "search", "total".
        options: The options used.
        scenario: The prepared base scenario.
    """

    held: bool
    candidate: Candidate
    data: dict
    command: str
    screened: tuple[ScreenResult, ...]
    trials: tuple[Trial, ...]
    verification: tuple[Trial, ...]
    floor: object
    bound: object
    timings: dict
    options: TuneOptions
    scenario: Scenario


def _move(source: str | None, target: str | None) -> None:
    """Move a saved trial's result directory to ``target`` (replacing it)."""
    import shutil

    if source is None or target is None or not Path(source).is_dir():
        return
    shutil.rmtree(target, ignore_errors=True)
    shutil.move(source, target)


PROGRESS_EVERY = 3.0
"""The longest silence [s] of `tune`'s progress lines while its runs go on."""


def _map(
    jobs: list[tuple],
    workers: int,
    progress: Callable[[int], None],
    trial: Callable[[tuple], Trial] = run_trial,
) -> list[Trial]:
    """``trial`` over the jobs, in order; in worker processes when there is more than one.

    The workers are `pp_pin._pool`'s: a worker that dies costs only its trial, which
    fails naming the signal; Ctrl-C or SIGTERM stops them all. ``progress`` is called with
    the number of runs done at least every `PROGRESS_EVERY` seconds while runs go on (in
    one process: after each run that ends later).
    """
    if workers <= 1 or len(jobs) <= 1:
        trials, last = [], time.perf_counter()
        for job in jobs:
            trials.append(trial(job))
            if time.perf_counter() - last >= PROGRESS_EVERY and len(trials) < len(jobs):
                progress(len(trials))
                last = time.perf_counter()
        return trials
    done: dict[int, Trial] = {}
    finished = threading.Event()

    def report() -> None:
        while not finished.wait(PROGRESS_EVERY):
            progress(len(done))

    reporter = threading.Thread(target=report, daemon=True)
    reporter.start()
    try:
        numbered = list(enumerate(jobs))
        for (index, job), outcome in imap_unordered(partial(_numbered, trial), numbered, workers):
            done[index] = crashed_trial(job, outcome) if isinstance(outcome, Crash) else outcome
    finally:
        finished.set()
        reporter.join()
    return [done[i] for i in range(len(jobs))]


def _numbered(trial: Callable[[tuple], Trial], numbered: tuple[int, tuple]) -> Trial:
    """``trial`` of a job that travels with its index (a worker's function)."""
    return trial(numbered[1])


class _Throttled:
    """A progress line of the screen at most every `PROGRESS_EVERY` seconds."""

    def __init__(self, say: Callable[[str], None], started: float):
        self.say, self.started, self.last = say, started, time.perf_counter()

    def __call__(self, count: int) -> None:
        now = time.perf_counter()
        if now - self.last >= PROGRESS_EVERY:
            self.say(f"screen: {count} candidates screened ({now - self.started:.1f} s)")
            self.last = now


def _runs_done(say: Callable[[str], None], round_: int, total: int, started: float, done: int):
    """One progress line of a search round."""
    say(f"round {round_}: {done} of {total} runs done ({time.perf_counter() - started:.1f} s)")


def _time_bound(screen: Screen, scenario: Scenario, corners: int, options: TuneOptions) -> str:
    """What bounds the tune's time: the physics step of every run and what sets it."""
    from ..inspection import physics_step

    step = physics_step(screen.setup, scenario)
    period = scenario.sampling.control_period
    line = (
        f"tune {scenario.name}: each run is {scenario.simulation.horizon:g} s at T_s "
        f"{period:g} s with a physics step of {step.step:.3g} s ({step.substeps} RK4 steps "
        f"per period), on {corners} plant corner(s), up to {options.rounds} rounds of "
        f"{options.chains} gain sets"
    )
    if step.configured is not None:
        return line + " (simulation.physics_dt)"
    return (
        line
        + f"; the step is set by the {step.limited_by}"
        + (f"; {step.relax}" if step.relax else "")
    )


def tune(
    scenario: Scenario | str | Path,
    options: TuneOptions | None = None,
    out: str | Path | None = None,
    command: str = "",
    progress: Callable[[str], None] | None = None,
) -> TuneResult:
    """Tune the PPC of a scenario for its arm, task, loop and plant (see the module docstring).

    Args:
        scenario: A loaded scenario, a TOML path or a bundled name.
        options: How to tune (default `TuneOptions()`).
        out: If given, write ``tuned.toml``, ``report.md`` and ``verification/`` there.
        command: The command line to write at the top of ``tuned.toml``.
        progress: Called with one line per stage (for a CLI).

    Returns:
        What was found; ``held`` says whether it was verified on every plant corner.
    """
    from .report import write_outputs

    options = options or TuneOptions()
    say = progress or (lambda text: None)
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    started = time.perf_counter()
    data, period, horizon = prepare(scenario, options)
    base_scenario = parse_scenario(data, scenario.name)
    workers = options.workers or os.cpu_count() or 1
    screen = Screen(base_scenario, options.mode, options.target)
    say(_time_bound(screen, base_scenario, len(corners_of(scenario, options)), options))
    base = envelope_choices(screen.setup.task)
    say("screen: the starting envelopes (noise floor, contact, limits), then gain candidates")
    starting = start_envelopes(screen, base)
    gains = scenario.gains
    floor_c = gains.force_rate_floor if gains.force_rate_floor > 0 else 2.0
    own = own_candidate(base_scenario, screen, starting)
    screened, ranked = generate(screen, starting, floor_c, own, _Throttled(say, started))
    t_screen = time.perf_counter() - started
    say(
        f"screened {len(screened)} candidates in {t_screen:.2f} s "
        f"({1e3 * np.mean([r.seconds for r in screened]):.1f} ms each), "
        f"{sum(r.passed for r in screened)} passed"
    )
    floors = largest_per_family(screen, screen.floor.rho_inf)
    trials: list[Trial] = []  # every run, one per candidate and plant corner
    chains = [Chain(c, screen, floors) for c in distinct(ranked, options.chains)]
    corners = corners_of(scenario, options)
    name = scenario.name
    directory = Path(out) if out is not None else None
    searched: list[tuple[Trial, tuple[Trial, ...], str | None]] = []  # (combined, runs, saved)
    for round_ in range(options.rounds):
        if any(c.held for c in chains):  # a chain that never held is dominated: drop it
            chains = [c for c in chains if c.held is not None]
        active = [c for c in chains if not c.done]
        if not active:
            break
        jobs = []
        for c in active:
            keep = None if directory is None else f"{directory}/trials/{round_}_{len(jobs)}"
            jobs += [
                (data, name, c.current, corner, options.target, keep if corner == "plant" else None)
                for corner in corners
            ]
        outcome = _map(jobs, workers, partial(_runs_done, say, round_ + 1, len(jobs), started))
        trials += outcome
        for i, chain in enumerate(active):
            runs = tuple(outcome[i * len(corners) : (i + 1) * len(corners)])
            trial = combined(runs)
            searched.append((trial, runs, jobs[i * len(corners)][-1]))
            chain.update(trial)
        say(
            f"round {round_ + 1}: {len(active)} candidates on {len(corners)} plant corners "
            f"({', '.join(corners)}), {sum(t.accepted for t, _, _ in searched[-len(active) :])} "
            f"held with the margin ({time.perf_counter() - started:.1f} s)"
        )
    t_search = time.perf_counter() - started - t_screen
    held = [(t, runs, saved) for t, runs, saved in searched if t.accepted]
    verification: tuple[Trial, ...] = ()
    if held:
        best, verification, saved = min(held, key=lambda h: tightness(h[0].candidate))
        chosen = best.candidate
        if directory is not None:
            _move(saved, str(directory / "verification"))
    elif searched:
        chosen = max(searched, key=lambda h: h[0].t_end)[0].candidate
    elif ranked:
        chosen = ranked[0]
    else:
        chosen = None
    tuned = apply_overrides(data, chosen.overrides(data)) if chosen is not None else data
    tuned = as_written(tuned, scenario.source)
    bound = None
    if chosen is not None and screen.twin:
        bound = screen.screen(chosen).bound
    timings = {"screen": t_screen, "search": t_search, "total": time.perf_counter() - started}
    result = TuneResult(
        bool(held),
        chosen,
        tuned,
        command,
        tuple(screened),
        tuple(trials),
        verification,
        screen.floor,
        bound,
        timings,
        options,
        base_scenario,
    )
    if directory is not None:
        import shutil

        shutil.rmtree(directory / "trials", ignore_errors=True)
        write_outputs(result, directory)
    return result
