import copy
import dataclasses
import math
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from scenario_variants import VARIANTS, mutate

from pp_pin.exceptions import (
    ContactGuaranteeError,
    EnvelopeError,
    InfeasibleSpecificationError,
    RobotModelError,
    ScenarioError,
    ScenarioInfeasibleError,
)
from pp_pin.robot import TIP_FRAME
from pp_pin.scenario import build, list_scenarios, load_scenario, parse_scenario
from pp_pin.trajectories import Line, SmoothStep

if sys.version_info >= (3, 11):
    import tomllib
else:
    import tomli as tomllib


@pytest.fixture()
def paper_data():
    from pp_pin._resources import scenario_dir

    return tomllib.loads((scenario_dir() / "paper.toml").read_text())


def test_one_position_envelope_serves_both_axes_and_a_list_gives_each_its_own(paper_data):
    single = parse_scenario(paper_data).task.position_envelopes
    assert single[0] == single[1]
    data = copy.deepcopy(paper_data)
    first = dict(data["task"]["envelope"]["position"])
    second = {**first, "rho_inf": 2e-6, "decay": 4.0}
    data["task"]["envelope"]["position"] = [first, second]
    px, py = parse_scenario(data).task.position_envelopes
    assert px == single[0]
    assert (py.rho_inf, py.decay) == (2e-6, 4.0) and py.rho0 == px.rho0


def test_bundled_scenarios_are_listed():
    assert "paper" in list_scenarios()


def test_paper_scenario_has_the_papers_numbers(paper_scenario):
    s = paper_scenario
    np.testing.assert_allclose(s.q0, [math.pi / 4, 0.7849, math.pi / 2])
    np.testing.assert_array_equal(s.dq0, np.zeros(3))
    assert (s.robot, s.tip_frame, s.contact.tip_radius) == ("paper_arm", "fingertip", 0.05)
    assert s.contact.normal_law.stiffness_coefficient == 5000.0
    assert s.contact.normal_law.exponent == 1.5
    assert s.contact.friction.mu == 0.5
    assert s.contact.plane.initial_force == 3.0
    px, py = s.task.position_envelopes
    assert (px.rho0, px.rho_inf, px.decay, px.overshoot, px.scale) == (
        0.2 * math.sqrt(2),
        1e-6,
        5.0,
        0.0,
        0.1,
    )
    pf = s.task.force_envelope
    assert (pf.rho0, pf.rho_inf, pf.decay, pf.overshoot, pf.scale) == (4.0, 1e-3, 5.0, 0.0, 0.1)
    g = s.gains
    assert (g.alpha, g.beta, g.zeta_f, g.zeta_r, g.damping) == (5.0, 5.0, 0.5, 1.0, 5.0)
    assert s.simulation.horizon == 4.0
    for t in (0.0, 0.7, 2.1):
        pd = s.task.position.evaluate(t)[0]
        assert pd[0] == pytest.approx(0.8 + 0.2 * math.cos(2 * math.pi * t + math.pi / 4))
        assert pd[1] == pytest.approx(0.8 + 0.2 * math.sin(2 * math.pi * t + math.pi / 4))
        assert s.task.force.evaluate(t)[0][0] == pytest.approx(3 - 2 * math.cos(t))


def test_paper_scenario_builds_the_papers_initial_state(paper_setup, paper_scenario):
    state = paper_setup.dynamics.contact_state(paper_scenario.q0, paper_scenario.dq0)
    assert state.normal_force == pytest.approx(3.0, rel=1e-12)
    p0 = paper_setup.kinematics.tip_position(paper_scenario.q0)
    np.testing.assert_allclose(p0[:2], [0.8, 0.8], atol=1e-6)
    e0 = paper_setup.task.errors(0.0, p0, 3.0)
    np.testing.assert_allclose(e0, [-0.1 * math.sqrt(2), -0.1 * math.sqrt(2), 2.0], atol=1e-6)


MALFORMED = [
    (
        "colour",
        "blue",
        "colour: unknown key (valid here: actuators, contact, controller, description, "
        "plant, robot, sensors, simulation, task)",
    ),
    ("robot.urdf", 3, "robot.urdf: expected a string, got 3"),
    ("robot.tip_frame", KeyError, "robot.tip_frame: missing required key"),
    ("robot.q0", [0.1, "a", 0.2], "robot.q0: expected a list of numbers, got [0.1, 'a', 0.2]"),
    ("robot.joint_damping", -1.0, "robot.joint_damping: must be >= 0.0, got -1.0"),
    ("contact.tip_radius", True, "contact.tip_radius: expected a number, got True"),
    (
        "contact.normal_force.law",
        "hooke",
        "contact.normal_force.law: 'hooke' is not one of power, linear, hunt_crossley",
    ),
    ("contact.normal_force.stiffness", 0.0, "contact.normal_force.stiffness: must be > 0, got 0.0"),
    (
        "contact.normal_force.exponent",
        0.5,
        "contact.normal_force.exponent: must be in [1, 10], got 0.5",
    ),
    ("contact.friction.mu", -0.1, "contact.friction.mu: must be in [0, 10], got -0.1"),
    (
        "contact.plane.point",
        [0.0, 0.0, 0.0],
        "contact.plane: give exactly one of point or initial_force",
    ),
    ("contact.plane.normal", [0.0, 1.0], "contact.plane.normal: expected 3 numbers, got 2"),
    (
        "task.position.type",
        "spiral",
        "task.position.type: 'spiral' is not one of circle, sinusoid, constant, line, smooth_step, "
        "piecewise",
    ),
    (
        "task.position.colour",
        "blue",
        "task.position.colour: unknown key "
        "(valid here: centre, frequency, origin, phase, radius, ramp_time, type, u, v)",
    ),
    (
        "task.force.radius",
        0.2,
        "task.force.radius: unknown key (valid here: amplitude, frequency, offset, phase, type)",
    ),
    ("robot.tip_offset", [0.0, 0.1], "robot.tip_offset: expected 3 numbers, got 2"),
    (
        "robot.tip_offset",
        [0.0, 0.0, "0.1"],
        "robot.tip_offset: expected a list of numbers, got [0.0, 0.0, '0.1']",
    ),
    (
        "robot.locked_joints",
        {"elbow_joint": "zero"},
        "robot.locked_joints.elbow_joint: expected a number, got 'zero'",
    ),
    ("robot.locked_joints", [0.0], "robot.locked_joints: expected a table, got list"),
    (
        "task.position",
        {"type": "line", "start": [0.9, 0.9, 0.0], "end": [0.7, 0.9, 0.0], "duration": 0.0},
        "task.position.duration: must be > 0, got 0.0",
    ),
    (
        "task.position",
        {"type": "line", "start": [0.9, 0.9], "end": [0.7, 0.9, 0.0], "duration": 1.0},
        "task.position.start: expected 3 numbers, got 2",
    ),
    (
        "task.position",
        {
            "type": "line",
            "start": [0.9, 0.9, 0.0],
            "end": [0.7, 0.9, 0.0],
            "duration": 1.0,
            "start-time": 0.1,
        },
        "task.position.start-time: unknown key "
        "(did you mean 'start_time'? valid here: duration, end, origin, start, start_time, type)",
    ),
    (
        "task.force",
        {"type": "smooth_step", "before": [1.0], "after": 3.0, "time": 0.2, "duration": 0.3},
        "task.force.before: expected a number, got [1.0]",
    ),
    (
        "task.force",
        {"type": "smooth_step", "before": 1.0, "after": 3.0, "duration": 0.3},
        "task.force.time: missing required key",
    ),
    ("task.position.radius", -0.2, "task.position.radius: must be > 0, got -0.2"),
    (
        "task.envelope.force.rho_inf",
        5.0,
        "task.envelope.force: envelope needs rho0 > rho_inf > 0, got rho0 = 4.0, rho_inf = 5.0",
    ),
    (
        "task.envelope.position.overshoot",
        2.0,
        "task.envelope.position.overshoot: must be in [0, 1], got 2.0",
    ),
    (
        "controller.type",
        "pid",
        "controller.type: 'pid' is not one of ppc, passive, pd_pi, impedance",
    ),
    ("controller.zeta_r", 0.0, "controller.zeta_r: must be > 0, got 0.0"),
    (
        "simulation.method",
        "RK45",
        "simulation.method: 'RK45' is not one of Radau",
    ),
    ("simulation.rtol", "1e-6", "simulation.rtol: expected a number, got '1e-6'"),
]


@pytest.mark.parametrize(("path", "value", "message"), MALFORMED, ids=[m[0] for m in MALFORMED])
def test_malformed_scenarios_name_the_key(paper_data, path, value, message):
    with pytest.raises(ScenarioError) as info:
        parse_scenario(mutate(paper_data, path, value))
    assert str(info.value) == message


def test_a_misspelled_required_key_is_pointed_out(paper_data):
    law = paper_data["contact"]["normal_force"]
    data = mutate(paper_data, "contact.normal_force.stiffness", KeyError)
    data["contact"]["normal_force"]["stifness"] = law["stiffness"]
    with pytest.raises(ScenarioError) as info:
        parse_scenario(data)
    assert str(info.value) == (
        "contact.normal_force.stiffness: missing required key (is 'stifness' a misspelling of it?)"
    )


def test_hunt_crossley_needs_its_damping_and_linear_needs_no_exponent(paper_data):
    data = mutate(paper_data, "contact.normal_force.law", "hunt_crossley")
    with pytest.raises(
        ScenarioError,
        match=r"^contact.normal_force.damping: missing required "
        r"key$",
    ):
        parse_scenario(data)
    data["contact"]["normal_force"]["damping"] = 0.3
    law = parse_scenario(data).contact.normal_law
    assert (law.stiffness_coefficient, law.exponent, law.damping_coefficient) == (5000.0, 1.5, 0.3)
    data = mutate(paper_data, "contact.normal_force.law", "linear")
    with pytest.raises(ScenarioError, match=r"contact.normal_force.exponent: unknown key"):
        parse_scenario(data)
    del data["contact"]["normal_force"]["exponent"]
    assert parse_scenario(data).contact.normal_law.exponent == 1.0


def test_ppc_without_a_task_is_an_error(paper_data):
    data = copy.deepcopy(paper_data)
    del data["task"]
    with pytest.raises(
        ScenarioError,
        match=r"controller.type: 'ppc' needs a \[task\] and a "
        r"\[contact\]",
    ):
        parse_scenario(data)


LINE = {"type": "line", "start": [0.9, 0.9, 0.0], "end": [0.7, 0.9, 0.0], "duration": 1.0}
STEP = {"type": "smooth_step", "before": 1.0, "after": 3.0, "time": 0.2, "duration": 0.3}


def test_line_and_smooth_step_references(paper_data):
    data = mutate(
        mutate(paper_data, "task.position", dict(LINE, start_time=0.1)), "task.force", STEP
    )
    task = parse_scenario(data).task
    assert isinstance(task.position, Line) and isinstance(task.force, SmoothStep)
    assert repr(task.position) == (
        "Line(start=[0.9, 0.9, 0.0], end=[0.7, 0.9, 0.0], duration=1.0, start_time=0.1)"
    )
    assert repr(task.force) == "SmoothStep(before=[1.0], after=[3.0], time=0.2, duration=0.3)"
    assert parse_scenario(mutate(paper_data, "task.position", LINE)).task.position.start_time == 0
    vector_step = dict(STEP, before=[0.9, 0.9, 0.0], after=[0.8, 0.8, 0.0])
    assert parse_scenario(mutate(paper_data, "task.position", vector_step)).task.position.dim == 3
    line_force = {"type": "line", "start": 1.0, "end": 3.0, "duration": 0.5}
    assert parse_scenario(mutate(paper_data, "task.force", line_force)).task.force.dim == 1


def test_ppc_tracks_a_line_and_a_force_step_inside_its_envelopes(paper_data):
    data = mutate(
        mutate(paper_data, "task.position", dict(LINE, start_time=0.1)), "task.force", STEP
    )
    data["simulation"]["horizon"] = 0.3
    scenario = parse_scenario(data)
    result = build(scenario).simulator.run(scenario.q0)
    assert result.metrics["status"] == "finished", result.metrics["message"]
    assert result.metrics["inside_envelope"] and not result.metrics["contact_lost"]
    e, lower, upper = result["e"], result["lower"], result["upper"]
    assert np.all((lower < e) & (e < upper)) and np.all(np.abs(result["step_xi"]) < 1)
    # the references the loop saw are the line and the step
    task = scenario.task
    np.testing.assert_allclose(result["p_d"], task.position.sample(result["t"]), atol=1e-15)
    np.testing.assert_allclose(result["f_d"].ravel(), task.force.sample(result["t"]).ravel())


def test_locked_joints_and_tip_offset_reach_the_robot(paper_data):
    data = copy.deepcopy(paper_data)
    data["robot"].update(
        urdf="panda",
        tip_frame="panda_hand",
        locked_joints={"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0},
        tip_offset=[0.0, 0.0, 0.1034],
        q0=[0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785],
        dq0=[0.0] * 7,
    )
    del data["task"]
    data["controller"] = {"type": "passive"}
    scenario = parse_scenario(data)
    assert scenario.locked_joints == (("panda_finger_joint1", 0.0), ("panda_finger_joint2", 0.0))
    np.testing.assert_array_equal(scenario.tip_offset, [0.0, 0.0, 0.1034])
    setup = build(scenario)
    robot = setup.robot
    assert (robot.nq, robot.tip_frame, robot.locked_joints) == (
        7,
        TIP_FRAME,
        scenario.locked_joints,
    )
    assert setup.kinematics.tip_frame == TIP_FRAME
    data_ = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data_, scenario.q0)
    tcp = data_.oMf[robot.model.getFrameId("panda_hand_tcp")].translation
    np.testing.assert_allclose(setup.kinematics.tip_position(scenario.q0), tcp, atol=1e-15)
    # the plane is placed under the offset tip, and the plant's contact acts there
    state = setup.dynamics.contact_state(scenario.q0, scenario.dq0)
    assert state.normal_force == pytest.approx(3.0, rel=1e-12)
    np.testing.assert_allclose(setup.dynamics.tip_position(), tcp, atol=1e-15)


def test_paper_tip_as_an_offset_from_the_forearm(paper_data, paper_setup, paper_scenario):
    data = copy.deepcopy(paper_data)
    data["robot"].update(tip_frame="forearm", tip_offset=[0.0, 0.0, 0.8])
    setup = build(parse_scenario(data))
    assert setup.robot.tip_frame == TIP_FRAME and setup.robot.tip_offset == (0.0, 0.0, 0.8)
    q0 = paper_scenario.q0
    np.testing.assert_allclose(
        setup.kinematics.tip_position(q0), paper_setup.kinematics.tip_position(q0), atol=1e-15
    )
    np.testing.assert_allclose(setup.plane.point, paper_setup.plane.point, atol=1e-15)
    assert setup.dynamics.contact_state(q0, paper_scenario.dq0).normal_force == pytest.approx(3.0)


def test_an_unknown_locked_joint_is_reported_when_loading(paper_data):
    data = copy.deepcopy(paper_data)
    data["robot"]["locked_joints"] = {"wrist_joint": 0.0}
    with pytest.raises(RobotModelError) as info:
        parse_scenario(data)
    assert str(info.value).endswith(
        "paper_arm.urdf: cannot lock joint 'wrist_joint': no such joint; the model has: "
        "turret_joint, shoulder_joint, elbow_joint"
    )


def test_free_motion_scenario_without_plane_runs(paper_data):
    data = copy.deepcopy(paper_data)
    for key in ("task", "contact"):
        del data[key]
    data["controller"] = {"type": "passive"}
    data["simulation"]["horizon"] = 0.05
    scenario = parse_scenario(data, "free")
    result = build(scenario).simulator.run(scenario.q0)
    assert result.metrics["status"] == "finished" and result.metrics["errors"] == []


def test_initial_error_outside_the_envelope_is_caught_before_the_run(paper_data):
    """build() checks the start as the run will, and names the key (as the CLI does)."""
    data = mutate(paper_data, "task.envelope.position.rho0", 0.1)
    with pytest.raises(
        ScenarioInfeasibleError,
        match=r"^task.envelope.position: envelope of 'x' infeasible at t = 0: e\(0\) < 0 "
        r"needs -rho0 < e\(0\) < M rho0",
    ) as info:
        build(parse_scenario(data))
    assert isinstance(info.value.__cause__, EnvelopeError)


def test_force_envelope_that_cannot_guarantee_contact_is_caught(paper_data):
    data = mutate(paper_data, "task.envelope.force.overshoot", 0.5)  # 0.5 rho_f(0) = 2 N > f_d(0)
    scenario = parse_scenario(data)
    with pytest.raises(ScenarioInfeasibleError) as info:
        build(scenario)
    assert isinstance(info.value.__cause__, ContactGuaranteeError)
    assert str(info.value) == (
        "task.envelope.force: force envelope cannot guarantee contact: case A: M_f rho_f(t) < "
        "f_d(t) fails at t = 0 s (2 N >= 1 N)"
    )


def test_case_b_is_checked_when_the_initial_force_is_low(paper_data):
    data = mutate(paper_data, "contact.plane.initial_force", 0.5)  # e_f(0) = -0.5 < 0
    scenario = parse_scenario(data)
    with pytest.raises(
        ScenarioInfeasibleError,
        match=r"^task.envelope.force: .*case B: rho_f\(t\) < f_d\(t\) fails at "
        r"t = 0 s \(4 N >= 1 N\)",
    ):
        build(scenario)


def test_unknown_scenario_and_bad_toml(tmp_path):
    with pytest.raises(
        ScenarioError,
        match=r"scenario 'nope' is neither a file nor a bundled "
        r"scenario \(fr3_table, kinova_line, panda_1khz, panda_tilted_circle, paper, "
        r"paper_sampled, ur5_500hz, ur5_line, xarm7_1khz\)",
    ):
        load_scenario("nope")
    bad = tmp_path / "bad.toml"
    bad.write_text("[robot\n")
    with pytest.raises(ScenarioError, match="bad.toml: not valid TOML"):
        load_scenario(bad)


def test_relative_urdf_path_is_resolved_from_the_scenario_folder(tmp_path, paper_data):
    import shutil

    from pp_pin._resources import urdf_dir

    folder = tmp_path / "experiment"
    (folder / "robots").mkdir(parents=True)
    shutil.copy(urdf_dir() / "paper_arm.urdf", folder / "robots" / "my_arm.urdf")
    from pp_pin._resources import scenario_dir

    source = (
        (scenario_dir() / "paper.toml")
        .read_text()
        .replace('urdf = "paper_arm"', 'urdf = "robots/my_arm.urdf"')
    )
    (folder / "mine.toml").write_text(source)
    scenario = load_scenario(folder / "mine.toml")
    assert scenario.robot == str(folder / "robots" / "my_arm.urdf")
    assert build(scenario).robot.urdf_path == folder / "robots" / "my_arm.urdf"


def test_a_task_needs_a_contact(paper_data):
    data = copy.deepcopy(paper_data)
    del data["contact"]
    data["controller"] = {"type": "passive"}
    with pytest.raises(ScenarioError) as info:
        parse_scenario(data)
    assert str(info.value) == "task: a [task] tracks a force on a plane and needs a [contact]"


def test_a_tip_that_is_not_in_contact_at_the_start_is_an_error(paper_data, paper_setup):
    data = copy.deepcopy(paper_data)
    point = paper_setup.plane.point + [0.0, 0.0, -0.01]  # the table 1 cm lower
    data["contact"]["plane"] = {"normal": [0.0, 0.0, -1.0], "point": point.tolist()}
    scenario = parse_scenario(data)
    with pytest.raises(InfeasibleSpecificationError) as info:
        build(scenario)
    assert str(info.value).startswith(
        "contact.plane: the tip is not in contact at t = 0: penetration chi(0) = -0.00288"
    )


def test_a_singular_start_is_an_error(paper_setup):
    from pp_pin.exceptions import SingularJacobianError

    q = np.array([np.pi / 4, 0.7849, 0.0])  # the elbow straight: J_v loses rank
    with pytest.raises(SingularJacobianError) as info:
        paper_setup.controller.reset(q, np.zeros(3), 3.0, 1.0)
    assert str(info.value).startswith("task Jacobian is singular at t = 0 s, q = [0.785398")


def test_jacobian_damping_is_an_optional_controller_key(paper_data):
    assert parse_scenario(paper_data).gains.jacobian_damping == 0.0
    data = mutate(paper_data, "controller.jacobian_damping", 0.02)
    assert parse_scenario(data).gains.jacobian_damping == 0.02
    with pytest.raises(
        ScenarioError,
        match=r"^controller.jacobian_damping: must be in \[0, 10\], got -1.0$",
    ):
        parse_scenario(mutate(paper_data, "controller.jacobian_damping", -1.0))


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        (
            "robot.q0",
            [0.1, 0.2],
            "robot.q0: expected 3 numbers (one angle or length per joint) for paper_arm "
            "(joints turret_joint, shoulder_joint, elbow_joint), got 2",
        ),
        (
            "robot.dq0",
            [0.0, 0.0],
            "robot.dq0: expected 3 numbers (one velocity per joint) for paper_arm "
            "(joints turret_joint, shoulder_joint, elbow_joint), got 2",
        ),
        (
            "robot.q0",
            [0.7, 0.7, 3.5],
            "robot.q0: joint 'elbow_joint' = 3.5 is outside its limits [-3.14159, 3.14159]",
        ),
        (
            "contact.plane.normal",
            [0.0, 0.0, 0.0],
            "contact.plane: plane normal must be 3 finite numbers, not zero, got [0.0, 0.0, 0.0]",
        ),
    ],
)
def test_inputs_checked_against_the_robot_name_the_key(paper_data, key, value, message):
    with pytest.raises(ScenarioError) as info:
        build(parse_scenario(mutate(paper_data, key, value)))
    assert str(info.value) == message


def test_a_task_larger_than_the_arm_names_the_task(paper_data):
    data = copy.deepcopy(paper_data)
    data["task"]["orientation"] = {
        "target": "initial",
        "components": ["x", "y"],
        "envelope": data["task"]["envelope"]["force"],
    }
    with pytest.raises(ScenarioError) as info:
        build(parse_scenario(data))
    assert str(info.value) == (
        "task: the task has dimension 5 (x, y, rx, ry, f) but the arm has only 3 joints"
    )


def test_a_tip_deep_in_the_surface_is_an_error(paper_data, paper_setup):
    data = copy.deepcopy(paper_data)
    point = paper_setup.plane.point + [0.0, 0.0, 0.2]  # the table 20 cm higher
    data["contact"]["plane"] = {"normal": [0.0, 0.0, -1.0], "point": point.tolist()}
    scenario = parse_scenario(data)
    with pytest.raises(
        InfeasibleSpecificationError,
        match=r"^contact.plane: the tip starts inside the surface: "
        r"penetration chi\(0\) = 0.20711\d* m exceeds the tip radius 0.05 m",
    ):
        build(scenario)


VALID = Path(__file__).parent / "scenarios_malformed" / "_valid.toml"


def test_a_utf8_byte_order_mark_is_skipped(tmp_path):
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + VALID.read_bytes())
    assert load_scenario(path).description == "the base of the malformed scenario files"


def test_a_file_that_is_not_utf8_names_the_byte_and_line(tmp_path):
    path = tmp_path / "latin1.toml"
    path.write_bytes(VALID.read_bytes().replace(b"the base", b"caf\xe9 base"))
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert str(info.value) == (
        f"{path}: not UTF-8 text (byte 0xe9 on line 2); save the file as UTF-8"
    )


@pytest.mark.parametrize(
    ("line", "message"),
    [
        (
            "horizon = 1" + "0" * 400,
            "simulation.horizon: expected a finite number, got 100000… (an integer of 401 digits)",
        ),
        ("horizon = inf", "simulation.horizon: expected a finite number, got inf"),
        ("horizon = nan", "simulation.horizon: expected a finite number, got nan"),
    ],
    ids=["integer too large for a float", "inf", "nan"],
)
def test_numbers_a_float_cannot_hold_are_errors_naming_the_key(tmp_path, line, message):
    path = tmp_path / "big.toml"
    path.write_text(VALID.read_text().replace("horizon = 0.01", line))
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert str(info.value) == message


def test_an_integer_too_long_to_read_is_invalid_toml(tmp_path):
    path = tmp_path / "long.toml"
    path.write_text(VALID.read_text().replace("horizon = 0.01", "horizon = 1" + "0" * 5000))
    with pytest.raises(ScenarioError, match=r"long.toml: not valid TOML \("):
        load_scenario(path)


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        (
            "robot.q0",
            [0.1, 0.2],
            "robot.q0: expected 3 numbers (one angle or length per joint) for paper_arm",
        ),
        ("robot.q0", [0.7, 0.7, 3.5], "robot.q0: joint 'elbow_joint' = 3.5 is outside"),
        ("robot.tip_frame", "nope", "robot.tip_frame: frame 'nope' not found"),
        ("robot.urdf", "nope_arm", "robot.urdf: robot 'nope_arm' is not a file"),
        ("controller.damping", [1.0, 2.0], "controller.damping: expected 3 numbers, got 2"),
    ],
)
def test_errors_that_need_the_robot_are_raised_by_load_scenario(key, value, message):
    with pytest.raises(ScenarioError) as info:
        load_scenario(VALID, {key: value})
    assert str(info.value).startswith(message)


def test_every_error_of_a_file_can_be_listed(paper_data):
    from pydantic import ValidationError

    from pp_pin.scenario.errors import describe_all
    from pp_pin.scenario.schema import ScenarioFile

    data = mutate(mutate(paper_data, "simulation.horizon", -1.0), "contact.friction.mu", "x")
    with pytest.raises(ValidationError) as info:
        ScenarioFile.model_validate(data)
    assert describe_all(info.value, ScenarioFile, data) == [
        "contact.friction.mu: expected a number, got 'x'",
        "simulation.horizon: must be > 0, got -1.0",
    ]


@pytest.mark.parametrize("data", VARIANTS, ids=range(len(VARIANTS)))
def test_every_kind_of_table_loads(data):
    """Every trajectory type, law, controller and sensor table reaches its loaded object."""
    scenario = parse_scenario(data)
    if scenario.task is not None:
        t = 0.3
        assert scenario.task.position.evaluate(t)[0].shape == (3,)
        assert scenario.task.force.evaluate(t)[0].shape == (1,)
    if scenario.task is None or scenario.task.orientation is None:  # 3 joints: x, y, f only
        build(scenario)


@pytest.mark.parametrize("name", list_scenarios())
def test_a_loaded_scenario_is_immutable(name):
    """docs/scenarios.md: its dataclasses are frozen and its numpy arrays read-only."""
    seen = {"dataclasses": 0, "arrays": 0}

    def walk(value, path):
        if isinstance(value, np.ndarray):
            assert not value.flags.writeable, path
            seen["arrays"] += 1
        elif isinstance(value, (list, tuple)):
            for i, v in enumerate(value):
                walk(v, f"{path}[{i}]")
        elif dataclasses.is_dataclass(value):
            field = dataclasses.fields(value)[0].name
            with pytest.raises(dataclasses.FrozenInstanceError):
                setattr(value, field, getattr(value, field))
            seen["dataclasses"] += 1
            for f in dataclasses.fields(value):
                walk(getattr(value, f.name), f"{path}.{f.name}")
        elif hasattr(value, "__dict__") and type(value).__module__.startswith("pp_pin"):
            for k, v in vars(value).items():
                walk(v, f"{path}.{k}")

    walk(load_scenario(name), name)
    assert seen["dataclasses"] > 8 and seen["arrays"] > 3
