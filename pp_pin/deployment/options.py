"""How ``pp-pin deploy`` runs a scenario on a Franka: its guarded moves, thresholds, modes."""

from __future__ import annotations

import ipaddress
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..exceptions import UsageError

REALTIME_MODES = ("auto", "enforce", "ignore")
"""``enforce``: libfranka's ``RealtimeConfig.kEnforce`` (a real-time kernel, on the robot);
``ignore``: ``kIgnore`` (a simulator); ``auto``: ``ignore`` for a loopback host, else
``enforce``."""
MAX_APPROACH_SPEED = 0.05
"""The fastest guarded move deploy accepts [m/s]."""
FR3_JOINT_STIFFNESS = (600.0, 600.0, 600.0, 600.0, 250.0, 150.0, 50.0)
"""The guarded moves' joint stiffness [N m/rad] (libfranka's joint impedance example)."""
FR3_JOINT_DAMPING = (50.0, 50.0, 50.0, 50.0, 30.0, 25.0, 15.0)
"""The guarded moves' joint damping [N m s/rad]."""


def _positive(name: str, value: float, unit: str, upper: float = math.inf) -> None:
    if not (isinstance(value, (int, float)) and 0 < value <= upper and math.isfinite(value)):
        bound = "" if upper == math.inf else f" and at most {upper:g}"
        raise UsageError(f"{name} must be a number > 0{bound} [{unit}], got {value!r}")


@dataclass(frozen=True)
class DeployOptions:
    """The settings of one deployment (they are not scenario keys: they belong to the lab).

    Attributes:
        approach_speed: Speed of the guarded move towards the surface, along the plane's
            normal [m/s], at most `MAX_APPROACH_SPEED`.
        approach_reach: How far the guarded move goes before it gives up (``no_surface``)
            [m].
        retreat_distance: How far the arm leaves the surface after the task [m].
        settle_time: How long the arm holds still after the retreat before the motion ends
            [s].
        joint_stiffness: The guarded moves' joint stiffness [N m/rad], one per joint.
        joint_damping: The guarded moves' joint damping [N m s/rad], one per joint.
        lower_torque_thresholds: libfranka's contact thresholds per joint [N m].
        upper_torque_thresholds: libfranka's collision thresholds per joint (a reflex stops
            the robot above them) [N m].
        lower_force_thresholds: Cartesian contact thresholds (x, y, z, R, P, Y) [N, N m].
        upper_force_thresholds: Cartesian collision thresholds [N, N m].
        realtime: One of `REALTIME_MODES`.
        connect_timeout: The longest wait for the robot's first answer [s].
        error_recovery: Call libfranka's ``automatic_error_recovery`` after a robot error.
        dry_run: Run the loop and log what would be commanded; command zero torque.
        force_source: None (the robot's estimate ``O_F_ext_hat_K``), or a callable that
            returns the force the tool exerts on the surface in the base frame [N] from the
            robot state (an external F/T sensor: `pp_pin.deployment.force`).
    """

    approach_speed: float = 0.01
    approach_reach: float = 0.05
    retreat_distance: float = 0.02
    settle_time: float = 0.2
    joint_stiffness: tuple[float, ...] = FR3_JOINT_STIFFNESS
    joint_damping: tuple[float, ...] = FR3_JOINT_DAMPING
    lower_torque_thresholds: tuple[float, ...] = (20.0,) * 7
    upper_torque_thresholds: tuple[float, ...] = (40.0, 40.0, 36.0, 36.0, 32.0, 28.0, 24.0)
    lower_force_thresholds: tuple[float, ...] = (20.0,) * 6
    upper_force_thresholds: tuple[float, ...] = (40.0,) * 6
    realtime: str = "auto"
    connect_timeout: float = 5.0
    error_recovery: bool = False
    dry_run: bool = False
    force_source: Callable[[object], np.ndarray] | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        _positive("approach_speed", self.approach_speed, "m/s", MAX_APPROACH_SPEED)
        _positive("approach_reach", self.approach_reach, "m", 1.0)
        _positive("retreat_distance", self.retreat_distance, "m", 1.0)
        _positive("settle_time", self.settle_time, "s", 10.0)
        _positive("connect_timeout", self.connect_timeout, "s", 600.0)
        if self.realtime not in REALTIME_MODES:
            raise UsageError(
                f"realtime must be one of {', '.join(REALTIME_MODES)}, got {self.realtime!r}"
            )
        for name, size in (
            ("joint_stiffness", 7),
            ("joint_damping", 7),
            ("lower_torque_thresholds", 7),
            ("upper_torque_thresholds", 7),
            ("lower_force_thresholds", 6),
            ("upper_force_thresholds", 6),
        ):
            values = np.asarray(getattr(self, name), dtype=float)
            if values.shape != (size,) or not np.all(np.isfinite(values) & (values > 0)):
                raise UsageError(f"{name} must be {size} numbers > 0, got {getattr(self, name)!r}")

    def realtime_enforced(self, host: str) -> bool:
        """Whether libfranka must enforce real-time scheduling for ``host``."""
        if self.realtime != "auto":
            return self.realtime == "enforce"
        return not is_loopback(host)


def is_loopback(host: str) -> bool:
    """``localhost`` or a loopback address (127.0.0.0/8, ::1): a simulator's host."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:  # a host name
        return False
