"""One simulated trial of a candidate: run it, judge it against the margin, fit its envelopes.

Runs go through the public scenario API (TOML data with dotted overrides → `parse_scenario`
→ `run_scenario`), so they get whichever simulator implementation pp_pin has. A trial
returns only what the search needs (its verdict, the usage of every envelope, the fitted
ρ∞): the arrays stay in the worker unless the trial is asked to save them.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from ..advisor import describe_failure
from ..exceptions import PPPinError
from ..scenario import apply_overrides, parse_scenario, run_scenario
from .candidate import Candidate, kind_of
from .envelope_fit import fitted_rho_inf

FASTER = (1.5, 2.0)  # decay factors whose fit a trial reports too


class Trial(NamedTuple):
    """The outcome of one run.

    Attributes:
        candidate: What ran.
        corner: Which plant ("plant": the scenario's; "nominal": without its perturbation;
            "stiffness xK": the contact stiffness times K; "payload M kg": the scenario's
            plant with a payload of M kg; "mujoco", "pinocchio": the scenario's plant on
            that engine).
        status: The verdict's status (or "error" when the run could not start).
        failure: Why it was not accepted ("" when it was).
        accepted: Finished, every |ξ| within the margin target, no torque or rate limit
            active at any sample.
        usage: Per task error, the largest ξ over the bound of its side (1: on the bound).
        fitted: Per envelope family, the smallest ρ∞ the run's errors fit with the margin
            (meaningful when the run reached its horizon).
        faster: Per family, the same fit with a faster decay: {decay factor: ρ∞}.
        failing: The envelope families the failure points at (all for a limit or a
            divergence).
        t_end: Where the run ended [s].
        wall: Its wall time (build and simulation) [s].
        too_fast: The joints that crossed their velocity limit (a loop that rings: a
            velocity gain too large for the joint's inertia at T_s, which no envelope cures).
            A command that rings fails like an envelope instead (`rang`): the sensors'
            noise through gains that grow as the envelopes tighten.
        robust_gain: The largest robustifying gain ζ_r [·] of (28) in the run [N m s/rad]
            (with D_j, the joint's velocity gain).
        rang: A joint's command rang in the run (`rang`), whether or not that ended it.
    """

    candidate: Candidate
    corner: str
    status: str
    failure: str
    accepted: bool
    usage: dict
    fitted: dict
    faster: dict
    failing: tuple[str, ...]
    t_end: float
    wall: float
    too_fast: tuple[str, ...] = ()
    robust_gain: float = 0.0
    rang: bool = False


def corner_overrides(corner: str, data: dict) -> dict:
    """The dotted keys of a plant corner (see `Trial.corner`)."""
    if corner == "plant":
        return {}
    plant = data.get("plant", {})
    engine = {k: v for k, v in plant.items() if k in ("engine", "mujoco")}
    if corner == "nominal":  # without the perturbation, on the scenario's engine
        return {"plant": engine}
    if corner == "mujoco":
        return {"plant.engine": "mujoco"}
    if corner == "pinocchio":
        return {"plant": {k: v for k, v in plant.items() if k not in engine}}
    if corner.startswith("stiffness x"):
        factor = float(corner.removeprefix("stiffness x"))
        stiffness = data["contact"]["normal_force"]["stiffness"]
        return {"contact.normal_force.stiffness": stiffness * factor}
    if corner.startswith("payload ") and corner.endswith(" kg"):
        mass = float(corner.removeprefix("payload ").removesuffix(" kg"))
        return {"plant.payload": mass}
    raise PPPinError(f"unknown plant corner {corner!r}")


def usage_of(arrays: dict) -> np.ndarray:
    """Per error, max over the physics steps of ξ over the bound of its side."""
    xi = np.atleast_2d(arrays["step_xi"])
    rho = arrays["rho"][0]
    lower, upper = arrays["lower"][0] / rho, arrays["upper"][0] / rho
    with np.errstate(divide="ignore", invalid="ignore"):
        above = np.where(xi > 0, xi / upper, 0.0)
        below = np.where(xi < 0, np.where(lower < 0, xi / lower, math.inf), 0.0)
    return np.maximum(above, below).max(axis=0)


def run_trial(job: tuple) -> Trial:
    """Simulate one candidate on one plant corner (a worker's job).

    ``job`` is (TOML data, scenario name, candidate, corner, target, directory to save the
    result in or None).
    """
    data, name, candidate, corner, target, keep = job
    start = time.perf_counter()
    quiet = logging.getLogger("pp_pin")
    level = quiet.level
    quiet.setLevel(logging.ERROR)  # the verdict's warning lines are the trial's failure here
    try:
        overrides = {**candidate.overrides(data), **corner_overrides(corner, data)}
        scenario = parse_scenario(apply_overrides(data, overrides), name)
        result = run_scenario(scenario)
    except PPPinError as exc:
        families = tuple(k for k, _ in candidate.envelopes)
        wall = time.perf_counter() - start
        return Trial(candidate, corner, "error", f"{exc}", False, {}, {}, {}, families, 0.0, wall)
    finally:
        quiet.setLevel(level)
    trial = judge(candidate, corner, scenario, result, target, time.perf_counter() - start)
    if keep is not None and trial.accepted:
        result.save(keep)
    return trial


def crashed_trial(job: tuple, crash) -> Trial:
    """The trial of a job whose worker process died (`pp_pin._pool.Crash`): it failed."""
    _, _, candidate, corner, _, _ = job
    families = tuple(k for k, _ in candidate.envelopes)
    failure = f"crashed: {crash.describe()}"
    return Trial(candidate, corner, "crashed", failure, False, {}, {}, {}, families, 0.0, 0.0)


def combined(trials: Sequence[Trial]) -> Trial:
    """One candidate's trial over several plant corners: it holds only where every corner's does.

    Its fit and usage are the worst corner's, its failures every failing corner's (each
    named by its corner), its end the earliest.
    """
    failed = [t for t in trials if not t.accepted]
    finished = all(t.fitted for t in trials)
    fitted = {k: max(t.fitted[k] for t in trials) for k in trials[0].fitted} if finished else {}
    faster = (
        {k: {f: max(t.faster[k][f] for t in trials) for f in FASTER} for k in fitted}
        if finished
        else {}
    )
    names = dict.fromkeys(n for t in trials for n in t.usage)
    return Trial(
        trials[0].candidate,
        "+".join(t.corner for t in trials),
        failed[0].status if failed else "finished",
        "; ".join(f"{t.corner}: {t.failure}" for t in failed),
        not failed,
        {n: max(t.usage.get(n, 0.0) for t in trials) for n in names},
        fitted,
        faster,
        tuple(dict.fromkeys(k for t in failed for k in t.failing)),
        min(t.t_end for t in trials),
        sum(t.wall for t in trials),
        tuple(dict.fromkeys(j for t in trials for j in t.too_fast)),
        max(t.robust_gain for t in trials),
        any(t.rang for t in trials),
    )


RATE_LIMITED_SHARE = 0.005
"""The share of samples a drive's rate limit may clip in a trial that holds."""


def judge(candidate: Candidate, corner: str, scenario, result, target: float, wall: float) -> Trial:
    """The trial of a finished simulation."""
    m, a = result.metrics, result.arrays
    names = tuple(m["errors"])
    usage = dict(zip(names, usage_of(a).tolist()))
    over = [n for n in names if usage[n] > target]
    # a drive that clips the command's rate (a Franka's) may act on a few samples of a
    # smooth run: the robot would have run it so; more is a loop that leans on it
    clipped = m.get("n_rate_limited", 0) > RATE_LIMITED_SHARE * max(len(a["t"]), 1)
    limited = m.get("n_effort_limited", 0) or clipped
    families = tuple(k for k, _ in candidate.envelopes)
    if m["status"] != "finished":
        failure = f"{m['status']}: {describe_failure(m)}"
        violation = m.get("first_violation") or (m.get("event") or {})
        signal = violation.get("signal")
        failing = (kind_of(signal, names),) if signal in names else families
    elif limited:
        failure = (
            f"a drive limit was active: {m.get('n_effort_limited', 0)} torque-limited, "
            f"{m.get('n_rate_limited', 0)} rate-limited samples"
        )
        failing = families
    elif over:
        worst = max(over, key=usage.get)
        failure = f"margin: max |xi_{worst}| = {usage[worst]:.3g} > {target:g}"
        failing = tuple(dict.fromkeys(kind_of(n, names) for n in over))
    else:
        failure, failing = "", ()
    fitted, faster = {}, {}
    if m["status"] == "finished":
        fitted = _fit(candidate, scenario, a, names, target)
        faster = {
            kind: {f: _fit(candidate, scenario, a, names, target, f)[kind] for f in FASTER}
            for kind in fitted
        }
    return Trial(
        candidate,
        corner,
        m["status"],
        failure,
        not failure,
        usage,
        fitted,
        faster,
        failing,
        float(m["t_end"]),
        wall,
        tuple(c["joint"] for c in m.get("limit_crossings", ()) if c["kind"] == "velocity"),
        float(np.max(a["robust_gain"], initial=0.0)),
        rang(m.get("smoothness") or {}),
    )


def rang(figures: dict) -> bool:
    """A joint's command rang in the run (its ``smoothness`` figures), whatever ended it."""
    shares = figures.get("max_reversal_share") or ()
    return any(share > figures["ringing_share"] for share in shares)


def _fit(
    candidate: Candidate,
    scenario,
    arrays: dict,
    names: tuple,
    target: float,
    speed_up: float = 1.0,
) -> dict:
    """The smallest ρ∞ of each family that the run's errors fit with the margin target.

    ``speed_up``: the fit for the envelopes' decays times this factor.
    """
    t = arrays["step_t"]
    xi = np.atleast_2d(arrays["step_xi"])
    task = scenario.task
    rho0 = {"position": task.position_envelopes[0].rho0, "force": task.force_envelope.rho0}
    if task.orientation is not None:
        rho0["orientation"] = task.orientation.envelope.rho0
    rho_start = arrays["rho"][0]
    lower = arrays["lower"][0] / rho_start
    fitted: dict[str, float] = {}
    for i, name in enumerate(names):
        kind = kind_of(name, names)
        choice = candidate.envelope(kind)
        decaying = (rho0[kind] - choice.rho_inf) * np.exp(-choice.decay * t)
        error = xi[:, i] * (decaying + choice.rho_inf)
        positive = lower[i] > -1.0 or choice.overshoot == 1.0
        value = fitted_rho_inf(
            t, error, rho0[kind], choice.decay * speed_up, target, bool(positive), choice.overshoot
        )
        fitted[kind] = max(fitted.get(kind, 0.0), value)
    return fitted
