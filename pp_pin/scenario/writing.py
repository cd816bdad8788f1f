"""A scenario as TOML text, each value with its unit in a comment (read from the schema).

For files the toolkit writes for people to read and edit (``pp-pin tune``'s ``tuned.toml``):
the units are the ones docs/scenarios.md gives, the reference's and the error's resolved
to [m], [N] or [rad] by the table they are in.
"""

from __future__ import annotations

import json
import numbers
import typing
from collections.abc import Sequence
from typing import Any

from pydantic import BaseModel

from .docs import _is_table, _literal
from .errors import TAG, _members, _Node, _unwrap
from .schema import ScenarioFile

COMMENT_COLUMN = 52  # where the unit comments start, as in the bundled scenarios
FAMILY_UNITS = {  # what "ref." and "err." are in each table
    "task.position": "[m]",
    "task.force": "[N]",
    "task.envelope.position": "[m]",
    "task.envelope.force": "[N]",
    "task.orientation.envelope": "[rad]",
}
ITEM_UNITS = {"robot.locked_joints": "[rad] or [m]"}  # tables of free keys: their values'


def scenario_toml(data: dict, header: Sequence[str] = ()) -> str:
    """``data`` (a scenario's TOML data) as TOML text, ``header`` as comment lines on top.

    A header line is one comment line whatever it holds: control characters (a newline in
    a path) and what UTF-8 cannot encode (a path's bytes that are not UTF-8) are escaped.
    """
    lines = [f"# {_comment(line)}".rstrip() for line in header]
    _table(lines, (), ScenarioFile, data)
    return "\n".join(lines).strip("\n") + "\n"


def _comment(text: str) -> str:
    """``text`` as the body of one TOML comment line (TOML forbids control characters there)."""
    text = text.encode("utf-8", "backslashreplace").decode("utf-8")
    return "".join(c if c == "\t" or c.isprintable() else repr(c)[1:-1] for c in text)


def _model(node: _Node, value: Any) -> type[BaseModel] | None:
    """The table a value of this schema node is (None: a plain value or a table of items)."""
    members = _members(node)
    if members:
        found = None
        for tag, member in members.items():
            key, _, wanted = tag.partition(TAG)
            model = _model(member, value)
            if model is not None and (not wanted or str(value.get(key)) == wanted):
                return model
            found = found or model
        return found  # the default member when the tag key is absent
    annotation = _unwrap(node).annotation
    if isinstance(value, list) and typing.get_origin(annotation) is list and value:
        return _model(_Node(typing.get_args(annotation)[0], ()), value[0])
    return annotation if _is_table(annotation) and isinstance(value, dict) else None


def _unit(path: tuple[str, ...], model: type[BaseModel] | None, key: str) -> str:
    dotted = ".".join(path)
    if model is None:
        return ITEM_UNITS.get(dotted, "—")
    info = model.model_fields.get(key)
    unit = (info.json_schema_extra or {}).get("x-unit", "—") if info is not None else "—"
    return FAMILY_UNITS.get(dotted, unit) if unit in ("ref.", "err.") else unit


def _value(value: Any) -> str:
    """A TOML literal (strings: basic strings, every control character escaped)."""
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False).replace("\x7f", "\\u007f")
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    if isinstance(value, numbers.Integral) and not isinstance(value, bool):
        return str(int(value))  # numpy's integers too
    if isinstance(value, numbers.Real):
        return _literal(float(value))  # numpy's floats print as np.float64(…)
    return _literal(value)


def _key(key: str) -> str:
    """A bare key, or a quoted one when it needs it."""
    bare = key and all(c.isascii() and (c.isalnum() or c in "-_") for c in key)
    return key if bare else _value(key)


def _is_tables(value: Any) -> bool:
    return isinstance(value, dict) or (
        isinstance(value, list) and bool(value) and all(isinstance(v, dict) for v in value)
    )


def _table(
    lines: list[str], path: tuple[str, ...], model: type[BaseModel] | None, data: dict
) -> None:
    for key, value in data.items():
        if _is_tables(value):
            continue
        text = f"{_key(key)} = {_value(value)}"
        unit = _unit(path, model, key)
        if unit != "—":
            text = f"{text.ljust(COMMENT_COLUMN - 1)} # {unit}"
        lines.append(text)
    for key, value in data.items():
        if not _is_tables(value):
            continue
        sub = (*path, key)
        info = model.model_fields.get(key) if model is not None else None
        node = _Node(info.annotation, tuple(info.metadata)) if info is not None else None
        name = ".".join(map(_key, sub))
        for item in value if isinstance(value, list) else [value]:
            implicit = isinstance(value, dict) and item and all(map(_is_tables, item.values()))
            if not implicit:  # a table of tables only needs its sub-tables' headers
                lines += ["", f"[[{name}]]" if isinstance(value, list) else f"[{name}]"]
            _table(lines, sub, _model(node, item) if node is not None else None, item)
