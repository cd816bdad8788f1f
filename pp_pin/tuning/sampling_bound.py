"""A sufficient sampling-period bound for the PPC's sampled velocity loop, linearised.

The argument is the one of sampled-data funnel control (Lanza, Dennstädt, Worthmann,
Schmitz et al., "Sampled-data funnel control and its use for safe continual learning",
arXiv 2303.00523; Lanza, "On derivative-free sample-and-hold control with prescribed
performance", arXiv 2402.05688): a held input must keep the error inside its funnel over a
whole sampling interval, which bounds the interval by the funnel's width over the largest
rate at which the error can move. We apply it to the PPC's inner loop, not to their
controllers: the constants below are derived here for the linearised loop (the proof is
in docs/tuning.md), not quoted from those papers.

The inner loop: s = θ̇ − θ̇_r is of relative degree one in the torque. Frozen over one
period T (M, K constant), with the torque held at s_k: ṡ = −M⁻¹K s_k + M⁻¹ r + d(t), where
r is a constant torque the held command leaves unbalanced (the unknown payload's weight)
and d the varying rest (the reference acceleration θ̈_r). Split s = s_ss + s̃ with
K s_ss = r: s̃(t_k + t) = (I − t M⁻¹K) s̃_k + t d̄. In the norm ‖s‖_M = √(sᵀ M s), with λ the
eigenvalues of M⁻¹K (K the symmetric velocity gain), the ball ‖s̃‖_M ≤ ψ̃ is invariant
over the whole period (between the samples too) for every drift of size δ ≥ ‖M^{1/2} d̄‖
if and only if

    δ ≤ λ_min ψ̃   (the slowest velocity mode holds the drift)   and
    T ≤ 2 / (λ_max + δ/ψ̃)                                        (the bound),

and ‖s‖_M ≤ ψ follows with ψ̃ = ψ − ‖s_ss‖_M (authority: the static offset fits, ψ̃ > 0).

The funnel ψ comes from the outer (PPC) loop: (22)–(23) give ε̇_i = ϑ_i (A s)_i − γ_i ε_i
(γ = α on the motion rows, β on the force row, whose rate carries the contact stiffness
∂f: ε̇_f = ϑ_f ∂f (A s)_f − β ε_f − …), so ε_i cannot pass T(λ) (ξ_i = λ, the margin target)
while |(A s)_i| ≤ γ_i ρ_i T(λ)/T'(λ) (divided by ∂f on the force row); with
|(A s)_i| ≤ ‖M^{−1/2} a_i‖ ‖s‖_M that gives ψ. Assumptions: M, K, ∂f frozen at the
linearisation state; exact measurements; the static torque carried by the velocity loop
alone. It is conservative: the worst drift direction is assumed at every instant, the
outer loop's bound uses only γ ε (not the robustifying terms), and the static residual is
charged to D s_q although the PPC's position term Jᵀϑε carries part of it.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import scipy.linalg


class SamplingBound(NamedTuple):
    """The bound and the numbers it is made of.

    Attributes:
        period: T* [s]: every T_s ≤ T* keeps the velocity funnel invariant (0: none does,
            the authority condition fails).
        funnel: ψ [√(kg m²) rad/s], the velocity funnel in the M-norm.
        offset: ‖s_ss‖_M, the static offset the residual torque needs [√(kg m²) rad/s].
        drift: δ [√(kg m²) rad/s²], the varying drift's bound in the M-norm.
        rate_min: λ_min(M⁻¹K) [1/s].
        rate_max: λ_max(M⁻¹K) [1/s].
        authority: ‖s_ss‖_M < ψ and δ ≤ λ_min (ψ − ‖s_ss‖_M) hold.
    """

    period: float
    funnel: float
    offset: float
    drift: float
    rate_min: float
    rate_max: float
    authority: bool

    def describe(self) -> str:
        """One line for humans."""
        room = self.funnel - self.offset
        if room <= 0:
            return (
                f"no sampling period: the static torque residual needs a velocity error "
                f"{self.offset:.3g} beyond the funnel {self.funnel:.3g} (M-norm)"
            )
        if not self.authority:
            return (
                f"no sampling period: the slowest velocity mode ({self.rate_min:.3g} 1/s) "
                f"cannot hold the drift {self.drift:.3g} inside the room {room:.3g} the "
                f"funnel leaves (needs drift <= {self.rate_min * room:.3g})"
            )
        return (
            f"T_s <= {self.period:.3g} s (2 / (lambda_max {self.rate_max:.3g} 1/s + drift "
            f"{self.drift:.3g} / room {room:.3g}))"
        )


def invariance_bound(rate_min: float, rate_max: float, drift: float, room: float) -> float:
    """T* = 2 / (λ_max + δ/ψ̃) when ψ̃ > 0 and δ ≤ λ_min ψ̃, else 0 [s] (module docstring)."""
    if not (room > 0 and drift <= rate_min * room):
        return 0.0
    return 2.0 / (rate_max + drift / room)


def transformation_ratio(target: float, overshoot: float = 1.0) -> float:
    """T(λ)/T'(λ) of the paper's T for ξ = λ on the positive side (ρ-free, c-free).

    T(ξ) = c ln((M + ξ)/(1 − ξ)), T'(ξ) = c (1/(M + ξ) + 1/(1 − ξ)).
    """
    lo, hi = overshoot + target, 1.0 - target
    return math.log(lo / hi) / (1.0 / lo + 1.0 / hi)


def sampling_bound(
    mass: np.ndarray,
    velocity_gain: np.ndarray,
    task_rows: np.ndarray,
    decay_rates: np.ndarray,
    rho: np.ndarray,
    residual: np.ndarray,
    drift: np.ndarray,
    target: float,
    contact_stiffness: float,
) -> SamplingBound:
    """The bound for one linearised loop.

    Args:
        mass: M [kg m²].
        velocity_gain: K (symmetrised here) [N m s/rad].
        task_rows: The task matrix A, one row per error, the force row (nᵀ J_v) last.
        decay_rates: γ per error (α on the motion rows, β on the force) [1/s].
        rho: ρ per error (the settled envelopes: ρ∞) [m, rad, N].
        residual: r, the constant torque the held command leaves unbalanced [N m].
        drift: The largest varying drift d of ṡ [rad/s²] (one entry per joint).
        target: λ, the margin target.
        contact_stiffness: ∂f/∂χ [N/m].
    """
    gain = 0.5 * (velocity_gain + velocity_gain.T)
    rates = scipy.linalg.eigh(gain, mass, eigvals_only=True)
    root = scipy.linalg.sqrtm(mass).real
    inverse_root = np.linalg.inv(root)
    widths = decay_rates * rho * transformation_ratio(target)
    widths[-1] /= max(contact_stiffness, 1e-12)
    reach = np.linalg.norm(task_rows @ inverse_root, axis=1)
    funnel = float(np.min(widths / reach))
    offset = float(np.linalg.norm(root @ np.linalg.solve(gain, residual)))
    delta = float(np.linalg.norm(root @ drift))
    room = funnel - offset
    period = invariance_bound(float(rates[0]), float(rates[-1]), delta, room)
    return SamplingBound(
        period,
        funnel,
        offset,
        delta,
        float(rates[0]),
        float(rates[-1]),
        bool(room > 0 and delta <= rates[0] * room),
    )
