"""``[actuators]``: what the drives add and what they limit."""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import Field

from ...actuators import Actuators
from ...drive_profiles import PROFILES, RATE_ACTIONS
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
    profile: Literal[("auto", *PROFILES)] = key(
        "auto",
        doc="the drive profile (`pp_pin.drive_profiles`): the rate, speed, acceleration and "
        "jerk limits a vendor states for its arm; `auto` picks it from the URDF's robot "
        "name, `generic` adds nothing to the URDF's limits",
    )
    rate_limit: PositiveOrList | None = key(
        None,
        doc="the command's change per sample is at most rate × T_s from the second sample "
        "on (flagged per sample)",
        unit="[N m/s]",
        valid="> 0, or one per joint; sampled mode only",
        absent="the profile's",
        type_name="number or list",
    )
    rate_action: Literal[RATE_ACTIONS] | None = key(
        None,
        doc="`clip`: the interface limits the command's rate (libfranka's limitRate); "
        "`stop`: nothing clips it and a faster command ends the run (a reflex)",
        absent="the profile's",
    )
    acceleration_limit: PositiveOrList | None = key(
        None,
        doc="joint accelerations at the samples above it end the run's verdict (sampled)",
        unit="[rad/s^2]",
        valid="> 0, or one per joint",
        absent="the profile's",
        type_name="number or list",
    )
    jerk_limit: PositiveOrList | None = key(
        None,
        doc="the change of the joint accelerations per sample, over T_s, above it fails "
        "the verdict (sampled)",
        unit="[rad/s^3]",
        valid="> 0, or one per joint",
        absent="the profile's",
        type_name="number or list",
    )

    def make(self) -> Actuators:
        """The actuators."""
        effort = self.effort_limit
        if isinstance(effort, str):
            effort = {"urdf": None, "none": math.inf}[effort]

        def values(value):
            return tuple(value) if isinstance(value, list) else value

        return Actuators(
            values(effort),
            values(self.rate_limit),
            self.gravity_compensation,
            self.friction_compensation,
            self.profile,
            self.rate_action,
            values(self.acceleration_limit),
            values(self.jerk_limit),
        )

    @domain_check
    def _check(self) -> None:
        self.make()
