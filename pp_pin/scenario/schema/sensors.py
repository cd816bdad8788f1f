"""``[sensors]``: the force sensor and the joint encoders."""

from __future__ import annotations

import math
from typing import Literal

from ...sensors import ForceSensor, JointEncoders
from ...simulation.options import MAX_OUTPUT_SAMPLES
from ._keys import MAX_SEED, Table, Whole, domain_check, key


# ------------------------------------------------------------------ [sensors], [actuators]
class ForceSensorTable(Table):
    """``[sensors.force]``: bias + noise → range → low-pass → latency → dropout."""

    noise_std: float = key(
        ForceSensor().noise_std, doc="white-noise standard deviation", unit="[N]", ge=0.0
    )
    bias: float = key(ForceSensor().bias, doc="constant offset", unit="[N]")
    range: float | None = key(
        None,
        doc="saturation: −range ≤ f ≤ range (flagged per sample)",
        unit="[N]",
        absent="no limit",
        gt=0,
    )
    cutoff_frequency: float | None = key(
        None,
        doc="first-order low-pass y += (1 − e^(−2π f_c T_s)) (x − y)",
        unit="[Hz]",
        absent="no filter",
        gt=0,
    )
    latency: Whole = key(
        ForceSensor().latency,
        doc="delay of the delivered value",
        unit="[samples]",
        valid="< the run's control samples",
        ge=0,
        le=MAX_OUTPUT_SAMPLES,
    )
    dropout_probability: float = key(
        0.0, doc="chance a sample is missing (never the first)", ge=0.0, lt=1
    )
    dropout_policy: Literal["hold", "skip", "stop"] = key(
        ForceSensor().dropout_policy,
        doc="on a missing sample: the controller gets the last delivered force; the "
        "controller is not run (last torque held); the run ends",
    )
    seed: Whole = key(
        ForceSensor().seed, doc="seed of the noise and dropout draws", ge=0, lt=MAX_SEED
    )

    def make(self) -> ForceSensor:
        """The sensor."""
        values = self.model_dump()
        for name in ("range", "cutoff_frequency"):
            values[name] = math.inf if values[name] is None else values[name]
        return ForceSensor(**values)

    @domain_check
    def _check(self) -> None:
        self.make()


class EncodersTable(Table):
    """``[sensors.encoders]``: the joint encoders."""

    resolution: float = key(
        JointEncoders().resolution,
        doc="quantisation step of q (2π/2¹⁸ by default; 0: none)",
        unit="[rad]",
        ge=0.0,
    )
    noise_std: float = key(
        JointEncoders().noise_std, doc="position noise before quantisation", unit="[rad]", ge=0.0
    )
    velocity_noise_std: float = key(
        JointEncoders().velocity_noise_std,
        doc="velocity noise (`measured` only)",
        unit="[rad/s]",
        ge=0.0,
    )
    velocity: Literal["measured", "difference"] = key(
        JointEncoders().velocity,
        doc="q̇ + noise, or the difference quotient of the quantised q",
    )
    seed: Whole = key(JointEncoders().seed, doc="seed of the noise draws", ge=0, lt=MAX_SEED)

    def make(self) -> JointEncoders:
        """The encoders."""
        return JointEncoders(**self.model_dump())

    @domain_check
    def _check(self) -> None:
        self.make()


class SensorsTable(Table):
    """``[sensors]``: a sub-table present, even empty, is a typical sensor; absent, exact."""

    force: ForceSensorTable | None = key(
        None, doc="the normal-force channel", absent="none (exact force)"
    )
    encoders: EncodersTable | None = key(None, doc="the joint encoders", absent="none (exact q, q̇)")
