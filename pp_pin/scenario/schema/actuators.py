"""``[actuators]``: what the drives add and what they limit."""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import Field

from ...actuators import Actuators
from ._keys import Positive, PositiveOrList, Table, domain_check, key, kind_of, one_of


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

    @domain_check
    def _check(self) -> None:
        self.make()
