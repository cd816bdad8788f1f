"""Scenario files (TOML): an experiment described in one file, loaded into immutable objects.

- `schema`: every table and key (pydantic models), the one source of validation, of
  docs/scenarios.md and of the JSON Schema;
- `reading`: file → checked `Scenario` (`load_scenario`, `parse_scenario`);
- `overrides`: ``dotted.key=value`` changes (`parse_override`, `apply_overrides`);
- `variants`: a loaded scenario changed on its TOML (`with_overrides`, `sampled`);
- `building`: `Scenario` → robot, plant, controller, simulator (`build`, `run_scenario`);
- `docs`: the Markdown reference and the JSON Schema (``pp-pin schema``).
"""

from .building import BASELINES, Setup, build, run_scenario
from .overrides import apply_overrides, parse_override
from .reading import list_scenarios, load_scenario, parse_scenario
from .spec import ContactSpec, OrientationSpec, PlaneSpec, Scenario, TaskSpec
from .variants import sampled, sampled_keys, with_overrides

__all__ = [
    "BASELINES",
    "ContactSpec",
    "OrientationSpec",
    "PlaneSpec",
    "Scenario",
    "Setup",
    "TaskSpec",
    "apply_overrides",
    "build",
    "list_scenarios",
    "load_scenario",
    "parse_override",
    "parse_scenario",
    "run_scenario",
    "sampled",
    "sampled_keys",
    "with_overrides",
]
