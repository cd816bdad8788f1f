"""The joint drives: the torque interface of a real arm.

A torque-controlled arm does not apply the controller's command as it is: its drives add
what their own model of the arm predicts (gravity g_d(θ), optionally joint friction) and
then enforce torque-rate and torque limits on the sum, which is what the motors deliver.
The drives' model is the URDF as loaded, so a payload or a wrong mass in the plant
(`pp_pin.perturbation`) makes it wrong by exactly that. Nothing in `pp_pin.control` may
import this module: the controller never sees the compensation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from ._compiled import CompiledObject, describe, native
from .drive_profiles import RATE_ACTIONS, DriveProfile, resolve
from .exceptions import InfeasibleSpecificationError

GRAVITY_COMPENSATIONS = ("none", "drive")


class ActuatorOutput(NamedTuple):
    """The torque the drives apply during one control period.

    Attributes:
        torque: Applied joint torques [N m].
        effort_limited: Some joint's command exceeded its torque limit.
        rate_limited: Some joint's command changed faster than its rate limit.
    """

    torque: np.ndarray
    effort_limited: bool
    rate_limited: bool


class DriveLimits(NamedTuple):
    """What the drives of one arm enforce, per joint: the profile's, the scenario's first.

    Attributes:
        profile: The drive profile they come from.
        effort: Torque limits of the motor torque [N m] (inf: none).
        torque_rate: Rate limits of the command [N m/s] (inf: none).
        rate_action: ``"clip"`` (the interface limits the rate) or ``"stop"`` (a reflex).
        velocity: Speed limits [rad/s] (inf: none).
        acceleration: [rad/s^2] (inf: none).
        jerk: [rad/s^3] (inf: none).
    """

    profile: DriveProfile
    effort: np.ndarray
    torque_rate: np.ndarray
    rate_action: str
    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray


@dataclass(frozen=True)
class Actuators:
    """The drives: compensation from their own model, then |τ| ≤ effort, |τ_k − τ_{k−1}| ≤ rate T_s.

    The motor torque is τ = limits(u + c(θ, θ̇)) for the controller's command u and the
    drives' compensation c (`Compensation`). In a sampled loop the rate limit acts on the
    command, relative to the command delivered the previous period (not at the first
    sample), as a torque interface such as libfranka's limits the torque it is sent, then
    the torque limit on the motor torque; in continuous time nothing is clipped and the
    effort limit is what the verdict checks the motor torque against.

    The arm's drive profile (`pp_pin.drive_profiles`) gives the defaults of the rate,
    speed, acceleration and jerk limits; a value set here overrides it.

    Attributes:
        effort_limit: Per-joint torque limits [N m], a scalar, or None for the URDF's
            ``<limit effort>``; inf means unlimited.
        rate_limit: Per-joint torque-rate limits of the command [N m/s] or a scalar (inf:
            none), or None for the profile's.
        gravity_compensation: ``"none"`` (the motors deliver the command) or ``"drive"``
            (the drives add g_d(θ) of their model).
        friction_compensation: The drives also add their model's joint friction
            F_c tanh(θ̇/v).
        profile: The drive profile's name, or ``"auto"`` (from the URDF's robot name).
        rate_action: ``"clip"`` or ``"stop"``, or None for the profile's.
        acceleration_limit: [rad/s^2], a scalar or per joint, or None for the profile's.
        jerk_limit: [rad/s^3], a scalar or per joint, or None for the profile's.
    """

    effort_limit: float | tuple[float, ...] | None = None
    rate_limit: float | tuple[float, ...] | None = None
    gravity_compensation: str = "none"
    friction_compensation: bool = False
    profile: str = "auto"
    rate_action: str | None = None
    acceleration_limit: float | tuple[float, ...] | None = None
    jerk_limit: float | tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        if self.rate_action not in (None, *RATE_ACTIONS):
            raise InfeasibleSpecificationError(
                f"actuator rate_action must be one of {', '.join(RATE_ACTIONS)}, got "
                f"{self.rate_action!r}"
            )
        for name in ("effort_limit", "rate_limit", "acceleration_limit", "jerk_limit"):
            value = getattr(self, name)
            if value is None:
                continue
            array = np.atleast_1d(np.asarray(value, dtype=float))
            if array.ndim != 1 or np.isnan(array).any() or not np.all(array > 0):
                raise InfeasibleSpecificationError(
                    f"actuator {name} must be > 0 (a scalar or one per joint), got {value!r}"
                )
        if self.gravity_compensation not in GRAVITY_COMPENSATIONS:
            raise InfeasibleSpecificationError(
                f"actuator gravity_compensation must be one of "
                f"{', '.join(GRAVITY_COMPENSATIONS)}, got {self.gravity_compensation!r}"
            )
        if not isinstance(self.friction_compensation, bool):
            raise InfeasibleSpecificationError(
                f"actuator friction_compensation must be true or false, got "
                f"{self.friction_compensation!r}"
            )

    def compensation(self, model: pin.Model, friction_velocity: float) -> Compensation | None:
        """The drives' compensation from their ``model`` (the URDF as loaded), or None."""
        gravity = self.gravity_compensation == "drive"
        if not (gravity or self.friction_compensation):
            return None
        return Compensation(model, gravity, self.friction_compensation, friction_velocity)

    def effort(self, urdf_effort: np.ndarray) -> np.ndarray:
        """The torque limit of each joint [N m] of an arm with these URDF limits."""
        value = urdf_effort if self.effort_limit is None else self.effort_limit
        return self._per_joint("effort_limit", value, urdf_effort)

    @staticmethod
    def _per_joint(name: str, value, urdf_effort: np.ndarray) -> np.ndarray:
        nv = urdf_effort.size
        array = np.asarray(value, dtype=float)
        if array.ndim > 1 or array.size not in (1, nv):
            raise InfeasibleSpecificationError(
                f"actuator {name}: expected a scalar or {nv} values, got {value!r}"
            )
        limits = np.broadcast_to(array.reshape(-1), (nv,)).copy()
        if name == "effort_limit" and not np.all(limits > 0):
            raise InfeasibleSpecificationError(
                f"the URDF's effort limits {urdf_effort.tolist()} N m include a zero: set "
                "actuator effort_limit explicitly"
            )
        return limits

    def limits(
        self, robot_name: str, urdf_effort: np.ndarray, urdf_velocity: np.ndarray
    ) -> DriveLimits:
        """What the drives of this arm enforce: its profile's limits, these values first.

        Args:
            robot_name: The URDF's robot name (``profile = "auto"`` matches it).
            urdf_effort: The URDF's effort limits [N m], one per joint.
            urdf_velocity: The URDF's velocity limits [rad/s] (<= 0 or inf: none).
        """
        nv = urdf_effort.size
        profile = resolve(self.profile, robot_name, nv)

        def chosen(name: str, own, stated) -> np.ndarray:
            value = own if own is not None else (math.inf if stated is None else stated)
            return self._per_joint(name, value, urdf_effort)

        velocity = np.asarray(urdf_velocity, float)
        velocity = np.where(velocity > 0, velocity, math.inf)
        if profile.velocity is not None:
            velocity = np.asarray(profile.velocity, float)
        return DriveLimits(
            profile,
            self.effort(urdf_effort),
            chosen("rate_limit", self.rate_limit, profile.torque_rate),
            self.rate_action or profile.rate_action,
            velocity,
            chosen("acceleration_limit", self.acceleration_limit, profile.acceleration),
            chosen("jerk_limit", self.jerk_limit, profile.jerk),
        )

    def drive(self, limits: DriveLimits, period: float) -> Drive:
        """The drives' limits commanded every ``period`` [s] (the rate clipped or not)."""
        clipped = limits.torque_rate if limits.rate_action == "clip" else math.inf
        return Drive(limits.effort, np.broadcast_to(clipped, limits.effort.shape) * period)


class Compensation(CompiledObject):
    """What the drives add to the command: g_d(θ) and F_c,d tanh(θ̇/v) of their own model.

    The compiled drive model (`native`) evaluates it: Pinocchio's generalised gravity of
    the drives' model and the plant's regularised friction law.

    Args:
        model: The drives' model of the arm (copied: later changes do not reach it).
        gravity: Add the model's generalised gravity.
        friction: Add the model's joint Coulomb friction (``model.friction``), regularised
            as the plant's, F_c tanh(θ̇/v).
        friction_velocity: v of the regularisation [rad/s].
    """

    def __init__(self, model: pin.Model, gravity: bool, friction: bool, friction_velocity: float):
        self._model = pin.Model(model)
        self.gravity, self.friction = gravity, friction
        self._velocity = float(friction_velocity)

    def _compile(self) -> native.Compensation:
        """The compiled compensation, from its own copy of the model."""
        coulomb = np.array(self._model.friction, dtype=float)
        description = describe(self._model, 0)
        return native.Compensation(
            description, coulomb, self.gravity, self.friction, self._velocity
        )

    def torque(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """c(θ, θ̇) [N m] at joint coordinates θ [rad] and velocities θ̇ [rad/s]."""
        return self.native.torque(np.asarray(q, dtype=float), np.asarray(dq, dtype=float))


class Drive(CompiledObject):
    """The limits of `Actuators` during one sampled run (their state: the last torque).

    Args:
        effort: Torque limits [N m].
        step: Largest change of the torque per control period [N m].
    """

    def __init__(self, effort: np.ndarray, step: np.ndarray):
        self.effort, self.step = effort, step

    def _compile(self) -> native.Drive:
        """The compiled limits (they hold the last applied torque)."""
        return native.Drive(self.effort, self.step)

    def apply(self, command: np.ndarray, compensation: np.ndarray | None = None) -> ActuatorOutput:
        """The motor torque [N m] for the controller's command and the drives' compensation [N m].

        The rate limit acts on the command (relative to the command delivered last), the
        torque limit on the motor torque: command + compensation.
        """
        command = np.asarray(command, dtype=float)
        if not np.all(np.isfinite(command)):
            raise ValueError(f"actuator command must be finite, got {command.tolist()}")
        held = np.zeros_like(command) if compensation is None else np.asarray(compensation, float)
        return ActuatorOutput(*self.native.apply(command, held))
