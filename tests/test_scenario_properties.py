"""Property-based hostile scenarios (hypothesis): valid bundled scenarios, mutated.

One mutation per example, on the paper arm's continuous and sampled scenarios: a value of
another type, a non-finite or extreme number, a missing or an extra key, or the file in
another encoding. Every outcome is a `PPPinError` whose message names a scenario key (or
the file), or a run with a defined status whose finished result holds no NaN; never
another exception. Runs are kept short (the horizon is cut to 10 ms unless the mutation
is the horizon itself, and a run that would take more than 2e4 steps is only built);
the examples are derandomized (the same on every run).
"""

from __future__ import annotations

import copy
import logging
import math
import re

import numpy as np
import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pp_pin._resources import scenario_dir
from pp_pin._text import read_toml
from pp_pin.exceptions import PPPinError
from pp_pin.scenario import build, load_scenario, run_scenario
from pp_pin.simulation.verdict import STATUSES

SETTINGS = settings(
    max_examples=30,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
SCENARIOS = ("paper", "paper_sampled")
HORIZON = 0.01
TABLES = ("robot", "contact", "task", "controller", "simulation", "sensors", "actuators", "plant")
NAMES_A_KEY = re.compile(r"\b(" + "|".join(TABLES) + r"|description)\b")
MAX_STEPS = 20_000


def leaves(data, path=()):
    """The dotted paths of every value in a TOML document (list items by index)."""
    if isinstance(data, dict):
        for key, value in data.items():
            yield from leaves(value, (*path, key))
    elif isinstance(data, list) and data and all(isinstance(v, dict) for v in data):
        for i, value in enumerate(data):
            yield from leaves(value, (*path, i))
    else:
        yield path


def parent_of(data, path):
    node = data
    for part in path[:-1]:
        node = node[part]
    return node


VALUES = st.one_of(
    st.sampled_from(
        [math.nan, math.inf, -math.inf, 1e300, -1e300, 1e-300, -1e-300, 0.0, -1.0, 0, -1, 2**70]
    ),
    st.sampled_from(["", "nan", "1e300", "\x00", "ü" * 3, True, False, [], {}, [math.nan]]),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=4),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(2**80), max_value=2**80),
)
KINDS = ("replace", "replace", "replace", "delete", "extra", "encoding")
ENCODINGS = ("utf-16", "utf-32", "latin-1", "utf-8-bom", "cp1252")


def mutate(data: dict, draw) -> tuple[dict, bytes | None, str]:
    """A mutated copy of ``data`` (or its file bytes for an encoding) and what was done."""
    data = copy.deepcopy(data)
    kind = draw(st.sampled_from(KINDS))
    if kind == "encoding":
        encoding = draw(st.sampled_from(ENCODINGS))
        data["description"] = "Bras articulé — «test» µ"
        text = tomli_w.dumps(data)
        raw = b"\xef\xbb\xbf" + text.encode() if encoding == "utf-8-bom" else None
        return data, raw or text.encode(encoding, errors="replace"), f"encoding {encoding}"
    paths = sorted(leaves(data), key=str)
    path = draw(st.sampled_from(paths))
    node = parent_of(data, path)
    if kind == "delete":
        del node[path[-1]]
    elif kind == "extra":
        node[draw(st.sampled_from(["extra", "horizon_", "Type", "q0 "]))] = 1.0
    else:
        node[path[-1]] = draw(VALUES)
    return data, None, f"{kind} {'.'.join(map(str, path))}"


def run_briefly(data: dict, mutation: str):
    """Cut the horizon (unless it is what was mutated); None when the run would be long."""
    simulation = data.setdefault("simulation", {})
    if isinstance(simulation, dict) and "simulation.horizon" not in mutation:
        simulation["horizon"] = HORIZON
    return data


@pytest.mark.parametrize("name", SCENARIOS)
@SETTINGS
@given(st.data())
def test_a_mutated_bundled_scenario_is_refused_by_key_or_runs_to_a_status(
    name, tmp_path_factory, data
):
    original = read_toml(scenario_dir() / f"{name}.toml", PPPinError)
    mutated, raw, mutation = mutate(original, data.draw)
    path = tmp_path_factory.mktemp("scenario") / f"{name}.toml"
    if raw is None:
        try:
            raw = tomli_w.dumps(run_briefly(mutated, mutation)).encode()
        except (TypeError, ValueError):  # not writable as TOML (e.g. a NaN key): no case
            return
    path.write_bytes(raw)
    logging.disable(logging.WARNING)  # the warnings are not what is tested here
    try:
        scenario = load_scenario(path)
        sampling = scenario.sampling
        horizon = scenario.simulation.horizon
        step = sampling.control_period if sampling else scenario.simulation.output_dt
        physics = sampling.physics_dt if sampling and sampling.physics_dt else step
        if horizon / min(step, physics) > MAX_STEPS or (sampling and horizon > 10 * HORIZON):
            build(scenario)  # too long a run for a test: built only
            return
        result = run_scenario(scenario)  # as `pp-pin run` does
    except PPPinError as exc:
        message = str(exc)
        assert "\n" not in message, (mutation, message)
        assert NAMES_A_KEY.search(message) or str(path) in message, (mutation, message)
        return
    finally:
        logging.disable(logging.NOTSET)
    status = result.metrics["status"]
    assert status in STATUSES, (mutation, status)
    if status == "finished":
        for key in ("t", "q", "dq", "f", "u", "p"):
            assert np.all(np.isfinite(result[key])), (mutation, key)
