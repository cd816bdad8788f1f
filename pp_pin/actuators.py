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


@dataclass(frozen=True)
class Actuators:
    """The drives: compensation from their own model, then |τ| ≤ effort, |τ_k − τ_{k−1}| ≤ rate T_s.

    The motor torque is τ = limits(u + c(θ, θ̇)) for the controller's command u and the
    drives' compensation c (`Compensation`). In a sampled loop the rate limit is applied
    first, relative to the torque of the previous period (not at the first sample), then
    the torque limit; in continuous time nothing is clipped and the effort limit is what
    the verdict checks the motor torque against.

    Attributes:
        effort_limit: Per-joint torque limits [N m], a scalar, or None for the URDF's
            ``<limit effort>``; inf means unlimited.
        rate_limit: Per-joint torque-rate limits [N m/s] or a scalar (inf: none).
        gravity_compensation: ``"none"`` (the motors deliver the command) or ``"drive"``
            (the drives add g_d(θ) of their model).
        friction_compensation: The drives also add their model's joint friction
            F_c tanh(θ̇/v).
    """

    effort_limit: float | tuple[float, ...] | None = None
    rate_limit: float | tuple[float, ...] = math.inf
    gravity_compensation: str = "none"
    friction_compensation: bool = False

    def __post_init__(self) -> None:
        for name in ("effort_limit", "rate_limit"):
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

    def drive(self, urdf_effort: np.ndarray, period: float) -> Drive:
        """The limits of an arm with these URDF limits [N m], commanded every ``period`` [s]."""
        rate = self._per_joint("rate_limit", self.rate_limit, urdf_effort)
        return Drive(self.effort(urdf_effort), rate * period)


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

    def apply(self, command: np.ndarray) -> ActuatorOutput:
        """The motor torque [N m] for a requested torque [N m] (command + compensation)."""
        command = np.asarray(command, dtype=float)
        if not np.all(np.isfinite(command)):
            raise ValueError(f"actuator command must be finite, got {command.tolist()}")
        return ActuatorOutput(*self.native.apply(command))
