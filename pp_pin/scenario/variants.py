"""Variants of a loaded scenario, made on its TOML data so that a result keeps the run.

A `Scenario` is immutable; a variant is its TOML source with dotted keys set, parsed
again (`with_overrides`). `dataclasses.replace` would drop that source, and with it the
``scenario.toml`` a saved result writes so that ``plot`` and ``view`` rebuild the run.
"""

from __future__ import annotations

from collections.abc import Mapping

from ..exceptions import ScenarioError
from ..simulation import SamplingOptions
from .overrides import apply_overrides
from .reading import parse_scenario
from .spec import Scenario


def with_overrides(scenario: Scenario, overrides: Mapping[str, object]) -> Scenario:
    """The scenario parsed again from its `Scenario.source` with dotted keys set.

    The keys are those of `apply_overrides`, e.g. ``{"simulation.horizon": 1.0}``.

    Raises:
        ScenarioError: A scenario built in Python (or by `dataclasses.replace`), which
            has no source.
    """
    if scenario.source is None:
        raise ScenarioError(
            f"scenario {scenario.name!r} has no TOML source to override: load it with "
            "load_scenario or parse_scenario"
        )
    return parse_scenario(apply_overrides(scenario.source, overrides), scenario.name)


def sampled_keys(data: Mapping, period: float | None = None) -> dict[str, object]:
    """The dotted keys that make a scenario's TOML ``data`` a sampled loop at T_s [s].

    ``period`` None: the scenario's own T_s, else `SamplingOptions`' default. A scenario
    without measurement models gets the typical ones (``[sensors.force]`` and
    ``[sensors.encoders]`` with their defaults).
    """
    simulation = data.get("simulation", {})
    if period is None:
        own = simulation.get("control_period") if simulation.get("mode") == "sampled" else None
        period = SamplingOptions().control_period if own is None else own
    keys: dict[str, object] = {"simulation.mode": "sampled", "simulation.control_period": period}
    sensors = data.get("sensors", {})
    for name in ("force", "encoders"):
        if name not in sensors:
            keys[f"sensors.{name}"] = {}
    return keys


def sampled(scenario: Scenario, period: float | None = None) -> Scenario:
    """The scenario as a sampled loop at T_s [s], typical sensors where it has none.

    See `sampled_keys`; parsed again from the scenario's source (`with_overrides`).
    """
    if scenario.source is None:
        raise ScenarioError(
            f"scenario {scenario.name!r} has no TOML source to make sampled: load it with "
            "load_scenario or parse_scenario"
        )
    return with_overrides(scenario, sampled_keys(scenario.source, period))
