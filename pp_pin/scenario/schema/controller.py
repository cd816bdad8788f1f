"""``[controller]``: the PPC, the passive arm and the baselines."""

from __future__ import annotations

import math
from typing import Literal

from ...baselines import ImpedanceGains, PDPIGains
from ...control import PPCGains
from ._keys import MAX_JACOBIAN_DAMPING, PositiveOrList, Table, domain_check, key, one_of, tagged_by

# ------------------------------------------------------------------ [controller]
_CONTROLLER = (
    'the paper\'s controller, zero torque (`passive`: no gains), or a baseline (docs: "Baselines")'
)

_GAINS = PPCGains(1.0, 1.0, 1.0, 1.0, 1.0)  # the defaults of the optional gains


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
        'the paper\'s law (docs: "Sampled-data control")',
        unit="[N/s]",
        ge=0.0,
    )
    saturation_margin: float = key(
        _GAINS.saturation_margin,
        doc='δ of the sampled loop\'s `simulation.envelope_policy = "saturate"`: ξ is '
        "clipped δ × (domain width) inside the domain",
        gt=0,
        lt=0.5,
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
            self.saturation_margin,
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

    @domain_check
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

    @domain_check
    def _check(self) -> None:
        self.make()


ControllerTable = one_of(
    tagged_by("type"),
    type__ppc=PPCTable,
    type__passive=PassiveTable,
    type__pd_pi=PDPITable,
    type__impedance=ImpedanceTable,
)
