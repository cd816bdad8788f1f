"""Drive profiles: what a real arm's torque interface accepts, as data.

A profile holds the limits a vendor states for its arm under torque control: the torque
rate of the command, the joint speeds and, where stated, joint accelerations and jerks.
A scenario selects one by name (``[actuators] profile``); ``"auto"`` picks it from the
URDF's robot name, and an arm no profile knows gets `GENERIC`, which adds nothing to the
URDF's own limits. Values are per joint, in the order of θ (the arm's joints, locked ones
removed); a profile whose joint count differs from the arm's is refused.

How each limit acts in a sampled run (`pp_pin.actuators`, `pp_pin.simulation.smoothness`):

- ``torque_rate`` with ``rate_action = "clip"``: the interface limits the command's change
  per period to rate × T_s, relative to the command it delivered last (libfranka's
  ``limitRate`` of ``kMaxTorqueRate``), so the robot never sees a faster command;
  with ``"stop"``: nothing clips it and the robot's reflex stops a run whose command
  changes faster (status ``torque_rate_exceeded``).
- ``velocity``: replaces the URDF's ``<limit velocity>`` in the verdict.
- ``acceleration``, ``jerk``: the joints' motion at the control samples is checked against
  them (statuses ``acceleration_limit_exceeded``, ``jerk_limit_exceeded``). No bundled
  profile states them for torque control (Franka's bound its motion generators, which a
  torque command bypasses); a scenario sets them with ``actuators.acceleration_limit`` and
  ``actuators.jerk_limit``.
"""

from __future__ import annotations

import logging
import math
import re
from dataclasses import dataclass

from .exceptions import InfeasibleSpecificationError

logger = logging.getLogger(__name__)

RATE_ACTIONS = ("clip", "stop")
"""``clip``: the interface limits the command's rate; ``stop``: a reflex ends the run."""


@dataclass(frozen=True)
class DriveProfile:
    """The limits one arm's torque interface enforces.

    Attributes:
        name: The profile's name (a key of `PROFILES`).
        arm: The arm it describes.
        source: Where the numbers come from.
        torque_rate: Per-joint limit of the command's rate [N m/s] (inf: none stated).
        rate_action: How the interface applies it (`RATE_ACTIONS`).
        velocity: Per-joint speed limits [rad/s], or None for the URDF's.
        acceleration: Per-joint acceleration limits [rad/s^2], or None (none stated).
        jerk: Per-joint jerk limits [rad/s^3], or None (none stated).
    """

    name: str
    arm: str
    source: str
    torque_rate: tuple[float, ...] | float = math.inf
    rate_action: str = "clip"
    velocity: tuple[float, ...] | None = None
    acceleration: tuple[float, ...] | None = None
    jerk: tuple[float, ...] | None = None

    def joints(self) -> int | None:
        """The number of joints the profile's per-joint values describe (None: any)."""
        sizes = {
            len(v)
            for v in (self.torque_rate, self.velocity, self.acceleration, self.jerk)
            if isinstance(v, tuple)
        }
        return sizes.pop() if sizes else None


def _degrees(*per_joint: float) -> tuple[float, ...]:
    """Speeds given in [deg/s] as [rad/s]."""
    return tuple(math.radians(v) for v in per_joint)


_FRANKA_SOURCE = (
    "Franka Control Interface specifications and libfranka's rate_limiting.h: "
    "kMaxTorqueRate = 1000 N m/s per joint, limitRate on the command; the joint "
    "acceleration and jerk limits stated there bound the motion generators' commands, "
    "not a torque command, and are not applied"
)
_UR_SOURCE = (
    "Universal Robots technical specifications of the {} (joint speeds); no torque rate stated"
)

GENERIC = DriveProfile(
    "generic",
    "an arm no profile describes",
    "none: the URDF's own limits only",
)

PROFILES = {
    p.name: p
    for p in (
        GENERIC,
        DriveProfile(
            "franka_panda",
            "Franka Emika Panda",
            _FRANKA_SOURCE,
            torque_rate=(1000.0,) * 7,
            velocity=(2.175,) * 4 + (2.61,) * 3,
        ),
        DriveProfile(
            "franka_fr3",
            "Franka Research 3",
            _FRANKA_SOURCE,
            torque_rate=(1000.0,) * 7,
            velocity=(2.62,) * 4 + (5.26, 4.18, 5.26),
        ),
        DriveProfile(
            "ur3",
            "Universal Robots UR3 / UR3e",
            _UR_SOURCE.format("UR3e"),
            velocity=_degrees(180, 180, 180, 360, 360, 360),
        ),
        DriveProfile(
            "ur5",
            "Universal Robots UR5 / UR5e",
            _UR_SOURCE.format("UR5e"),
            velocity=_degrees(180, 180, 180, 180, 180, 180),
        ),
        DriveProfile(
            "ur10",
            "Universal Robots UR10 / UR10e",
            _UR_SOURCE.format("UR10e"),
            velocity=_degrees(120, 120, 180, 180, 180, 180),
        ),
        DriveProfile(
            "ur16",
            "Universal Robots UR16e",
            _UR_SOURCE.format("UR16e"),
            velocity=_degrees(120, 120, 180, 180, 180, 180),
        ),
        DriveProfile(
            "kinova_gen3",
            "Kinova Gen3 (7 DoF)",
            "Kinova Gen3 user guide (EN-UG-014), joint speed limits; no torque rate stated",
            velocity=_degrees(100, 100, 100, 100, 180, 180, 180),
        ),
        DriveProfile(
            "kinova_jaco2",
            "Kinova JACO² (6 DoF)",
            "Kinova's torque mode states actuator torque limits only (the URDF's); "
            "no torque rate or speed limit for torque control",
        ),
        DriveProfile(
            "ufactory_xarm7",
            "UFACTORY xArm 7",
            "UFACTORY xArm 7 specifications: maximum joint speed 180 deg/s; no torque rate stated",
            velocity=_degrees(*(180,) * 7),
        ),
    )
}
"""Every bundled profile by name."""

_NAME_PATTERNS = (
    (r"fr3", "franka_fr3"),
    (r"panda", "franka_panda"),
    (r"ur3", "ur3"),
    (r"ur5", "ur5"),
    (r"ur10", "ur10"),
    (r"ur16", "ur16"),
    (r"gen3", "kinova_gen3"),
    (r"j2[ns]6s|jaco|kinova", "kinova_jaco2"),
    (r"xarm7", "ufactory_xarm7"),
)
"""A URDF robot name (lower case) → its profile: the first pattern that matches."""


def profile_named(name: str) -> DriveProfile:
    """The profile called ``name``; an unknown name lists the known ones."""
    try:
        return PROFILES[name]
    except KeyError:
        known = ", ".join(["auto", *PROFILES])
        raise InfeasibleSpecificationError(
            f"actuators.profile: unknown drive profile {name!r}; known: {known}"
        ) from None


def profile_for(robot_name: str, nv: int) -> DriveProfile:
    """The profile ``"auto"`` selects for a URDF's robot name and an arm of ``nv`` joints.

    A name no pattern matches, or a profile for another joint count (a joint of the arm
    locked, say), gives `GENERIC`; the second case is logged.
    """
    lowered = robot_name.lower()
    for pattern, name in _NAME_PATTERNS:
        if re.search(pattern, lowered):
            profile = PROFILES[name]
            if profile.joints() not in (None, nv):
                logger.warning(
                    "drive profile %s describes %d joints, the arm %r has %d: using the "
                    "generic profile (set actuators.profile)",
                    name,
                    profile.joints(),
                    robot_name,
                    nv,
                )
                return GENERIC
            return profile
    return GENERIC


def resolve(selection: str, robot_name: str, nv: int) -> DriveProfile:
    """The profile a scenario's ``actuators.profile`` selects for this arm.

    Args:
        selection: ``"auto"`` or a profile's name.
        robot_name: The URDF's robot name.
        nv: The arm's joint count (θ).

    Raises:
        InfeasibleSpecificationError: An unknown name, or a named profile for another
            joint count.
    """
    if selection == "auto":
        return profile_for(robot_name, nv)
    profile = profile_named(selection)
    if profile.joints() not in (None, nv):
        raise InfeasibleSpecificationError(
            f"actuators.profile = {selection!r} describes {profile.joints()} joints, but the "
            f"arm {robot_name!r} has {nv}; choose another profile, or 'generic'"
        )
    return profile
