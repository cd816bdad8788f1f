"""The scenario schema: every table and key of a scenario file (pydantic v2), a module per table.

Validation, docs/scenarios.md (`pp_pin.scenario.docs`) and the JSON Schema that editors
use (`pp-pin schema`) all come from these models. Each key is declared with `key`: its
type, default, bounds, unit and meaning. Checks across keys, and those that need a
domain object, are the models' ``_check`` validators; checks that need the robot are in
`pp_pin.scenario.reading`.

Conventions that `pp_pin.scenario.errors` relies on to phrase errors:

- every table is a `Table` (unknown keys forbidden, strict types, finite numbers);
- a choice between tables or value kinds is a `one_of` union, whose tags are
  ``"KEY=VALUE"`` (``"=number"``, ``"=list"`` … for a choice by the value's kind);
- a domain check raises `invalid`, optionally naming a key of the table.
"""

from ._keys import MAX_SEED, Table, Whole, key, kind_of, one_of
from .scenario_file import ScenarioFile
from .task import EnvelopeTable
from .trajectory import FORCE_TRAJECTORIES, POSITION_TRAJECTORIES

__all__ = [
    "FORCE_TRAJECTORIES",
    "MAX_SEED",
    "POSITION_TRAJECTORIES",
    "EnvelopeTable",
    "ScenarioFile",
    "Table",
    "Whole",
    "key",
    "kind_of",
    "one_of",
]
