"""The physics step of a sampled simulation, from the contact's and the arm's time scales."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from .._linalg import generalized_eigh
from ..dynamics import GroundTruthDynamics

# how far explicit RK4 reaches on the imaginary and the negative real axis (|h λ|)
RK4_IMAGINARY_LIMIT = 2.828
RK4_REAL_LIMIT = 2.785
# advised step / stability limit: ~11 steps per contact oscillation; a decaying (friction,
# damping) mode needs stability, not resolution
OSCILLATION_SAFETY, DECAY_SAFETY = 0.2, 0.5
TINY_SUBSTEPS = 8  # more RK4 steps per control period than this: `StepSizeAdvice.tiny` says why


class StepSizeAdvice(NamedTuple):
    """The plant's fastest time scales at one configuration and the step they allow.

    Attributes:
        normal_inertia: Λ_n = 1/(nᵀ J M⁻¹ Jᵀ n), the arm's inertia along the normal [kg].
        tangent_inertia: The smallest inertia along the plane [kg].
        contact_stiffness: ∂f/∂χ at the given force [N/m].
        contact_frequency: ω = √(∂f/∂χ / Λ_n) [rad/s].
        friction_rate: Friction slope / tangent inertia [1/s].
        joint_damping_rate: λ_max(M⁻¹ (B + F_c/v)) [1/s]: the fastest decay of the joints'
            viscous damping B and of their regularised Coulomb friction, whose slope at
            rest is F_c/v.
        stable_step: Largest step of explicit RK4 that is stable on these modes [s].
        step: The advised physics step: `OSCILLATION_SAFETY` × the contact's limit and
            `DECAY_SAFETY` × the friction's and the joint damping's [s].
        limited_by: The term that sets `step`, with its numbers and where they come from.
        relax: How to lengthen `step` (the scenario keys that set that term).
    """

    normal_inertia: float
    tangent_inertia: float
    contact_stiffness: float
    contact_frequency: float
    friction_rate: float
    joint_damping_rate: float
    stable_step: float
    step: float
    limited_by: str = ""
    relax: str = ""

    def describe(self) -> str:
        """One line for humans."""
        return (
            f"physics step {self.step:.3g} s (RK4 stable below {self.stable_step:.3g} s): "
            f"contact {self.contact_stiffness:.4g} N/m on {self.normal_inertia:.3g} kg "
            f"(omega {self.contact_frequency:.4g} rad/s), friction rate "
            f"{self.friction_rate:.4g} 1/s, joint damping rate {self.joint_damping_rate:.4g} 1/s"
        )

    def substeps(self, control_period: float) -> int:
        """RK4 steps per control period T_s [s] with this step (the simulator's rounding)."""
        return math.ceil(control_period / min(self.step, control_period) - 1e-9)

    def tiny(self, control_period: float) -> str:
        """Why the step costs more than `TINY_SUBSTEPS` RK4 steps per period, or "".

        One line: the step, the term that sets it and how to relax it.
        """
        n = self.substeps(control_period)
        if n <= TINY_SUBSTEPS:
            return ""
        return (
            f"the physics step {self.step:.3g} s takes {n} RK4 steps per {control_period:g} s "
            f"control period (each run costs ~{n}x one step per period): it is set by the "
            f"{self.limited_by}; {self.relax}"
        )


def advise_step(dynamics: GroundTruthDynamics, q: np.ndarray, force: float) -> StepSizeAdvice:
    """The advice at joint coordinates q [rad] with normal force ``force`` [N] (plant only).

    Without a contact model only the joints' damping and friction set it (the contact's
    entries are NaN, its rates 0).
    """
    contact = dynamics.contact
    mass = dynamics.mass_matrix(q)
    normal_inertia = tangent_inertia = stiffness = omega = math.nan
    friction_rate = slope = 0.0
    if contact is not None:
        model, data = dynamics.model, dynamics.data
        frame = dynamics.robot.tip_frame_id
        pin.computeJointJacobians(model, data, dynamics.coordinates.configuration(q))
        pin.updateFramePlacements(model, data)
        J = pin.getFrameJacobian(model, data, frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[:3]
        mobility = J @ np.linalg.solve(mass, J.T)  # Λ⁻¹
        n, E = contact.plane.normal, contact.plane.basis
        normal_inertia = 1.0 / float(n @ mobility @ n)
        tangent_inertia = 1.0 / float(np.linalg.eigvalsh(E.T @ mobility @ E)[-1])
        law = contact.normal_law
        stiffness = law.stiffness(law.penetration(force)) if force > 0 else 0.0
        omega = math.sqrt(stiffness / normal_inertia)
        slope = contact.friction.slope(force) if contact.friction is not None else 0.0
        friction_rate = slope / tangent_inertia
    joints = np.diag(dynamics.joint_damping + dynamics.friction_slope())
    rates, modes = generalized_eigh(joints, mass)
    damping_rate = float(rates[-1])
    limits = [
        RK4_IMAGINARY_LIMIT / omega if omega > 0 else math.inf,  # NaN > 0 is False
        RK4_REAL_LIMIT / friction_rate if friction_rate > 0 else math.inf,
        RK4_REAL_LIMIT / damping_rate if damping_rate > 0 else math.inf,
    ]
    safety = (OSCILLATION_SAFETY, DECAY_SAFETY, DECAY_SAFETY)
    steps = [s * limit for s, limit in zip(safety, limits)]
    which = int(np.argmin(steps))
    if not math.isfinite(steps[which]):
        cause = ("nothing: no contact, joint damping or friction", "")
    elif which == 0:
        cause = (
            f"contact oscillation omega {omega:.4g} rad/s (stiffness {stiffness:.4g} N/m at "
            f"{force:.3g} N on the arm's normal inertia {normal_inertia:.3g} kg)",
            "a softer contact (contact.normal_force.stiffness) lengthens it",
        )
    elif which == 1:
        cause = (
            f"contact friction rate {friction_rate:.4g} 1/s (slope {slope:.4g} N s/m of the "
            f"regularised friction on the tangent inertia {tangent_inertia:.3g} kg)",
            "raise contact.friction.slip_velocity (its tanh regularisation; the slope is "
            "mu f / slip_velocity) or lower contact.friction.mu"
            if hasattr(contact.friction, "slip_velocity")
            else "lower contact.friction.coefficient",
        )
    else:
        cause = _joint_damping_cause(dynamics, mass, damping_rate, modes[:, -1])
    return StepSizeAdvice(
        normal_inertia,
        tangent_inertia,
        stiffness,
        omega,
        friction_rate,
        damping_rate,
        min(limits),
        steps[which],
        *cause,
    )


def _joint_damping_cause(
    dynamics: GroundTruthDynamics, mass: np.ndarray, rate: float, mode: np.ndarray
) -> tuple[str, str]:
    """What makes λ_max(M⁻¹(B + F_c/v)) large: B or F_c/v, on which joint, how to relax it."""
    j = int(np.argmax(np.abs(mode)))
    name = dynamics.robot.joint_names[j]
    damping, slope = dynamics.joint_damping[j], dynamics.friction_slope()[j]
    where = f"joint {name!r} (M_jj {mass[j, j]:.3g} kg m^2)"
    if slope >= damping:
        return (
            f"joint damping rate {rate:.4g} 1/s from the joint friction's slope F_c/v = "
            f"{slope:.4g} N m s/rad (F_c {dynamics.joint_friction[j]:.3g} N m, "
            f"robot.friction_velocity v = {dynamics.friction_velocity:g} rad/s) on {where}",
            "raise robot.friction_velocity (the slope is F_c/v), or lower the URDF's "
            "<dynamics friction>",
        )
    return (
        f"joint damping rate {rate:.4g} 1/s from the joint damping B = {damping:.4g} N m s/rad "
        f"on {where}",
        "lower robot.joint_damping (default: the URDF's <dynamics damping>)",
    )
