"""Finite-difference and closed-loop-equation checks of the controller, Eqs. (16)–(28)."""

import dataclasses

import numpy as np
import pytest

from pp_pin import Envelope, ForcePositionTask, Plane, PPCGains, PrescribedPerformanceController
from pp_pin.exceptions import InfeasibleSpecificationError, OutsideDomainError
from pp_pin.kinematics import KinematicModel
from pp_pin.trajectories import Circle, Sinusoid

Q0 = np.array([np.pi / 4, 0.7849, np.pi / 2])
K, N = 5000.0, 1.5  # a contact law for the checks of (23); the controller never sees it


@pytest.fixture()
def controller(paper_setup):
    ctrl = paper_setup.controller
    ctrl.reset(Q0, np.zeros(3), 3.0, 4.0)
    return ctrl


def _states(rng, ctrl, count=6):
    """Admissible measurements near the paper's start, with f > f_d(t), at t in (0.05, 2) s."""
    found = 0
    for _ in range(50 * count):
        t = float(rng.uniform(0.05, 2.0))
        state = (
            t,
            Q0 + rng.normal(scale=0.05, size=3),
            rng.normal(scale=0.5, size=3),
            3 - 2 * np.cos(t) + float(rng.uniform(0.2, 4.0)),
        )
        if _inside(ctrl, *state):
            found += 1
            yield state
            if found == count:
                return
    raise AssertionError(f"only {found} admissible states")


def _inside(ctrl, t, q, dq, f):
    try:
        ctrl.signals(t, q, dq, f)
        return True
    except OutsideDomainError:
        return False


TILT = np.deg2rad(20.0)


@pytest.fixture(params=["table", "tilted", "table, c = 2 N/s"])
def relaxed(request, paper_setup):
    """The paper's controller with wide envelopes (position overshoot M = 0.3, so the side
    matters), on the paper's table or on a plane tilted by 20° (towards x and y); and the
    sampled-data-safe variant (ḟ_r² + c² in (18))."""
    task = paper_setup.task
    plane = task.plane
    gains = PPCGains.paper()
    if request.param.endswith("c = 2 N/s"):
        gains = dataclasses.replace(gains, force_rate_floor=2.0)
    if request.param == "tilted":
        # tilted towards x and y, so that every component of the normal is used
        normal = np.array([np.sin(TILT) * 0.8, np.sin(TILT) * 0.6, -np.cos(TILT)])
        plane = Plane(task.plane.point, normal, tangent=[0.0, 1.0, 0.0])
    position = Envelope(2.0, 1.0, 2.0, 0.3, 0.1)
    wide = ForcePositionTask(
        plane,
        task.position,
        task.force,
        (position, position),
        Envelope(20.0, 10.0, 2.0, 0.0, 0.1),
    )
    ctrl = PrescribedPerformanceController(paper_setup.kinematics, wide, gains)
    ctrl.reset(Q0, np.zeros(3), 3.0, 4.0)
    return ctrl


def test_reference_acceleration_is_the_derivative_at_fixed_force(relaxed, paper_setup, rng):
    """q̈_rk (26) = ∂q̇_r/∂t + ∂q̇_r/∂q q̇: q̇_r's derivative along (t, q(t)) at fixed f."""
    ctrl, h = relaxed, 1e-6
    for t, q, dq, f in _states(rng, ctrl):
        s = ctrl.signals(t, q, dq, f)
        plus = ctrl.signals(t + h, q + h * dq, dq, f).dq_r
        minus = ctrl.signals(t - h, q - h * dq, dq, f).dq_r
        np.testing.assert_allclose(s.ddq_rk, (plus - minus) / (2 * h), rtol=1e-5, atol=1e-6)


def test_force_partial_is_the_unknown_direction(relaxed, paper_setup, rng):
    """∂p_f/∂f: q̇_r(f + h) − q̇_r(f − h) = 2h J⁻¹ n ∂p_f/∂f."""
    ctrl, h = relaxed, 1e-6
    n = ctrl.task.plane.normal
    for t, q, dq, f in _states(rng, ctrl):
        s = ctrl.signals(t, q, dq, f)
        fd = (
            ctrl.signals(t, q, dq, f + h).reference_velocity
            - ctrl.signals(t, q, dq, f - h).reference_velocity
        ) / (2 * h)
        assert fd[-1] == pytest.approx(s.dpf_df, rel=1e-6)  # v_r = [p_m; p_f]
        J = paper_setup.kinematics.evaluate(q, dq).jacobian[:3]
        np.testing.assert_allclose(
            (ctrl.signals(t, q, dq, f + h).dq_r - ctrl.signals(t, q, dq, f - h).dq_r) / (2 * h),
            np.linalg.solve(J, n) * s.dpf_df,
            rtol=1e-6,
            atol=1e-12,
        )


def test_closed_loop_error_equations_22_and_23(relaxed, paper_setup, rng):
    """Along any motion, ε̇_p = ϑ_p Q s_p − α ε_p (22) and ε̇_f of (23), with f = k χ^n."""
    ctrl, h = relaxed, 1e-6
    plane, kin = ctrl.task.plane, paper_setup.kinematics
    g = ctrl.gains

    def force(q):
        chi = plane.signed_distance(kin.tip_position(q)) + 0.05
        assert chi > 0
        return K * chi**N, K * N * chi ** (N - 1)

    checked = 0
    for t, q, dq, _ in _states(rng, ctrl, count=40):
        if plane.signed_distance(kin.tip_position(q)) + 0.05 < 2e-3:
            continue
        f, stiffness = force(q)
        if not _inside(ctrl, t, q, dq, f):
            continue
        checked += 1
        s = ctrl.signals(t, q, dq, f)
        eps_dot = (
            ctrl.signals(t + h, q + h * dq, dq, force(q + h * dq)[0]).epsilon
            - ctrl.signals(t - h, q - h * dq, dq, force(q - h * dq)[0]).epsilon
        ) / (2 * h)
        theta = (ctrl.envelopes.transform(s.xi)[1]) / s.rho
        s_p = kin.evaluate(q, dq).jacobian[:3] @ s.s_q
        np.testing.assert_allclose(
            eps_dot[:2],
            theta[:2] * (plane.basis.T @ s_p) - g.alpha * s.epsilon[:2],
            rtol=1e-5,
            atol=1e-6,
        )
        expected_f = (
            theta[2] * stiffness * (plane.normal @ s_p)
            - g.beta * s.epsilon[2]
            - g.zeta_f
            * stiffness
            * theta[2] ** 2
            * (s.force_rate**2 + g.force_rate_floor**2)
            * s.epsilon[2]
            - theta[2] * s.force_rate
        )
        assert eps_dot[2] == pytest.approx(expected_f, rel=1e-5, abs=1e-5)
    assert checked >= 5


def test_reference_velocity_follows_the_papers_formulas(controller):
    """(16)–(19) written out with the paper's Sec. V transformations (independent of the code)."""
    t, q, dq, f = 0.02, Q0 + [1e-3, -2e-3, 1e-3], np.array([0.3, -0.2, 0.1]), 3.4
    s = controller.signals(t, q, dq, f)
    rho_p = (0.2 * np.sqrt(2) - 1e-6) * np.exp(-5 * t) + 1e-6
    rho_f = (4 - 1e-3) * np.exp(-5 * t) + 1e-3
    drho_p, drho_f = -5 * (rho_p - 1e-6), -5 * (rho_f - 1e-3)

    def T_x(xi):
        return 0.1 * np.log(-(1 + xi) / xi)

    def T_f(xi):
        return 0.1 * np.log(xi / (1 - xi))

    def derivative(T, xi, h=1e-7):
        return (T(xi + h) - T(xi - h)) / (2 * h)

    p = controller.kinematics.evaluate(q, dq).position
    pd, vd, _ = Circle([0.8, 0.8, 0], 0.2, 2 * np.pi, np.pi / 4).evaluate(t)
    (fd,), (dfd,), _ = Sinusoid(3.0, -2.0, 1.0).evaluate(t)
    e = p[:2] - pd[:2]
    theta_p = np.array([derivative(T_x, x) for x in e / rho_p]) / rho_p
    eps_p = T_x(e / rho_p)
    p_m = vd[:2] + drho_p / rho_p * e - 5 * eps_p / theta_p
    e_f = f - fd
    theta_f = derivative(T_f, e_f / rho_f) / rho_f
    eps_f = T_f(e_f / rho_f)
    f_r = dfd + drho_f / rho_f * e_f - 5 * eps_f / theta_f
    p_f = -0.5 * theta_f * f_r**2 * eps_f
    np.testing.assert_allclose(s.reference_velocity, [p_m[0], p_m[1], p_f], rtol=1e-6)
    assert s.force_rate == pytest.approx(f_r, rel=1e-6)


def test_torque_is_equation_27_with_gain_28(relaxed):
    """Re-assemble u from the signals and the Jacobian: u = −JᵀQϑε + Jᵀn f_d − (D + gain) s_q."""
    controller = relaxed
    t, q, dq, f = 0.3, Q0 + [2e-3, 1e-3, -1e-3], np.array([0.1, 0.2, -0.3]), 2.9
    s = controller.signals(t, q, dq, f)
    tip = controller.kinematics.evaluate(q, dq)
    J = tip.jacobian[:3]
    E, n = controller.task.plane.basis, controller.task.plane.normal
    theta = controller.envelopes.transform(s.xi)[1] / s.rho
    fd = 3 - 2 * np.cos(t)
    position_term = -J.T @ E @ (theta[:2] * s.epsilon[:2])
    chi_dot = n @ J @ dq
    bracket = (
        np.linalg.norm(J.T @ n * theta[2] * s.epsilon[2]) ** 2
        + np.linalg.norm(s.ddq_rk) ** 2
        + np.linalg.norm(np.linalg.inv(J) @ n * s.dpf_df * chi_dot) ** 2
        + np.linalg.norm(dq) ** 2 * (np.linalg.norm(s.dq_r) ** 2 + 1)
        + (np.linalg.norm(J.T @ n) * 20.0) ** 2
        + np.linalg.svd(J)[1][0] ** 2
        + 1
    )
    assert s.robust_gain == pytest.approx(1.0 * bracket, rel=1e-12)
    np.testing.assert_allclose(
        s.torque, position_term + J.T @ n * fd - 5 * s.s_q - bracket * s.s_q, rtol=1e-10
    )


def test_outside_the_domain_raises_with_the_signal(controller):
    with pytest.raises(OutsideDomainError, match=r"xi_f = -0.0\d+ outside the domain of T"):
        controller.signals(0.0, Q0, np.zeros(3), 0.95)  # e_f < 0 on the positive side


def test_torque_before_reset_is_an_error(paper_setup):
    with pytest.raises(RuntimeError, match=r"call reset\(\) with the initial measurement"):
        paper_setup.controller.torque(0.0, Q0, np.zeros(3), 3.0)


def test_a_task_larger_than_the_arm_is_an_error(paper_setup):
    from pp_pin import load_robot

    pendulum = load_robot("double_pendulum", "link2")
    with pytest.raises(InfeasibleSpecificationError) as info:
        PrescribedPerformanceController(
            KinematicModel(pendulum.model, "link2"), paper_setup.task, PPCGains.paper()
        )
    assert str(info.value) == ("the task has dimension 3 (x, y, f) but the arm has only 2 joints")


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"alpha": 0.0}, "gain alpha must be > 0, got 0.0"),
        ({"zeta_r": -1.0}, "gain zeta_r must be > 0, got -1.0"),
        ({"damping": (5.0, 0.0, 5.0)}, r"gain damping D must be positive"),
    ],
)
def test_gains_are_validated(kwargs, message):
    values = dict(alpha=5.0, beta=5.0, zeta_f=0.5, zeta_r=1.0, damping=5.0) | kwargs
    with pytest.raises(InfeasibleSpecificationError, match=message):
        PPCGains(**values)


def test_p_m_and_p_f_derivatives_match_finite_differences(relaxed, paper_setup, rng):
    """A q̈_rk + Ȧ q̇_r = [ṗ_m; ∂p_f/∂t] (26), A = [E n]ᵀ J: each part against its own
    difference quotient.

    p_m (17) is differentiated along the motion (t, q(t)); p_f (18) in t at fixed q and f.
    """
    ctrl, h = relaxed, 1e-6
    frame = np.column_stack([ctrl.task.plane.basis, ctrl.task.plane.normal])
    for t, q, dq, f in _states(rng, ctrl):
        s = ctrl.signals(t, q, dq, f)
        tip = paper_setup.kinematics.evaluate(q, dq)
        combined = frame.T @ (tip.jacobian[:3] @ s.ddq_rk + tip.jacobian_dot[:3] @ s.dq_r)
        plus = ctrl.signals(t + h, q + h * dq, dq, f).reference_velocity
        minus = ctrl.signals(t - h, q - h * dq, dq, f).reference_velocity
        np.testing.assert_allclose(combined[:2], (plus - minus)[:2] / (2 * h), rtol=1e-6)
        later = ctrl.signals(t + h, q, dq, f).reference_velocity
        earlier = ctrl.signals(t - h, q, dq, f).reference_velocity
        assert combined[2] == pytest.approx((later - earlier)[2] / (2 * h), rel=1e-6)


@pytest.mark.parametrize("margin", [0.0, 0.5, -0.1])
def test_the_saturation_margin_is_a_gain_in_zero_one_half(margin):
    with pytest.raises(InfeasibleSpecificationError) as info:
        PPCGains(5.0, 5.0, 0.5, 1.0, 5.0, saturation_margin=margin)
    assert str(info.value) == f"saturation_margin must be in (0, 0.5), got {margin!r}"
    assert PPCGains(5.0, 5.0, 0.5, 1.0, 5.0, saturation_margin=0.499).saturation_margin == 0.499
