import numpy as np
import pinocchio as pin
import pytest

from pp_pin import KinematicModel, load_robot
from pp_pin.exceptions import FrameNotFoundError

H = 1e-6


@pytest.fixture(scope="module", params=[("paper_arm", "fingertip"), ("ur5", "tool0")])
def arm(request):
    robot = load_robot(*request.param)
    return robot, KinematicModel(robot.model, robot.tip_frame)


def test_kinematic_model_holds_no_dynamics(arm):
    _, kin = arm
    model = kin._model
    assert all(inertia.mass == 0 and np.all(inertia.inertia == 0) for inertia in model.inertias)
    assert all(frame.inertia.mass == 0 for frame in model.frames)
    assert np.all(model.gravity.vector == 0)
    for name in ("armature", "damping", "friction", "rotorInertia"):
        assert np.all(getattr(model, name) == 0)


def test_jacobian_and_its_derivative_match_finite_differences(arm, rng):
    robot, kin = arm
    for _ in range(5):
        q = pin.randomConfiguration(robot.model, -np.ones(robot.nq), np.ones(robot.nq))
        dq = rng.normal(size=robot.nv)
        tip = kin.evaluate(q, dq)
        # J: the tip velocity is J q̇ (linear part against the position's finite difference)
        dp = (kin.tip_position(q + H * dq) - kin.tip_position(q - H * dq)) / (2 * H)
        np.testing.assert_allclose(tip.jacobian[:3] @ dq, dp, atol=1e-8)
        # J̇ along q̇
        jp = kin.evaluate(q + H * dq, dq).jacobian
        jm = kin.evaluate(q - H * dq, dq).jacobian
        np.testing.assert_allclose(tip.jacobian_dot, (jp - jm) / (2 * H), atol=1e-7)
        # J̇ q̇ is the classical acceleration: second derivative of the position along q(t)
        ddp = (
            kin.tip_position(q + H * 100 * dq)
            - 2 * tip.position
            + kin.tip_position(q - H * 100 * dq)
        ) / (H * 100) ** 2
        np.testing.assert_allclose(kin.bias_acceleration(q, dq)[:3], ddp, atol=1e-5)
        np.testing.assert_allclose(kin.bias_acceleration(q, dq), tip.jacobian_dot @ dq, atol=1e-12)
        # the rotation's derivative is [ω]× R with ω = J_ω q̇
        rp, rm = kin.evaluate(q + H * dq, dq).rotation, kin.evaluate(q - H * dq, dq).rotation
        omega = tip.jacobian[3:] @ dq
        np.testing.assert_allclose((rp - rm) / (2 * H), pin.skew(omega) @ tip.rotation, atol=1e-7)


def test_bias_acceleration_is_pinocchio_classical_acceleration(arm, rng):
    robot, kin = arm
    model = robot.model
    data = model.createData()
    q = pin.randomConfiguration(model, -np.ones(robot.nq), np.ones(robot.nq))
    dq = rng.normal(size=robot.nv)
    pin.forwardKinematics(model, data, q, dq, np.zeros(robot.nv))
    classical = pin.getFrameClassicalAcceleration(
        model, data, robot.tip_frame_id, pin.LOCAL_WORLD_ALIGNED
    )
    np.testing.assert_allclose(kin.bias_acceleration(q, dq), classical.vector, atol=1e-12)


def test_unknown_tip_frame_lists_frames(paper_robot):
    with pytest.raises(
        FrameNotFoundError,
        match="frame 'tool' not found; the model has: universe, base, turret_joint, turret",
    ):
        KinematicModel(paper_robot.model, "tool")
