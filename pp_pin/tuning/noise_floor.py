"""The noise floor: the smallest ρ∞ the sensors let the controller hold, from their specs alone.

The controller sees the *measured* errors and stops when a measured ξ leaves the domain of T
(``envelope_policy = "stop"``). If the true error may use a fraction λ (the margin target)
of its envelope, the measurement error n must fit in the rest: λ ρ∞ + |n| < ρ∞, i.e.
ρ∞ > |n|/(1 − λ). The bound on |n| is, per error row i of the task matrix A (tangent rows
Eᵀ J_v, orientation rows J_o, both [m/rad] or [rad/rad]):

- encoder quantisation q (uniform, at most q/2 per joint): Σ_j |A_ij| q/2 (a hard bound);
- encoder noise σ_θ: k σ_θ ‖A_i‖ (Gaussian);
- force: |bias| + k σ_f √(a/(2 − a)) (the first-order filter's output std for a gain a);

with k the Gaussian quantile that N = horizon/T_s samples stay inside with probability
1 − `MISS_PROBABILITY`. Only the sensors' datasheet values and the kinematics enter: no
dynamic model.
"""

from __future__ import annotations

from statistics import NormalDist
from typing import NamedTuple

import numpy as np

from .._compiled import native
from ..sensors import Sensors

MISS_PROBABILITY = 0.01  # chance that one of the run's samples exceeds the Gaussian bound


class NoiseFloor(NamedTuple):
    """The measurement error bound of each task error and the ρ∞ it permits.

    Attributes:
        names: The task errors.
        bound: |n_i|, the measurement error bound [m, rad, N].
        k: The Gaussian quantile used.
        target: λ, the fraction of the envelope the true error may use.
    """

    names: tuple[str, ...]
    bound: np.ndarray
    k: float
    target: float

    @property
    def rho_inf(self) -> np.ndarray:
        """The smallest ρ∞ of each error: |n_i| / (1 − λ) [m, rad, N]."""
        return self.bound / (1.0 - self.target)


def gaussian_quantile(samples: int, miss: float = MISS_PROBABILITY) -> float:
    """The k with P(max of ``samples`` draws of |N(0, 1)| > k) ≈ ``miss`` (union bound)."""
    return NormalDist().inv_cdf(1.0 - miss / (2.0 * max(samples, 1)))


def filtered_std(sensors: Sensors, period: float) -> float:
    """The force channel's noise std after its first-order low-pass [N]."""
    force = sensors.force
    gain = native.low_pass_gain(force.cutoff_frequency, period)  # 1 without a filter
    return native.filtered_noise_std(force.noise_std, gain)


def noise_floor(
    task_rows: np.ndarray,
    names: tuple[str, ...],
    sensors: Sensors,
    period: float,
    horizon: float,
    target: float,
) -> NoiseFloor:
    """The noise floor of each error of a task.

    Args:
        task_rows: The motion rows of the task matrix (tangent position, orientation; one
            per error except the force), over the joints [m/rad, rad/rad].
        names: The errors, the force last.
        sensors: The sensors' specs.
        period: T_s [s].
        horizon: The run's length [s] (the number of samples the bound must hold for).
        target: λ in (0, 1), the margin target.
    """
    k = gaussian_quantile(round(horizon / period))
    encoders = sensors.encoders
    rows = np.atleast_2d(task_rows)
    motion = np.abs(rows).sum(
        axis=1
    ) * encoders.resolution / 2.0 + k * encoders.noise_std * np.linalg.norm(rows, axis=1)
    force = abs(sensors.force.bias) + k * filtered_std(sensors, period)
    return NoiseFloor(tuple(names), np.append(motion, force), k, target)
