"""6-D tasks: the orientation error's Jacobian and its derivative, and q̈_rk with orientation,
on the UR5 (6 rows, square) and the Panda (7-DoF, pseudo-inverse)."""

import numpy as np
import pinocchio as pin
import pytest
from arms import ARMS, WIDE, load_arm, wide_controller

from pp_pin import Envelope, KinematicModel, PPCGains, load_robot
from pp_pin.exceptions import InfeasibleSpecificationError, OutsideDomainError
from pp_pin.orientation import OrientationTarget

H = 1e-6


@pytest.fixture(scope="module", params=sorted(ARMS))
def arm(request):
    return load_arm(request.param)


GAINS = PPCGains(alpha=3.0, beta=5.0, zeta_f=0.5, zeta_r=1.0, damping=5.0)  # α ≠ β


def _target(kin, q0, rng, components=("x", "y", "z"), spread=0.2):
    """A constant target near the orientation at q0 (``spread`` 0: exactly it, where the
    small-angle series are used)."""
    R0 = kin.evaluate(q0, np.zeros(kin.nv)).rotation
    return OrientationTarget(
        R0 @ pin.exp3(rng.normal(scale=spread, size=3)),
        components,
        (Envelope(2.0, 1.0, 2.0, 1.0, 0.1),) * len(components),
    )


def test_orientation_jacobian_and_its_derivative(arm, rng):
    robot, kin, q0 = arm
    target = _target(kin, q0, rng)

    def at(q, dq):
        tip = kin.evaluate(q, dq)
        return target.jacobians(tip.rotation, tip.jacobian[3:], tip.jacobian_dot[3:], dq)

    for _ in range(5):
        q, dq = q0 + rng.normal(scale=0.1, size=robot.nv), rng.normal(size=robot.nv)
        e, J_o, dJ_o = at(q, dq)
        np.testing.assert_allclose(e, target.error(kin.evaluate(q, dq).rotation))
        plus, minus = at(q + H * dq, dq), at(q - H * dq, dq)
        np.testing.assert_allclose(J_o @ dq, (plus[0] - minus[0]) / (2 * H), atol=1e-8)
        np.testing.assert_allclose(dJ_o, (plus[1] - minus[1]) / (2 * H), atol=1e-7)


def _controller(robot, kin, q0, target, gains=GAINS):
    return wide_controller(kin, q0, target, gains)


def _samples(controller, robot, q0, rng, count=8):
    for _ in range(40 * count):
        t = float(rng.uniform(0.05, 1.0))
        q, dq = q0 + rng.normal(scale=0.02, size=robot.nv), rng.normal(scale=0.3, size=robot.nv)
        f = 3 - np.cos(t) + float(rng.uniform(0.2, 3.0))
        try:
            controller.signals(t, q, dq, f)
        except OutsideDomainError:
            continue
        yield t, q, dq, f
        count -= 1
        if not count:
            return
    raise AssertionError(f"{count} admissible samples missing")


@pytest.mark.parametrize(("spread", "lam"), [(0.2, 0.0), (0.0, 0.0), (0.2, 0.05)])
def test_reference_acceleration_with_orientation(arm, rng, spread, lam):
    """q̈_rk by finite differences: away from the target, at it (small-angle series), and
    with the damped pseudo-inverse."""
    robot, kin, q0 = arm
    gains = PPCGains(alpha=3.0, beta=5.0, zeta_f=0.5, zeta_r=1.0, damping=5.0, jacobian_damping=lam)
    controller = _controller(robot, kin, q0, _target(kin, q0, rng, spread=spread), gains)
    assert controller.task.error_names == ("x", "y", "rx", "ry", "rz", "f")
    for t, q, dq, f in _samples(controller, robot, q0, rng):
        s = controller.signals(t, q, dq, f)
        plus = controller.signals(t + H, q + H * dq, dq, f).dq_r
        minus = controller.signals(t - H, q - H * dq, dq, f).dq_r
        np.testing.assert_allclose(s.ddq_rk, (plus - minus) / (2 * H), rtol=1e-5, atol=1e-6)


def test_orientation_error_equation(arm, rng):
    """ε̇_o = ϑ_o J_o s_q − α ε_o, the orientation rows' version of Eq. (22)."""
    robot, kin, q0 = arm
    target = _target(kin, q0, rng, ("x", "y"))  # the tool axis only
    controller = _controller(robot, kin, q0, target)
    assert controller.task.error_names == ("x", "y", "rx", "ry", "f")
    for t, q, dq, f in _samples(controller, robot, q0, rng):
        s = controller.signals(t, q, dq, f)
        eps_dot = (
            controller.signals(t + H, q + H * dq, dq, f).epsilon
            - controller.signals(t - H, q - H * dq, dq, f).epsilon
        ) / (2 * H)
        tip = kin.evaluate(q, dq)
        _, J_o, _ = target.jacobians(tip.rotation, tip.jacobian[3:], tip.jacobian_dot[3:], dq)
        theta = controller.envelopes.transform(s.xi)[1] / s.rho
        alpha = controller.gains.alpha
        np.testing.assert_allclose(
            eps_dot[2:4], theta[2:4] * (J_o @ s.s_q) - alpha * s.epsilon[2:4], rtol=1e-5, atol=1e-6
        )


def test_torque_is_equation_27_with_gain_28_on_six_rows(arm, rng):
    """u = −A_mᵀ(ϑε)_m + Jᵀn f_d − (D + gain) s_q with A = [Eᵀ J_v; J_o; nᵀ J_v]."""
    robot, kin, q0 = arm
    target = _target(kin, q0, rng)
    controller = _controller(robot, kin, q0, target)
    E, n = controller.task.plane.basis, controller.task.plane.normal
    for t, q, dq, f in _samples(controller, robot, q0, rng, count=3):
        s = controller.signals(t, q, dq, f)
        tip = kin.evaluate(q, dq)
        _, J_o, _ = target.jacobians(tip.rotation, tip.jacobian[3:], tip.jacobian_dot[3:], dq)
        J = tip.jacobian[:3]
        A = np.vstack([E.T @ J, J_o, n @ J])
        theta = controller.envelopes.transform(s.xi)[1] / s.rho
        fd = 3 - np.cos(t)
        bracket = (
            np.linalg.norm(J.T @ n * theta[-1] * s.epsilon[-1]) ** 2
            + s.ddq_rk @ s.ddq_rk
            + np.linalg.norm(np.linalg.pinv(A)[:, -1] * s.dpf_df * (n @ J @ dq)) ** 2
            + (dq @ dq) * (s.dq_r @ s.dq_r + 1)
            + (np.linalg.norm(J.T @ n) * 20.0) ** 2
            + np.linalg.svd(A)[1][0] ** 2
            + 1
        )
        assert s.robust_gain == pytest.approx(bracket, rel=1e-10)
        u = -A[:-1].T @ (theta[:-1] * s.epsilon[:-1]) + J.T @ n * fd - (5.0 + bracket) * s.s_q
        np.testing.assert_allclose(s.torque, u, rtol=1e-9, atol=1e-9)


def test_task_larger_than_the_arm_is_an_error():
    paper = load_robot("paper_arm", "fingertip")
    kin = KinematicModel(paper.model, "fingertip")
    q0 = np.array([np.pi / 4, 0.7849, np.pi / 2])
    target = OrientationTarget(np.eye(3), ("x", "y", "z"), (WIDE,) * 3)
    with pytest.raises(InfeasibleSpecificationError) as info:
        _controller(paper, kin, q0, target)
    assert str(info.value) == (
        "the task has dimension 6 (x, y, rx, ry, rz, f) but the arm has only 3 joints"
    )


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"rotation": 2 * np.eye(3)}, "must be a 3 x 3 rotation matrix"),
        ({"components": ("x", "w")}, r"must be distinct axes among x, y, z, got \('x', 'w'\)"),
        ({"components": ("x", "x")}, "must be distinct axes"),
        ({"envelopes": (WIDE,)}, "3 orientation components need as many envelopes, got 1"),
    ],
)
def test_orientation_target_is_validated(kwargs, message):
    values = {"rotation": np.eye(3), "components": ("x", "y", "z"), "envelopes": (WIDE,) * 3}
    with pytest.raises(InfeasibleSpecificationError, match=message):
        OrientationTarget(**(values | kwargs))


@pytest.mark.parametrize("angle", [0.0, 1e-9, 1e-6, 5e-5, 3e-3, 9e-3, 1.1e-2, 1.0])
def test_jlog3_derivative_matches_finite_differences_down_to_identity(angle, rng):
    from pp_pin.orientation import jlog3, jlog3_derivative

    axis = rng.normal(size=3)
    R = pin.exp3(angle * axis / np.linalg.norm(axis))
    v = rng.normal(size=3)
    h = 1e-6
    fd = (pin.Jlog3(R @ pin.exp3(h * v)) - pin.Jlog3(R @ pin.exp3(-h * v))) / (2 * h)
    np.testing.assert_allclose(jlog3_derivative(R, v), fd, atol=1e-8)
    if angle > 1e-3:  # where Pinocchio's Jlog3/Hlog3 are accurate, the series agree with them
        np.testing.assert_allclose(jlog3_derivative(R, v), pin.Hlog3(R, v), atol=1e-11)
        np.testing.assert_allclose(jlog3(R), pin.Jlog3(R), atol=1e-13)
