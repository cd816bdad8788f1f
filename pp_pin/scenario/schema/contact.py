"""``[contact]``: the plane and the contact laws."""

from __future__ import annotations

from typing import Literal

from pydantic import ConfigDict

from ...contact import CoulombFriction, HuntCrossley, PowerLaw, ViscousFriction
from ...plane import Plane
from ._keys import Table, Vector3, domain_check, invalid, key, one_of, tagged_by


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

    @domain_check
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
