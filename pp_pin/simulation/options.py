"""Settings of a continuous-time closed-loop simulation."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..exceptions import InfeasibleSpecificationError

METHODS = ("Radau", "BDF")


@dataclass(frozen=True)
class SimulationOptions:
    """How to integrate the closed loop.

    Attributes:
        horizon: Simulated time [s].
        method: scipy implicit integrator, ``"Radau"`` (default) or ``"BDF"``.
        rtol: Relative tolerance of the error control.
        atol: Absolute tolerance [rad, rad/s].
        output_dt: Spacing of the output grid [s].
        max_step: Largest step [s] (inf: no limit).
        max_speed: A joint speed above this [rad/s] ends the run as diverged.
        max_rollbacks: How often in a row an accepted step that leaves the envelope may be
            undone and retried with a quarter of the step before it counts as a violation.
    """

    horizon: float = 4.0
    method: str = "Radau"
    rtol: float = 1e-6
    atol: float = 1e-9
    output_dt: float = 1e-3
    max_step: float = math.inf
    max_speed: float = 1e3
    max_rollbacks: int = 20

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise InfeasibleSpecificationError(
                f"integrator method must be one of {', '.join(METHODS)}, got {self.method!r}"
            )
        for name in ("horizon", "rtol", "atol", "output_dt", "max_step", "max_speed"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and value > 0):
                raise InfeasibleSpecificationError(f"simulation {name} must be > 0, got {value!r}")
        if self.output_dt > self.horizon:
            raise InfeasibleSpecificationError(
                f"output_dt = {self.output_dt} s exceeds the horizon {self.horizon} s"
            )
