"""The measurement side of a sampled loop."""

from __future__ import annotations

from dataclasses import dataclass, field

from .force_sensor import ForceSensor
from .joint_encoders import JointEncoders


@dataclass(frozen=True)
class Sensors:
    """The force sensor and the joint encoders; the defaults are a typical arm's.

    Attributes:
        force: The normal-force channel (default: 0.02 N noise).
        encoders: The joint encoders (default: 18-bit, 1e-3 rad/s velocity noise).
    """

    force: ForceSensor = field(default_factory=ForceSensor)
    encoders: JointEncoders = field(default_factory=JointEncoders)

    @classmethod
    def ideal(cls) -> Sensors:
        """Exact measurements: the paper's assumption."""
        return cls(ForceSensor.ideal(), JointEncoders.ideal())
