"""The model-free prescribed-performance force/position controller, Eqs. (16)–(19), (24)–(28)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .._compiled import CompiledObject, native
from ..exceptions import InfeasibleSpecificationError, OutsideDomainError, SingularJacobianError
from ..kinematics import KinematicModel
from ..performance import EnvelopeSet
from ..task import ForcePositionTask
from .controller import Controller
from .ppc_gains import PPCGains

SINGULAR = -2  # what the compiled law's evaluate() returns when the task matrix is singular


class PPCSignals(NamedTuple):
    """Every intermediate quantity of one controller evaluation (one entry per task error).

    Attributes:
        error: e = [e_p; e_o; e_f] [m, rad, N].
        rho: ρ(t) [m, N].
        xi: ξ = e/ρ.
        epsilon: ε = T(ξ).
        reference_velocity: v_r, Eq. (16), in task coordinates: the tangent components of
            p_m [m/s] and p_f along the normal [m/s].
        force_rate: ḟ_r, Eq. (19) [N/s].
        dq_r: q̇_r, Eq. (24) [rad/s].
        ddq_rk: The computable reference acceleration q̈_rk, Eq. (26) [rad/s²].
        dpf_df: ∂p_f/∂f, which multiplies the unknown stiffness in q̈_r [m/(N s)].
        s_q: q̇ − q̇_r, Eq. (25) [rad/s].
        robust_gain: The bracket of Eq. (28) times ζ_r.
        torque: u, Eq. (27) [N m].
        condition_number: σ_max/σ_min of the task Jacobian.
    """

    error: np.ndarray
    rho: np.ndarray
    xi: np.ndarray
    epsilon: np.ndarray
    reference_velocity: np.ndarray
    force_rate: float
    dq_r: np.ndarray
    ddq_rk: np.ndarray
    dpf_df: float
    s_q: np.ndarray
    robust_gain: float
    torque: np.ndarray
    condition_number: float


class PrescribedPerformanceController(CompiledObject, Controller):
    """The controller of Bechlioulis, Doulgeri & Rovithakis (2010), for any arm.

    It is model-free by construction: it holds a `KinematicModel` (a Pinocchio model with
    every inertia zeroed), the task and the gains, and reads q, q̇ and the measured normal
    force. The envelope sides are chosen in `reset` from the initial errors. A 3-joint arm
    uses J⁻¹ (24); a redundant arm the pseudo-inverse J⁺ = Jᵀ(JJᵀ + λ²I)⁻¹ with its exact
    time derivative in q̈_rk (λ = `PPCGains.jacobian_damping`, 0 by default).

    Args:
        kinematics: The kinematics view of the arm.
        task: The force/position task.
        gains: The controller gains.
        saturation_margin: 0 (default): `torque` raises `OutsideDomainError` when a
            measured ξ leaves the domain of T (the ``stop`` policy). δ in (0, 0.5): the
            ``saturate`` policy of a sampled loop: T is evaluated at ξ clipped to δ times
            the domain's width inside it, and `diagnostics` counts the saturated errors.
    """

    model_information: tuple[str, ...] = ()  # no dynamics: kinematics and the plane only

    def __init__(
        self,
        kinematics: KinematicModel,
        task: ForcePositionTask,
        gains: PPCGains,
        saturation_margin: float = 0.0,
    ):
        if not 0.0 <= saturation_margin < 0.5:
            raise InfeasibleSpecificationError(
                f"saturation_margin must be in [0, 0.5), got {saturation_margin!r}"
            )
        m = len(task.error_names)
        if kinematics.nv < m:
            raise InfeasibleSpecificationError(
                f"the task has dimension {m} ({', '.join(task.error_names)}) but the arm has "
                f"only {kinematics.nv} joints"
            )
        self.kinematics, self.task, self.gains = kinematics, task, gains
        self.saturation_margin = saturation_margin
        self.envelopes: EnvelopeSet | None = None
        _ = self.native  # built now: a D of the wrong size is refused here

    def _compile(self) -> native.PrescribedPerformance:
        """The compiled law: the kinematics' model (no dynamic parameters), task and gains."""
        return native.PrescribedPerformance(
            self.kinematics.native,
            self.task.native,
            self.gains.compiled(self.kinematics.nv, self.saturation_margin),
            list(self.task.error_names),
        )

    def reset(self, q: np.ndarray, dq: np.ndarray, f: float, horizon: float) -> None:
        """Bind the envelopes to the sides of e(0) and check them (see `ForcePositionTask.bind`)."""
        tip = self.kinematics.evaluate(q, dq)
        self.envelopes = self.task.bind(tip.position, f, horizon, tip.rotation)
        self.native.set_envelopes(self.envelopes.parameters)
        self.torque(0.0, q, dq, f)  # a singular start raises here; sets the diagnostics

    def torque(self, t: float, q: np.ndarray, dq: np.ndarray, f: float) -> np.ndarray:
        """Eq. (27). Raises `OutsideDomainError` when ξ leaves the domain of T."""
        u = self.native.torque(t, q, dq, f)
        if u is None:
            self._raise(t, q, dq, f)
        return u

    def signals(self, t: float, q: np.ndarray, dq: np.ndarray, f: float) -> PPCSignals:
        """Evaluate Eqs. (16)–(19), (24)–(28) at one measurement."""
        if self.native.evaluate(t, q, dq, f) != -1:
            self._raise(t, q, dq, f)
        return PPCSignals(*self.native.signals())

    def velocity_gain(self) -> np.ndarray:
        """D + (robustifying gain) I [N m s/rad]: the gain on s_q = q̇ − q̇_r in (27)."""
        return self.native.velocity_gain()

    def diagnostics(self) -> dict[str, float]:
        """Of the last evaluation.

        ``robust_gain`` (the bracket of (28) times ζ_r), ``condition_number`` (σ_max/σ_min of
        the task Jacobian) and ``saturated`` (how many ξ the ``saturate`` policy clipped).
        """
        law = self.native
        return {
            "robust_gain": law.robust_gain,
            "condition_number": law.condition,
            "saturated": float(law.saturated),
        }

    def _raise(self, t: float, q: np.ndarray, dq: np.ndarray, f: float) -> None:
        """The error of an evaluation that failed (the state it failed at)."""
        if self.envelopes is None:
            raise RuntimeError("call reset() with the initial measurement before torque()")
        outside = self.native.evaluate(t, q, dq, f)
        if outside == SINGULAR:
            raise SingularJacobianError(t, q)
        raise OutsideDomainError(t, self.envelopes.names[outside], float(self.native.xi[outside]))
