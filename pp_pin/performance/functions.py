"""ρ(t) and T(ξ) with their derivatives, evaluated by the compiled core.

The controller and the envelope monitor call the same compiled functions, so the
finite-difference tests of `EnvelopeSet` check the code the controller runs.
"""

from __future__ import annotations

import numpy as np

from .._compiled import native


def performance(t, rho0, rho_inf, decay) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """ρ(t) = (ρ0 − ρ∞) e^{−l t} + ρ∞, and ρ̇, ρ̈, one column per envelope.

    ``t`` is a time [s] (results of shape (k,)) or an array of times (shape ``t.shape + (k,)``).
    """
    times = np.asarray(t, dtype=float)
    values = native.performance(times.reshape(-1), rho0, rho_inf, decay)
    shape = times.shape + (np.size(rho0),)
    return tuple(v.reshape(shape) for v in values)


def transformation(xi, lower, upper, scale) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """T(ξ) = c ln((ξ − a)/(b − ξ)) on (a, b) = (lower, upper), and T′, T″, element-wise."""
    return native.transformation(
        np.asarray(xi, dtype=float), *np.broadcast_arrays(lower, upper, scale)
    )
