"""The model-free claim, measured: the tuned PPC against the model-based baselines.

Each controller runs the tuned scenario's loop (T_s, sensors, drives' limits, the unknown
payload in the plant). The baselines (`pp_pin.baselines`) add the nominal model's gravity
themselves, so their runs switch the drives' gravity compensation off (the same nominal
model compensates either way, it is not added twice); they track position and force only,
so a task's orientation rows are dropped for them. A baseline monitors no envelope: the
tightest envelope it "holds" is the one its errors fit with the same margin, ρ0 and decay
(`envelope_fit`), over the whole run. Its gains: the defaults (tuned once for the paper
arm) scaled to the arm, the best of a small grid (`BASELINE_STIFFNESS`).
"""

from __future__ import annotations

import logging
import math
from typing import NamedTuple

import numpy as np

from ..exceptions import PPPinError
from ..scenario import apply_overrides, build, parse_scenario
from .envelope_fit import fitted_rho_inf
from .options import TARGET

BASELINE_STIFFNESS = (1000.0, 3000.0, 10000.0)  # K along the plane [N/m] tried per baseline


class Row(NamedTuple):
    """One controller on one plant.

    Attributes:
        controller: "ppc", "pd_pi" or "impedance".
        payload: The unknown payload in the plant [kg].
        status: The verdict.
        position: The tightest position ρ∞ held [m] (PPC: its own envelope when it
            finished; a baseline: what its errors fit), inf when none.
        force: The same for the force [N].
        gains: A short description of the gains.
    """

    controller: str
    payload: float
    status: str
    position: float
    force: float
    gains: str


def variant(data: dict, controller: str, payload: float, stiffness: float | None) -> dict:
    """The TOML data of one controller on a plant with ``payload`` [kg]."""
    overrides: dict = {"plant.payload": payload}
    if controller != "ppc":
        data = {k: v for k, v in data.items()}
        data["task"] = {k: v for k, v in data["task"].items() if k != "orientation"}
        overrides.update(
            {
                "controller": {"type": controller},
                "actuators.gravity_compensation": "none",  # the baseline adds g(q) itself
            }
        )
        if controller == "pd_pi":
            overrides.update(
                {
                    "controller.position_stiffness": stiffness,
                    "controller.position_damping": 2.0 * math.sqrt(stiffness),
                }
            )
        else:
            overrides.update(
                {
                    "controller.stiffness": stiffness,
                    "controller.damping": 2.0 * math.sqrt(stiffness),
                }
            )
    return apply_overrides(data, overrides)


def run_row(job: tuple) -> Row:
    """Simulate one (data, controller, payload, stiffness) and judge it."""
    data, controller, payload, stiffness = job
    quiet = logging.getLogger("pp_pin")
    level = quiet.level
    quiet.setLevel(logging.ERROR)
    gains = "tuned" if controller == "ppc" else f"K {stiffness:g} N/m"
    try:
        scenario = parse_scenario(variant(data, controller, payload, stiffness), "comparison")
        setup = build(scenario)
        result = setup.simulator.run(scenario.q0, scenario.dq0)
    except PPPinError as exc:
        return Row(controller, payload, f"error: {exc}", math.inf, math.inf, gains)
    finally:
        quiet.setLevel(level)
    m = result.metrics
    if m["status"] != "finished":
        return Row(controller, payload, m["status"], math.inf, math.inf, gains)
    if controller == "ppc":
        task = scenario.task
        return Row(
            controller,
            payload,
            m["status"],
            task.position_envelopes[0].rho_inf,
            task.force_envelope.rho_inf,
            gains,
        )
    return Row(controller, payload, m["status"], *_fitted(setup, result), gains)


def _fitted(setup, result) -> tuple[float, float]:
    """The tightest position and force ρ∞ a baseline's errors fit (ρ0, decay: the task's)."""
    task = setup.task
    a = result.arrays
    errors = np.array([task.errors(t, p, f)[[0, 1, -1]] for t, p, f in zip(a["t"], a["p"], a["f"])])
    out = []
    for columns, envelope in (
        (slice(0, 2), task.position_envelopes[0]),
        (slice(2, 3), task.force_envelope),
    ):
        worst = np.abs(errors[:, columns]).max(axis=1)
        out.append(fitted_rho_inf(a["t"], worst, envelope.rho0, envelope.decay, TARGET))
    return out[0], out[1]


def score(row: Row | None) -> float:
    """Lower is tighter: log ρ_p∞ + log ρ_f∞ of a row that finished, else inf."""
    if row is None or row.status != "finished":
        return math.inf
    return math.log(max(row.position, 1e-12)) + math.log(max(row.force, 1e-12))
