"""``[simulation]``: the integration, continuous or sampled."""

from __future__ import annotations

import math
from typing import Literal

from pydantic import ConfigDict

from ...simulation import SamplingOptions, SimulationOptions
from ...simulation.options import MAX_HORIZON
from ._keys import Table, domain_check, invalid, key

# ------------------------------------------------------------------ [simulation]
_SIM, _SAMPLED = SimulationOptions(), SamplingOptions()
SAMPLED_ONLY = ("control_period", "physics_dt", "envelope_policy")


class SimulationTable(Table):
    """``[simulation]``: the integration."""

    model_config = ConfigDict(
        json_schema_extra={  # the sampled loop's keys only with mode = "sampled"
            "if": {"not": {"required": ["mode"], "properties": {"mode": {"const": "sampled"}}}},
            "then": {"not": {"anyOf": [{"required": [name]} for name in SAMPLED_ONLY]}},
        }
    )

    horizon: float = key(
        _SIM.horizon,
        doc="simulated time",
        unit="[s]",
        gt=0,
        schema={"maximum": MAX_HORIZON},  # SimulationOptions refuses more, with its message
    )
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
        "event, or evaluate T at ξ clipped `controller.saturation_margin` inside and count it "
        "(`sampled`)",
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
        return SamplingOptions(self.control_period, self.physics_dt, self.envelope_policy)

    @domain_check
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
