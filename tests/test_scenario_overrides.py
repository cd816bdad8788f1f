"""Overrides of scenario keys by dotted path, validated by the scenario parser."""

import json
import subprocess
import sys

import pytest

from pp_pin.exceptions import ScenarioError
from pp_pin.scenario import apply_overrides, load_scenario, parse_override


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("contact.normal_force.stiffness=5000", ("contact.normal_force.stiffness", 5000)),
        ("task.envelope.force.rho_inf = 1e-2", ("task.envelope.force.rho_inf", 0.01)),
        ("contact.friction.law=none", ("contact.friction.law", "none")),
        ('robot.urdf="ur5"', ("robot.urdf", "ur5")),
        ("robot.q0=[0.1, 0.2, 0.3]", ("robot.q0", [0.1, 0.2, 0.3])),
    ],
)
def test_values_are_toml_literals_or_bare_strings(text, expected):
    assert parse_override(text) == expected


def test_overrides_reach_the_scenario_and_leave_the_data_alone():
    scenario = load_scenario(
        "paper",
        {
            "contact.normal_force.stiffness": 20000,
            "contact.friction.mu": 0.1,
            "simulation.horizon": 1.5,
            "plant.payload": 0.2,
        },
    )
    assert scenario.contact.normal_law.stiffness_coefficient == 20000
    assert scenario.contact.friction.mu == 0.1
    assert scenario.simulation.horizon == 1.5
    assert scenario.plant.payload == 0.2 and scenario.plant.mass_scale == 1.0
    data = {"a": {"b": 1}}
    assert apply_overrides(data, {"a.b": 2, "c.d": 3}) == {"a": {"b": 2}, "c": {"d": 3}}
    assert data == {"a": {"b": 1}}
    listed = {"p": [{"r": 1}, {"r": 2}]}
    assert apply_overrides(listed, {"p.1.r": 5}) == {"p": [{"r": 1}, {"r": 5}]}


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (
            {"contact.normal_force.stifness": 1.0},
            "contact.normal_force.stifness: unknown key (did you mean 'stiffness'? valid here: "
            "exponent, law, stiffness)",
        ),
        (
            {"contact.normal_force.stiffness": "abc"},
            ("contact.normal_force.stiffness: expected a number, got 'abc'"),
        ),
        (
            {"contact.friction.law": "glue"},
            ("contact.friction.law: 'glue' is not one of coulomb, viscous, none"),
        ),
        (
            {"robot.urdf.name": 1},
            (
                "override 'robot.urdf.name': robot.urdf is 'paper_arm', not a table that "
                "holds 'name'"
            ),
        ),
        (
            {"task.envelope.position.0.rho_inf": 1},
            (
                "task.envelope.position.0: unknown key "
                "(valid here: decay, overshoot, rho0, rho_inf, scale)"
            ),
        ),
        (
            {"simulation..horizon": 1},
            "override 'simulation..horizon': empty part in the dotted key",
        ),
    ],
)
def test_bad_overrides_name_the_key(overrides, message):
    with pytest.raises(ScenarioError) as info:
        load_scenario("paper", overrides)
    assert str(info.value) == message


def test_bad_override_text():
    with pytest.raises(ScenarioError) as info:
        parse_override("simulation.horizon")
    assert str(info.value) == (
        "override 'simulation.horizon': expected KEY=VALUE, e.g. simulation.horizon=2"
    )


def test_run_command_takes_set(tmp_path):
    done = subprocess.run(
        [
            sys.executable, "-m", "pp_pin.cli", "run", "paper", "--out", str(tmp_path),
            "--no-figures", "--set", "simulation.horizon=0.05", "--set", "plant.mass_scale=2",
        ],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["t_end"] == pytest.approx(0.05)
    bad = subprocess.run(
        [sys.executable, "-m", "pp_pin.cli", "run", "paper", "--out", str(tmp_path),
         "--set", "plant.mass_scale=-1"],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert bad.returncode == 2
    assert bad.stderr == "pp-pin: error: plant.mass_scale: must be > 0, got -1\n"


def test_an_override_into_a_list_of_tables_needs_its_index():
    data = {"task": {"envelope": {"position": [{"rho0": 1.0}, {"rho0": 2.0}]}}}
    with pytest.raises(ScenarioError) as info:
        apply_overrides(data, {"task.envelope.position.rho0": 3.0})
    assert str(info.value) == (
        "override 'task.envelope.position.rho0': task.envelope.position is a list of tables: "
        "set the whole list (task.envelope.position=[...]) or one table's key "
        "(task.envelope.position.0.KEY=...)"
    )
    with pytest.raises(ScenarioError, match=r"task\.envelope\.position\.2 needs an index 0\.\.1"):
        apply_overrides(data, {"task.envelope.position.2.rho0": 3.0})
    changed = apply_overrides(data, {"task.envelope.position.1.rho0": 3.0})
    assert changed["task"]["envelope"]["position"] == [{"rho0": 1.0}, {"rho0": 3.0}]
    assert data["task"]["envelope"]["position"][1] == {"rho0": 2.0}  # a copy


def test_an_override_sets_one_item_of_a_list_of_values_by_its_index():
    data = {"robot": {"q0": [0.1, 0.2, 0.3]}}
    assert apply_overrides(data, {"robot.q0.1": 0.5}) == {"robot": {"q0": [0.1, 0.5, 0.3]}}
    assert data == {"robot": {"q0": [0.1, 0.2, 0.3]}}  # the input is not changed
    with pytest.raises(ScenarioError) as info:
        apply_overrides(data, {"robot.q0.x": 1.0})
    assert str(info.value) == (
        "override 'robot.q0.x': robot.q0 is a list of values: set the whole list (robot.q0=[...])"
    )
