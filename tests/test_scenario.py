import copy
import math
import sys

import numpy as np
import pytest

from pp_pin.exceptions import ContactGuaranteeError, EnvelopeError, ScenarioError
from pp_pin.scenario import build, list_scenarios, load_scenario, parse_scenario

if sys.version_info >= (3, 11):
    import tomllib
else:
    import tomli as tomllib


@pytest.fixture()
def paper_data():
    from pp_pin._resources import scenario_dir

    return tomllib.loads((scenario_dir() / "paper.toml").read_text())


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
    assert px == py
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


def _mutate(data, path, value):
    data = copy.deepcopy(data)
    *parents, key = path.split(".")
    node = data
    for p in parents:
        node = node[p]
    if value is KeyError:
        del node[key]
    else:
        node[key] = value
    return data


MALFORMED = [
    (
        "colour",
        "blue",
        "colour: unknown key (valid here: contact, controller, description, "
        "robot, simulation, task)",
    ),
    ("robot.urdf", 3, "robot.urdf: expected a string, got 3"),
    ("robot.tip_frame", KeyError, "robot.tip_frame: missing required key"),
    ("robot.q0", [0.1, "a", 0.2], "robot.q0: expected a list of numbers, got [0.1, 'a', 0.2]"),
    ("robot.dq0", [0.0, 0.0], "robot.dq0: expected 3 numbers (as many as robot.q0), got 2"),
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
        "contact.normal_force.exponent: must be >= 1.0, got 0.5",
    ),
    ("contact.friction.mu", -0.1, "contact.friction.mu: must be >= 0.0, got -0.1"),
    (
        "contact.plane.point",
        [0.0, 0.0, 0.0],
        "contact.plane: give exactly one of point or initial_force",
    ),
    ("contact.plane.normal", [0.0, 1.0], "contact.plane.normal: expected 3 numbers, got 2"),
    (
        "task.position.type",
        "spiral",
        "task.position.type: 'spiral' is not one of circle, sinusoid, constant",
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
        r"task.envelope.position: envelope overshoot M "
        r"must be in [0, 1], got 2.0",
    ),
    ("controller.type", "pid", "controller.type: 'pid' is not one of ppc, passive"),
    ("controller.zeta_r", 0.0, "controller.zeta_r: must be > 0, got 0.0"),
    (
        "simulation.method",
        "RK45",
        "simulation: integrator method must be one of Radau, got 'RK45'",
    ),
    ("simulation.rtol", "1e-6", "simulation.rtol: expected a number, got '1e-6'"),
]


@pytest.mark.parametrize(("path", "value", "message"), MALFORMED, ids=[m[0] for m in MALFORMED])
def test_malformed_scenarios_name_the_key(paper_data, path, value, message):
    with pytest.raises(ScenarioError) as info:
        parse_scenario(_mutate(paper_data, path, value))
    assert str(info.value) == message


def test_a_misspelled_required_key_is_pointed_out(paper_data):
    law = paper_data["contact"]["normal_force"]
    data = _mutate(paper_data, "contact.normal_force.stiffness", KeyError)
    data["contact"]["normal_force"]["stifness"] = law["stiffness"]
    with pytest.raises(ScenarioError) as info:
        parse_scenario(data)
    assert str(info.value) == (
        "contact.normal_force.stiffness: missing required key (is 'stifness' a misspelling of it?)"
    )


def test_hunt_crossley_needs_its_damping_and_linear_needs_no_exponent(paper_data):
    data = _mutate(paper_data, "contact.normal_force.law", "hunt_crossley")
    with pytest.raises(
        ScenarioError,
        match=r"^contact.normal_force.damping: missing required "
        r"key$",
    ):
        parse_scenario(data)
    data["contact"]["normal_force"]["damping"] = 0.3
    law = parse_scenario(data).contact.normal_law
    assert (law.stiffness_coefficient, law.exponent, law.damping_coefficient) == (5000.0, 1.5, 0.3)
    data = _mutate(paper_data, "contact.normal_force.law", "linear")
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
    data = _mutate(paper_data, "task.envelope.position.rho0", 0.1)
    setup = build(parse_scenario(data))
    with pytest.raises(
        EnvelopeError,
        match=r"envelope of 'x' infeasible at t = 0: e\(0\) <= 0 "
        r"needs -rho0 < e\(0\) < M rho0",
    ):
        setup.simulator.run(parse_scenario(data).q0)


def test_force_envelope_that_cannot_guarantee_contact_is_caught(paper_data):
    data = _mutate(paper_data, "task.envelope.force.overshoot", 0.5)  # 0.5 rho_f(0) = 2 N > f_d(0)
    scenario = parse_scenario(data)
    with pytest.raises(ContactGuaranteeError) as info:
        build(scenario).simulator.run(scenario.q0)
    assert str(info.value) == (
        "force envelope cannot guarantee contact: case A: M_f rho_f(t) < "
        "f_d(t) fails at t = 0 s (2 N >= 1 N)"
    )


def test_case_b_is_checked_when_the_initial_force_is_low(paper_data):
    data = _mutate(paper_data, "contact.plane.initial_force", 0.5)  # e_f(0) = -0.5 < 0
    scenario = parse_scenario(data)
    with pytest.raises(
        ContactGuaranteeError,
        match=r"case B: rho_f\(t\) < f_d\(t\) fails at "
        r"t = 0 s \(4 N >= 1 N\)",
    ):
        build(scenario).simulator.run(scenario.q0)


def test_unknown_scenario_and_bad_toml(tmp_path):
    with pytest.raises(
        ScenarioError,
        match=r"scenario 'nope' is neither a file nor a bundled "
        r"scenario \(paper",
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
