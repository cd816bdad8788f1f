"""The building blocks of the scenario tables: `key`, `Table`, tagged unions, value types."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Annotated, Any, Union

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Discriminator,
    Field,
    PlainValidator,
    Tag,
    model_validator,
)
from pydantic.json_schema import SkipJsonSchema
from pydantic_core import PydanticCustomError

from ...exceptions import InfeasibleSpecificationError

NONE = "—"  # the unit of a pure number
MAX_JACOBIAN_DAMPING = 10.0
"""The largest λ [m]: J⁺ ≈ Jᵀ/λ² once λ exceeds J's singular values (an arm's reach)."""
MAX_SEED = 2**63
"""Seeds are below this (numpy's generators take any, a typo of 5000 digits is no seed)."""


def key(
    default: Any = ...,
    *,
    doc: str,
    unit: str = NONE,
    valid: str | None = None,
    absent: str | None = None,
    type_name: str | None = None,
    schema: dict | None = None,
    **bounds: float,
) -> Any:
    """One key of a table.

    Args:
        default: The default value; ``...`` for a required key, None for an optional one
            whose absence means ``absent``.
        doc: What the key means (the docs' "meaning" column, the editors' hover text).
        unit: The unit in brackets (``"[m]"``), ``"—"`` for a pure number, ``"ref."``/
            ``"err."`` for the unit of the reference/error.
        valid: What else is valid, beyond the type and bounds (docs' "valid" column).
        absent: What an absent optional key means (docs' "default" column).
        type_name: The type as the docs name it, when the annotation's is not right.
        schema: More JSON Schema for the key (what the checks of ``_check`` can say there).
        **bounds: ``gt``, ``ge``, ``lt``, ``le``: the valid range of a number.
    """
    extra = {"x-unit": unit, **(schema or {})}
    for name, value in (("x-valid", valid), ("x-absent", absent), ("x-type", type_name)):
        if value is not None:
            extra[name] = value
    return Field(default, description=doc, json_schema_extra=extra, **bounds)


def invalid(message: str, key: str | None = None) -> PydanticCustomError:
    """A domain error of a table (``key``: the key of the table it is about, dotted)."""
    return PydanticCustomError("scenario", "{message}", {"message": message, "key": key})


class Table(BaseModel):
    """A TOML table: unknown keys are errors, types are strict, numbers finite."""

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, frozen=True)


def kind_of(value: Any) -> str:
    """The tag of a value's kind, for `one_of` unions of values."""
    if isinstance(value, dict):
        return "=table"
    if isinstance(value, list):
        return "=list"
    if isinstance(value, str):
        return "=keyword"
    return "=number"


def tagged_by(field: str, default: str | None = None) -> Callable[[Any], str | None]:
    """The tag of a table by the value of its key ``field`` (None: missing or not a table)."""

    def tag(value: Any) -> str | None:
        if isinstance(value, BaseModel):  # a default or already validated table
            return f"{field}={getattr(value, field)}"
        if not isinstance(value, dict):
            return None
        chosen = value.get(field, default)
        if chosen is None:
            return None
        return f"{field}={chosen}" if isinstance(chosen, str) else f"{field}={chosen!r}"

    tag.__name__ = f"by_{field}"
    return tag


def one_of(choose: Callable[[Any], str | None], **members: Any) -> Any:
    """A union whose member is picked by ``choose``: members by tag, e.g. ``{"=list": ...}``.

    Tags are passed as keyword names with ``__`` for ``=``: ``type__circle`` is ``type=circle``.
    """
    tagged = tuple(Annotated[tp, Tag(name.replace("__", "=", 1))] for name, tp in members.items())
    return Annotated[Union[tagged], Discriminator(choose)]  # noqa: UP007


# ------------------------------------------------------------------ value types
Vector3 = Annotated[list[float], Field(min_length=3, max_length=3)]
MAX_LENGTH = 10.0  # [m]: no tool, payload or tip is 10 m from its frame
Offset3 = Annotated[
    list[Annotated[float, Field(ge=-MAX_LENGTH, le=MAX_LENGTH)]], Field(min_length=3, max_length=3)
]
"""A point within `MAX_LENGTH` of a frame's origin [m]."""


def _whole(value: Any) -> Any:
    """A float with no fractional part as the integer it is (TOML's 1.0 for 1)."""
    if isinstance(value, float) and math.isfinite(value) and value.is_integer():
        return int(value)
    return value


Whole = Annotated[int, BeforeValidator(_whole)]
"""An integer key: 1 or 1.0 (JSON Schema's "integer" holds both)."""
Numbers = Annotated[list[float], Field(min_length=1)]
Positive = Annotated[float, Field(gt=0)]
PositiveOrList = one_of(
    kind_of, __number=Positive, __list=Annotated[list[Positive], Field(min_length=1)]
)


def domain_check(fn: Callable) -> Any:
    """An after-validator of a table that turns domain errors into `invalid` errors."""

    def run(self):
        try:
            fn(self)
        except (InfeasibleSpecificationError, ValueError) as exc:
            if isinstance(exc, PydanticCustomError):
                raise
            raise invalid(str(exc)) from None
        return self

    run.__name__ = fn.__name__
    return model_validator(mode="after")(run)


def refused(message: str, key: str | None = None) -> Any:
    """A union member that is an error (and not in the JSON Schema): a known mistake."""

    def refuse(value: Any) -> None:
        raise invalid(message, key)

    return Annotated[Any, PlainValidator(refuse), SkipJsonSchema()]
