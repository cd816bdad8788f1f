"""Scenario errors in words: a pydantic error record (loc, type, ctx) → one message naming the key.

pydantic's own messages name neither the dotted key nor the valid choices, and know
nothing of misspellings; here each record is phrased from its type and context, with the
schema at its location to list the valid keys, choices and ranges (see the conventions in
`pp_pin.scenario.schema`).
"""

from __future__ import annotations

import datetime
import difflib
import math
import types
import typing
from typing import Any, Literal, Union

import annotated_types
from pydantic import BaseModel, ValidationError
from pydantic.fields import FieldInfo

TAG = "="  # union tags are "KEY=VALUE"; loc parts holding one are not keys


class _Node(typing.NamedTuple):
    """The schema at a location: its type and constraints."""

    annotation: Any
    metadata: tuple


def _unwrap(node: _Node) -> _Node:
    """Strip Annotated and Optional, collecting the constraints."""
    annotation, metadata = node
    while True:
        if typing.get_origin(annotation) is typing.Annotated:
            annotation, *extra = typing.get_args(annotation)
            metadata = (*metadata, *extra)
            continue
        args = typing.get_args(annotation)
        if typing.get_origin(annotation) in (Union, types.UnionType):
            others = [a for a in args if a is not type(None)]
            if len(others) == 1 and len(others) < len(args):
                annotation = others[0]
                continue
        return _Node(annotation, metadata)


def _field(model: type[BaseModel], name: str) -> _Node | None:
    info: FieldInfo | None = model.model_fields.get(name)
    if info is None:
        return None
    return _Node(info.annotation, tuple(info.metadata))


def _members(node: _Node) -> dict[str, _Node]:
    """The members of a tagged union by tag (empty if ``node`` is no such union)."""
    annotation = _unwrap(node).annotation
    if typing.get_origin(annotation) not in (Union, types.UnionType):
        return {}
    members = {}
    for arg in typing.get_args(annotation):
        if typing.get_origin(arg) is typing.Annotated:
            _, *extra = typing.get_args(arg)
            tags = [e.tag for e in extra if type(e).__name__ == "Tag"]
            if tags:
                members[tags[0]] = _Node(arg, ())
    return members


def walk(root: type[BaseModel], loc: tuple) -> tuple[list, _Node | None]:
    """The key path of ``loc`` (tags dropped) and the schema node it ends at."""
    node: _Node | None = _Node(root, ())
    path: list = []
    for part in loc:
        if node is None:
            path.append(part)
            continue
        if isinstance(part, str) and TAG in part:
            node = _members(node).get(part)
            continue
        path.append(part)
        annotation = _unwrap(node).annotation
        origin = typing.get_origin(annotation)
        if isinstance(annotation, type) and issubclass(annotation, BaseModel):
            node = _field(annotation, part)
        elif origin in (list, tuple):
            node = _Node(typing.get_args(annotation)[0], ())
        elif origin is dict:
            node = _Node(typing.get_args(annotation)[1], ())
        else:
            node = None
    return path, node


def dotted(path: list) -> str:
    """``["task", "values", 1]`` → ``"task.values[1]"``."""
    text = ""
    for part in path:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text


def _table_keys(node: _Node | None) -> list[str]:
    annotation = None if node is None else _unwrap(node).annotation
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return sorted(annotation.model_fields)
    return []


def _choices(node: _Node | None) -> list[str]:
    annotation = None if node is None else _unwrap(node).annotation
    if typing.get_origin(annotation) is Literal:
        return [str(a) for a in typing.get_args(annotation)]
    return []


def _bounds(node: _Node | None) -> str | None:
    """``"in [0, 1]"``-style text when ``node`` has a lower and an upper bound."""
    if node is None:
        return None
    found = {}
    for item in _unwrap(node).metadata:
        for constraint in getattr(item, "metadata", [item]):
            for name in ("gt", "ge", "lt", "le"):
                if isinstance(constraint, getattr(annotated_types, name.title())):
                    found[name] = getattr(constraint, name)
    low = [(k, v) for k, v in found.items() if k in ("gt", "ge")]
    high = [(k, v) for k, v in found.items() if k in ("lt", "le")]
    if not (low and high):
        return None
    (lk, lv), (hk, hv) = low[0], high[0]
    return f"in {'(' if lk == 'gt' else '['}{lv:g}, {hv:g}{')' if hk == 'lt' else ']'}"


def _items(node: _Node | None) -> str:
    """What the items of a list node are called: numbers, tables, lists of 3 numbers..."""
    annotation = None if node is None else _unwrap(node).annotation
    if typing.get_origin(annotation) not in (list, tuple):
        return "items"
    item = _unwrap(_Node(typing.get_args(annotation)[0], ()))
    if item.annotation in (float, int):
        return "numbers"
    if isinstance(item.annotation, type) and issubclass(item.annotation, BaseModel):
        return "tables"
    if typing.get_origin(item.annotation) is list:
        lengths = [getattr(m, "min_length", None) for m in item.metadata]
        size = next((n for n in lengths if n), None)
        return f"lists of {size} numbers" if size else "lists of numbers"
    if typing.get_origin(item.annotation) is Literal:
        return "strings"
    return "items"


def _type_name(value: Any) -> str:
    return "table" if isinstance(value, dict) else type(value).__name__


TOML_TIMES = {
    datetime.datetime: "date-time",
    datetime.date: "date",
    datetime.time: "time",
}
MAX_SHOWN = 60
"""The longest value a message shows in full (characters); longer ones are cut."""


def _shown(value: Any) -> str:
    """``repr(value)``, a long one cut in the middle (an integer: its first digits and count)."""
    long_int = isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 200
    if long_int:  # more than 60 digits
        if value.bit_length() < 10_000:  # str() refuses more than 4300 digits
            text = str(abs(value))
            return f"{'-' * (value < 0)}{text[:6]}… (an integer of {len(text)} digits)"
        return f"an integer of about {int(value.bit_length() * math.log10(2)) + 1} digits"
    if isinstance(value, datetime.date | datetime.time):  # TOML's dates and times
        text = f"the TOML {TOML_TIMES[type(value)]} {value.isoformat()}"
    else:
        text = repr(value)
    return text if len(text) <= MAX_SHOWN else f"{text[: MAX_SHOWN - 12]}…{text[-8:]}"


def _describe(error: dict, root: type[BaseModel], errors: list[dict], data: Any) -> str:
    """One error record as ``dotted.key: what is wrong, and what is valid``."""
    kind, loc, ctx, value = error["type"], error["loc"], error.get("ctx") or {}, error["input"]
    path, node = walk(root, loc)

    def at(text: str, extra: str | None = None) -> str:
        name = dotted([*path, *(extra.split(".") if extra else [])])
        return f"{name}: {text}" if name else text

    if kind == "scenario":
        return at(ctx["message"], ctx.get("key"))
    if kind == "missing":
        return at("missing required key" + _hint(path, errors, root))
    if kind == "extra_forbidden":
        valid = _table_keys(walk(root, loc[:-1])[1])
        close = difflib.get_close_matches(str(path[-1]), valid, n=1, cutoff=0.7) if path else []
        guess = f"did you mean {close[0]!r}? " if close else ""
        return at(f"unknown key ({guess}valid here: {', '.join(valid)})")
    if kind in ("union_tag_invalid", "union_tag_not_found"):
        tags = list(_members(node)) if node is not None else []
        field = tags[0].split(TAG)[0] if tags else ""
        if not isinstance(value, dict):
            expected = " or ".join(t.split(TAG)[1] for t in tags) if not field else "table"
            return at(f"expected a {expected}, got {_type_name(value)}")
        if field not in value:
            return at("missing required key" + _close(field, list(value)), field)
        names = ", ".join(t.split(TAG, 1)[1] for t in tags)
        return at(f"{_shown(value[field])} is not one of {names}", field)
    if kind == "literal_error":
        return at(f"{_shown(value)} is not one of {', '.join(_choices(node))}")
    if kind in ("float_type", "int_type", "finite_number") and path and isinstance(path[-1], int):
        # a bad entry of a list of numbers: the whole list, as the user wrote it
        items = _at(data, path[:-1])
        parent = walk(root, loc[:-1])[1]
        if _items(parent) == "numbers":
            return f"{dotted(path[:-1])}: expected a list of numbers, got {_shown(items)}"
    if kind == "float_type":
        if isinstance(value, int) and not isinstance(value, bool):
            return at(f"expected a finite number, got {_shown(value)}")  # too large for a float
        return at(f"expected a number, got {_shown(value)}")
    if kind == "finite_number":
        return at(f"expected a finite number, got {_shown(value)}")
    if kind == "int_type":
        return at(f"expected a whole number, got {_shown(value)}")
    if kind == "string_type":
        return at(f"expected a string, got {_shown(value)}")
    if kind == "bool_type":
        return at(f"expected true or false, got {_shown(value)}")
    if kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        both = _bounds(node)
        if both:
            return at(f"must be {both}, got {_shown(value)}")
        # "> 0" (positive), ">= 1.0" (a minimum, as the number it is compared with)
        sign = {"greater_than": ">", "greater_than_equal": ">=", "less_than": "<"}
        sign["less_than_equal"] = "<="
        bound = next(iter(ctx.values()))
        shown = f"{bound:g}" if kind in ("greater_than", "less_than") else repr(bound)
        return at(f"must be {sign[kind]} {shown}, got {_shown(value)}")
    if kind in ("too_short", "too_long"):
        low, high = _lengths(node)
        items = _items(node)
        count = ctx.get("actual_length", len(value) if hasattr(value, "__len__") else "?")
        if low == high:
            return at(f"expected {low} {items}, got {count}")
        if kind == "too_short":
            return at(f"expected at least {low} {items}, got {count}")
        return at(f"expected at most {high} {items}, got {count}")
    if kind == "list_type":
        return at(f"expected a list of {_items(node)}, got {_shown(value)}")
    if kind in ("dict_type", "model_type", "model_attributes_type"):
        return at(f"expected a table, got {_type_name(value)}")
    return at(error["msg"])  # pragma: no cover - a record this module does not phrase yet


def _lengths(node: _Node | None) -> tuple[int | None, int | None]:
    low = high = None
    for item in () if node is None else _unwrap(node).metadata:
        for constraint in getattr(item, "metadata", [item]):
            if isinstance(constraint, annotated_types.MinLen):
                low = constraint.min_length
            if isinstance(constraint, annotated_types.MaxLen):
                high = constraint.max_length
    return low, high


def _at(data: Any, path: list) -> Any:
    for part in path:
        data = data[part]
    return data


def _close(name: str, spare: list[str]) -> str:
    close = difflib.get_close_matches(name, spare, n=1)
    return f" (is {close[0]!r} a misspelling of it?)" if close else ""


def _hint(path: list, errors: list[dict], root: type[BaseModel]) -> str:
    """A misspelling hint from the unknown keys of the same table."""
    spare = []
    for other in errors:
        if other["type"] == "extra_forbidden":
            other_path, _ = walk(root, other["loc"])
            if other_path[:-1] == path[:-1]:
                spare.append(other_path[-1])
    return _close(path[-1], spare)


def describe(exc: ValidationError, root: type[BaseModel], data: Any) -> str:
    """The message of the first error of a validation of ``data`` against ``root``."""
    errors = exc.errors(include_url=False)
    return _describe(errors[0], root, errors, data)


def describe_all(exc: ValidationError, root: type[BaseModel], data: Any) -> list[str]:
    """Every error of a validation, one message each."""
    errors = exc.errors(include_url=False)
    return [_describe(e, root, errors, data) for e in errors]
