"""A force/torque sensor's normal-force channel as a sampled measurement."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .._compiled import CompiledObject, native
from ..exceptions import InfeasibleSpecificationError
from ._checks import check_number

DROPOUT_POLICIES = ("hold", "skip", "stop")


class ForceReading(NamedTuple):
    """One sample of the force channel.

    Attributes:
        value: The force the controller receives [N] (the last delivered one on a dropout).
        valid: False when the sample was dropped.
        saturated: The transducer's range clipped the raw sample this value comes from.
    """

    value: float
    valid: bool
    saturated: bool


@dataclass(frozen=True)
class ForceSensor:
    """Bias, Gaussian noise, range, first-order low-pass, latency and dropouts.

    The true normal force passes, in this order: + bias + noise → clipped to ±``range``
    (flagged) → low-pass y_k = y_{k−1} + a (x_k − y_{k−1}), a = 1 − exp(−2π f_c T_s) → delayed
    by ``latency`` samples → dropped with probability ``dropout_probability`` (never the
    first sample: a loop starts on a delivered measurement). A dropped
    sample is reported as invalid and the loop applies ``dropout_policy``: ``"hold"`` gives the
    controller the last delivered value, ``"skip"`` does not run the controller (the previous
    torque is held another period), ``"stop"`` ends the run with a ``sensor_dropout`` event.

    Attributes:
        noise_std: Standard deviation of the white noise [N].
        bias: Constant offset [N].
        range: Saturation |f| ≤ range [N] (inf: none).
        cutoff_frequency: f_c of the low-pass [Hz] (inf: no filter).
        latency: Delay [control samples].
        dropout_probability: Chance that a sample is missing, in [0, 1).
        dropout_policy: ``"hold"``, ``"skip"`` or ``"stop"``.
        seed: Seed of the noise and dropout draws.
    """

    noise_std: float = 0.02
    bias: float = 0.0
    range: float = math.inf
    cutoff_frequency: float = math.inf
    latency: int = 0
    dropout_probability: float = 0.0
    dropout_policy: str = "hold"
    seed: int = 0

    def __post_init__(self) -> None:
        check_number("force sensor", "noise_std", self.noise_std)
        if not (isinstance(self.bias, numbers.Real) and math.isfinite(self.bias)):
            raise InfeasibleSpecificationError(
                f"force sensor bias must be a finite number [N], got {self.bias!r}"
            )
        check_number("force sensor", "range", self.range, positive=True, inf=True)
        check_number(
            "force sensor", "cutoff_frequency", self.cutoff_frequency, positive=True, inf=True
        )
        if (
            not (isinstance(self.latency, int) and not isinstance(self.latency, bool))
            or self.latency < 0
        ):
            raise InfeasibleSpecificationError(
                f"force sensor latency must be a whole number of samples >= 0, got {self.latency!r}"
            )
        p = self.dropout_probability
        if not (isinstance(p, numbers.Real) and 0 <= p < 1):
            raise InfeasibleSpecificationError(
                f"force sensor dropout_probability must be in [0, 1), got {p!r}"
            )
        if self.dropout_policy not in DROPOUT_POLICIES:
            raise InfeasibleSpecificationError(
                f"force sensor dropout_policy must be one of {', '.join(DROPOUT_POLICIES)}, "
                f"got {self.dropout_policy!r}"
            )

    @classmethod
    def ideal(cls) -> ForceSensor:
        """The exact force, every sample."""
        return cls(noise_std=0.0)

    def settings(self, period: float) -> native.ForceSensorSettings:
        """The compiled channel's settings for a run sampled every ``period`` [s].

        Their ``gain`` is the low-pass's, 1 − exp(−2π f_c T_s) (`native.low_pass_gain`).
        """
        return native.ForceSensorSettings(
            noise_std=float(self.noise_std),
            bias=float(self.bias),
            range=float(self.range),
            cutoff_frequency=float(self.cutoff_frequency),
            period=float(period),
            latency=self.latency,
            dropout_probability=float(self.dropout_probability),
        )

    def sampled_draws(self, period: float, reads: int) -> native.ForceDraws:
        """The settings, the dropout policy and the draws of a run of ``reads`` samples."""
        normals, uniforms = self.draws(reads)
        policy = native.DropoutPolicy[self.dropout_policy]
        return native.ForceDraws(self.settings(period), policy, normals, uniforms)

    def draws(self, reads: int, rng: np.random.Generator | None = None) -> tuple[np.ndarray, ...]:
        """The noise and dropout draws of ``reads`` samples, one of each per sample.

        In the order of the sensor's random stream (seeded by `seed`, or ``rng``): a normal
        draw with noise, then a uniform draw with dropouts; zeros where there is none.
        """
        rng = np.random.default_rng(self.seed) if rng is None else rng
        noisy, dropping = bool(self.noise_std), self.dropout_probability > 0
        normals, uniforms = np.zeros(reads), np.zeros(reads)
        if noisy and dropping:
            for k in range(reads):
                normals[k], uniforms[k] = rng.standard_normal(), rng.random()
        elif noisy:
            normals = rng.standard_normal(reads)
        elif dropping:
            uniforms = rng.random(reads)
        return normals, uniforms

    def channel(self, period: float, f0: float) -> ForceChannel:
        """A reader for one run sampled every ``period`` [s], settled at the true f(0) [N]."""
        return ForceChannel(self, period, f0)


class ForceChannel(CompiledObject):
    """The state of a `ForceSensor` during one run (filter, delay line, random stream)."""

    def __init__(self, sensor: ForceSensor, period: float, f0: float):
        self.sensor, self.period, self.f0 = sensor, period, float(f0)
        self._rng = np.random.default_rng(sensor.seed)

    def _compile(self) -> native.ForceChannel:
        """The compiled channel (filter and delay line), settled at f(0)."""
        return native.ForceChannel(self.sensor.settings(self.period), self.f0)

    def read(self, f: float) -> ForceReading:
        """The sample of the true normal force ``f`` [N] taken now."""
        normal, uniform = self.sensor.draws(1, self._rng)
        return ForceReading(*self.native.read(float(f), normal[0], uniform[0]))
