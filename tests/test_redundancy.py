"""Redundant arms: the pseudo-inverse, its exact derivative and q̈_rk on the UR5 (6-DoF) and
the Panda (7-DoF, fingers locked, a spherical tip 12 cm below the hand)."""

import numpy as np
import pytest
from arms import ARMS, load_arm, wide_controller
from pp_pin._native.testing import pseudo_inverse, pseudo_inverse_rate

from pp_pin import KinematicModel
from pp_pin.exceptions import OutsideDomainError

H = 1e-6


@pytest.fixture(scope="module", params=sorted(ARMS))
def arm(request):
    robot, kinematics, _ = load_arm(request.param)
    assert robot.nv == {"ur5": 6, "panda": 7}[request.param]
    return robot, kinematics


def _configuration(robot, rng):
    """A seeded configuration away from singularities (σ_min of J_v > 0.05)."""
    kin = KinematicModel(robot.model, robot.tip_frame)
    for _ in range(100):
        q = rng.uniform(-2.0, 2.0, robot.nq)
        J = kin.evaluate(q, np.zeros(robot.nv)).jacobian[:3]
        if np.linalg.svd(J, compute_uv=False)[-1] > 0.05:
            return q
    raise AssertionError("no well-conditioned configuration found")


@pytest.mark.parametrize("lam", [0.0, 0.05])
def test_pseudo_inverse_and_its_derivative(arm, rng, lam):
    robot, kin = arm
    for _ in range(5):
        q, dq = _configuration(robot, rng), rng.normal(size=robot.nv)
        v = rng.normal(size=3)
        tip = kin.evaluate(q, dq)
        J, dJ = tip.jacobian[:3].copy(), tip.jacobian_dot[:3].copy()
        J_pinv, W, ok = pseudo_inverse(J, lam, J @ J.T)
        assert ok
        if lam == 0.0:
            np.testing.assert_allclose(J_pinv, np.linalg.pinv(J), atol=1e-10)
            np.testing.assert_allclose(J @ J_pinv, np.eye(3), atol=1e-10)

        def pinv_at(s, q=q, dq=dq):
            Js = kin.evaluate(q + s * dq, dq).jacobian[:3].copy()
            return pseudo_inverse(Js, lam, Js @ Js.T)[0]

        fd = (pinv_at(H) - pinv_at(-H)) / (2 * H) @ v
        np.testing.assert_allclose(pseudo_inverse_rate(J, dJ, J_pinv, W, v), fd, atol=1e-6)


def _controller(robot, kin, rng):
    q0 = _configuration(robot, rng)
    return wide_controller(kin, q0), q0


def test_reference_acceleration_of_a_redundant_arm(arm, rng):
    """q̈_rk = ∂q̇_r/∂t + ∂q̇_r/∂q q̇ with q̇_r = J⁺ p_r (24), (26)."""
    robot, kin = arm
    controller, q0 = _controller(robot, kin, rng)
    checked = 0
    for _ in range(30):
        t = float(rng.uniform(0.05, 1.0))
        q, dq = q0 + rng.normal(scale=0.02, size=robot.nv), rng.normal(scale=0.3, size=robot.nv)
        f = 3 - np.cos(t) + float(rng.uniform(0.2, 3.0))
        try:
            s = controller.signals(t, q, dq, f)
            plus = controller.signals(t + H, q + H * dq, dq, f).dq_r
            minus = controller.signals(t - H, q - H * dq, dq, f).dq_r
        except OutsideDomainError:
            continue
        checked += 1
        np.testing.assert_allclose(s.ddq_rk, (plus - minus) / (2 * H), rtol=1e-5, atol=1e-6)
        J = kin.evaluate(q, dq).jacobian[:3]
        frame = np.column_stack([controller.task.plane.basis, controller.task.plane.normal])
        np.testing.assert_allclose(frame.T @ J @ s.dq_r, s.reference_velocity, atol=1e-10)
    assert checked >= 5


def test_null_space_motion_is_damped(arm, rng):
    """A pure null-space velocity is not in q̇_r, so s_q carries it and D s_q damps it."""
    robot, kin = arm
    controller, q0 = _controller(robot, kin, rng)
    J = kin.evaluate(q0, np.zeros(robot.nv)).jacobian[:3]
    null = (np.eye(robot.nv) - np.linalg.pinv(J) @ J) @ rng.normal(size=robot.nv)
    at_rest = controller.signals(0.0, q0, np.zeros(robot.nv), 3.0)
    moving = controller.signals(0.0, q0, null, 3.0)
    np.testing.assert_allclose(moving.s_q - at_rest.s_q, null, atol=1e-9)
    assert null @ (moving.torque - at_rest.torque) < 0  # it opposes the null-space motion
