"""The prescribed-performance specification of one scalar error."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

from ..exceptions import InfeasibleSpecificationError

SCALE = 0.1
"""The paper's scale c of the transformation T(ξ) = c ln(…), the default."""


def _is_real(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


@dataclass(frozen=True)
class Envelope:
    """Bounds on one error e(t) and the transformation that enforces them (Sec. II).

    ρ(t) = (ρ0 − ρ∞) e^{−l t} + ρ∞. For e(0) > 0 the bound is −M ρ(t) < e(t) < ρ(t),
    for e(0) < 0 it is −ρ(t) < e(t) < M ρ(t); e(0) = 0 needs M > 0 and takes the first.
    T vanishes at the middle of the bounds, so the error settles at ±(1 − M) ρ∞/2: at 0
    only with M = 1. The transformation is the paper's
    T(ξ) = c ln((ξ + 1)/(M − ξ)) (negative side) or c ln((M + ξ)/(1 − ξ)) (positive side).

    Attributes:
        rho0: ρ(0), the initial bound [unit of the error].
        rho_inf: ρ∞, the steady-state bound [unit of the error].
        decay: l, the exponential rate [1/s].
        overshoot: M ∈ [0, 1], the admitted overshoot as a fraction of ρ(t).
        scale: c > 0, the scale of T (`SCALE`, the paper's, by default).
    """

    rho0: float
    rho_inf: float
    decay: float
    overshoot: float = 0.0
    scale: float = SCALE

    def __post_init__(self) -> None:
        for name in ("rho0", "rho_inf", "decay", "overshoot", "scale"):
            value = getattr(self, name)
            if not _is_real(value) or not math.isfinite(value):
                raise InfeasibleSpecificationError(
                    f"envelope {name} must be a finite number, got {value!r}"
                )
        if not self.rho0 > self.rho_inf > 0:
            raise InfeasibleSpecificationError(
                f"envelope needs rho0 > rho_inf > 0, got rho0 = {self.rho0}, "
                f"rho_inf = {self.rho_inf}"
            )
        if not self.decay > 0:
            raise InfeasibleSpecificationError(f"envelope decay must be > 0, got {self.decay}")
        if not 0 <= self.overshoot <= 1:
            raise InfeasibleSpecificationError(
                f"envelope overshoot M must be in [0, 1], got {self.overshoot}"
            )
        if not self.scale > 0:
            raise InfeasibleSpecificationError(f"envelope scale c must be > 0, got {self.scale}")
