"""The scenario schema: every table and key of a scenario file, in one place (pydantic v2).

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

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Annotated, Any, Literal, Union

from pydantic import (
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    PlainValidator,
    Tag,
    ValidationInfo,
    field_validator,
    model_validator,
)
from pydantic.json_schema import SkipJsonSchema
from pydantic_core import PydanticCustomError

from ..actuators import Actuators
from ..baselines import ImpedanceGains, PDPIGains
from ..contact import CoulombFriction, HuntCrossley, PowerLaw, ViscousFriction
from ..control import PPCGains
from ..dynamics import FRICTION_VELOCITY, MAX_FRICTION_VELOCITY
from ..exceptions import InfeasibleSpecificationError
from ..orientation import OrientationTarget
from ..performance import Envelope
from ..perturbation import FRICTION_SCALE_RANGE, PlantPerturbation
from ..plane import Plane
from ..sensors import ForceSensor, JointEncoders
from ..simulation import SamplingOptions, SimulationOptions
from ..simulation.options import MAX_OUTPUT_SAMPLES
from ..trajectories import Circle, Constant, Line, Piecewise, Sinusoid, SmoothStep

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
Numbers = Annotated[list[float], Field(min_length=1)]
Positive = Annotated[float, Field(gt=0)]
PositiveOrList = one_of(
    kind_of, __number=Positive, __list=Annotated[list[Positive], Field(min_length=1)]
)


def _check(fn: Callable) -> Any:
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


# ------------------------------------------------------------------ [robot]
class RobotTable(Table):
    """``[robot]``: the arm and its initial state."""

    urdf: str = key(
        doc="the arm",
        valid="a `.urdf` path (relative: from the scenario's folder), a bundled name "
        "(`paper_arm`) or an example-robot-data name (`ur5`, `panda`, …)",
    )
    tip_frame: str = key(
        doc="the frame of the tip centre, or of `tip_offset`",
        valid="a frame of the URDF (an unknown one lists the frames)",
    )
    q0: Numbers = key(
        doc="initial joint coordinates θ(0)",
        unit="[rad] ([m] for a prismatic joint)",
        valid="one per joint (a continuous joint too: its angle), inside the URDF's joint limits",
    )
    dq0: Numbers | None = key(
        None,
        doc="initial joint velocities",
        unit="[rad/s] ([m/s] prismatic)",
        valid="one per joint",
        absent="zeros",
    )
    joint_damping: float | None = key(
        None,
        doc="viscous joint damping B of the plant",
        unit="[N m s/rad]",
        absent="the URDF's `<dynamics damping>`",
        ge=0.0,
    )
    friction_velocity: float = key(
        FRICTION_VELOCITY,
        doc="v of the joints' Coulomb friction F_c tanh(q̇/v) (F_c: the URDF's `<dynamics "
        "friction>`), in the plant and in the drives' compensation",
        unit="[rad/s]",
        gt=0,
        le=MAX_FRICTION_VELOCITY,
    )
    tip_offset: Offset3 | None = key(
        None, doc="the tip centre in `tip_frame`", unit="[m]", absent="none (the frame's origin)"
    )
    locked_joints: dict[str, float] | None = key(
        None,
        doc="URDF joints that are not part of the arm (e.g. fingers), fixed at a value "
        "[rad] or [m]",
        valid="joints of the URDF",
        absent="none",
        type_name="table of numbers",
    )


# ------------------------------------------------------------------ [contact]
class PlaneTable(Table):
    """``[contact.plane]``: where the plane is."""

    model_config = ConfigDict(
        json_schema_extra={"oneOf": [{"required": ["point"]}, {"required": ["initial_force"]}]}
    )

    normal: Vector3 = key(
        doc="normal pointing into the surface",
        valid="not zero (normalised)",
        schema={"not": {"const": [0, 0, 0]}},
    )
    point: Vector3 | None = key(
        None,
        doc="a point of the plane (world frame)",
        unit="[m]",
        valid="exactly one of `point`, `initial_force`",
        absent="none",
    )
    initial_force: float | None = key(
        None,
        doc="place the plane under the tip at `q0` so that f(0) is this",
        unit="[N]",
        valid="exactly one of `point`, `initial_force`",
        absent="none",
        gt=0,
    )
    tangent: Vector3 | None = key(
        None,
        doc="first tangent axis of the plane's basis, projected onto the plane",
        valid="not parallel to the normal",
        absent="world x (world y if x is nearly normal)",
    )

    @_check
    def _check(self) -> None:
        if (self.point is None) == (self.initial_force is None):
            raise invalid("give exactly one of point or initial_force")
        Plane(self.point or [0.0, 0.0, 0.0], self.normal, self.tangent)


_STIFFNESS = "k"


class PowerLawTable(Table):
    """f = k χⁿ."""

    law: Literal["power"] = key(doc="f = k χⁿ; f = k χ; f = k χⁿ (1 + d χ̇)")
    stiffness: float = key(doc=_STIFFNESS, unit="[N/m^n] ([N/m] linear)", gt=0)
    exponent: float = key(doc="n", ge=1.0, le=10.0)

    def make(self) -> PowerLaw:
        """The law."""
        return PowerLaw(self.stiffness, self.exponent)


class LinearLawTable(Table):
    """f = k χ."""

    law: Literal["linear"] = key(doc="f = k χⁿ; f = k χ; f = k χⁿ (1 + d χ̇)")
    stiffness: float = key(doc=_STIFFNESS, unit="[N/m^n] ([N/m] linear)", gt=0)

    def make(self) -> PowerLaw:
        """The law."""
        return PowerLaw(self.stiffness, 1.0)


class HuntCrossleyTable(Table):
    """f = k χⁿ (1 + d χ̇)."""

    law: Literal["hunt_crossley"] = key(doc="f = k χⁿ; f = k χ; f = k χⁿ (1 + d χ̇)")
    stiffness: float = key(doc=_STIFFNESS, unit="[N/m^n] ([N/m] linear)", gt=0)
    exponent: float = key(doc="n", ge=1.0, le=10.0)
    damping: float = key(doc="d", unit="[s/m]", ge=0.0)

    def make(self) -> HuntCrossley:
        """The law."""
        return HuntCrossley(self.stiffness, self.exponent, self.damping)


NormalForceTable = one_of(
    tagged_by("law"),
    law__power=PowerLawTable,
    law__linear=LinearLawTable,
    law__hunt_crossley=HuntCrossleyTable,
)

_FRICTION = "μ f tanh(v/v_s); c v; none"


class CoulombTable(Table):
    """Coulomb friction, regularised."""

    law: Literal["coulomb"] = key(doc=_FRICTION)
    mu: float = key(doc="Coulomb coefficient μ", ge=0.0, le=10.0)
    slip_velocity: float = key(1e-3, doc="tanh regularisation v_s", unit="[m/s]", ge=1e-9, le=10.0)

    def make(self) -> CoulombFriction:
        """The law."""
        return CoulombFriction(self.mu, self.slip_velocity)


class ViscousTable(Table):
    """Viscous friction."""

    law: Literal["viscous"] = key(doc=_FRICTION)
    coefficient: float = key(doc="viscous coefficient c", unit="[N s/m]", ge=0.0)

    def make(self) -> ViscousFriction:
        """The law."""
        return ViscousFriction(self.coefficient)


class NoFrictionTable(Table):
    """No tangential force."""

    law: Literal["none"] = key(doc=_FRICTION)

    def make(self) -> None:
        """No law."""
        return None


FrictionTable = one_of(
    tagged_by("law"),
    law__coulomb=CoulombTable,
    law__viscous=ViscousTable,
    law__none=NoFrictionTable,
)


class ContactTable(Table):
    """``[contact]``: the plane and the contact laws."""

    tip_radius: float = key(0.0, doc="radius of the spherical tip", unit="[m]", ge=0.0, le=1.0)
    plane: PlaneTable = key(doc="where the plane is")
    normal_force: NormalForceTable = key(doc="the normal force law f(χ, χ̇)")
    friction: FrictionTable | None = key(
        None, doc="the tangential force", absent="none (no friction)"
    )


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
            __validators__={"_check": _check(make), **(validators or {})},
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


def refused(message: str, key: str | None = None) -> Any:
    """A union member that is an error (and not in the JSON Schema): a known mistake."""

    def refuse(value: Any) -> None:
        raise invalid(message, key)

    return Annotated[Any, PlainValidator(refuse), SkipJsonSchema()]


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


# ------------------------------------------------------------------ <envelope>
class EnvelopeTable(Table):
    """A prescribed-performance bound ρ(t) = (ρ0 − ρ∞) e^(−decay t) + ρ∞."""

    rho0: float = key(doc="ρ(0)", unit="err.", valid="> `rho_inf`", gt=0, le=1e6)
    rho_inf: float = key(
        doc="ρ∞, the steady-state bound", unit="err.", valid="< `rho0`", gt=0, le=1e6
    )
    decay: float = key(doc="the rate of ρ's exponential decay", unit="[1/s]", gt=0, le=1e6)
    overshoot: float = key(
        0.0, doc="M: how far past zero the error may go, as a fraction of ρ", ge=0, le=1
    )
    scale: float = key(1.0, doc="c of the transformation T(ξ) = c ln(…)", gt=0)

    def make(self) -> Envelope:
        """The envelope."""
        return Envelope(self.rho0, self.rho_inf, self.decay, self.overshoot, self.scale)

    @_check
    def _check(self) -> None:
        self.make()


PositionEnvelopes = one_of(
    kind_of,
    __table=EnvelopeTable,
    __list=Annotated[list[EnvelopeTable], Field(min_length=2, max_length=2)],
)


class EnvelopesTable(Table):
    """``[task.envelope]``: the envelopes."""

    position: PositionEnvelopes = key(
        doc="one envelope for both tangent axes, or one each",
        valid="an `<envelope>`",
        type_name="table, or list of 2 tables",
    )
    force: EnvelopeTable = key(doc="the force error's envelope", valid="an `<envelope>`")


class InitialOrientationTable(Table):
    """R_d: the tip's orientation at q0."""

    target: Literal["initial"] = key(doc="R_d: the tip's orientation at `q0`, or `rotation`")
    components: Annotated[list[Literal["x", "y", "z"]], Field(min_length=1)] = key(
        ["x", "y", "z"], doc="which components of e_o are controlled", valid="a subset"
    )
    envelope: EnvelopeTable = key(
        doc="the envelope of each orientation component [rad]", valid="an `<envelope>`"
    )

    @_check
    def _check(self) -> None:
        OrientationTarget(
            self.rotation_matrix(), self.components, (self.envelope.make(),) * len(self.components)
        )

    def rotation_matrix(self):
        """R_d, or None for the tip's at q0."""
        import numpy as np

        rows = getattr(self, "rotation", None)
        return np.eye(3) if rows is None else np.array(rows, dtype=float)


class RotationOrientationTable(InitialOrientationTable):
    """R_d: a given rotation."""

    target: Literal["rotation"] = key(doc="R_d: the tip's orientation at `q0`, or `rotation`")
    rotation: Annotated[list[Vector3], Field(min_length=3, max_length=3)] = key(
        doc="R_d (world frame)",
        valid="a rotation matrix, by rows",
        type_name="3 lists of 3 numbers",
    )


OrientationTable = one_of(
    tagged_by("target"),
    target__initial=InitialOrientationTable,
    target__rotation=RotationOrientationTable,
)


class TaskTable(Table):
    """``[task]``: references and envelopes."""

    position: PositionTable = key(
        doc="desired tip path p_d(t) (world frame; the normal part is ignored)",
        valid="a `<trajectory>` of dimension 3",
    )
    force: ForceTable = key(
        doc="desired normal force f_d(t)", valid="a `<trajectory>` of dimension 1"
    )
    envelope: EnvelopesTable = key(doc="the envelopes")
    orientation: OrientationTable | None = key(
        None,
        doc="a constant desired orientation R_d, error e_o = log3(R_dᵀ R)",
        absent="none (position and force only)",
    )


# ------------------------------------------------------------------ [controller]
_CONTROLLER = (
    "the paper's controller, zero torque (`passive`: no gains), or a baseline (README, "
    '"Baselines")'
)


class PPCTable(Table):
    """The paper's controller."""

    type: Literal["ppc"] = key(doc=_CONTROLLER)
    alpha: float = key(doc="α, position error decay in Eq. (17)", unit="[1/s]", gt=0)
    beta: float = key(doc="β, force error decay in Eq. (19)", unit="[1/s]", gt=0)
    zeta_f: float = key(
        doc="ζ_f, force-loop gain in Eq. (18): p_f = −ζ_f ϑ_f ḟ_r² ε_f [m/s]",
        unit="[m s/N]",
        gt=0,
    )
    zeta_r: float = key(
        doc="ζ_r, robustifying gain in Eq. (28); the bracket it multiplies adds terms of "
        "different units, so it carries none of its own",
        gt=0,
    )
    damping: PositiveOrList = key(
        doc="D of Eq. (27): D = d I, or diag(list)",
        unit="[N m s/rad]",
        valid="> 0; a list has one per joint",
        type_name="number, or list of numbers",
    )
    jacobian_damping: float = key(
        0.0,
        doc="λ of the damped pseudo-inverse Jᵀ(JJᵀ + λ²I)⁻¹; 0 is the paper's J⁻¹ (or J⁺)",
        unit="[m] (position rows), [rad] (orientation rows)",
        valid="far below J's singular values (about the arm's reach): a larger λ leaves "
        "next to no command",
        ge=0.0,
        le=MAX_JACOBIAN_DAMPING,
    )
    force_rate_floor: float = key(
        0.0,
        doc="c of the sampled-data-safe variant: ḟ_r² + c² replaces ḟ_r² in Eq. (18); 0 is "
        'the paper\'s law (README, "Sampled-data control")',
        unit="[N/s]",
        ge=0.0,
    )

    def make(self) -> PPCGains:
        """The gains."""
        damping = tuple(self.damping) if isinstance(self.damping, list) else self.damping
        return PPCGains(
            self.alpha,
            self.beta,
            self.zeta_f,
            self.zeta_r,
            damping,
            self.jacobian_damping,
            self.force_rate_floor,
        )


class PassiveTable(Table):
    """Zero torque."""

    type: Literal["passive"] = key(doc=_CONTROLLER)

    def make(self) -> None:
        """No gains."""
        return None


_PDPI, _IMPEDANCE = PDPIGains.paper_arm(), ImpedanceGains.paper_arm()


class PDPITable(Table):
    """The parallel force/position baseline; every gain defaults to the paper arm's."""

    type: Literal["pd_pi"] = key(doc=_CONTROLLER)
    position_stiffness: float = key(
        _PDPI.position_stiffness, doc="K_p along the plane", unit="[N/m]", gt=0
    )
    position_damping: float = key(
        _PDPI.position_damping, doc="K_d along the plane", unit="[N s/m]", gt=0
    )
    force_gain: float = key(_PDPI.force_gain, doc="k_P on the force error", unit="[N/N]", ge=0.0)
    force_integral_gain: float = key(
        _PDPI.force_integral_gain, doc="k_I on the force error", unit="[1/s]", ge=0.0
    )
    integral_period: float = key(
        _PDPI.integral_period, doc="the force integrator's sampling period", unit="[s]", gt=0
    )
    integral_limit: float | None = key(
        None, doc="anti-windup bound on k_I ∫e_f dt", unit="[N]", absent="no limit", gt=0
    )
    normal_damping: float = key(
        _PDPI.normal_damping, doc="D_n on the tip's normal velocity", unit="[N s/m]", ge=0.0
    )
    joint_damping: float = key(
        _PDPI.joint_damping, doc="D_q on every joint velocity", unit="[N m s/rad]", ge=0.0
    )

    def make(self) -> PDPIGains:
        """The gains."""
        values = self.model_dump(exclude={"type"})
        values["integral_limit"] = values["integral_limit"] or math.inf
        return PDPIGains(**values)

    @_check
    def _check(self) -> None:
        self.make()


class ImpedanceTable(Table):
    """The impedance baseline; every gain defaults to the paper arm's."""

    type: Literal["impedance"] = key(doc=_CONTROLLER)
    stiffness: float = key(_IMPEDANCE.stiffness, doc="K along the plane", unit="[N/m]", gt=0)
    damping: float = key(_IMPEDANCE.damping, doc="D along the plane", unit="[N s/m]", gt=0)
    normal_damping: float = key(
        _IMPEDANCE.normal_damping, doc="D_n on the tip's normal velocity", unit="[N s/m]", ge=0.0
    )
    joint_damping: float = key(
        _IMPEDANCE.joint_damping, doc="D_q on every joint velocity", unit="[N m s/rad]", ge=0.0
    )

    def make(self) -> ImpedanceGains:
        """The gains."""
        return ImpedanceGains(**self.model_dump(exclude={"type"}))

    @_check
    def _check(self) -> None:
        self.make()


ControllerTable = one_of(
    tagged_by("type"),
    type__ppc=PPCTable,
    type__passive=PassiveTable,
    type__pd_pi=PDPITable,
    type__impedance=ImpedanceTable,
)

# ------------------------------------------------------------------ [simulation]
_SIM, _SAMPLED = SimulationOptions(), SamplingOptions()
SAMPLED_ONLY = ("control_period", "physics_dt", "envelope_policy", "saturation_margin")


class SimulationTable(Table):
    """``[simulation]``: the integration."""

    horizon: float = key(_SIM.horizon, doc="simulated time", unit="[s]", gt=0)
    method: Literal["Radau"] = key(_SIM.method, doc="the implicit integrator (scipy's Radau IIA)")
    rtol: float = key(_SIM.rtol, doc="relative tolerance of the error control", ge=1e-13, le=1.0)
    atol: float = key(_SIM.atol, doc="absolute tolerance on q and q̇", unit="[rad, rad/s]", gt=0)
    output_dt: float = key(
        _SIM.output_dt,
        doc="spacing of the output grid of `result.npz`",
        unit="[s]",
        valid="≤ `horizon`",
        gt=0,
    )
    max_step: float | None = key(
        None, doc="the integrator's largest step", unit="[s]", absent="no limit", gt=0
    )
    limits: Literal["stop", "report"] = key(
        _SIM.limits,
        doc="at the first crossing of a joint's position, velocity or torque limit: end the "
        "run, or go on (the status names it either way)",
    )
    startup_window: float = key(
        _SIM.startup_window,
        doc="the motor torque is checked against the effort limits from this time on (past "
        "the horizon: never, with a warning)",
        unit="[s]",
        ge=0.0,
        le=1e5,
    )
    mode: Literal["continuous", "sampled"] = key(
        "continuous",
        doc="the paper's continuous-time loop, or a sampled-data loop (zero-order hold)",
    )
    control_period: float = key(
        _SAMPLED.control_period,
        doc="T_s: the controller runs at t = k T_s; its torque is held in between (`sampled`)",
        unit="[s]",
        gt=0,
    )
    physics_dt: float | None = key(
        None,
        doc="the plant's RK4 step, rounded down to T_s / n (`sampled`)",
        unit="[s]",
        valid="≤ `control_period`",
        absent="the step-size advice, ≤ T_s",
        gt=0,
    )
    envelope_policy: Literal["stop", "saturate"] = key(
        _SAMPLED.envelope_policy,
        doc="at a measured or true ξ outside the domain: end the run with a violation "
        "event, or evaluate T at ξ clipped inside and count it (`sampled`)",
    )
    saturation_margin: float = key(
        _SAMPLED.saturation_margin,
        doc="δ of `saturate`: ξ is clipped δ × (domain width) inside the domain (`sampled`)",
        gt=0,
        lt=0.5,
    )

    def options(self) -> SimulationOptions:
        """The integration settings."""
        return SimulationOptions(
            horizon=self.horizon,
            method=self.method,
            rtol=self.rtol,
            atol=self.atol,
            output_dt=self.output_dt,
            max_step=math.inf if self.max_step is None else self.max_step,
            limits=self.limits,
            startup_window=self.startup_window,
        )

    def sampling(self) -> SamplingOptions | None:
        """The sampled-data loop, or None for the continuous-time one."""
        if self.mode == "continuous":
            return None
        return SamplingOptions(
            self.control_period, self.physics_dt, self.envelope_policy, self.saturation_margin
        )

    @_check
    def _check(self) -> None:
        if self.mode == "continuous":
            for name in SAMPLED_ONLY:
                if name in self.model_fields_set:
                    raise invalid(
                        'only for a sampled loop; add mode = "sampled" to [simulation] (the '
                        "default mode is continuous)",
                        name,
                    )
        self.options()
        self.sampling()


# ------------------------------------------------------------------ [sensors], [actuators]
class ForceSensorTable(Table):
    """``[sensors.force]``: bias + noise → range → low-pass → latency → dropout."""

    noise_std: float = key(
        ForceSensor().noise_std, doc="white-noise standard deviation", unit="[N]", ge=0.0
    )
    bias: float = key(ForceSensor().bias, doc="constant offset", unit="[N]")
    range: float | None = key(
        None,
        doc="saturation: −range ≤ f ≤ range (flagged per sample)",
        unit="[N]",
        absent="no limit",
        gt=0,
    )
    cutoff_frequency: float | None = key(
        None,
        doc="first-order low-pass y += (1 − e^(−2π f_c T_s)) (x − y)",
        unit="[Hz]",
        absent="no filter",
        gt=0,
    )
    latency: int = key(
        ForceSensor().latency,
        doc="delay of the delivered value",
        unit="[samples]",
        valid="< the run's control samples",
        ge=0,
        le=MAX_OUTPUT_SAMPLES,
    )
    dropout_probability: float = key(
        0.0, doc="chance a sample is missing (never the first)", ge=0.0, lt=1
    )
    dropout_policy: Literal["hold", "skip", "stop"] = key(
        ForceSensor().dropout_policy,
        doc="on a missing sample: the controller gets the last delivered force; the "
        "controller is not run (last torque held); the run ends",
    )
    seed: int = key(
        ForceSensor().seed, doc="seed of the noise and dropout draws", ge=0, lt=MAX_SEED
    )

    def make(self) -> ForceSensor:
        """The sensor."""
        values = self.model_dump()
        for name in ("range", "cutoff_frequency"):
            values[name] = math.inf if values[name] is None else values[name]
        return ForceSensor(**values)

    @_check
    def _check(self) -> None:
        self.make()


class EncodersTable(Table):
    """``[sensors.encoders]``: the joint encoders."""

    resolution: float = key(
        JointEncoders().resolution,
        doc="quantisation step of q (2π/2¹⁸ by default; 0: none)",
        unit="[rad]",
        ge=0.0,
    )
    noise_std: float = key(
        JointEncoders().noise_std, doc="position noise before quantisation", unit="[rad]", ge=0.0
    )
    velocity_noise_std: float = key(
        JointEncoders().velocity_noise_std,
        doc="velocity noise (`measured` only)",
        unit="[rad/s]",
        ge=0.0,
    )
    velocity: Literal["measured", "difference"] = key(
        JointEncoders().velocity,
        doc="q̇ + noise, or the difference quotient of the quantised q",
    )
    seed: int = key(JointEncoders().seed, doc="seed of the noise draws", ge=0, lt=MAX_SEED)

    def make(self) -> JointEncoders:
        """The encoders."""
        return JointEncoders(**self.model_dump())

    @_check
    def _check(self) -> None:
        self.make()


class SensorsTable(Table):
    """``[sensors]``: a sub-table present, even empty, is a typical sensor; absent, exact."""

    force: ForceSensorTable | None = key(
        None, doc="the normal-force channel", absent="none (exact force)"
    )
    encoders: EncodersTable | None = key(None, doc="the joint encoders", absent="none (exact q, q̇)")


class ActuatorsTable(Table):
    """``[actuators]``: the drives: their compensation, torque and torque-rate limits."""

    gravity_compensation: Literal["none", "drive"] = key(
        "none", doc="`drive`: the drives add g_d(θ) of the URDF's model to the command"
    )
    friction_compensation: bool = key(
        False, doc="the drives also add the URDF's joint friction F_c tanh(θ̇/v)"
    )
    effort_limit: one_of(
        kind_of,
        __keyword=Literal["urdf", "none"],
        __number=Positive,
        __list=Annotated[list[Positive], Field(min_length=1)],
    ) = key(
        "urdf",
        doc="torque limit of the motor torque: −limit ≤ τ ≤ limit (sampled: clipped and "
        "flagged per sample; both modes: checked by the verdict)",
        unit="[N m]",
        valid='`"urdf"`, `"none"`, > 0, or one per joint',
        type_name="string, number or list",
    )
    rate_limit: PositiveOrList | None = key(
        None,
        doc="from the second sample on, the change of τ per sample is at most rate × T_s "
        "(flagged per sample)",
        unit="[N m/s]",
        valid="> 0, or one per joint; sampled mode only",
        absent="no limit",
        type_name="number or list",
    )

    def make(self) -> Actuators:
        """The actuators."""
        effort = self.effort_limit
        if isinstance(effort, str):
            effort = {"urdf": None, "none": math.inf}[effort]
        rate = math.inf if self.rate_limit is None else self.rate_limit
        return Actuators(
            tuple(effort) if isinstance(effort, list) else effort,
            tuple(rate) if isinstance(rate, list) else rate,
            self.gravity_compensation,
            self.friction_compensation,
        )

    @_check
    def _check(self) -> None:
        self.make()


class PlantTable(Table):
    """``[plant]``: how the ground-truth arm differs from its URDF; the controller never sees it."""

    mass_scale: float = key(
        1.0,
        doc="every link's mass and rotational inertia of the plant are multiplied by this",
        gt=0,
    )
    payload: float = key(
        0.0,
        doc="the mass of a tool or load held at the tip (unknown to the drives)",
        unit="[kg]",
        ge=0.0,
    )
    payload_offset: Offset3 = key(
        [0.0, 0.0, 0.0], doc="its centre of mass, in the tip frame", unit="[m]"
    )
    payload_inertia: Annotated[
        list[Annotated[float, Field(ge=0.0)]], Field(min_length=3, max_length=3)
    ] = key(
        [0.0, 0.0, 0.0],
        doc="its principal moments of inertia about its centre of mass, along the tip "
        "frame's axes (zeros: a point mass)",
        unit="[kg m²]",
        valid="each ≥ 0, the triangle inequality; needs `payload` > 0",
        type_name="list of 3 numbers",
    )
    friction_scale: float = key(
        1.0,
        doc="the plant's joint Coulomb friction is the URDF's times this (the drives keep "
        "the URDF's)",
        ge=FRICTION_SCALE_RANGE[0],
        le=FRICTION_SCALE_RANGE[1],
    )

    def make(self) -> PlantPerturbation:
        """The perturbation."""
        return PlantPerturbation(
            self.mass_scale,
            self.payload,
            tuple(self.payload_offset),
            tuple(self.payload_inertia),
            self.friction_scale,
        )

    @_check
    def _check(self) -> None:
        self.make()


# ------------------------------------------------------------------ the file
class ScenarioFile(Table):
    """A scenario file: the robot, the contact, the task, the controller and the integration."""

    model_config = ConfigDict(
        title="pp_pin scenario",
        json_schema_extra={
            "allOf": [
                {"if": {"required": ["task"]}, "then": {"required": ["contact"]}},
                {
                    "if": {
                        "properties": {"controller": {"properties": {"type": {"const": "passive"}}}}
                    },
                    "else": {"required": ["task", "contact"]},
                },
            ]
        },
    )

    description: str = key("", doc="one line, shown by `pp-pin list`", valid="any")
    robot: RobotTable = key(doc="the arm")
    contact: ContactTable | None = key(
        None,
        doc="the plane and the contact laws; needed by a `[task]`",
        absent="none (free motion)",
    )
    task: TaskTable | None = key(
        None,
        doc='references and envelopes; needed by `controller.type = "ppc"`',
        valid="needs `[contact]`",
        absent="none",
    )
    controller: ControllerTable = key(doc="the controller and its gains")
    simulation: SimulationTable = key(SimulationTable(), doc="the integration", type_name="table")
    sensors: SensorsTable | None = key(
        None,
        doc="the measurement models",
        valid='needs `simulation.mode = "sampled"`',
        absent="none (exact measurements)",
    )
    actuators: ActuatorsTable | None = key(
        None,
        doc="the drives: what they add to the command, their torque (and, sampled, "
        "torque-rate) limits",
        absent="no compensation, the URDF's torque limits",
    )
    plant: PlantTable | None = key(
        None,
        doc="how the ground-truth arm differs from its URDF; the controller never sees it",
        absent="none (the URDF's arm)",
    )

    @_check
    def _check(self) -> None:
        if self.task is not None and self.contact is None:
            raise invalid("a [task] tracks a force on a plane and needs a [contact]", "task")
        kind = self.controller.type
        if kind != "passive" and (self.task is None or self.contact is None):
            raise invalid(f"{kind!r} needs a [task] and a [contact]", "controller.type")
        if self.simulation.mode != "sampled":
            if self.sensors is not None:
                raise invalid(
                    'measurement models need simulation.mode = "sampled" (the '
                    "continuous-time loop is the paper's: exact measurements)",
                    "sensors",
                )
            if self.actuators is not None and self.actuators.rate_limit is not None:
                raise invalid(
                    'only for a sampled loop; add mode = "sampled" to [simulation] (in '
                    "continuous time the torque is checked, not limited)",
                    "actuators.rate_limit",
                )
        damping = getattr(self.controller, "damping", None)
        if kind == "ppc" and isinstance(damping, list) and len(damping) != len(self.robot.q0):
            raise invalid(
                f"expected {len(self.robot.q0)} numbers, got {len(damping)}", "controller.damping"
            )
