"""Settings of a continuous-time closed-loop simulation."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

from ..exceptions import InfeasibleSpecificationError

# Radau IIA only: BDF was 30x slower on the paper's loop in the reference measurements, and
# undoing one of its accepted steps would also need its difference table rescaled.
METHODS = ("Radau",)


@dataclass(frozen=True)
class SimulationOptions:
    """How to integrate the closed loop.

    Attributes:
        horizon: Simulated time [s].
        method: The implicit integrator; ``"Radau"`` (scipy's Radau IIA, order 5).
        rtol: Relative tolerance of the error control.
        atol: Absolute tolerance [rad, rad/s].
        output_dt: Spacing of the output grid [s].
        max_step: Largest step [s] (inf: no limit).
        max_speed: A joint speed above this [rad/s] ends the run as diverged.
        max_rollbacks: How often in a row an accepted step that leaves the envelope may be
            undone and retried with a quarter of the step before it counts as a violation.
        condition_warning: A task-Jacobian condition number σ_max/σ_min above this is a
            warning event in the result.
    """

    horizon: float = 4.0
    method: str = "Radau"
    rtol: float = 1e-6
    atol: float = 1e-9
    output_dt: float = 1e-3
    max_step: float = math.inf
    max_speed: float = 1e3
    max_rollbacks: int = 20
    condition_warning: float = 1e3

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise InfeasibleSpecificationError(
                f"integrator method must be one of {', '.join(METHODS)}, got {self.method!r}"
            )
        for name in (
            "horizon",
            "rtol",
            "atol",
            "output_dt",
            "max_step",
            "max_speed",
            "condition_warning",
        ):
            value = getattr(self, name)
            real = isinstance(value, numbers.Real) and not isinstance(value, bool)
            if not (real and value > 0) or (name != "max_step" and not math.isfinite(value)):
                finite = "" if name == "max_step" else "finite and "
                raise InfeasibleSpecificationError(
                    f"simulation {name} must be {finite}> 0, got {value!r}"
                )
        if self.output_dt > self.horizon:
            raise InfeasibleSpecificationError(
                f"output_dt = {self.output_dt} s exceeds the horizon {self.horizon} s"
            )
