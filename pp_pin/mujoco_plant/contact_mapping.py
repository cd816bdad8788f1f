"""pp_pin's contact laws → MuJoCo's soft contact: a mapping, not an equality.

MuJoCo's contact is a soft constraint: its normal force solves a convex problem whose
reference acceleration is a spring and damper in the penetration r (``solref``), weighted by
an impedance d (``solimp``). In a static press MuJoCo's force is

    f = k r / ((1 − d) Â)    (measured on MuJoCo 3.x, tests/test_mujoco_contact.py)

for the direct ``solref = (−k, −b)`` and a constant impedance d, where Â [1/kg] is MuJoCo's
diagonal approximation of the contact's inverse inertia (the tip body's ``body_invweight0``).
The mapping chooses k so that this static stiffness is the secant of pp_pin's law at the
operating penetration χ* (where pp_pin's law gives the operating force f*):

    K = f(χ*) / χ*,    k = K (1 − d) Â,    b = B (1 − d) Â.

So a static press at χ* gives the same force on both engines, and for a linear law at every
penetration. The impedance d is how much of a change of the applied forces the contact force
takes up at once (MuJoCo: a₁ + d (b v + k r) = (1 − d) a₀, so f = (1 − d) K r + d f_rigid at
rest); pp_pin's spring takes up none, so the default d is MuJoCo's smallest
(`pp_pin.mujoco_plant.settings.DEFAULT_IMPEDANCE`). What differs is dynamic: MuJoCo's
spring is linear, its damping acts through the impedance, its friction is a cone of soft
constraints, not a regularised Coulomb law.

================  =============================  ============================================
pp_pin key        MuJoCo                         mapping
================  =============================  ============================================
normal_force      pair solref = (−k, −b)         K = f(χ*)/χ* (secant), k = K (1 − d) Â
hunt_crossley d   the damping b                  B = d f* [N s/m], b = B (1 − d) Â
friction coulomb  condim 3, friction (μ, μ)      μ as is; ``slip_velocity`` has no
                                                 counterpart (MuJoCo's cone is not
                                                 regularised by tanh; it creeps softly)
friction none     condim 1 (frictionless)        exact
friction viscous  none                           refused
tip_radius = 0    none (a sphere needs r > 0)    refused
================  =============================  ============================================
"""

from __future__ import annotations

from dataclasses import dataclass

from ..contact import CoulombFriction, PowerLaw, ViscousFriction
from ..contact.contact_model import ContactModel
from ..exceptions import ScenarioError

SOLIMP_WIDTH = 1e-3
"""solimp's transition width [m]; irrelevant with d constant (d_min = d_max)."""


@dataclass(frozen=True)
class ContactMapping:
    """MuJoCo's contact parameters for one pp_pin contact.

    Attributes:
        stiffness: K, the secant of pp_pin's law at χ* [N/m].
        damping: B [N s/m] (0 for a power or linear law: they have none).
        operating_force: f* [N].
        operating_penetration: χ* [m].
        impedance: d, MuJoCo's constant impedance (``solimp`` d_min = d_max) [-].
        condim: 3 with friction, 1 without.
        friction: MuJoCo's five friction coefficients (sliding ×2, torsional, rolling ×2).
    """

    stiffness: float
    damping: float
    operating_force: float
    operating_penetration: float
    impedance: float
    condim: int
    friction: tuple[float, float, float, float, float]

    def solref(self, inverse_weight: float) -> tuple[float, float]:
        """MuJoCo's direct ``solref`` (−k, −b) for the contact's Â [1/kg]."""
        scale = (1.0 - self.impedance) * inverse_weight
        return -self.stiffness * scale, -self.damping * scale

    def solimp(self) -> tuple[float, float, float, float, float]:
        """MuJoCo's ``solimp``: the impedance d at every penetration."""
        d = self.impedance
        return d, d, SOLIMP_WIDTH, 0.5, 2.0

    def describe(self) -> dict:
        """The mapping as a result records it."""
        return {
            "stiffness": self.stiffness,
            "damping": self.damping,
            "operating_force": self.operating_force,
            "operating_penetration": self.operating_penetration,
            "impedance": self.impedance,
            "condim": self.condim,
            "friction": list(self.friction),
        }


def map_contact(contact: ContactModel, operating_force: float, impedance: float) -> ContactMapping:
    """The mapping of ``contact`` at the operating force f* [N] > 0.

    Raises:
        ScenarioError: A law without a MuJoCo counterpart, naming its key.
    """
    if not contact.tip_radius > 0:
        raise ScenarioError(
            "contact.tip_radius: plant.engine = 'mujoco' needs a spherical tip of radius > 0 m "
            "(MuJoCo's contact is between geoms; a point has no geom), got "
            f"{contact.tip_radius:g}"
        )
    if not operating_force > 0:  # pragma: no cover - the callers pass a positive force
        raise ValueError(f"the operating force must be > 0 N, got {operating_force!r}")
    law = contact.normal_law
    if not isinstance(law, PowerLaw):
        raise ScenarioError(
            f"contact.normal_force: {type(law).__name__} has no MuJoCo counterpart; "
            "plant.engine = 'mujoco' maps power, linear and hunt_crossley"
        )
    chi = law.penetration(operating_force)
    damping = law.damping(chi)  # ∂f/∂χ̇ at rest: d f* for Hunt-Crossley, 0 otherwise
    friction = contact.friction
    if friction is None:
        condim, coefficients = 1, (1.0, 1.0, 0.0, 0.0, 0.0)
    elif isinstance(friction, CoulombFriction):
        condim, coefficients = 3, (friction.mu, friction.mu, 0.0, 0.0, 0.0)
    elif isinstance(friction, ViscousFriction):
        raise ScenarioError(
            "contact.friction.law: 'viscous' has no MuJoCo counterpart (MuJoCo's friction is a "
            "Coulomb cone); with plant.engine = 'mujoco' use 'coulomb' or 'none'"
        )
    else:
        raise ScenarioError(
            f"contact.friction.law: {type(friction).__name__} has no MuJoCo counterpart; "
            "with plant.engine = 'mujoco' use 'coulomb' or 'none'"
        )
    return ContactMapping(
        operating_force / chi,
        damping,
        float(operating_force),
        float(chi),
        float(impedance),
        condim,
        coefficients,
    )
