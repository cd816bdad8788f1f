"""Settings of a closed-loop simulation, and the bounds on every size they imply.

Every count a run implies is bounded (`check_sizes`), so that a typo (a horizon of 1e300 s,
a period of 1e-300 s) is refused before any work instead of hanging or ending in
``MemoryError``. The bounds are far above any real use: `MAX_HORIZON` simulated seconds,
`MAX_OUTPUT_SAMPLES` output samples (horizon / output_dt; in a sampled loop one per
control period) and `MAX_STEPS` integration steps (horizon / physics_dt; in continuous
time horizon / max_step, the fewest steps Radau takes; a run whose Radau takes more ends as
``solver_failed``). Each message names the scenario key and its valid range.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

from ..exceptions import InfeasibleSpecificationError
from .verdict import LIMIT_POLICIES

# Radau IIA only: BDF was 30x slower on the paper's loop in the reference measurements, and
# undoing one of its accepted steps would also need its difference table rescaled.
METHODS = ("Radau",)
MAX_OUTPUT_SAMPLES = 5_000_000
"""The most samples of the output grid (horizon / output_dt) a run records."""
MAX_HORIZON = 1e5
"""The longest simulated time [s] (27 h)."""
MAX_STEPS = 10_000_000
"""The most integration steps a run may imply (10 s at a 1 µs physics step)."""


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
        max_retries: How often in a run a step-size underflow restarts Radau from the last
            accepted state (a fresh Jacobian, LU and step history, the initial step chosen
            as at t = 0; 10x shorter for each earlier restart from the same state) before
            the run ends as ``step_size_underflow`` (0: never). Each restart is a warning
            in the result: an underflow that a fresh start gets past came from the step
            history, not from the closed loop, but a run that needs more than a few is one
            whose verdict the solver decides.
        condition_warning: A task-Jacobian condition number σ_max/σ_min above this is a
            warning event in the result.
        limits: ``"stop"``: the run ends at the first crossing of a joint position,
            velocity or torque limit; ``"report"``: it goes on, and the verdict names it.
        startup_window: The motor torque is checked against the effort limits from this
            time on [s] (0: from the start), at most the horizon.
    """

    horizon: float = 4.0
    method: str = "Radau"
    rtol: float = 1e-6
    atol: float = 1e-9
    output_dt: float = 1e-3
    max_step: float = math.inf
    max_speed: float = 1e3
    max_rollbacks: int = 20
    max_retries: int = 3
    condition_warning: float = 1e3
    limits: str = "stop"
    startup_window: float = 0.0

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
        for name in ("max_rollbacks", "max_retries"):
            value = getattr(self, name)
            if not (isinstance(value, numbers.Integral) and not isinstance(value, bool)) or (
                value < 0
            ):
                raise InfeasibleSpecificationError(
                    f"simulation {name} must be a whole number >= 0, got {value!r}"
                )
        if self.limits not in LIMIT_POLICIES:
            raise InfeasibleSpecificationError(
                f"simulation limits must be one of {', '.join(LIMIT_POLICIES)}, got {self.limits!r}"
            )
        window = self.startup_window
        if not (isinstance(window, numbers.Real) and math.isfinite(window) and window >= 0):
            raise InfeasibleSpecificationError(
                f"simulation startup_window must be finite and >= 0 s, got {window!r}"
            )
        if self.output_dt > self.horizon:
            raise InfeasibleSpecificationError(
                f"output_dt = {self.output_dt} s exceeds the horizon {self.horizon} s"
            )
        if self.horizon > MAX_HORIZON:
            raise InfeasibleSpecificationError(
                f"horizon = {self.horizon:g} s: at most {MAX_HORIZON:g} s is simulated"
            )
        if self.horizon / self.output_dt > MAX_OUTPUT_SAMPLES:
            raise InfeasibleSpecificationError(
                f"output_dt = {self.output_dt:g} s: horizon / output_dt = "
                f"{self.horizon / self.output_dt:.3g} output samples; at most "
                f"{MAX_OUTPUT_SAMPLES:g} are recorded (valid: output_dt >= "
                f"{self.horizon / MAX_OUTPUT_SAMPLES:.3g} s for this horizon)"
            )


ENVELOPE_POLICIES = ("stop", "saturate")


@dataclass(frozen=True)
class SamplingOptions:
    """A sampled-data loop: the controller runs every ``control_period`` with a zero-order hold.

    Attributes:
        control_period: T_s [s].
        physics_dt: Step of the plant's RK4 integration between samples [s], rounded down
            to T_s / n; None: the step-size advice at t = 0 (`advise_step`), at most T_s.
        envelope_policy: ``"stop"`` (default): a measured or true ξ outside the domain ends
            the run with a violation event. ``"saturate"``: the controller evaluates T at ξ
            clipped its ``saturation_margin`` inside the domain (a controller parameter,
            `PrescribedPerformanceController`); every such sample is counted, true
            violations are reported, and the run goes on.
    """

    control_period: float = 1e-3
    physics_dt: float | None = None
    envelope_policy: str = "stop"

    def __post_init__(self) -> None:
        for name in ("control_period", "physics_dt"):
            value = getattr(self, name)
            if value is None and name == "physics_dt":
                continue
            real = isinstance(value, numbers.Real) and not isinstance(value, bool)
            if not (real and math.isfinite(value) and value > 0):
                raise InfeasibleSpecificationError(
                    f"sampling {name} must be finite and > 0 s, got {value!r}"
                )
        if self.physics_dt is not None and self.physics_dt > self.control_period:
            raise InfeasibleSpecificationError(
                f"sampling physics_dt = {self.physics_dt} s exceeds control_period = "
                f"{self.control_period} s: the plant must be integrated at least once per sample"
            )
        if self.envelope_policy not in ENVELOPE_POLICIES:
            raise InfeasibleSpecificationError(
                f"sampling envelope_policy must be one of {', '.join(ENVELOPE_POLICIES)}, "
                f"got {self.envelope_policy!r}"
            )


def check_sizes(simulation: SimulationOptions, sampling: SamplingOptions | None) -> None:
    """Refuse a run whose sample or step count exceeds its bound (see the module).

    The horizon and the output grid are checked by `SimulationOptions` itself.

    Raises:
        InfeasibleSpecificationError: The message names the key, the count and the bound.
    """
    horizon = simulation.horizon
    if sampling is None:
        steps = horizon / simulation.max_step
        if steps > MAX_STEPS:
            raise InfeasibleSpecificationError(
                f"simulation.max_step = {simulation.max_step:g} s: horizon / max_step = "
                f"{steps:.3g} steps; at most {MAX_STEPS:g} (valid: max_step >= "
                f"{horizon / MAX_STEPS:.3g} s for this horizon, or no max_step)"
            )
        return
    period = sampling.control_period
    if period >= horizon:
        raise InfeasibleSpecificationError(
            f"simulation.control_period = {period:g} s is not shorter than simulation.horizon "
            f"= {horizon:g} s: the controller would run once, at t = 0 (valid: control_period "
            "< horizon)"
        )
    samples = horizon / period
    whole = round(samples)
    if abs(whole * period - horizon) > 1e-9 * max(horizon, period):
        raise InfeasibleSpecificationError(
            f"simulation.horizon = {horizon:g} s is not a whole number of control periods "
            f"({period:g} s): use e.g. {max(whole, 1) * period:g} s"
        )
    if samples > MAX_OUTPUT_SAMPLES:
        raise InfeasibleSpecificationError(
            f"simulation.control_period = {period:g} s: horizon / control_period = "
            f"{samples:.3g} control samples; at most {MAX_OUTPUT_SAMPLES:g} are recorded "
            f"(valid: control_period >= {horizon / MAX_OUTPUT_SAMPLES:.3g} s for this horizon)"
        )
    if sampling.physics_dt is not None:
        check_physics_steps(horizon, sampling.physics_dt, "simulation.physics_dt")


def check_physics_steps(horizon: float, step: float, key: str) -> None:
    """Refuse a physics step [s] that makes more than `MAX_STEPS` over ``horizon`` [s]."""
    steps = horizon / step
    if steps > MAX_STEPS:
        raise InfeasibleSpecificationError(
            f"{key} = {step:g} s: horizon / physics_dt = {steps:.3g} physics steps; at most "
            f"{MAX_STEPS:g} (valid: physics_dt >= {horizon / MAX_STEPS:.3g} s for this "
            "horizon)"
        )
