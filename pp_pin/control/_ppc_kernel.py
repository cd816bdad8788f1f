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
def pseudo_inverse(J, lam, JJt):
    """J⁺ = Jᵀ W with W = (J Jᵀ + λ² I)⁻¹ (damped for λ > 0), W, and whether W exists.

    ``JJt`` is J Jᵀ. For λ > 0, J J⁺ ≠ I: the error equations (22), (23) then hold only
    approximately (λ² weighs the metre and radian rows alike).
    """
    W, invertible = _inverse(JJt + lam * lam * np.eye(J.shape[0]))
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
    orientation_error,
    orientation_J,
    orientation_dJ,
    envelope,
    gains,
    damping,
    e,
    rho,
    xi,
    eps,
    v_r,
    dq_r,
    ddq_rk,
    s_q,
    u,
):
    """One evaluation of the controller, for m = 3 + k task rows.

    The rows are the two tangent position errors, k orientation errors (k may be 0) and the
    normal-force error. With A the m × nv task matrix [Eᵀ J_v; J_o; nᵀ J_v], the reference
    is v_r = [p_m; o_m; p_f] in task coordinates and q̇_r = A⁺ v_r: for the paper's 3-DOF
    arm A = [E n]ᵀ J and A⁻¹ v_r = J⁻¹ (E p_m + n p_f), Eqs. (16), (24).

    Args:
        t: Time [s].
        J: Position Jacobian J_v (3 × nv).
        dJ: Its time derivative J̇_v.
        p: Tip position [m].
        dq: Joint velocities [rad/s].
        f: Measured normal force [N].
        position_ref: Rows p_d, ṗ_d, p̈_d [m, m/s, m/s²].
        force_ref: Rows f_d, ḟ_d, f̈_d [N, N/s, N/s²] (shape (3, 1)).
        basis: Tangent basis E (3 × 2) of the plane.
        normal: Unit normal n of the plane.
        orientation_error: The k orientation errors e_o [rad] (the desired orientation is
            constant, so ė_o = J_o q̇).
        orientation_J: J_o (k × nv).
        orientation_dJ: J̇_o (k × nv).
        envelope: Rows ρ0, ρ∞, l, lower and upper limit of ξ, scale c; a column per error.
        gains: α, β, ζ_f, ζ_r, λ of the damped pseudo-inverse (0: A⁻¹ or A⁺), the force-rate
            floor c [N/s] of the sampled-data-safe variant (0: the paper's (18)) and the
            saturation margin δ (0: stop when ξ leaves the domain; > 0: evaluate T at ξ
            clipped to δ inside the domain's width).
        damping: Diagonal of D [N m s/rad].
        e: Output: the errors (m).
        rho: Output: ρ(t).
        xi: Output: ξ.
        eps: Output: ε.
        v_r: Output: the reference velocity in task coordinates, Eq. (16).
        dq_r: Output: Eq. (24).
        ddq_rk: Output: Eq. (26).
        s_q: Output: Eq. (25).
        u: Output: Eq. (27).

    Returns:
        (outside, f_r, dpf_df, robust_gain, condition, clipped); ``outside`` is the index of
        the first error outside the domain of T, `SINGULAR` when A is singular, or −1. When
        it is not −1, the outputs are incomplete. ``condition`` is σ_max/σ_min of A;
        ``clipped`` has bit i set when ξ_i was saturated (δ > 0 only).
    """
    rho0, rho_inf, decay = envelope[0], envelope[1], envelope[2]
    lower, upper, scale = envelope[3], envelope[4], envelope[5]
    pd, vd, ad = position_ref[0], position_ref[1], position_ref[2]
    fd, dfd, ddfd = force_ref[0, 0], force_ref[1, 0], force_ref[2, 0]
    k = orientation_error.size
    m = 3 + k  # task rows; the force is the last
    nv = J.shape[1]
    # the task matrix A and its derivative
    A = np.empty((m, nv))
    dA = np.empty((m, nv))
    for j in range(nv):
        for i in range(2):
            A[i, j] = basis[0, i] * J[0, j] + basis[1, i] * J[1, j] + basis[2, i] * J[2, j]
            dA[i, j] = basis[0, i] * dJ[0, j] + basis[1, i] * dJ[1, j] + basis[2, i] * dJ[2, j]
        for i in range(k):
            A[2 + i, j] = orientation_J[i, j]
            dA[2 + i, j] = orientation_dJ[i, j]
        A[m - 1, j] = normal[0] * J[0, j] + normal[1] * J[1, j] + normal[2] * J[2, j]
        dA[m - 1, j] = normal[0] * dJ[0, j] + normal[1] * dJ[1, j] + normal[2] * dJ[2, j]
    motion = _matvec(A, dq)  # Eᵀ ṗ, ė_o, χ̇ along the measured motion
    ref_rate = np.zeros(m)  # desired rates and accelerations, task coordinates
    ref_acc = np.zeros(m)
    tangent_error = _tmatvec(basis, p - pd)
    tangent_vd, tangent_ad = _tmatvec(basis, vd), _tmatvec(basis, ad)
    for i in range(2):
        e[i] = tangent_error[i]
        ref_rate[i], ref_acc[i] = tangent_vd[i], tangent_ad[i]
    for i in range(k):
        e[2 + i] = orientation_error[i]
    e[m - 1] = f - fd
    ref_rate[m - 1], ref_acc[m - 1] = dfd, ddfd
    gain = np.full(m, gains[0])
    gain[m - 1] = gains[1]
    zeta_f, zeta_r, floor_sq = gains[2], gains[3], gains[5] ** 2
    rho_t, drho, ddrho = performance(t, rho0, rho_inf, decay)
    rho[:] = rho_t
    xi[:] = e / rho
    margin, clipped = gains[6], 0
    for i in range(m):
        if not (lower[i] < xi[i] < upper[i]):
            if margin == 0.0 or not np.isfinite(xi[i]):
                return i, 0.0, 0.0, 0.0, 0.0, 0
        width = margin * (upper[i] - lower[i])
        if margin > 0.0 and not (lower[i] + width <= xi[i] <= upper[i] - width):
            xi[i] = min(max(xi[i], lower[i] + width), upper[i] - width)
            clipped |= 1 << i
    T, dT, ddT = transformation(xi, lower, upper, scale)  # T(ξ), T'(ξ), T''(ξ)
    eps[:] = T
    theta = dT / rho  # ϑ_T, Eq. (4)
    g = eps / dT  # ε/(ρ ϑ) = T/T'
    dg = 1.0 - eps * ddT / dT**2  # d(T/T')/dξ
    rate = drho / rho
    feedback = rate * e - gain * rho * g  # (ρ̇/ρ) e − γ ϑ⁻¹ ε
    d_feedback_de = rate - gain * dg
    d_feedback_dt = (ddrho / rho - rate**2) * e - gain * drho * (g - xi * dg)
    # Eq. (17) for every motion row, and its total derivative along the measured motion
    dv_r = np.empty(m)
    for i in range(m - 1):
        v_r[i] = ref_rate[i] + feedback[i]
        dv_r[i] = ref_acc[i] + d_feedback_dt[i] + d_feedback_de[i] * (motion[i] - ref_rate[i])
    # Eqs. (19), (18) and their partial derivatives at fixed f and at fixed t
    i = m - 1
    f_r = dfd + feedback[i]
    df_r_dt = ddfd + d_feedback_dt[i] - d_feedback_de[i] * dfd
    df_r_df = d_feedback_de[i]
    th, ep, r_f = theta[i], eps[i], rho[i]
    dxi_dt = -dfd / r_f - xi[i] * rate[i]
    dth_dt = ddT[i] * dxi_dt / r_f - th * rate[i]
    dth_df = ddT[i] / r_f**2
    rate_sq = f_r**2 + floor_sq  # ḟ_r² (18), or ḟ_r² + c² (sampled-data-safe variant)
    v_r[i] = -zeta_f * th * rate_sq * ep  # p_f
    dv_r[i] = -zeta_f * (  # ∂p_f/∂t
        dth_dt * rate_sq * ep + 2.0 * th * f_r * df_r_dt * ep + th * rate_sq * dT[i] * dxi_dt
    )
    dpf_df = -zeta_f * (dth_df * rate_sq * ep + 2.0 * th * f_r * df_r_df * ep + th**2 * rate_sq)
    # Eqs. (24)–(26)
    AAt = _gram(A, A)
    eigenvalues = np.linalg.eigvalsh(AAt)
    norm_A_sq = eigenvalues[-1]  # ‖A‖₂² (= ‖J‖₂² for the paper's arm)
    condition = np.sqrt(eigenvalues[-1] / eigenvalues[0]) if eigenvalues[0] > 0 else np.inf
    lam = gains[4]
    if m == nv and lam == 0.0:
        A_inv, invertible = _inverse(A)  # A⁻¹ (24)
        if not invertible:
            return SINGULAR, 0.0, 0.0, 0.0, condition, clipped
        dq_r[:] = _matvec(A_inv, v_r)
        dA_inv_v_r = -_matvec(A_inv, _matvec(dA, dq_r))  # −A⁻¹ Ȧ A⁻¹ v_r (26)
    else:
        A_inv, W, invertible = pseudo_inverse(A, lam, AAt)
        if not invertible:
            return SINGULAR, 0.0, 0.0, 0.0, condition, clipped
        dq_r[:] = _matvec(A_inv, v_r)
        dA_inv_v_r = pseudo_inverse_rate(A, dA, A_inv, W, v_r)
    s_q[:] = dq - dq_r
    ddq_rk[:] = dA_inv_v_r + _matvec(A_inv, dv_r)
    # Eq. (28)
    A_f = A[m - 1]  # Jᵀ n, the force row
    chi_dot = motion[m - 1]
    unknown = A_inv[:, m - 1] * (dpf_df * chi_dot)
    nn = A_f @ A_f
    robust_gain = zeta_r * (
        nn * (th * ep) ** 2
        + ddq_rk @ ddq_rk
        + unknown @ unknown
        + (dq @ dq) * (dq_r @ dq_r + 1.0)
        + nn * rho0[m - 1] ** 2
        + norm_A_sq
        + 1.0
    )
    # Eq. (27)
    motion_force = theta[: m - 1] * eps[: m - 1]
    u[:] = -_tmatvec(A[: m - 1], motion_force) + A_f * fd - (damping + robust_gain) * s_q
    return -1, f_r, dpf_df, robust_gain, condition, clipped
