"""The reference tables: ``[task.position]``, ``[task.force]``."""

from __future__ import annotations

from collections.abc import Callable
from typing import Annotated, Any, Literal

from pydantic import Field, ValidationInfo, field_validator

from ...trajectories import Circle, Constant, Line, Piecewise, Sinusoid, SmoothStep
from ._keys import Table, Vector3, domain_check, invalid, key, one_of, refused, tagged_by


# ------------------------------------------------------------------ <trajectory>
def _vector_or_number(dim: int) -> Any:
    return Vector3 if dim == 3 else float


_ORIGIN = key(
    "world",
    doc="`initial_tip`: the path's points are relative to the tip at `q0`",
)


def _trajectory_tables(dim: int) -> dict[str, type[Table]]:
    """The reference types of a ``dim``-D reference (3: the path, 1: the force)."""
    from pydantic import create_model

    value = _vector_or_number(dim)
    ref = "ref."
    value_type = "number or list of 3 numbers"
    common: dict[str, Any] = {}
    if dim == 3:
        common["origin"] = (Literal["world", "initial_tip"], _ORIGIN)

    def build(name: str, doc: str, make: Callable, validators=None, **fields) -> type[Table]:
        model = create_model(
            f"{name.title().replace('_', '')}{dim}D",
            __base__=Table,
            __doc__=doc,
            __validators__={"_check": domain_check(make), **(validators or {})},
            type=(Literal[name], key(doc="the shape")),
            **fields,
            **common,
        )
        model.make = make
        return model

    frequency = (float, key(doc="angular frequency ω", unit="[rad/s]",
                            valid="the sign sets the direction"))  # fmt: skip
    phase = (float, key(0.0, doc="phase φ: θ = ω t + φ", unit="[rad]"))
    duration = (float, key(doc="the minimum-jerk ramp's length", unit="[s]", gt=0))
    tables = {}
    if dim == 3:
        tables["circle"] = build(
            "circle",
            "A circle.",
            lambda t: Circle(t.centre, t.radius, t.frequency, t.phase, t.u, t.v, t.ramp_time),
            centre=(Vector3, key(doc="circle: centre", unit="[m]")),
            radius=(float, key(doc="circle: radius", unit="[m]", gt=0)),
            frequency=frequency,
            phase=phase,
            u=(Vector3, key([1.0, 0.0, 0.0], doc="circle: first in-plane axis",
                            valid="orthonormal with `v`")),
            v=(Vector3, key([0.0, 1.0, 0.0], doc="circle: second in-plane axis",
                            valid="orthonormal with `u`")),
            ramp_time=(float, key(0.0, doc="circle: the angular speed rises from 0 to ω over "
                                  "this time (starts at rest)", unit="[s]", ge=0.0)),
        )  # fmt: skip
    tables["sinusoid"] = build(
        "sinusoid",
        "offset + amplitude cos(ω t + φ).",
        lambda t: Sinusoid(t.offset, t.amplitude, t.frequency, t.phase),
        offset=(
            value,
            key(doc="sinusoid: offset + amplitude cos(ω t + φ)", unit=ref, type_name=value_type),
        ),
        amplitude=(value, key(doc="sinusoid: amplitude", unit=ref, type_name=value_type)),
        frequency=frequency,
        phase=phase,
    )
    tables["constant"] = build(
        "constant",
        "A constant.",
        lambda t: Constant(t.value),
        value=(value, key(doc="constant: the value", unit=ref, type_name=value_type)),
    )
    tables["line"] = build(
        "line",
        "A minimum-jerk ramp from start to end.",
        lambda t: Line(t.start, t.end, t.duration, t.start_time),
        start=(value, key(doc="line: value until `start_time`", unit=ref, type_name=value_type)),
        end=(
            value,
            key(doc="line: value after `start_time + duration`", unit=ref, type_name=value_type),
        ),
        duration=duration,
        start_time=(float, key(0.0, doc="line: when the motion starts", unit="[s]")),
    )
    tables["smooth_step"] = build(
        "smooth_step",
        "A minimum-jerk step from before to after.",
        lambda t: SmoothStep(t.before, t.after, t.time, t.duration),
        before=(value, key(doc="smooth step: value until `time`", unit=ref, type_name=value_type)),
        after=(
            value,
            key(doc="smooth step: value after `time + duration`", unit=ref, type_name=value_type),
        ),
        time=(float, key(doc="smooth step: when the ramp starts", unit="[s]")),
        duration=duration,
    )

    def one_per_time(cls, values, info: ValidationInfo):
        times = info.data.get("times")
        if times is not None and len(values) != len(times):
            what = "number" if dim == 1 else f"list of {dim} numbers"
            raise invalid(f"expected one {what} per breakpoint time ({len(times)}), got {values!r}")
        return values

    tables["piecewise"] = build(
        "piecewise",
        "Minimum-jerk ramps between breakpoints.",
        lambda t: Piecewise(t.times, t.values),
        {"_one_per_time": field_validator("values")(one_per_time)},
        times=(
            Annotated[list[float], Field(min_length=2)],
            key(doc="piecewise: breakpoint times t_k", unit="[s]", valid="strictly increasing"),
        ),
        values=(
            list[value],
            key(
                doc="piecewise: the reference at each breakpoint",
                unit=ref,
                valid="one per time",
                type_name="list of numbers, or of lists",
            ),
        ),  # fmt: skip
    )
    return tables


POSITION_TRAJECTORIES = _trajectory_tables(3)
FORCE_TRAJECTORIES = _trajectory_tables(1)

PositionTable = one_of(
    tagged_by("type"), **{f"type__{name}": t for name, t in POSITION_TRAJECTORIES.items()}
)


ForceTable = one_of(
    tagged_by("type"),
    **{f"type__{name}": t for name, t in FORCE_TRAJECTORIES.items()},
    type__circle=refused(
        "a circle is a 3-D path, this reference is 1-D (valid here: "
        + ", ".join(FORCE_TRAJECTORIES)
        + ")",
        "type",
    ),
)
