"""`scenario_toml`: what the toolkit writes for people reads back as the same data, with units."""

import numpy as np
import pytest
import tomllib

from pp_pin._resources import scenario_dir
from pp_pin.scenario import list_scenarios
from pp_pin.scenario.writing import scenario_toml


@pytest.mark.parametrize("name", list_scenarios())
def test_reads_back_as_the_same_data(name):
    data = tomllib.loads((scenario_dir() / f"{name}.toml").read_text())
    assert tomllib.loads(scenario_toml(data, ["a header", ""])) == data


def test_units_come_from_the_schema_and_the_table_they_are_in():
    data = {
        "task": {
            "position": {"type": "line", "start": [0.0, 0.0, 0.0], "duration": 1.0},
            "envelope": {
                "position": [{"rho0": 0.02, "rho_inf": 0.01}, {"rho0": 0.03, "rho_inf": 0.01}],
                "force": {"rho0": 2.0, "rho_inf": 1.0, "overshoot": 1.0},
            },
        },
        "robot": {"locked_joints": {"finger joint": 0.0}},
        "simulation": {"horizon": 4.0, "mode": "sampled"},
    }
    text = scenario_toml(data, ["Made by: a test"])
    lines = text.splitlines()
    assert lines[0] == "# Made by: a test"
    assert "[task]" not in lines  # a table of tables needs only its sub-tables' headers
    assert lines.count("[[task.envelope.position]]") == 2

    def has(start: str, end: str) -> bool:
        return any(line.startswith(start) and line.endswith(end) for line in lines)

    assert has("start = [0.0, 0.0, 0.0]", "# [m]") and has("rho0 = 2.0", "# [N]")
    assert has("duration = 1.0", "# [s]")
    assert any(line.startswith('"finger joint" = 0.0') and "[rad]" in line for line in lines)
    assert "overshoot = 1.0" in lines and 'mode = "sampled"' in lines  # no unit: no comment
    assert tomllib.loads(text) == data


def test_strings_with_control_characters_and_quotes_read_back():
    data = {"description": 'a "quoted"\ttab, a newline\n, DEL \x7f and é'}
    assert tomllib.loads(scenario_toml(data)) == data


def test_numpy_numbers_are_written_as_toml_numbers():
    data = {"controller": {"alpha": np.float64(2.5), "damping": [np.float64(1.0), np.int64(3)]}}
    text = scenario_toml(data)
    assert "np." not in text
    assert tomllib.loads(text) == {"controller": {"alpha": 2.5, "damping": [1.0, 3]}}
