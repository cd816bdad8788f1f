"""Gains of the prescribed-performance controller."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from .._compiled import native
from ..exceptions import InfeasibleSpecificationError


@dataclass(frozen=True)
class PPCGains:
    """Gains of the controller; the paper's claim is that they only set the torque level.

    Attributes:
        alpha: α > 0, position error decay in (17) [1/s].
        beta: β > 0, force error decay in (19) [1/s].
        zeta_f: ζ_f > 0, force-loop gain in (18).
        zeta_r: ζ_r > 0, robustifying gain in (28).
        damping: D ≻ 0 in (27), a scalar (D = d I) or one entry per joint [N m s/rad].
        jacobian_damping: λ ≥ 0 of the damped pseudo-inverse Jᵀ(JJᵀ + λ²I)⁻¹ that replaces
            J⁻¹ in (24)–(28) near singularities; 0 (default) is the paper's J⁻¹ or J⁺. With
            λ > 0, J J⁺ ≠ I and the error equations (22), (23) hold only approximately, so
            the envelope guarantee is traded for robustness to the singularity; λ² weighs
            the position [m] and orientation [rad] rows alike.
        force_rate_floor: c ≥ 0 [N/s] of the sampled-data-safe variant, which replaces ḟ_r²
            by ḟ_r² + c² in (18) so that the force loop's gain ζ_f ϑ_f (ḟ_r² + c²) cannot
            vanish when ḟ_r crosses zero; 0 (default) is the paper's law. In the proof of
            Section IV it adds −ζ_f ∂f ϑ_f² c² ε_f² ≤ 0 to V̇_f, so the continuous-time
            guarantee is unchanged (see README, "Sampled-data control").
        saturation_margin: δ of the sampled loop's ``saturate`` envelope policy: a ξ
            outside the domain is clipped δ × (the domain's width) inside it, in (0, 0.5).
    """

    alpha: float
    beta: float
    zeta_f: float
    zeta_r: float
    damping: float | tuple[float, ...]
    jacobian_damping: float = 0.0
    force_rate_floor: float = 0.0
    saturation_margin: float = 1e-3

    def __post_init__(self) -> None:
        for name in ("alpha", "beta", "zeta_f", "zeta_r"):
            value = getattr(self, name)
            if not (
                isinstance(value, numbers.Real)
                and not isinstance(value, bool)
                and math.isfinite(value)
                and value > 0
            ):
                raise InfeasibleSpecificationError(f"gain {name} must be > 0, got {value!r}")
        damping = np.atleast_1d(np.asarray(self.damping, dtype=float))
        if damping.ndim != 1 or not np.all(np.isfinite(damping)) or not np.all(damping > 0):
            raise InfeasibleSpecificationError(
                f"gain damping D must be positive (scalar or per joint), got {self.damping!r}"
            )
        for name in ("jacobian_damping", "force_rate_floor"):
            value = getattr(self, name)
            if not (isinstance(value, numbers.Real) and math.isfinite(value) and value >= 0):
                raise InfeasibleSpecificationError(
                    f"gain {name} must be finite and >= 0, got {value!r}"
                )
        margin = self.saturation_margin
        if not (isinstance(margin, numbers.Real) and 0 < margin < 0.5):
            raise InfeasibleSpecificationError(
                f"saturation_margin must be in (0, 0.5), got {margin!r}"
            )

    def compiled(self, nv: int, saturation_margin: float = 0.0) -> native.PPCGains:
        """The gains the compiled law takes, D one entry per joint of an ``nv``-joint arm.

        Args:
            nv: The number of joints.
            saturation_margin: δ of the ``saturate`` policy (0: ``stop``), see
                `PrescribedPerformanceController`.
        """
        gains = native.PPCGains()
        gains.alpha, gains.beta = self.alpha, self.beta
        gains.zeta_f, gains.zeta_r = self.zeta_f, self.zeta_r
        gains.jacobian_damping = self.jacobian_damping
        gains.force_rate_floor = self.force_rate_floor
        gains.saturation_margin = saturation_margin
        gains.damping = self.joint_damping(nv)
        return gains

    def joint_damping(self, nv: int) -> np.ndarray:
        """D's diagonal for an ``nv``-joint arm [N m s/rad]."""
        return np.broadcast_to(np.atleast_1d(self.damping), (nv,)).astype(float)

    def velocity_gain(self, nv: int, robust_gain: float) -> np.ndarray:
        """D + (robustifying gain) I [N m s/rad], the gain on s_q in (27) (nv × nv).

        Args:
            nv: The number of joints.
            robust_gain: The bracket of (28) times ζ_r (the controller's ``robust_gain``
                diagnostic) [N m s/rad].
        """
        return native.velocity_gain(self.joint_damping(nv), float(robust_gain))

    @classmethod
    def paper(cls) -> PPCGains:
        """The gains of the paper's Section V: α = β = 5, ζ_f = 0.5, ζ_r = 1, D = 5 I."""
        return cls(alpha=5.0, beta=5.0, zeta_f=0.5, zeta_r=1.0, damping=5.0)
