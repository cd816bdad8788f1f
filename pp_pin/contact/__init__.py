"""Contact mechanics of the ground truth: normal force laws, friction, the contact wrench."""

from .contact_model import ContactModel, ContactState
from .coulomb_friction import CoulombFriction
from .friction_law import FrictionLaw
from .hunt_crossley import HuntCrossley
from .normal_force_law import NormalForceLaw
from .power_law import PowerLaw
from .viscous_friction import ViscousFriction

__all__ = [
    "ContactModel",
    "ContactState",
    "CoulombFriction",
    "FrictionLaw",
    "HuntCrossley",
    "NormalForceLaw",
    "PowerLaw",
    "ViscousFriction",
]
