"""The controller interface."""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np


class Controller(ABC):
    """A torque controller that reads measured joint states and the normal force.

    The simulator calls `reset` once with the initial measurement (so that a controller can
    choose and validate its envelopes before the run starts), then `torque` at every
    evaluation of the closed loop.
    """

    def reset(self, q: np.ndarray, dq: np.ndarray, f: float, horizon: float) -> None:
        """Prepare a run that starts at t = 0 from this measurement and lasts ``horizon`` [s]."""

    @abstractmethod
    def torque(self, t: float, q: np.ndarray, dq: np.ndarray, f: float) -> np.ndarray:
        """Joint torques u [N m] from the measurements.

        Args:
            t: Time [s].
            q: Measured joint positions [rad].
            dq: Measured joint velocities [rad/s].
            f: Measured normal force [N].
        """

    def velocity_gain(self) -> np.ndarray | None:
        """K [N m s/rad] in u ≈ −K q̇ + … at the last `torque` evaluation, or None (unknown).

        A loop sampled every T_s breaks when T_s λ_max(M⁻¹ K) exceeds about 2 (explicit
        Euler on M q̈ = −K q̇); `pp_pin.simulation.SampledSimulator` watches it.
        """
        return None

    def diagnostics(self) -> dict[str, float]:
        """Named scalars of the last `torque` evaluation, recorded with every output sample.

        The default has none.
        """
        return {}
