"""The step-size advice names the term that sets the physics step and how to relax it."""

import numpy as np
import pytest

from pp_pin.dynamics import GroundTruthDynamics
from pp_pin.robot import load_robot
from pp_pin.scenario import build, load_scenario
from pp_pin.simulation import advise_step


def test_contact_friction_sets_the_panda_step():
    scenario = load_scenario("panda_1khz")
    setup = build(scenario)
    advice = advise_step(setup.dynamics, scenario.q0, 3.0)
    # mu f / v_s = 0.3 x 3 N / 1e-3 m/s on the tangent inertia
    assert advice.limited_by.startswith(
        f"contact friction rate {advice.friction_rate:.4g} 1/s (slope 900 N s/m"
    )
    assert "contact.friction.slip_velocity" in advice.relax
    assert advice.tiny(1e-3) == ""  # 1 or 2 RK4 steps per period: not tiny


@pytest.mark.parametrize(("damping", "term"), [(0.0, "friction"), (500.0, "damping")])
def test_joint_friction_or_damping_on_a_light_wrist(damping, term):
    robot = load_robot("xarm7", "link_eef")
    q = np.array([0.0, 0.3, 0.0, 0.8, 0.0, 0.6, 0.0])
    dynamics = GroundTruthDynamics(robot, joint_damping=damping)  # F_c = 1 N m (URDF)
    advice = advise_step(dynamics, q, 0.0)
    mass = dynamics.mass_matrix(q)
    slope = dynamics.joint_damping + dynamics.friction_slope()
    rates, modes = np.linalg.eig(np.linalg.solve(mass, np.diag(slope)))
    assert advice.joint_damping_rate == pytest.approx(rates.real.max(), rel=1e-9)
    joint = robot.joint_names[int(np.argmax(np.abs(modes[:, np.argmax(rates.real)])))]
    assert f"on joint {joint!r}" in advice.limited_by
    assert advice.step == pytest.approx(0.5 * 2.785 / advice.joint_damping_rate)
    tiny = advice.tiny(1e-3)
    substeps = int(np.ceil(1e-3 / advice.step))
    assert tiny.startswith(f"the physics step {advice.step:.3g} s takes {substeps} RK4 steps")
    if term == "friction":
        assert "F_c/v = 100 N m s/rad" in advice.limited_by
        assert "robot.friction_velocity v = 0.01 rad/s" in advice.limited_by
        assert "raise robot.friction_velocity" in advice.relax
    else:
        assert "joint damping B = 500 N m s/rad" in advice.limited_by
        assert "lower robot.joint_damping" in advice.relax
