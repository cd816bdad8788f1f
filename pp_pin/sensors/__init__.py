"""Measurement models of a sampled loop: the force sensor and the joint encoders."""

from .force_sensor import DROPOUT_POLICIES, ForceReading, ForceSensor
from .joint_encoders import VELOCITY_SOURCES, JointEncoders
from .sensors import Sensors

__all__ = [
    "DROPOUT_POLICIES",
    "VELOCITY_SOURCES",
    "ForceReading",
    "ForceSensor",
    "JointEncoders",
    "Sensors",
]
