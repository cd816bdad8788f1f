"""The normal force a deployment measures: the robot's estimate, or an external sensor.

A force source is a callable that takes the robot state (pylibfranka's ``RobotState``) and
returns the force the tool exerts on the surface, in the robot's base frame [N]; the
normal force is its component along the plane's normal (which points into the surface).
It then passes the scenario's ``[sensors.force]`` filter options (`ForceSensor`: range,
low-pass, latency) as the simulated sensor's measurement does; the simulated sensor's
noise, bias and dropouts are not added to a real measurement.

An external F/T sensor plugs in as its own source::

    def ft_sensor(state):
        return base_rotation @ my_sensor.latest_force()  # [N], base frame, on the surface

    options = DeployOptions(force_source=ft_sensor)
    pp_pin.deployment.deploy("fr3_table", "172.16.0.2", options=options)

The callable runs in the 1 kHz loop: it must return at once (read the sensor's latest
sample from a buffer another thread fills, never block on it).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..sensors import ForceSensor
from ..sensors.force_sensor import ForceChannel


class RobotForceEstimate:
    """The force from libfranka's ``O_F_ext_hat_K``.

    That is the estimated external wrench on the stiffness frame K, in the base frame, from
    the joint-torque sensors and the robot's model. Its force is the one the robot exerts
    on its environment (libfranka's convention: a pull on the flange along +z reads as a
    negative z), so the force on the surface is ``sign`` × its first three entries; check
    it with a known weight before a run.

    Args:
        sign: +1 (libfranka's convention) or −1.
    """

    def __init__(self, sign: float = 1.0):
        if sign not in (1.0, -1.0):
            raise ValueError(f"sign must be +1 or -1, got {sign!r}")
        self.sign = float(sign)

    def __call__(self, state) -> np.ndarray:
        """The force on the surface [N] (base frame)."""
        return self.sign * np.asarray(state.O_F_ext_hat_K[:3], dtype=float)


def measurement_sensor(sensor: ForceSensor | None) -> ForceSensor:
    """The scenario's force sensor as a filter of a real measurement: no noise, bias, dropout."""
    sensor = sensor or ForceSensor.ideal()
    return dataclasses.replace(
        sensor, noise_std=0.0, bias=0.0, dropout_probability=0.0, dropout_policy="hold"
    )


class NormalForce:
    """The normal force [N] of each cycle: a source projected on the normal, then filtered.

    Args:
        source: The force source (`RobotForceEstimate` or an external sensor's callable).
        normal: The plane's unit normal, into the surface.
        sensor: The scenario's force sensor (its filter options are applied).
        period: The loop's period [s].
    """

    def __init__(self, source, normal: np.ndarray, sensor: ForceSensor | None, period: float):
        self.source, self.normal = source, np.asarray(normal, dtype=float)
        self.sensor, self.period = measurement_sensor(sensor), period
        self.channel: ForceChannel | None = None

    def raw(self, state) -> float:
        """The unfiltered normal force [N]."""
        return float(self.normal @ self.source(state))

    def read(self, state) -> tuple[float, float]:
        """(raw, filtered) normal force [N]; the filter settles at the first raw value."""
        raw = self.raw(state)
        if self.channel is None:
            self.channel = self.sensor.channel(self.period, raw)
        return raw, self.channel.read(raw).value
