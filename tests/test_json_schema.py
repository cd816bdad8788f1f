"""The JSON Schema of scenario files, checked by an independent validator (jsonschema).

Every bundled scenario and campaign must validate; every malformed scenario of
tests/scenarios_malformed/ is either caught by the JSON Schema (so an editor marks it as
it is typed) or listed here with what catches it later.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import jsonschema
import pytest

from pp_pin._resources import scenario_dir

if sys.version_info >= (3, 11):
    import tomllib
else:
    import tomli as tomllib

SCHEMAS = scenario_dir() / "schema"
MALFORMED = sorted((Path(__file__).parent / "scenarios_malformed").glob("[!_]*.toml"))
BUNDLED = sorted(scenario_dir().glob("*.toml"))
# what the JSON Schema cannot say, and what says it instead
LATER = {
    "invalid_toml": "the TOML reader",
    "rho_inf_above_rho0": "the schema's checks across keys (Envelope)",
    "piecewise_times_not_increasing": "the schema's checks across keys (Piecewise)",
    "piecewise_values_count": "the schema's checks across keys (one value per time)",
    "q0_wrong_length": "load_scenario, against the robot",
    "q0_outside_joint_limits": "load_scenario, against the robot",
    "unknown_frame": "load_scenario, against the robot",
    "unknown_robot": "load_scenario, against the robot",
    "contact_not_guaranteed": "the physics, at the start of the run",
    "infeasible_position_envelope": "the physics, at the start of the run",
    "tip_not_in_contact": "the physics, at the start of the run",
}


def validator(name: str) -> jsonschema.Draft202012Validator:
    schema = json.loads((SCHEMAS / f"{name}.json").read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


@pytest.mark.parametrize("path", BUNDLED, ids=lambda p: p.stem)
def test_bundled_scenarios_validate_and_name_the_schema(path):
    lines = path.read_text().splitlines()
    assert lines[0].startswith("#:schema "), f"{path.name}: no #:schema line first"
    target = (path.parent / lines[0].removeprefix("#:schema ").strip()).resolve()
    assert target == (SCHEMAS / "scenario.json").resolve()
    errors = [e.message for e in validator("scenario").iter_errors(tomllib.loads(path.read_text()))]
    assert errors == []


def test_bundled_campaigns_validate_and_name_the_schema():
    paths = sorted((scenario_dir() / "campaigns").glob("*.toml"))
    assert paths
    for path in paths:
        first = path.read_text().splitlines()[0]
        assert (path.parent / first.removeprefix("#:schema ")).resolve() == (
            SCHEMAS / "campaign.json"
        ).resolve()
        assert list(validator("campaign").iter_errors(tomllib.loads(path.read_text()))) == []


@pytest.mark.parametrize("path", MALFORMED, ids=lambda p: p.stem)
def test_malformed_scenarios_are_caught_by_the_json_schema_or_listed(path):
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError:
        assert path.stem in LATER
        return
    caught = not validator("scenario").is_valid(data)
    assert caught == (path.stem not in LATER), (
        f"{path.stem}: {'caught' if caught else 'not caught'} by the JSON Schema"
    )


def test_most_mistakes_are_caught_as_they_are_typed():
    assert set(LATER) <= {p.stem for p in MALFORMED}
    assert len(MALFORMED) - len(LATER) >= 18


def test_pp_pin_schema_prints_the_committed_schemas():
    for flags, name in (([], "scenario"), (["--campaign"], "campaign")):
        done = subprocess.run(
            [sys.executable, "-m", "pp_pin.cli", "schema", *flags],
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert done.returncode == 0, done.stderr
        assert done.stdout == (SCHEMAS / f"{name}.json").read_text()
