"""The scenario as the tuner runs it, its plant corners and its starting point."""

from __future__ import annotations

import copy
import dataclasses

import numpy as np

from ..exceptions import PPPinError
from ..scenario import Scenario, apply_overrides, sampled_keys
from .candidate import Candidate, EnvelopeChoice, kind_of
from .options import TuneOptions
from .screen import Screen

BELOW_RHO0 = 0.98  # the loosest ρ∞ tried, as a fraction of ρ0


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
    keys = sampled_keys(scenario.source, options.period)
    period = keys["simulation.control_period"]
    horizon = options.horizon or scenario.simulation.horizon
    horizon = max(1, round(horizon / period)) * period
    data = copy.deepcopy(scenario.source)
    simulation = data.setdefault("simulation", {})
    for key in ("rtol", "atol", "output_dt", "max_step", "method"):
        simulation.pop(key, None)  # continuous-time settings: not used by a sampled loop
    keys.update(
        {"simulation.horizon": float(horizon), **{f"simulation.{k}": "stop" for k in TRIAL_ONLY}}
    )
    data = apply_overrides(data, keys)
    return data, period, float(horizon)


TRIAL_ONLY = ("envelope_policy", "limits")
"""[simulation] keys every trial sets to "stop" (a run that fails ends there), which the
tuned scenario takes back as the user wrote them (`as_written`)."""


def as_written(data: dict, source: dict) -> dict:
    """The tuned TOML ``data`` with the `TRIAL_ONLY` keys as in the user's ``source``.

    A candidate that held ended no trial early, so these keys do not change its verdict.
    """
    data = copy.deepcopy(data)
    simulation, own = data["simulation"], source.get("simulation", {})
    for name in TRIAL_ONLY:
        if name in own:
            simulation[name] = own[name]
        else:
            simulation.pop(name, None)
    return data


def corners_of(scenario: Scenario, options: TuneOptions) -> tuple[str, ...]:
    """The plant corners the tuned scenario must hold on (the scenario's plant first)."""
    if options.corners is not None:
        return ("plant", *options.corners)
    plant = scenario.plant
    return ("plant", "nominal") if plant is not None and not plant.is_identity else ("plant",)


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


def largest_per_family(screen: Screen, values) -> dict[str, float]:
    """Per envelope family, the largest of ``values`` (one per task error, `Screen.names`)."""
    largest: dict[str, float] = {}
    for name, value in zip(screen.names, values):
        kind = kind_of(name, screen.names)
        largest[kind] = max(largest.get(kind, 0.0), float(value))
    return largest


def start_envelopes(screen: Screen, base: dict[str, EnvelopeChoice]) -> dict:
    """The scenario's envelopes, raised above the noise floor and kept below ρ0.

    With e(0) = 0 (the task starts on its path) M = 1: the bounds are symmetric and T
    vanishes at e = 0 (with M < 1 the error would settle at (1 − M) ρ/2).
    """
    floors = largest_per_family(screen, screen.floor.rho_inf)
    e0 = _initial_errors(screen)
    start = {}
    for kind, choice in base.items():
        rho0 = screen.rho0(kind)
        rho = min(max(choice.rho_inf, 1.1 * floors[kind]), BELOW_RHO0 * rho0)
        overshoot = 1.0 if e0[kind] <= 1e-9 * rho0 else choice.overshoot
        start[kind] = dataclasses.replace(choice, rho_inf=rho, overshoot=overshoot)
    return start


def _initial_errors(screen: Screen) -> dict[str, float]:
    tip = screen.setup.kinematics.evaluate(screen.q0, screen.dq0)
    e0 = screen.setup.task.errors(0.0, tip.position, screen.f0, tip.rotation)
    return largest_per_family(screen, np.abs(e0))
