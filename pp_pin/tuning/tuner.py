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

import copy
import dataclasses
import math
import os
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np
import scipy.linalg

from ..exceptions import PPPinError
from ..scenario import Scenario, apply_overrides, load_scenario, parse_scenario
from .candidate import Candidate, EnvelopeChoice, envelope_choices, kind_of
from .screen import MODES, Screen, ScreenResult
from .trial_run import Trial, combined, run_trial

TARGET = 0.8  # default margin target: max |ξ| ≤ 0.8 of every bound
TWIN_LEVELS = (0.2, 0.4, 0.7, 1.0, 1.4)  # the twin's ladder of D: T_s λ_max(M⁻¹D) along
# the task's path, D_j ∝ M_jj(q0)
DATASHEET_LEVELS = (0.125, 0.25, 0.5, 1.0)  # D_j / (τ_max,j / θ̇_max,j), the model-free ladder
ZETA_R = (1e-3, 3e-3, 1e-2)  # larger: the bracket of (28) holds ‖q̇‖², a sampled runaway
RATES = ((2.5, 2.5), (5.0, 5.0), (10.0, 10.0), (10.0, 2.5), (2.5, 10.0))  # (α, β) [1/s]
FORCE_LOOPS = ((0.25, 2.0), (0.5, 2.0), (1.0, 2.0), (0.5, 1.0), (0.25, 4.0))  # (ζ_f, c)
KEEP = 2  # survivors kept from each screening stage
CONVERGED = 0.05  # a round that moves no ρ∞ by more than this fraction ends the search
LOOSEN = 2.0  # after a failure with nothing held yet, the failing ρ∞ times this
TIGHTEN = 4.0  # an accepted trial's next ρ∞ is at most this many times tighter
SLOWER = 4.0  # a joint that crossed its velocity limit: its velocity gain divided by this
BELOW_RHO0 = 0.98  # the loosest ρ∞ tried, as a fraction of ρ0
DRIFT_SPEED = 0.1  # twin: D_j ≥ r_j / (this × θ̇_max,j) for the unbalanced torque r


@dataclass(frozen=True)
class TuneOptions:
    """How to tune.

    Attributes:
        period: T_s [s] (None: the scenario's, or 1e-3 for a continuous-time scenario).
        mode: "twin" or "model-free" (see `pp_pin.tuning.screen`).
        target: λ: every |ξ| must stay within this fraction of its bound.
        workers: Processes for the simulations (None: all cores).
        horizon: The simulated time of every run and of the tuned scenario [s] (None: the
            scenario's, rounded to a whole number of periods).
        rounds: Simulation rounds of the envelope search.
        chains: How many of the best gain sets the search simulates.
        corners: Extra plant corners the result must hold on besides the scenario's plant
            (default: the nominal plant when the scenario has a perturbation).
    """

    period: float | None = None
    mode: str = "twin"
    target: float = TARGET
    workers: int | None = None
    horizon: float | None = None
    rounds: int = 8
    chains: int = 4
    corners: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise PPPinError(f"tune --mode must be one of {', '.join(MODES)}, got {self.mode!r}")
        if not 0.0 < self.target < 1.0:
            raise PPPinError(f"tune --target must be in (0, 1), got {self.target!r}")
        for name in ("period", "horizon"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value > 0):
                raise PPPinError(f"tune --{name} must be a finite number > 0 s, got {value!r}")
        for name in ("rounds", "chains"):
            if getattr(self, name) < 1:
                raise PPPinError(f"tune {name} must be >= 1, got {getattr(self, name)!r}")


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


def prepare(scenario: Scenario, options: TuneOptions) -> tuple[dict, float, float]:
    """The scenario's TOML data as the tuner runs it, its T_s [s] and horizon [s].

    Sampled at T_s, with typical sensors where it has none, the envelope policy "stop",
    the joint limits enforced ("stop") and a horizon of a whole number of periods.
    """
    if scenario.source is None:
        raise PPPinError(f"scenario {scenario.name!r} has no TOML data: load it with load_scenario")
    if scenario.controller != "ppc" or scenario.task is None:
        raise PPPinError(
            f"scenario {scenario.name!r}: tune needs [controller] type = 'ppc' with a [task]"
        )
    period = options.period
    if period is None:
        period = scenario.sampling.control_period if scenario.sampling else 1e-3
    horizon = options.horizon or scenario.simulation.horizon
    horizon = max(1, round(horizon / period)) * period
    data = copy.deepcopy(scenario.source)
    simulation = data.setdefault("simulation", {})
    for key in ("rtol", "atol", "output_dt", "max_step", "method"):
        simulation.pop(key, None)  # continuous-time settings: not used by a sampled loop
    simulation.update(
        mode="sampled",
        control_period=period,
        horizon=float(horizon),
        envelope_policy="stop",
        limits="stop",
    )
    sensors = data.setdefault("sensors", {})
    sensors.setdefault("force", {})
    sensors.setdefault("encoders", {})
    return data, period, float(horizon)


def corners_of(scenario: Scenario, options: TuneOptions) -> tuple[str, ...]:
    """The plant corners the tuned scenario must hold on (the scenario's plant first)."""
    if options.corners is not None:
        return ("plant", *options.corners)
    plant = scenario.plant
    return ("plant", "nominal") if plant is not None and not plant.is_identity else ("plant",)


def _speed_limits(screen: Screen) -> np.ndarray:
    """θ̇_max,j [rad/s] (π rad/s where the URDF gives none)."""
    velocity = screen.setup.robot.velocity_limit
    return np.where((velocity > 0) & np.isfinite(velocity), velocity, math.pi)


def _datasheet_damping(screen: Screen) -> np.ndarray:
    """τ_max,j / θ̇_max,j [N m s/rad]."""
    return screen.effort / _speed_limits(screen)


def _damping(screen: Screen, level: float, shape: np.ndarray | None = None) -> tuple[float, ...]:
    """D of one ladder level.

    Twin: D ∝ ``shape``, balanced (`balanced`) so that T_s λ_max(M⁻¹D) = ``level`` at the
    worst point of the path, and never below what holds the unbalanced torque's drift
    (`DRIFT_SPEED`); model-free: ``level`` × the datasheet ratio τ_max/θ̇_max.
    """
    if screen.twin:
        speed = _speed_limits(screen)
        residual = np.abs(screen.holding - screen.drive_torque)
        values = np.maximum(balanced(screen, shape, level), residual / (DRIFT_SPEED * speed))
    else:
        values = level * _datasheet_damping(screen)
    return tuple(float(f"{v:.3g}") for v in values)


def balanced(screen: Screen, shape: np.ndarray, level: float, iterations: int = 30) -> np.ndarray:
    """D ∝ ``shape`` per joint, lowered only on the joints of the modes that exceed ``level``.

    A uniform scaling lets the lightest coupled mode (two nearly coaxial wrist joints, say)
    set every joint's D; here each iteration finds the worst mode v of D v = λ M v along the
    path and lowers each D_j by (level / (T_s λ))^(p_j), p_j the joint's share of that mode's
    M-weighted energy (the largest share 1), until T_s λ_max ≤ level.
    """
    shape = np.asarray(shape, float)
    D = level * shape / np.max(shape / (np.diag(screen.plant.mass) / screen.period))
    for _ in range(iterations):
        gains = [scipy.linalg.eigh(np.diag(D), m) for m in screen.path_masses]
        worst = int(np.argmax([g[0][-1] for g in gains]))
        rate, mode = gains[worst][0][-1], gains[worst][1][:, -1]
        ratio = level / (screen.period * rate)
        if ratio >= 0.98:
            break
        share = mode**2 * np.diag(screen.path_masses[worst])
        D = D * ratio ** (share / share.max())
    return D


def damping_shapes(screen: Screen, own: Candidate) -> dict[str, np.ndarray]:
    """The twin's shapes of D across the joints (each is scaled to a path loop gain).

    - "critical": each joint's critical damping under the PPC's own stiffness,
      2 √(K_jj M_jj) (K from `Screen.joint_stiffness`), plus M_jj/T_s × 1 % for the joints
      no row holds (the null space, a free tool axis);
    - "inertia": M_jj/T_s, the same loop gain T_s D_j/M_jj on every joint.
    """
    mass = np.diag(screen.plant.mass)
    return {
        "critical": 2.0 * np.sqrt(screen.joint_stiffness(own) * mass) + 0.01 * mass / screen.period,
        "inertia": mass / screen.period,
    }


def _score(
    screen: Screen, base: dict[str, EnvelopeChoice], result: ScreenResult
) -> tuple[float, float]:
    """(how far the predicted ρ∞ exceed the widest envelope, how tight they are): lower is better.

    The first term is Σ log(predicted ρ∞ / (`BELOW_RHO0` ρ0)) over the families whose
    prediction no envelope below ρ0 can hold (0 when every family fits): a candidate that
    trades a force loop that cannot hold for a tighter position one ranks after every one
    that fits. The second is Σ log(predicted ρ∞ / the scenario's ρ∞).
    """
    predicted = _largest_per_family(screen, result.predicted)
    excess = sum(
        max(0.0, math.log(predicted[k] / (BELOW_RHO0 * screen._rho0(k)))) for k in predicted
    )
    return excess, sum(math.log(predicted[k] / base[k].rho_inf) for k in predicted)


def _largest_per_family(screen: Screen, values) -> dict[str, float]:
    """Per envelope family, the largest of ``values`` (one per task error, `Screen.names`)."""
    largest: dict[str, float] = {}
    for name, value in zip(screen.names, values):
        kind = kind_of(name, screen.names)
        largest[kind] = max(largest.get(kind, 0.0), float(value))
    return largest


def _start_envelopes(screen: Screen, base: dict[str, EnvelopeChoice]) -> dict:
    """The scenario's envelopes, raised above the noise floor and kept below ρ0.

    With e(0) = 0 (the task starts on its path) M = 1: the bounds are symmetric and T
    vanishes at e = 0 (with M < 1 the error would settle at (1 − M) ρ/2).
    """
    floors = _largest_per_family(screen, screen.floor.rho_inf)
    e0 = _initial_errors(screen)
    start = {}
    for kind, choice in base.items():
        rho0 = screen._rho0(kind)
        rho = min(max(choice.rho_inf, 1.1 * floors[kind]), BELOW_RHO0 * rho0)
        overshoot = 1.0 if e0[kind] <= 1e-9 * rho0 else choice.overshoot
        start[kind] = dataclasses.replace(choice, rho_inf=rho, overshoot=overshoot)
    return start


def _initial_errors(screen: Screen) -> dict[str, float]:
    tip = screen.setup.kinematics.evaluate(screen.q0, screen.dq0)
    e0 = screen.setup.task.errors(0.0, tip.position, screen.f0, tip.rotation)
    return _largest_per_family(screen, np.abs(e0))


def own_candidate(scenario: Scenario, screen: Screen, envelopes: dict) -> Candidate:
    """The scenario's own gains (the user's starting point) as a candidate."""
    g = scenario.gains
    damping = np.broadcast_to(np.atleast_1d(g.damping), screen.q0.shape)
    return Candidate(
        tuple(float(v) for v in damping),
        g.zeta_r,
        g.zeta_f,
        g.alpha,
        g.beta,
        g.force_rate_floor if g.force_rate_floor > 0 else 2.0,
        tuple(envelopes.items()),
        "the scenario's gains",
    )


def generate(screen: Screen, base: dict[str, EnvelopeChoice], floor_c: float, own: Candidate):
    """Screen the candidates stage by stage; returns (every result, the ranked survivors).

    The scenario's own gains (``own``, with c > 0) are screened first and, if they pass,
    simulated first.
    """
    results: list[ScreenResult] = []
    survived: list[ScreenResult] = []

    def screened(candidates: Sequence[Candidate]) -> list[ScreenResult]:
        """The candidates that pass (see below when none does).

        If none passes and the twin's linearised loop alone rejected some (every other
        check passed), those, best gain margin first: the loop is a model frozen at points
        of the path, and the simulations decide.
        """
        out = [screen.screen(c) for c in candidates]
        results.extend(out)
        passed = [r for r in out if r.passed]
        if not passed and screen.twin:
            passed = sorted((r for r in out if r.kind == "loop gain"), key=lambda r: -r.gain_margin)
        survived.extend(passed)
        return passed

    def best(survivors: list[ScreenResult], n: int) -> list[Candidate]:
        if screen.twin:
            survivors = sorted(survivors, key=lambda r: (*_score(screen, base, r), -r.gain_margin))
        return [r.candidate for r in survivors[:n]]

    envelopes = tuple(base.items())
    if not screen.twin:
        rate = max(5.0, 3.0 * max(c.decay for c in base.values()))
        noise = screen.k * screen.sensors.force.noise_std
        ladder = [
            Candidate(
                _damping(screen, level),
                1e-2,
                0.5,
                rate,
                rate,
                max(floor_c, rate * noise),
                envelopes,
                f"datasheet D x{level:g}",
            )
            for level in reversed(DATASHEET_LEVELS)
        ]
        first = screened([own])
        return results, [r.candidate for r in first] + [r.candidate for r in screened(ladder)]
    shapes = damping_shapes(screen, own)
    stage1 = [
        Candidate(
            _damping(screen, level, shape),
            zr,
            0.5,
            5.0,
            5.0,
            floor_c,
            envelopes,
            f"{name} D, path loop gain {level:g}",
        )
        for name, shape in shapes.items()
        for level in TWIN_LEVELS
        for zr in ZETA_R
    ]
    passed = screened(stage1)
    kept = [
        c
        for name in shapes
        for c in best([r for r in passed if r.candidate.label.startswith(name)], 1)
    ]
    stage2 = [dataclasses.replace(c, alpha=a, beta=b) for c in kept for a, b in RATES]
    kept = best(screened(stage2), KEEP)
    stage3 = [
        dataclasses.replace(c, zeta_f=z, force_rate_floor=f) for c in kept for z, f in FORCE_LOOPS
    ]
    screened(stage3)
    survivors = list(survived)
    first = screened([own])
    return results, [r.candidate for r in first] + best(survivors, len(survivors))


def _distinct(candidates: list[Candidate], n: int) -> list[Candidate]:
    """``n`` candidates: the first, then the best of each D shape, then distinct D's."""
    chosen: list[Candidate] = candidates[:1]
    for shape in ("critical", "inertia"):
        best = next((c for c in candidates if c.label.startswith(shape)), None)
        if best is not None and best not in chosen:
            chosen.append(best)
    seen = {c.damping for c in chosen}
    for c in candidates:
        if c.damping not in seen:
            seen.add(c.damping)
            chosen.append(c)
    rest = [c for c in candidates if c not in chosen]
    return (chosen + rest)[:n]


class _Chain:
    """The envelope search of one gain set: its current envelopes, what held, what failed."""

    def __init__(self, candidate: Candidate, screen: Screen, floors: dict[str, float]):
        self.current, self.screen, self.floors = candidate, screen, floors
        self.held: Trial | None = None
        self.failed: dict[str, float] = {}  # family → the loosest ρ∞ that failed
        self.done = False

    def update(self, trial: Trial) -> None:
        """Move the envelopes after a trial (see the module docstring)."""
        envelopes = dict(self.current.envelopes)
        if trial.accepted:
            if self.held is None or _tightness(trial.candidate) < _tightness(self.held.candidate):
                self.held = trial
            proposal = {k: self._tighter(k, c, trial) for k, c in envelopes.items()}
            moved = max(
                abs(proposal[k].rho_inf / envelopes[k].rho_inf - 1)
                + abs(proposal[k].decay / envelopes[k].decay - 1)
                for k in envelopes
            )
            self.done = moved < CONVERGED
        elif trial.too_fast:  # a joint's loop rang: lower its velocity gain, not the envelopes
            self.current = slower(self.current, trial, self.screen.setup.robot.joint_names)
            return
        else:
            proposal = dict(envelopes)
            held = dict(self.held.candidate.envelopes) if self.held is not None else None
            for kind in trial.failing or tuple(envelopes):
                rho = envelopes[kind].rho_inf
                self.failed[kind] = max(self.failed.get(kind, 0.0), rho)
                if held is not None:
                    back = held[kind]
                    target = math.sqrt(rho * back.rho_inf)
                    if abs(target / rho - 1) < CONVERGED:
                        target = back.rho_inf
                    proposal[kind] = dataclasses.replace(back, rho_inf=target)
                    continue
                target = max(rho * LOOSEN, trial.fitted.get(kind, 0.0))
                limit = BELOW_RHO0 * self.screen._rho0(kind)
                proposal[kind] = dataclasses.replace(envelopes[kind], rho_inf=min(target, limit))
            if proposal == envelopes:
                self.done = True
        self.current = self.current.with_envelopes(proposal)

    def _tighter(self, kind: str, choice: EnvelopeChoice, trial: Trial) -> EnvelopeChoice:
        """The next envelope of one family after an accepted trial.

        Its fit, not below the floor, at most `TIGHTEN` times tighter, and after a failure
        at most halfway (geometrically) from this ρ∞ to the one that failed; a faster decay
        when it costs less than 10 % of ρ∞.
        """
        lowest = max(1.05 * self.floors[kind], choice.rho_inf / TIGHTEN)
        if kind in self.failed:  # bisect between what failed and what holds, at most
            lowest = max(lowest, math.sqrt(self.failed[kind] * choice.rho_inf))
        rho = min(max(trial.fitted.get(kind, choice.rho_inf), lowest), choice.rho_inf)
        decay = choice.decay
        for factor, value in sorted((trial.faster.get(kind) or {}).items()):
            if value <= 1.1 * trial.fitted.get(kind, math.inf):
                decay = choice.decay * factor
        if kind in self.failed and decay != choice.decay:
            decay = choice.decay  # a failure happened with this decay's neighbours: keep it
        return dataclasses.replace(choice, rho_inf=rho, decay=decay)


def slower(candidate: Candidate, trial: Trial, names: Sequence[str]) -> Candidate:
    """The candidate with a lower velocity gain on the joints that crossed their speed limit.

    A joint's gain on s_q is D_j + r (r: the robustifying gain of (28), the same on every
    joint); whichever part was the larger in the run is divided by `SLOWER`: ζ_r when r
    outgrew D_j (r grows with the errors, the speeds and the references' rates; the
    lightest joint rings first), D_j otherwise. Uses only what the run measured.
    """
    fast = [names.index(j) for j in trial.too_fast]
    if trial.robust_gain > min(candidate.damping[i] for i in fast):
        return dataclasses.replace(
            candidate,
            zeta_r=float(f"{candidate.zeta_r / SLOWER:.3g}"),
            label=f"{candidate.label}, ζ_r/{SLOWER:g}",
        )
    damping = tuple(
        float(f"{d / SLOWER:.3g}") if i in fast else d for i, d in enumerate(candidate.damping)
    )
    return dataclasses.replace(
        candidate,
        damping=damping,
        label=f"{candidate.label}, D/{SLOWER:g} on {', '.join(trial.too_fast)}",
    )


def _move(source: str | None, target: str | None) -> None:
    """Move a saved trial's result directory to ``target`` (replacing it)."""
    import shutil

    if source is None or target is None or not Path(source).is_dir():
        return
    shutil.rmtree(target, ignore_errors=True)
    shutil.move(source, target)


def _tightness(candidate: Candidate) -> float:
    return sum(math.log(e.rho_inf) for _, e in candidate.envelopes)


def _map(jobs: list[tuple], workers: int) -> list[Trial]:
    """`run_trial` over the jobs, in parallel processes when there is more than one."""
    if workers <= 1 or len(jobs) <= 1:
        return [run_trial(job) for job in jobs]
    with ProcessPoolExecutor(min(workers, len(jobs))) as pool:
        return list(pool.map(run_trial, jobs))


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
    base = envelope_choices(screen.setup.task)
    start_envelopes = _start_envelopes(screen, base)
    gains = scenario.gains
    floor_c = gains.force_rate_floor if gains.force_rate_floor > 0 else 2.0
    own = own_candidate(base_scenario, screen, start_envelopes)
    screened, ranked = generate(screen, start_envelopes, floor_c, own)
    t_screen = time.perf_counter() - started
    say(
        f"screened {len(screened)} candidates in {t_screen:.2f} s "
        f"({1e3 * np.mean([r.seconds for r in screened]):.1f} ms each), "
        f"{sum(r.passed for r in screened)} passed"
    )
    floors = _largest_per_family(screen, screen.floor.rho_inf)
    trials: list[Trial] = []  # every run, one per candidate and plant corner
    chains = [_Chain(c, screen, floors) for c in _distinct(ranked, options.chains)]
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
        outcome = _map(jobs, workers)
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
        best, verification, saved = min(held, key=lambda h: _tightness(h[0].candidate))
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
