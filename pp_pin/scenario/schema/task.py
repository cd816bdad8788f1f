"""``[task]``: references, envelopes and orientation targets."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from ...orientation import OrientationTarget
from ...performance import Envelope
from ...performance.envelope import SCALE
from ._keys import Table, Vector3, domain_check, key, kind_of, one_of, tagged_by
from .trajectory import ForceTable, PositionTable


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
    scale: float = key(
        SCALE, doc="c of the transformation T(ξ) = c ln(…) (the paper's 0.1 by default)", gt=0
    )

    def make(self) -> Envelope:
        """The envelope."""
        return Envelope(self.rho0, self.rho_inf, self.decay, self.overshoot, self.scale)

    @domain_check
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
        ["x", "y", "z"],
        doc="which components of e_o are controlled",
        valid="a subset",
        schema={"uniqueItems": True},
    )
    envelope: EnvelopeTable = key(
        doc="the envelope of each orientation component [rad]", valid="an `<envelope>`"
    )

    @domain_check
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
