"""The tightest envelope that a recorded error trace fits inside, with a margin.

Given the errors e_i(t_j) of a run at every physics step and the envelope's ρ0 and side,
the smallest ρ∞ with |e_i(t)| ≤ λ ρ(t) = λ((ρ0 − ρ∞) e^{−l t} + ρ∞) at every step is

    ρ∞ ≥ max_j (|e_ij|/λ − ρ0 E_j) / (1 − E_j),   E_j = e^{−l t_j}   (t_j > 0),

with |e| measured against the bound of its side: on the overshoot side (−M ρ for a positive
side) |e|/M. A tighter envelope makes the controller stiffer, so the errors it then
leaves are usually smaller: the fit is a prediction that the next run verifies.
"""

from __future__ import annotations

import math

import numpy as np


def side_scale(error: np.ndarray, positive: bool, overshoot: float) -> np.ndarray:
    """|e| over the fraction of ρ its side allows (1 on the main side, M on the other)."""
    main = error >= 0 if positive else error <= 0
    other = overshoot if overshoot > 0 else math.inf
    return np.where(main, np.abs(error), np.abs(error) / other)


def fitted_rho_inf(
    t: np.ndarray,
    error: np.ndarray,
    rho0: float,
    decay: float,
    target: float,
    positive: bool = True,
    overshoot: float = 1.0,
) -> float:
    """The smallest ρ∞ whose envelope holds ``error`` [unit] at times ``t`` [s] with margin λ.

    Returns 0 when the trace fits any ρ∞ (the errors stay within λ ρ0 e^{−l t}), and inf
    when it cannot fit with this ρ0 (the start already uses more than λ ρ0).
    """
    need = side_scale(np.asarray(error, float), positive, overshoot) / target
    t = np.asarray(t, float)
    start = t <= 0
    if np.any(need[start] >= rho0):
        return math.inf
    late = ~start
    if not late.any():
        return 0.0
    E = np.exp(-decay * t[late])
    bound = (need[late] - rho0 * E) / (1.0 - E)
    return float(max(0.0, bound.max()))
