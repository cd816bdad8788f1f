"""ρ(t) and T(ξ) with their derivatives: the one implementation, compiled with numba.

`EnvelopeSet` and the controller kernel both call these, so the finite-difference tests of
`EnvelopeSet` check the code the controller runs.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def performance(t, rho0, rho_inf, decay):
    """ρ(t) = (ρ0 − ρ∞) e^{−l t} + ρ∞, and ρ̇, ρ̈, element-wise (arrays, one per error)."""
    decaying = (rho0 - rho_inf) * np.exp(-decay * t)
    return decaying + rho_inf, -decay * decaying, decay * decay * decaying


@njit(cache=True)
def transformation(xi, lower, upper, scale):
    """T(ξ) = c ln((ξ − a)/(b − ξ)) on (a, b) = (lower, upper), and T′, T″, element-wise."""
    below = xi - lower
    above = upper - xi
    return (
        scale * np.log(below / above),
        scale * (1.0 / below + 1.0 / above),
        scale * (1.0 / above**2 - 1.0 / below**2),
    )
