"""The model-free prescribed-performance force/position controller, Eqs. (16)–(19), (24)–(28)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..exceptions import InfeasibleSpecificationError, OutsideDomainError
from ..kinematics import KinematicModel
from ..performance import EnvelopeSet
from ..task import ForcePositionTask
from .controller import Controller


@dataclass(frozen=True)
class PPCGains:
    """Gains of the controller; the paper's claim is that they only set the torque level.

    Attributes:
        alpha: α > 0, position error decay in (17) [1/s].
        beta: β > 0, force error decay in (19) [1/s].
        zeta_f: ζ_f > 0, force-loop gain in (18).
        zeta_r: ζ_r > 0, robustifying gain in (28).
        damping: D ≻ 0 in (27), a scalar (D = d I) or one entry per joint [N m s/rad].
    """

    alpha: float
    beta: float
    zeta_f: float
    zeta_r: float
    damping: float | tuple[float, ...]

    def __post_init__(self) -> None:
        for name in ("alpha", "beta", "zeta_f", "zeta_r"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise InfeasibleSpecificationError(f"gain {name} must be > 0, got {value!r}")
        damping = np.atleast_1d(np.asarray(self.damping, dtype=float))
        if damping.ndim != 1 or not np.all(np.isfinite(damping)) or not np.all(damping > 0):
            raise InfeasibleSpecificationError(
                f"gain damping D must be positive (scalar or per joint), got {self.damping!r}")

    @classmethod
    def paper(cls) -> PPCGains:
        """The gains of the paper's Section V: α = β = 5, ζ_f = 0.5, ζ_r = 1, D = 5 I."""
        return cls(alpha=5.0, beta=5.0, zeta_f=0.5, zeta_r=1.0, damping=5.0)


class PPCSignals(NamedTuple):
    """Every intermediate quantity of one controller evaluation (one entry per error: x, y, f).

    Attributes:
        error: e = [e_p; e_f] [m, N].
        rho: ρ(t) [m, N].
        xi: ξ = e/ρ.
        epsilon: ε = T(ξ).
        reference_velocity: p_r, Eq. (16) [m/s].
        force_rate: ḟ_r, Eq. (19) [N/s].
        dq_r: q̇_r, Eq. (24) [rad/s].
        ddq_rk: The computable reference acceleration q̈_rk, Eq. (26) [rad/s²].
        dpf_df: ∂p_f/∂f, which multiplies the unknown stiffness in q̈_r [m/(N s)].
        s_q: q̇ − q̇_r, Eq. (25) [rad/s].
        robust_gain: The bracket of Eq. (28) times ζ_r.
        torque: u, Eq. (27) [N m].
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


class PrescribedPerformanceController(Controller):
    """The controller of Bechlioulis, Doulgeri & Rovithakis (2010), position-only task.

    It is model-free by construction: it holds a `KinematicModel` (a Pinocchio model with
    every inertia zeroed), the task and the gains, and reads q, q̇ and the measured normal
    force. The envelope sides are chosen in `reset` from the initial errors.

    Args:
        kinematics: The kinematics view of the arm.
        task: The force/position task.
        gains: The controller gains.
    """

    def __init__(self, kinematics: KinematicModel, task: ForcePositionTask, gains: PPCGains):
        if kinematics.nv != 3:
            raise InfeasibleSpecificationError(
                f"the position-only task has dimension 3 but the arm has {kinematics.nv} "
                "joints; this controller needs a square Jacobian (nv = 3)")
        damping = np.broadcast_to(np.atleast_1d(gains.damping), (kinematics.nv,))
        self.kinematics, self.task, self.gains = kinematics, task, gains
        self._damping = damping.astype(float).copy()
        self._gain = np.array([gains.alpha, gains.alpha, gains.beta])
        self._basis = np.asarray(task.plane.basis)
        self._normal = np.asarray(task.plane.normal)
        self.envelopes: EnvelopeSet | None = None

    def reset(self, q: np.ndarray, dq: np.ndarray, f: float, horizon: float) -> None:
        """Bind the envelopes to the sides of e(0) and check them (see `ForcePositionTask.bind`)."""
        p0 = self.kinematics.evaluate(q, dq).position
        self.envelopes = self.task.bind(p0, f, horizon)

    def torque(self, t: float, q: np.ndarray, dq: np.ndarray, f: float) -> np.ndarray:
        """Eq. (27). Raises `OutsideDomainError` when ξ leaves the domain of T."""
        return self.signals(t, q, dq, f).torque

    def signals(self, t: float, q: np.ndarray, dq: np.ndarray, f: float) -> PPCSignals:
        """Evaluate Eqs. (16)–(19), (24)–(28) at one measurement."""
        envelopes = self.envelopes
        if envelopes is None:
            raise RuntimeError("call reset() with the initial measurement before torque()")
        E, n, gain = self._basis, self._normal, self._gain
        kin = self.kinematics.evaluate(q, dq)
        J = kin.jacobian[:3]
        dp = J @ dq
        pd, vd, ad = self.task.position.evaluate(t)
        (fd,), (dfd,), (ddfd,) = self.task.force.evaluate(t)
        e = np.empty(3)
        e[:2] = E.T @ (kin.position - pd)
        e[2] = f - fd
        rho, drho, ddrho = envelopes.rho(t)
        xi = e / rho
        inside = envelopes.inside(xi)
        if not inside.all():
            i = int(np.argmin(inside))
            raise OutsideDomainError(t, envelopes.names[i], float(xi[i]))
        eps, dT, ddT = envelopes.transform(xi)
        theta = dT / rho                                   # ϑ_T (4)
        g = eps / dT                                       # ε/(ρϑ) = T/T'
        dg = 1.0 - eps * ddT / dT**2                       # d(T/T')/dξ
        rate = drho / rho
        feedback = rate * e - gain * rho * g               # (ρ̇/ρ)e − γ ϑ⁻¹ε
        d_feedback_de = rate - gain * dg                   # ∂/∂e of the feedback
        d_feedback_dt = (ddrho / rho - rate**2) * e - gain * drho * (g - xi * dg)
        # (17) and its total derivative along the measured motion
        p_m = E.T @ vd + feedback[:2]
        dp_m = E.T @ ad + d_feedback_dt[:2] + d_feedback_de[:2] * (E.T @ (dp - vd))
        # (19), (18) and their partial derivatives at fixed f and at fixed t
        f_r = dfd + feedback[2]
        df_r_dt = ddfd + d_feedback_dt[2] - d_feedback_de[2] * dfd
        df_r_df = d_feedback_de[2]
        zf, th, ep, r_f = self.gains.zeta_f, theta[2], eps[2], rho[2]
        dxi_dt = -dfd / r_f - xi[2] * rate[2]
        dth_dt = ddT[2] * dxi_dt / r_f - th * rate[2]
        dth_df = ddT[2] / r_f**2
        p_f = -zf * th * f_r**2 * ep
        dpf_dt = -zf * (dth_dt * f_r**2 * ep + 2 * th * f_r * df_r_dt * ep
                        + th * f_r**2 * dT[2] * dxi_dt)
        dpf_df = -zf * (dth_df * f_r**2 * ep + 2 * th * f_r * df_r_df * ep + th**2 * f_r**2)
        # (16), (24)–(26)
        p_r = E @ p_m + n * p_f
        J_inv = np.linalg.inv(J)
        dq_r = J_inv @ p_r
        s_q = dq - dq_r
        ddq_rk = J_inv @ (E @ dp_m + n * dpf_dt - kin.jacobian_dot[:3] @ dq_r)
        # (28)
        Jt_n = J.T @ n
        chi_dot = n @ dp
        unknown_direction = (J_inv @ n) * (dpf_df * chi_dot)
        robust_gain = self.gains.zeta_r * (
            (Jt_n @ Jt_n) * (th * ep) ** 2 + ddq_rk @ ddq_rk
            + unknown_direction @ unknown_direction + (dq @ dq) * (dq_r @ dq_r + 1.0)
            + (Jt_n @ Jt_n) * envelopes.rho0[2] ** 2 + np.linalg.norm(J, 2) ** 2 + 1.0)
        # (27)
        u = (-J.T @ (E @ (theta[:2] * eps[:2])) + Jt_n * fd - self._damping * s_q
             - robust_gain * s_q)
        return PPCSignals(e, rho, xi, eps, p_r, f_r, dq_r, ddq_rk, dpf_df, s_q, robust_gain, u)
