"""The arithmetic of Eqs. (16)–(19), (24)–(28), compiled with numba.

Everything here takes plain arrays and floats: the kinematics and the references are
evaluated by `PrescribedPerformanceController`, which raises when ξ leaves the domain.
Matrices are small (≤ 6 × 7), so explicit loops beat BLAS calls.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..performance.functions import performance, transformation

SINGULAR = -2  # returned instead of an error index when J has no inverse


@njit(cache=True)
def _matvec(a, x):
    out = np.zeros(a.shape[0])
    for i in range(a.shape[0]):
        for j in range(a.shape[1]):
            out[i] += a[i, j] * x[j]
    return out


@njit(cache=True)
def _tmatvec(a, x):
    out = np.zeros(a.shape[1])
    for i in range(a.shape[0]):
        for j in range(a.shape[1]):
            out[j] += a[i, j] * x[i]
    return out


@njit(cache=True)
def _gram(a, b):
    """The product a bᵀ of two matrices with the same number of columns."""
    out = np.zeros((a.shape[0], b.shape[0]))
    for i in range(a.shape[0]):
        for j in range(b.shape[0]):
            for k in range(a.shape[1]):
                out[i, j] += a[i, k] * b[j, k]
    return out


@njit(cache=True)
def _inverse(a):
    """Gauss–Jordan inverse with partial pivoting of a small square matrix.

    Returns the inverse and whether it exists: a pivot below 1e-12 of the largest entry
    counts as singular (the inverse is then not computed).
    """
    n = a.shape[0]
    m = a.copy()
    inv = np.eye(n)
    tiny = 1e-12 * np.abs(a).max()
    for col in range(n):
        pivot = col
        for row in range(col + 1, n):
            if abs(m[row, col]) > abs(m[pivot, col]):
                pivot = row
        if pivot != col:
            for k in range(n):
                m[col, k], m[pivot, k] = m[pivot, k], m[col, k]
                inv[col, k], inv[pivot, k] = inv[pivot, k], inv[col, k]
        d = m[col, col]
        if not abs(d) > tiny:
            return inv, False
        for k in range(n):
            m[col, k] /= d
            inv[col, k] /= d
        for row in range(n):
            if row != col:
                factor = m[row, col]
                for k in range(n):
                    m[row, k] -= factor * m[col, k]
                    inv[row, k] -= factor * inv[col, k]
    return inv, True


@njit(cache=True)
def pseudo_inverse(J, lam):
    """J⁺ = Jᵀ W with W = (J Jᵀ + λ² I)⁻¹ (damped for λ > 0), W, and whether W exists."""
    W, invertible = _inverse(_gram(J, J) + lam * lam * np.eye(J.shape[0]))
    return np.ascontiguousarray(J.T) @ W, W, invertible


@njit(cache=True)
def pseudo_inverse_rate(J, dJ, J_pinv, W, v):
    """d(J⁺)/dt v = J̇ᵀ W v − J⁺ (J̇ Jᵀ + J J̇ᵀ) W v: exact for constant λ.

    For λ = 0 this is spec §4's −J⁺ J̇ J⁺ + (I − J⁺ J) J̇ᵀ (J Jᵀ)⁻¹.
    """
    w = _matvec(W, v)
    dgram = _gram(dJ, J)
    return _tmatvec(dJ, w) - _matvec(J_pinv, _matvec(dgram, w) + _tmatvec(dgram, w))


@njit(cache=True)
def ppc_kernel(
    t,
    J,
    dJ,
    p,
    dq,
    f,
    position_ref,
    force_ref,
    basis,
    normal,
    envelope,
    gains,
    damping,
    e,
    rho,
    xi,
    eps,
    p_r,
    dq_r,
    ddq_rk,
    s_q,
    u,
):
    """One evaluation of the controller.

    Args:
        t: Time [s].
        J: Task Jacobian (3 × nv).
        dJ: Its time derivative J̇.
        p: Tip position [m].
        dq: Joint velocities [rad/s].
        f: Measured normal force [N].
        position_ref: Rows p_d, ṗ_d, p̈_d [m, m/s, m/s²].
        force_ref: Rows f_d, ḟ_d, f̈_d [N, N/s, N/s²] (shape (3, 1)).
        basis: Tangent basis E (3 × 2) of the plane.
        normal: Unit normal n of the plane.
        envelope: Rows ρ0, ρ∞, l, lower and upper limit of ξ, scale c; a column per error.
        gains: α, β, ζ_f, ζ_r, and λ of the damped pseudo-inverse (0: J⁻¹ or J⁺).
        damping: Diagonal of D [N m s/rad].
        e: Output: the errors.
        rho: Output: ρ(t).
        xi: Output: ξ.
        eps: Output: ε.
        p_r: Output: Eq. (16).
        dq_r: Output: Eq. (24).
        ddq_rk: Output: Eq. (26).
        s_q: Output: Eq. (25).
        u: Output: Eq. (27).

    Returns:
        (outside, f_r, dpf_df, robust_gain, condition); ``outside`` is the index of the
        first error outside the domain of T, `SINGULAR` when J is singular, or −1. When it
        is not −1, the outputs are incomplete. ``condition`` is σ_max/σ_min of J.
    """
    rho0, rho_inf, decay = envelope[0], envelope[1], envelope[2]
    lower, upper, scale = envelope[3], envelope[4], envelope[5]
    pd, vd, ad = position_ref[0], position_ref[1], position_ref[2]
    fd, dfd, ddfd = force_ref[0, 0], force_ref[1, 0], force_ref[2, 0]
    gain = np.array([gains[0], gains[0], gains[1]])
    zeta_f, zeta_r = gains[2], gains[3]
    k = rho0.size
    dp = _matvec(J, dq)
    tangent_error = _tmatvec(basis, p - pd)
    e[0], e[1], e[2] = tangent_error[0], tangent_error[1], f - fd
    rho_t, drho, ddrho = performance(t, rho0, rho_inf, decay)
    rho[:] = rho_t
    xi[:] = e / rho
    for i in range(k):
        if not (lower[i] < xi[i] < upper[i]):
            return i, 0.0, 0.0, 0.0, 0.0
    T, dT, ddT = transformation(xi, lower, upper, scale)  # T(ξ), T'(ξ), T''(ξ)
    eps[:] = T
    theta = dT / rho  # ϑ_T, Eq. (4)
    g = eps / dT  # ε/(ρ ϑ) = T/T'
    dg = 1.0 - eps * ddT / dT**2  # d(T/T')/dξ
    rate = drho / rho
    feedback = rate * e - gain * rho * g  # (ρ̇/ρ) e − γ ϑ⁻¹ ε
    d_feedback_de = rate - gain * dg
    d_feedback_dt = (ddrho / rho - rate**2) * e - gain * drho * (g - xi * dg)
    # Eq. (17) and its total derivative along the measured motion
    p_m = _tmatvec(basis, vd)
    p_m[0] += feedback[0]
    p_m[1] += feedback[1]
    tangent_rate = _tmatvec(basis, dp - vd)
    dp_m = _tmatvec(basis, ad)
    for i in range(2):
        dp_m[i] += d_feedback_dt[i] + d_feedback_de[i] * tangent_rate[i]
    # Eqs. (19), (18) and their partial derivatives at fixed f and at fixed t
    f_r = dfd + feedback[2]
    df_r_dt = ddfd + d_feedback_dt[2] - d_feedback_de[2] * dfd
    df_r_df = d_feedback_de[2]
    th, ep, r_f = theta[2], eps[2], rho[2]
    dxi_dt = -dfd / r_f - xi[2] * rate[2]
    dth_dt = ddT[2] * dxi_dt / r_f - th * rate[2]
    dth_df = ddT[2] / r_f**2
    p_f = -zeta_f * th * f_r**2 * ep
    dpf_dt = -zeta_f * (
        dth_dt * f_r**2 * ep + 2.0 * th * f_r * df_r_dt * ep + th * f_r**2 * dT[2] * dxi_dt
    )
    dpf_df = -zeta_f * (dth_df * f_r**2 * ep + 2.0 * th * f_r * df_r_df * ep + th**2 * f_r**2)
    # Eqs. (16), (24)–(26)
    p_r[:] = _matvec(basis, p_m) + normal * p_f
    JJt = _gram(J, J)
    eigenvalues = np.linalg.eigvalsh(JJt)
    norm_J_sq = eigenvalues[-1]  # ‖J‖₂²
    condition = np.sqrt(eigenvalues[-1] / eigenvalues[0]) if eigenvalues[0] > 0 else np.inf
    lam = gains[4]
    if J.shape[0] == J.shape[1] and lam == 0.0:
        J_inv, invertible = _inverse(J)  # J⁻¹ (24)
        if not invertible:
            return SINGULAR, 0.0, 0.0, 0.0, condition
        dq_r[:] = _matvec(J_inv, p_r)
        dJ_inv_p_r = -_matvec(J_inv, _matvec(dJ, dq_r))  # −J⁻¹ J̇ J⁻¹ p_r (26)
    else:
        J_inv, W, invertible = pseudo_inverse(J, lam)
        if not invertible:
            return SINGULAR, 0.0, 0.0, 0.0, condition
        dq_r[:] = _matvec(J_inv, p_r)
        dJ_inv_p_r = pseudo_inverse_rate(J, dJ, J_inv, W, p_r)
    s_q[:] = dq - dq_r
    ddq_rk[:] = dJ_inv_p_r + _matvec(J_inv, _matvec(basis, dp_m) + normal * dpf_dt)
    # Eq. (28)
    Jt_n = _tmatvec(J, normal)
    chi_dot = normal @ dp
    unknown = _matvec(J_inv, normal) * (dpf_df * chi_dot)
    nn = Jt_n @ Jt_n
    robust_gain = zeta_r * (
        nn * (th * ep) ** 2
        + ddq_rk @ ddq_rk
        + unknown @ unknown
        + (dq @ dq) * (dq_r @ dq_r + 1.0)
        + nn * rho0[2] ** 2
        + norm_J_sq
        + 1.0
    )
    # Eq. (27)
    position_force = _matvec(basis, theta[:2] * eps[:2])
    u[:] = -_tmatvec(J, position_force) + Jt_n * fd - (damping + robust_gain) * s_q
    return -1, f_r, dpf_df, robust_gain, condition
