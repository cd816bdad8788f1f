"""What the schema says, for people and editors: docs/scenarios.md and the JSON Schema.

``pp-pin schema`` prints the JSON Schema, ``pp-pin schema --markdown`` the page;
tests/test_scenario_docs.py fails when the committed files differ from these.
"""

from __future__ import annotations

import json
import re
import sys
import typing
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel
from pydantic.fields import FieldInfo

from .errors import _bounds, _lengths, _members, _Node, _unwrap
from .schema import FORCE_TRAJECTORIES, POSITION_TRAJECTORIES, EnvelopeTable, ScenarioFile

TEMPLATE = Path(__file__).with_name("scenarios.md.in")
SCHEMA_URL = "https://json-schema.org/draft/2020-12/schema"

# tables documented once, under a placeholder, instead of at each place they are used
PLACEHOLDERS = {
    "<trajectory>": ("task.position", "task.force"),
    "<envelope>": ("task.envelope.position", "task.envelope.force", "task.orientation.envelope"),
}
_STOP = set().union(*PLACEHOLDERS.values())
_ITEM_KEYS = {"robot.locked_joints": "<joint>"}


def _is_table(annotation: Any) -> bool:
    return isinstance(annotation, type) and issubclass(annotation, BaseModel)


def _tables(node: _Node) -> list[tuple[str | None, type[BaseModel]]]:
    """The tables a node may be: (tag value, model) pairs; empty for a value."""
    members = _members(node)
    if members:
        found = []
        for tag, member in members.items():
            annotation = _unwrap(member).annotation
            if _is_table(annotation):
                found.append((tag.split("=", 1)[1], annotation))
        return found
    annotation = _unwrap(node).annotation
    return [(None, annotation)] if _is_table(annotation) else []


def _literal(value: Any) -> str:
    """A default as a TOML literal."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return re.sub(r"e([+-])0*(\d)", lambda m: f"e{m[1].strip('+')}{m[2]}", repr(value))
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_literal(v) for v in value) + "]"
    return str(value)


def _type(info: FieldInfo) -> str:
    extra = info.json_schema_extra or {}
    if "x-type" in extra:
        return extra["x-type"]
    node = _unwrap(_Node(info.annotation, tuple(info.metadata)))
    return _type_of(node)


def _type_of(node: _Node) -> str:
    annotation = node.annotation
    if _tables(node):
        return "table"
    members = _members(node)
    if members:
        return " or ".join(dict.fromkeys(_type_of(_unwrap(m)) for m in members.values()))
    origin = typing.get_origin(annotation)
    if annotation is bool:
        return "boolean"
    if annotation is float:
        return "number"
    if annotation is int:
        return "whole number"
    if annotation is str or origin is Literal:
        return "string"
    if origin is dict:
        return "table"
    if origin is list:
        item = _type_of(_unwrap(_Node(typing.get_args(annotation)[0], ())))
        low, high = _lengths(node)
        size = low if low == high else None
        plural = {"number": "numbers", "string": "strings"}.get(item, f"{item}s")
        return f"list of {size} {plural}" if size else f"list of {plural}"
    return str(annotation)


def _valid(info: FieldInfo) -> str:
    node = _unwrap(_Node(info.annotation, tuple(info.metadata)))
    parts = []
    if node.annotation is bool:
        parts.append("`true`, `false`")
    elif typing.get_origin(node.annotation) is Literal:
        parts.append(", ".join(f"`{a}`" for a in typing.get_args(node.annotation)))
    elif typing.get_origin(node.annotation) is list:
        item = _unwrap(_Node(typing.get_args(node.annotation)[0], ()))
        if typing.get_origin(item.annotation) is Literal:
            parts.append("each of " + ", ".join(f"`{a}`" for a in typing.get_args(item.annotation)))
    low, high = _lengths(node)
    if low and low > 1 and high is None:
        parts.append(f"at least {low}")
    both = _bounds(node)
    if both:
        parts.append(both)
    else:
        for item in node.metadata:
            for c in getattr(item, "metadata", [item]):
                for name, sign in (("gt", ">"), ("ge", "≥"), ("lt", "<"), ("le", "≤")):
                    if hasattr(c, name) and type(c).__name__ == name.title():
                        parts.append(f"{sign} {getattr(c, name):g}")
    extra = (info.json_schema_extra or {}).get("x-valid")
    if extra:
        parts.append(extra)
    if not parts and node.annotation is float and "x-type" not in (info.json_schema_extra or {}):
        parts.append("finite")
    return "; ".join(parts)


def _default(info: FieldInfo) -> str:
    if info.is_required():
        return "required"
    if info.default is None:
        return (info.json_schema_extra or {}).get("x-absent", "none")
    if isinstance(info.default, BaseModel):
        return "all defaults"
    return f"`{_literal(info.default)}`"


def _cells(info: FieldInfo) -> dict[str, str]:
    return {
        "type": _type(info),
        "unit": (info.json_schema_extra or {}).get("x-unit", "—"),
        "default": _default(info),
        "valid": _valid(info),
        "meaning": info.description or "",
    }


def _merge(key: str, found: list[tuple[str | None, FieldInfo]], every: list[str | None]) -> str:
    """One row for a key that the members ``found`` (of ``every`` member) have."""
    columns: dict[str, dict[str, list[str]]] = {}
    for tag, info in found:
        for column, text in _cells(info).items():
            columns.setdefault(column, {}).setdefault(text, [])
            if tag is not None and tag not in columns[column][text]:
                columns[column][text].append(tag)
    partial = len({t for t, _ in found}) < len(set(every))
    tags = [typing.get_args(info.annotation) for _, info in found]
    if all(typing.get_origin(info.annotation) is Literal for _, info in found) and all(
        len(t) == 1 for t in tags
    ):  # the key that picks the member: its choices are the members
        choices = ", ".join(f"`{t[0]}`" for t in dict.fromkeys(tags))
        cells = _cells(found[0][1])
        cells["valid"] = choices
        return "| " + " | ".join([f"`{key}`", *cells.values()]) + " |"
    cells = [f"`{key}`"]
    for column in ("type", "unit", "default", "valid", "meaning"):
        variants = columns[column]
        if len(variants) == 1:
            ((text, tags),) = variants.items()
            if partial and column == "default" and tags:
                text += " (" + ", ".join(f"`{t}`" for t in tags) + ")"
            cells.append(text)
        else:
            cells.append(
                "; ".join(
                    text + (" (" + ", ".join(f"`{t}`" for t in tags) + ")" if tags else "")
                    for text, tags in variants.items()
                )
            )
    return "| " + " | ".join(cell.replace("|", "\\|") for cell in cells) + " |"


def _rows(path: str, tables: list[tuple[str | None, type[BaseModel]]], recurse: bool) -> list[str]:
    fields: dict[str, list[tuple[str | None, FieldInfo]]] = {}
    for tag, model in tables:
        for name, info in model.model_fields.items():
            fields.setdefault(name, []).append((tag, info))
    every = [tag for tag, _ in tables]
    rows = []
    for name, found in fields.items():
        key = f"{path}.{name}" if path else name
        if path in PLACEHOLDERS and name == "origin":
            continue  # documented where the path is (task.position.origin)
        rows.append(_merge(key, found, every))
        _, info = found[0]
        if key in _ITEM_KEYS:
            item = _unwrap(_Node(info.annotation, ())).annotation
            value = typing.get_args(item)[1]
            rows.append(
                f"| `{key}.{_ITEM_KEYS[key]}` | {_type_of(_Node(value, ()))} | [rad] or [m] | "
                "required | a joint of the URDF (revolute, prismatic or continuous), inside "
                "its limits | the value the joint is locked at (a continuous joint: its angle) |"
            )
        sub = _tables(_Node(info.annotation, tuple(info.metadata)))
        if recurse and sub and key not in _STOP:
            rows.extend(_rows(key, sub, True))
        if key == "task.position":
            origin = POSITION_TRAJECTORIES["circle"].model_fields["origin"]
            rows.append(_merge("task.position.origin", [(None, origin)], [None]))
    return rows


def _section(name: str) -> list[tuple[str, list, bool]]:
    """The tables of a marker: (path, tables, recurse) for each."""
    if name == "top":
        return [("", [(None, ScenarioFile)], False)]
    if name == "<trajectory>":
        merged = [*POSITION_TRAJECTORIES.items(), *FORCE_TRAJECTORIES.items()]
        return [(name, merged, False)]
    if name == "<envelope>":
        return [(name, [(None, EnvelopeTable)], False)]
    sections = []
    for path in name.split("+"):
        info = ScenarioFile.model_fields[path]
        sections.append((path, _tables(_Node(info.annotation, tuple(info.metadata))), True))
    return sections


HEADER = "| key | type | unit | default | valid | meaning |\n|---|---|---|---|---|---|"


def markdown() -> str:
    """docs/scenarios.md: the template's prose, a key table at each ``<!-- keys: ... -->``."""

    def table(match: re.Match) -> str:
        rows = [row for path, tables, recurse in _section(match[1]) for row in
                _rows(path, tables, recurse)]  # fmt: skip
        return "\n".join([HEADER, *rows]).replace("|  |", "| |")

    return re.sub(r"<!-- keys: (\S+) -->", table, TEMPLATE.read_text())


def _tidy(schema: Any) -> Any:
    """Titles out (noise in an editor), units into descriptions, no null defaults."""
    if isinstance(schema, dict):
        out = {}
        for name, value in schema.items():
            if name == "title" and isinstance(value, str) and "properties" not in schema:
                continue
            if name in ("x-type", "x-absent", "x-valid") or (name == "default" and value is None):
                continue
            out[name] = _tidy(value)
        if out.get("type") in ("number", "integer"):  # what a float holds, at most
            if not {"maximum", "exclusiveMaximum"} & out.keys():
                out["maximum"] = sys.float_info.max
            if not {"minimum", "exclusiveMinimum"} & out.keys():
                out["minimum"] = -sys.float_info.max
        unit = out.pop("x-unit", "—")
        if unit != "—" and "description" in out:
            out["description"] = f"{out['description']} {unit}"
        return out
    if isinstance(schema, list):
        return [_tidy(v) for v in schema]
    return schema


def json_schema(model: type[BaseModel] = ScenarioFile) -> dict:
    """The JSON Schema of a file of ``model`` (a scenario by default)."""
    schema = _tidy(model.model_json_schema())
    return {"$schema": SCHEMA_URL, **schema}


def json_schema_text(model: type[BaseModel] = ScenarioFile) -> str:
    """`json_schema` as the text of the committed file."""
    return json.dumps(json_schema(model), indent=2, ensure_ascii=False) + "\n"
