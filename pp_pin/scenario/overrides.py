"""Overrides: ``dotted.key=value`` set on a scenario's TOML data before it is checked."""

from __future__ import annotations

import copy
import sys
from collections.abc import Mapping

from .._text import too_long
from ..exceptions import ScenarioError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


def parse_override(text: str) -> tuple[str, object]:
    """Split ``"dotted.key=value"``; the value is a TOML literal, or else a bare string.

    Examples: ``contact.normal_force.stiffness=5000``, ``contact.friction.law=none``,
    ``robot.q0=[0.7, 0.8, 1.5]``, ``task.envelope.position.1.rho_inf=1e-3`` (an index
    picks a table of a list).
    """
    key, sep, raw = text.partition("=")
    key, raw = key.strip(), raw.strip()
    if not sep or not key or not raw:
        raise ScenarioError(f"override {text!r}: expected KEY=VALUE, e.g. simulation.horizon=2")
    try:
        value = tomllib.loads(f"value = {raw}")["value"]
    except tomllib.TOMLDecodeError:
        value = raw
    except ValueError as exc:  # an over-long integer
        raise ScenarioError(f"{key}: {too_long(exc)}") from None
    return key, value


def apply_overrides(data: dict, overrides: Mapping[str, object]) -> dict:
    """A copy of the TOML ``data`` with each dotted key set to its value.

    Missing tables on the way are created; `parse_scenario` then validates the values
    (and rejects unknown keys) with its usual messages naming the key.
    """
    data = copy.deepcopy(data)
    for key, value in overrides.items():
        parts = key.split(".")
        if not all(parts):
            raise ScenarioError(f"override {key!r}: empty part in the dotted key")
        node = data
        for depth, part in enumerate(parts[:-1]):
            where = ".".join(parts[: depth + 1])
            if isinstance(node, list):
                if not (part.isdigit() and int(part) < len(node)):
                    raise ScenarioError(
                        f"override {key!r}: {where} needs an index 0..{len(node) - 1}"
                    )
                node = node[int(part)]
            else:
                node = node.setdefault(part, {})
            if not isinstance(node, (dict, list)):
                raise ScenarioError(
                    f"override {key!r}: {where} is {node!r}, not a table that holds "
                    f"{parts[depth + 1]!r}"
                )
        last = parts[-1]
        if isinstance(node, list) and last.isdigit() and int(last) < len(node):
            node[int(last)] = copy.deepcopy(value)  # one item of a list: robot.q0.1=0.5
            continue
        if isinstance(node, list):
            what = "tables" if any(isinstance(v, dict) for v in node) else "values"
            raise ScenarioError(
                f"override {key!r}: {'.'.join(parts[:-1])} is a list of {what}: set the whole "
                f"list ({'.'.join(parts[:-1])}=[...])"
                + (
                    f" or one table's key ({'.'.join(parts[:-1])}.0.KEY=...)"
                    if what == "tables"
                    else ""
                )
            )
        node[parts[-1]] = copy.deepcopy(value)
    return data
