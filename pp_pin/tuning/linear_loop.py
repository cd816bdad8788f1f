"""The sampled closed loop linearised at one state: plant, zero-order hold, sensors, feedback.

Around a state x = (θ, θ̇) the plant ẋ = F(x, τ) is linear, δẋ = A δx + B δτ (A by central
differences of the ground-truth acceleration, contact and friction included; B = [0; M⁻¹]).
Held over one control period T_s, it becomes the exact discrete map δx_{k+1} = Φ δx_k + Γ δτ_k
with Φ = e^{A T_s} and Γ = ∫₀^{T_s} e^{A s} ds B. The torque at t_k is the controller's (and
the drives' compensation) at the measurements of t_k, linearised the same way:
δτ_k = K_θ δθ_m + K_θ̇ δθ̇_m + K_f δf_m. The force channel's first-order filter and latency
and a differenced velocity add states; `LinearLoop` holds the closed-loop transition matrix
of all of them, whose eigenvalues decide the linearised loop's stability.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np
import scipy.linalg

from .._compiled import native
from ..dynamics import GroundTruthDynamics
from ..sensors import Sensors

STABLE = 1.0 + 1e-7  # a spectral radius up to this counts as stable (a pure integrator is 1)
MARGIN_MAX = 64.0  # the gain margin is searched up to this factor
STATE_STEP = 1e-7  # central-difference step on θ [rad] and θ̇ [rad/s]


class PlantJacobians(NamedTuple):
    """δẋ = A δx + B δτ at one state, and where that state's acceleration is.

    Attributes:
        A: ∂ẋ/∂x (2 nv × 2 nv), x = (θ, θ̇).
        B: ∂ẋ/∂τ = [0; M⁻¹] (2 nv × nv).
        mass: M(θ) [kg m²].
        force_row: ∂f/∂x of the true normal force [N/rad, N s/rad] (zeros without contact).
        drift: ẋ at the state under the given torque: what a constant disturbance does.
    """

    A: np.ndarray
    B: np.ndarray
    mass: np.ndarray
    force_row: np.ndarray
    drift: np.ndarray


def plant_jacobians(
    dynamics: GroundTruthDynamics, q: np.ndarray, dq: np.ndarray, torque: np.ndarray
) -> PlantJacobians:
    """The plant linearised at (θ [rad], θ̇ [rad/s]) under the motor torque ``torque`` [N m]."""
    dyn = dynamics.clone()
    nv = q.size

    def acceleration(x: np.ndarray) -> tuple[np.ndarray, float]:
        state = dyn.contact_state(x[:nv], x[nv:])
        force = 0.0 if state is None else state.normal_force
        return dyn.acceleration(x[:nv], x[nv:], torque, state), force

    x0 = np.concatenate([q, dq])
    a0, _ = acceleration(x0)
    A = np.zeros((2 * nv, 2 * nv))
    A[:nv, nv:] = np.eye(nv)
    force_row = np.zeros(2 * nv)
    for i in range(2 * nv):
        step = np.zeros(2 * nv)
        step[i] = STATE_STEP
        (a_plus, f_plus), (a_minus, f_minus) = acceleration(x0 + step), acceleration(x0 - step)
        A[nv:, i] = (a_plus - a_minus) / (2 * STATE_STEP)
        force_row[i] = (f_plus - f_minus) / (2 * STATE_STEP)
    mass = dyn.mass_matrix(q)
    B = np.vstack([np.zeros((nv, nv)), np.linalg.inv(mass)])
    return PlantJacobians(A, B, mass, force_row, np.concatenate([dq, a0]))


def zero_order_hold(A: np.ndarray, B: np.ndarray, period: float) -> tuple[np.ndarray, np.ndarray]:
    """Φ = e^{A T}, Γ = ∫₀^T e^{A s} ds B: the exact map of ẋ = A x + B u with u held over T [s]."""
    n, m = B.shape
    block = np.zeros((n + m, n + m))
    block[:n, :n], block[:n, n:] = A, B
    exponential = scipy.linalg.expm(block * period)
    return exponential[:n, :n], exponential[:n, n:]


class FeedbackJacobians(NamedTuple):
    """δτ = K_q δθ_m + K_dq δθ̇_m + K_f δf_m of a torque law at one measurement.

    Attributes:
        K_q: ∂τ/∂θ_m [N m/rad].
        K_dq: ∂τ/∂θ̇_m [N m s/rad].
        K_f: ∂τ/∂f_m [N m/N].
        torque: The torque at the measurement [N m].
    """

    K_q: np.ndarray
    K_dq: np.ndarray
    K_f: np.ndarray
    torque: np.ndarray


def feedback_jacobians(
    torque: Callable[[np.ndarray, np.ndarray, float], np.ndarray],
    q: np.ndarray,
    dq: np.ndarray,
    f: float,
    force_step: float,
    state_step: float = STATE_STEP,
) -> FeedbackJacobians:
    """Central differences of ``torque(θ_m, θ̇_m, f_m)`` [N m] at one measurement.

    Args:
        torque: The torque law (the controller's command plus the drives' compensation).
        q: Measured joint positions [rad].
        dq: Measured joint velocities [rad/s].
        f: Measured normal force [N].
        force_step: The step on f [N] (small against the force envelope).
        state_step: The step on θ [rad] and θ̇ [rad/s].
    """
    nv = q.size
    K_q, K_dq = np.zeros((nv, nv)), np.zeros((nv, nv))
    for i in range(nv):
        e = np.zeros(nv)
        e[i] = state_step
        K_q[:, i] = (torque(q + e, dq, f) - torque(q - e, dq, f)) / (2 * state_step)
        K_dq[:, i] = (torque(q, dq + e, f) - torque(q, dq - e, f)) / (2 * state_step)
    K_f = (torque(q, dq, f + force_step) - torque(q, dq, f - force_step)) / (2 * force_step)
    return FeedbackJacobians(K_q, K_dq, K_f, torque(q, dq, f))


class LoopModel(NamedTuple):
    """The closed loop's discrete state-space model z_{k+1} = (P + κ Q) z_k.

    Attributes:
        plant: P: the loop with the drives' compensation but no controller feedback.
        feedback: Q: the controller's feedback, scaled by κ (κ = 1: the loop as built).
        output: The rows of z that are x = (θ, θ̇) (the first 2 nv).
        torque: G with δτ_k = G z_k (compensation included, κ = 1).
        noise: N with z_{k+1} += N w_k for the sensor noises w = (θ, θ̇, f) (unit std).
        noise_torque: H with δτ_k += H w_k.
    """

    plant: np.ndarray
    feedback: np.ndarray
    output: slice
    torque: np.ndarray
    noise: np.ndarray
    noise_torque: np.ndarray


def loop_model(
    jacobians: PlantJacobians,
    controller: FeedbackJacobians,
    compensation: FeedbackJacobians | None,
    period: float,
    sensors: Sensors,
    hold: tuple[np.ndarray, np.ndarray] | None = None,
) -> LoopModel:
    """Assemble the closed loop of the sampled simulator, linearised.

    The states are z = (δθ, δθ̇, the force filter's last outputs y_{k−1}…, δθ_{k−1} for a
    differenced velocity). The force channel is y_k = y_{k−1} + a (f_k − y_{k−1}),
    delivered ``latency`` samples later (`pp_pin.sensors.ForceSensor`). ``hold`` is
    (Φ, Γ) of `zero_order_hold` if already computed.
    """
    nv = controller.K_q.shape[0]
    n_x = 2 * nv
    force = sensors.force
    a = native.low_pass_gain(force.cutoff_frequency, period)
    latency = force.latency
    n_b = max(latency, 1)  # buffer[j] = y_{k-1-j}
    differenced = sensors.encoders.velocity == "difference"
    n_z = n_x + n_b + (nv if differenced else 0)
    b0 = n_x  # index of the force buffer
    p0 = n_x + n_b  # index of θ_{k-1}
    Phi, Gamma = hold or zero_order_hold(jacobians.A, jacobians.B, period)
    C = jacobians.force_row

    # the measurements as rows over z: θ_m, θ̇_m, f_m (delivered), and their noise inputs
    theta = np.zeros((nv, n_z))
    theta[:, :nv] = np.eye(nv)
    rate = np.zeros((nv, n_z))
    noise_rate = np.zeros((nv, 2 * nv + 1))  # θ̇_m's response to (θ noise, θ̇ noise, f noise)
    if differenced:
        rate[:, :nv] = np.eye(nv) / period
        rate[:, p0 : p0 + nv] = -np.eye(nv) / period
        noise_rate[:, :nv] = np.eye(nv) / period
    else:
        rate[:, nv:n_x] = np.eye(nv)
        noise_rate[:, nv : 2 * nv] = np.eye(nv)
    filtered = np.zeros(n_z)  # y_k over z
    filtered[:n_x] = a * C
    filtered[b0] = 1.0 - a
    delivered = filtered.copy() if latency == 0 else np.eye(n_z)[b0 + latency - 1]
    noise_force = np.zeros(2 * nv + 1)
    if latency == 0:
        noise_force[-1] = a

    def torque_rows(law: FeedbackJacobians | None) -> tuple[np.ndarray, np.ndarray]:
        if law is None:
            return np.zeros((nv, n_z)), np.zeros((nv, 2 * nv + 1))
        rows = law.K_q @ theta + law.K_dq @ rate + np.outer(law.K_f, delivered)
        noise = law.K_dq @ noise_rate + np.outer(law.K_f, noise_force)
        noise[:, :nv] += law.K_q
        return rows, noise

    G_c, H_c = torque_rows(controller)
    G_d, H_d = torque_rows(compensation)
    transition = np.zeros((n_z, n_z))
    transition[:n_x, :n_x] = Phi
    transition[b0] = filtered  # buffer'[0] = y_k
    for j in range(1, n_b):
        transition[b0 + j, b0 + j - 1] = 1.0
    if differenced:
        transition[p0 : p0 + nv, :nv] = np.eye(nv)
    plant = transition.copy()
    plant[:n_x] += Gamma @ G_d
    feedback = np.zeros_like(transition)
    feedback[:n_x] = Gamma @ G_c
    noise = np.zeros((n_z, 2 * nv + 1))
    noise[:n_x] = Gamma @ (H_c + H_d)
    noise[b0, -1] = a
    return LoopModel(plant, feedback, slice(0, n_x), G_c + G_d, noise, H_c + H_d)


def spectral_radius(matrix: np.ndarray) -> float:
    """The spectral radius max |λ| of a square matrix."""
    return float(np.abs(np.linalg.eigvals(matrix)).max())


def gain_margin(model: LoopModel, stable: float = STABLE, iterations: int = 8) -> float:
    """The factor κ ≥ 1 on the controller's feedback at which the sampled loop oscillates away.

    The modes that count are those a sampled feedback destabilises as its gain grows: the
    eigenvalues with a negative real part (z → −1: the loop overshoots every period). A
    slow real mode above 1 (an arm falling under gravity without the position feedback)
    is not a gain-margin matter. 0 when such a mode is outside ``stable`` as built (κ = 1);
    `MARGIN_MAX` when none is up to there; otherwise found by geometric bisection.
    """
    limit = stable

    def stable(kappa: float) -> bool:
        z = np.linalg.eigvals(model.plant + kappa * model.feedback)
        fast = z[z.real < 0]
        return not fast.size or float(np.abs(fast).max()) <= limit

    low, high = 1.0, MARGIN_MAX
    if not stable(low):
        return 0.0
    if stable(high):
        return high
    for _ in range(iterations):
        middle = math.sqrt(low * high)
        if stable(middle):
            low = middle
        else:
            high = middle
    return math.sqrt(low * high)


def velocity_loop_gain(mass: np.ndarray, K_dq: np.ndarray, period: float) -> float:
    """T_s λ_max(M⁻¹ K) for the velocity gain K = −∂τ/∂θ̇ (its symmetric part).

    The sampled loop's own check (`native.loop_gain_ratio`).
    """
    gain = -0.5 * (K_dq + K_dq.T)
    return native.loop_gain_ratio(period, gain, np.asarray(mass, dtype=float))


def steady_state(model: LoopModel, drift: np.ndarray, integral: np.ndarray) -> np.ndarray:
    """The offset δz_ss the closed loop settles at under the plant's constant drift ẋ₀.

    The drift (what the held torque leaves unbalanced, e.g. an unknown payload's weight)
    enters each period as ``integral`` ẋ₀ with ``integral`` = ∫₀^T e^{A s} ds (the Γ of
    `zero_order_hold` for B = I); the offset solves (I − A_cl) δz = w in the least-squares
    sense (a null-space joint without stiffness is an integrator).
    """
    n_x = drift.size
    w = np.zeros(model.plant.shape[0])
    w[:n_x] = integral @ drift
    closed = model.plant + model.feedback
    return np.linalg.lstsq(np.eye(closed.shape[0]) - closed, w, rcond=None)[0]


def noise_covariance(model: LoopModel, stds: np.ndarray, samples: int) -> np.ndarray:
    """The covariance of z after ``samples`` periods of white sensor noise of these stds.

    Σ_N = Σ_{k<N} A_cl^k W A_clᵀ^k by doubling (a stationary covariance need not exist: a
    null-space joint without stiffness integrates the noise, while the task errors stay
    bounded).

    Args:
        model: The loop.
        stds: Standard deviations of (θ noise per joint [rad], θ̇ noise per joint [rad/s],
            f noise [N]).
        samples: N, the number of periods (rounded up to a power of 2).
    """
    power = model.plant + model.feedback
    total = model.noise @ np.diag(np.asarray(stds, float) ** 2) @ model.noise.T
    for _ in range(max(0, math.ceil(math.log2(max(samples, 1))))):
        total = total + power @ total @ power.T
        power = power @ power
        if not np.all(np.isfinite(total)):
            break
    return total
