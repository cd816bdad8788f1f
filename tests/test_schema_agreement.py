"""The JSON Schema and the loader agree, value class by value class (a generated corpus).

Each case sets one key of a bundled scenario to a value of one class (a whole number
written as a float, a fraction, zero, a negative, a number no float holds, a boolean, a
string, a list with a repeated item …) or adds a key of the sampled loop to a
continuous-time scenario; the independent validator (jsonschema) and the loader's schema
(`pp_pin.scenario.reading.validate`) must give the same verdict. The keys are chosen so
that no check across keys that the JSON Schema cannot express (ρ0 > ρ∞, a robot's joint
count) decides the case.
"""

from __future__ import annotations

import copy
import json
import sys

import jsonschema
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pp_pin._resources import scenario_dir
from pp_pin.exceptions import ScenarioError
from pp_pin.scenario.reading import validate
from pp_pin.scenario.schema import ScenarioFile

if sys.version_info >= (3, 11):
    import tomllib
else:
    import tomli as tomllib

SCHEMA = jsonschema.Draft202012Validator(
    json.loads((scenario_dir() / "schema" / "scenario.json").read_text())
)
NUMBERS = {  # key → (scenario, the class of value it takes)
    "simulation.horizon": ("paper", "positive"),
    "simulation.rtol": ("paper", "positive"),
    "controller.alpha": ("paper", "positive"),
    "controller.zeta_r": ("paper", "positive"),
    "controller.jacobian_damping": ("paper", "non-negative"),
    "robot.friction_velocity": ("paper", "positive"),
    "sensors.force.latency": ("paper_sampled", "count"),
    "sensors.force.seed": ("paper_sampled", "count"),
    "sensors.encoders.seed": ("paper_sampled", "count"),
    "sensors.force.noise_std": ("paper_sampled", "non-negative"),
}
VALUES = st.sampled_from(
    [1, 1.0, 2, 2.0, 0.5, 0, 0.0, -1, -1.0, 3, 10**309, -(10**309), 1e300, 1e6, 2e5,
     True, False, "1", [1], {}]
)  # fmt: skip
SAMPLED_ONLY = {"control_period": 1e-3, "physics_dt": 1e-4, "envelope_policy": "saturate"}


def data_of(name: str) -> dict:
    return tomllib.loads((scenario_dir() / f"{name}.toml").read_text())


DATA = {name: data_of(name) for name in ("paper", "paper_sampled", "panda_1khz")}


def set_key(data: dict, dotted: str, value: object) -> dict:
    data = copy.deepcopy(data)
    *tables, last = dotted.split(".")
    node = data
    for table in tables:
        node = node.setdefault(table, {})
    node[last] = value
    return data


def verdicts(data: dict) -> tuple[bool, bool]:
    """(the JSON Schema accepts it, the loader's schema accepts it)."""
    try:
        validate(ScenarioFile, data)
        loaded = True
    except ScenarioError:
        loaded = False
    return SCHEMA.is_valid(data), loaded


@settings(max_examples=300, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(key=st.sampled_from(sorted(NUMBERS)), value=VALUES)
def test_a_number_is_refused_by_both_or_by_neither(key, value):
    scenario, _ = NUMBERS[key]
    data = set_key(DATA[scenario], key, value)
    schema, loader = verdicts(data)
    assert schema == loader, f"{key} = {value!r}: JSON Schema {schema}, loader {loader}"


@pytest.mark.parametrize(("value", "valid"), [(1.0, True), (1.5, False), (2**70, False)])
def test_a_latency_written_as_a_float_is_a_whole_number_for_both(value, valid):
    data = set_key(DATA["paper_sampled"], "sensors.force.latency", value)
    assert verdicts(data) == (valid, valid)


def test_a_horizon_past_the_simulated_limit_is_refused_by_both():
    assert verdicts(set_key(DATA["paper"], "simulation.horizon", 2e5)) == (False, False)


@pytest.mark.parametrize("components", [["x", "x"], ["z", "y", "z"]])
def test_repeated_orientation_components_are_refused_by_both(components):
    data = set_key(DATA["panda_1khz"], "task.orientation.components", components)
    assert verdicts(data) == (False, False)


@pytest.mark.parametrize(("key", "value"), sorted(SAMPLED_ONLY.items()))
def test_a_sampled_loop_key_in_a_continuous_scenario_is_refused_by_both(key, value):
    data = set_key(DATA["paper"], f"simulation.{key}", value)
    assert verdicts(data) == (False, False)
    sampled = set_key(data, "simulation.mode", "sampled")
    assert verdicts(sampled) == (True, True)


def test_measurement_models_and_a_rate_limit_need_the_sampled_loop_for_both():
    continuous = copy.deepcopy(DATA["paper_sampled"])
    del continuous["simulation"]["mode"]
    for name in ("control_period", "physics_dt", "envelope_policy"):
        continuous["simulation"].pop(name, None)
    assert verdicts(continuous) == (False, False)  # it keeps its [sensors]
    del continuous["sensors"]
    assert verdicts(continuous) == (True, True)
    limited = set_key(continuous, "actuators.rate_limit", 1000.0)
    assert verdicts(limited) == (False, False)
