"""The velocity gain D: the ladders that screen it, and lowering it on a joint that rang."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np
import scipy.linalg

from .candidate import Candidate
from .screen import Screen
from .trial_run import Trial

TWIN_LEVELS = (0.2, 0.4, 0.7, 1.0, 1.4)  # the twin's ladder of D: T_s λ_max(M⁻¹D) along
# the task's path, D_j ∝ M_jj(q0)
DATASHEET_LEVELS = (0.125, 0.25, 0.5, 1.0)  # D_j / (τ_max,j / θ̇_max,j), the model-free ladder
DRIFT_SPEED = 0.1  # twin: D_j ≥ r_j / (this × θ̇_max,j) for the unbalanced torque r
SLOWER = 4.0  # a joint that crossed its velocity limit: its velocity gain divided by this


def _speed_limits(screen: Screen) -> np.ndarray:
    """θ̇_max,j [rad/s] (π rad/s where the URDF gives none)."""
    velocity = screen.setup.robot.velocity_limit
    return np.where((velocity > 0) & np.isfinite(velocity), velocity, math.pi)


def _datasheet_damping(screen: Screen) -> np.ndarray:
    """τ_max,j / θ̇_max,j [N m s/rad]."""
    return screen.effort / _speed_limits(screen)


def damping_of(screen: Screen, level: float, shape: np.ndarray | None = None) -> tuple[float, ...]:
    """D of one ladder level.

    Twin: D ∝ ``shape``, balanced (`balanced`) so that T_s λ_max(M⁻¹D) = ``level`` at the
    worst point of the path, and never below what holds the unbalanced torque's drift
    (`DRIFT_SPEED`); model-free: ``level`` × the datasheet ratio τ_max/θ̇_max.
    """
    if screen.twin:
        speed = _speed_limits(screen)
        residual = np.abs(screen.holding - screen.drive_torque)
        values = np.maximum(balanced(screen, shape, level), residual / (DRIFT_SPEED * speed))
    else:
        values = level * _datasheet_damping(screen)
    return tuple(float(f"{v:.3g}") for v in values)


def balanced(screen: Screen, shape: np.ndarray, level: float, iterations: int = 30) -> np.ndarray:
    """D ∝ ``shape`` per joint, lowered only on the joints of the modes that exceed ``level``.

    A uniform scaling lets the lightest coupled mode (two nearly coaxial wrist joints, say)
    set every joint's D; here each iteration finds the worst mode v of D v = λ M v along the
    path and lowers each D_j by (level / (T_s λ))^(p_j), p_j the joint's share of that mode's
    M-weighted energy (the largest share 1), until T_s λ_max ≤ level.
    """
    shape = np.asarray(shape, float)
    D = level * shape / np.max(shape / (np.diag(screen.plant.mass) / screen.period))
    for _ in range(iterations):
        gains = [scipy.linalg.eigh(np.diag(D), m) for m in screen.path_masses]
        worst = int(np.argmax([g[0][-1] for g in gains]))
        rate, mode = gains[worst][0][-1], gains[worst][1][:, -1]
        ratio = level / (screen.period * rate)
        if ratio >= 0.98:
            break
        share = mode**2 * np.diag(screen.path_masses[worst])
        D = D * ratio ** (share / share.max())
    return D


def damping_shapes(screen: Screen, own: Candidate) -> dict[str, np.ndarray]:
    """The twin's shapes of D across the joints (each is scaled to a path loop gain).

    - "critical": each joint's critical damping under the PPC's own stiffness,
      2 √(K_jj M_jj) (K from `Screen.joint_stiffness`), plus M_jj/T_s × 1 % for the joints
      no row holds (the null space, a free tool axis);
    - "inertia": M_jj/T_s, the same loop gain T_s D_j/M_jj on every joint.
    """
    mass = np.diag(screen.plant.mass)
    return {
        "critical": 2.0 * np.sqrt(screen.joint_stiffness(own) * mass) + 0.01 * mass / screen.period,
        "inertia": mass / screen.period,
    }


def slower(candidate: Candidate, trial: Trial, names: Sequence[str]) -> Candidate:
    """The candidate with a lower velocity gain on the joints that crossed their speed limit.

    A joint's gain on s_q is D_j + r (r: the robustifying gain of (28), the same on every
    joint); whichever part was the larger in the run is divided by `SLOWER`: ζ_r when r
    outgrew D_j (r grows with the errors, the speeds and the references' rates; the
    lightest joint rings first), D_j otherwise. Uses only what the run measured.
    """
    fast = [names.index(j) for j in trial.too_fast]
    if trial.robust_gain > min(candidate.damping[i] for i in fast):
        return dataclasses.replace(
            candidate,
            zeta_r=float(f"{candidate.zeta_r / SLOWER:.3g}"),
            label=f"{candidate.label}, ζ_r/{SLOWER:g}",
        )
    damping = tuple(
        float(f"{d / SLOWER:.3g}") if i in fast else d for i, d in enumerate(candidate.damping)
    )
    return dataclasses.replace(
        candidate,
        damping=damping,
        label=f"{candidate.label}, D/{SLOWER:g} on {', '.join(trial.too_fast)}",
    )
