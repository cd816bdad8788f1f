"""The model-free prescribed-performance force/position controller, Eqs. (16)–(19), (24)–(28)."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ..exceptions import InfeasibleSpecificationError, OutsideDomainError, SingularJacobianError
from ..kinematics import KinematicModel
from ..performance import EnvelopeSet
from ..task import ForcePositionTask
from ._ppc_kernel import SINGULAR, ppc_kernel
from .controller import Controller
from .ppc_gains import PPCGains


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


class PrescribedPerformanceController(Controller):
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
        damping = np.broadcast_to(np.atleast_1d(gains.damping), (kinematics.nv,))
        self.kinematics, self.task, self.gains = kinematics, task, gains
        self._damping = damping.astype(float).copy()
        self._gains = np.array(
            [
                gains.alpha,
                gains.beta,
                gains.zeta_f,
                gains.zeta_r,
                gains.jacobian_damping,
                gains.force_rate_floor,
                saturation_margin,
            ]
        )
        self.saturation_margin = saturation_margin
        self._diagnostics = {
            "robust_gain": math.nan,
            "condition_number": math.nan,
            "saturated": 0.0,
        }
        self._basis = np.array(task.plane.basis)  # writable copies: numba's fast dispatch
        self._normal = np.array(task.plane.normal)
        self.envelopes: EnvelopeSet | None = None
        nv, m = kinematics.nv, len(task.error_names)
        # e, rho, xi, eps, v_r (one per task row), dq_r, ddq_rk, s_q, u (one per joint)
        self._buffers = tuple(np.zeros(n) for n in (m, m, m, m, m, nv, nv, nv, nv))
        self._no_orientation = np.zeros(0)
        self._no_orientation_rows = np.zeros((0, nv))
        self._reference_cache: dict[float, tuple[np.ndarray, np.ndarray]] = {}

    def reset(self, q: np.ndarray, dq: np.ndarray, f: float, horizon: float) -> None:
        """Bind the envelopes to the sides of e(0) and check them (see `ForcePositionTask.bind`)."""
        tip = self.kinematics.evaluate(q, dq)
        self.envelopes = self.task.bind(tip.position, f, horizon, tip.rotation)
        self._reference_cache.clear()
        self._evaluate(0.0, q, dq, f)  # compiles the kernel on a first run, before any timing

    def torque(self, t: float, q: np.ndarray, dq: np.ndarray, f: float) -> np.ndarray:
        """Eq. (27). Raises `OutsideDomainError` when ξ leaves the domain of T."""
        self._evaluate(t, q, dq, f)
        return self._buffers[-1].copy()

    def signals(self, t: float, q: np.ndarray, dq: np.ndarray, f: float) -> PPCSignals:
        """Evaluate Eqs. (16)–(19), (24)–(28) at one measurement."""
        f_r, dpf_df, robust_gain, condition = self._evaluate(t, q, dq, f)
        e, rho, xi, eps, p_r, dq_r, ddq_rk, s_q, u = (b.copy() for b in self._buffers)
        return PPCSignals(
            e, rho, xi, eps, p_r, f_r, dq_r, ddq_rk, dpf_df, s_q, robust_gain, u, condition
        )

    def velocity_gain(self) -> np.ndarray:
        """D + (robustifying gain) I [N m s/rad]: the gain on s_q = q̇ − q̇_r in (27)."""
        return np.diag(self._damping + self._diagnostics["robust_gain"])

    def diagnostics(self) -> dict[str, float]:
        """Of the last evaluation.

        ``robust_gain`` (the bracket of (28) times ζ_r), ``condition_number`` (σ_max/σ_min of
        the task Jacobian) and ``saturated`` (how many ξ the ``saturate`` policy clipped).
        """
        return dict(self._diagnostics)

    def _evaluate(self, t: float, q: np.ndarray, dq: np.ndarray, f: float) -> tuple:
        envelopes = self.envelopes
        if envelopes is None:
            raise RuntimeError("call reset() with the initial measurement before torque()")
        kin = self.kinematics.evaluate(q, dq)
        t, f, dq = float(t), float(f), np.ascontiguousarray(dq, dtype=float)
        position_ref, force_ref = self._references(t)
        if self.task.orientation is None:
            e_o, J_o, dJ_o = (
                self._no_orientation,
                self._no_orientation_rows,
                self._no_orientation_rows,
            )
        else:
            e_o, J_o, dJ_o = self.task.orientation.jacobians(
                kin.rotation, kin.jacobian[3:], kin.jacobian_dot[3:], dq
            )
        outside, f_r, dpf_df, robust_gain, condition, clipped = ppc_kernel(
            t,
            kin.jacobian[:3],
            kin.jacobian_dot[:3],
            kin.position,
            dq,
            f,
            position_ref,
            force_ref,
            self._basis,
            self._normal,
            e_o,
            J_o,
            dJ_o,
            envelopes.parameters,
            self._gains,
            self._damping,
            *self._buffers,
        )
        if outside == SINGULAR:
            raise SingularJacobianError(t, q)
        if outside >= 0:
            raise OutsideDomainError(t, envelopes.names[outside], float(self._buffers[2][outside]))
        diagnostics = self._diagnostics
        diagnostics["robust_gain"], diagnostics["condition_number"] = robust_gain, condition
        diagnostics["saturated"] = float(clipped.bit_count())
        return f_r, dpf_df, robust_gain, condition

    def _references(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """p_d, f_d and their derivatives at ``t``, kept for the last few times.

        An implicit solver evaluates the loop many times at the same instants (the stages
        of every Newton iteration, the columns of a difference Jacobian).
        """
        cache = self._reference_cache
        references = cache.get(t)
        if references is None:
            if len(cache) >= 16:
                cache.clear()
            references = cache[t] = (self.task.position.evaluate(t), self.task.force.evaluate(t))
        return references
