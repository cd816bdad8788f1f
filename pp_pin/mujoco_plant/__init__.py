"""MuJoCo as the plant of a sampled run (``[plant] engine = "mujoco"``).

The same URDF through MuJoCo's compiler (`model`), pp_pin's contact laws mapped to MuJoCo's
soft contact (`contact_mapping`), and MuJoCo driven from the compiled sampled loop (`plant`).
"""

from .contact_mapping import ContactMapping, map_contact
from .plant import MujocoPlant, import_mujoco
from .settings import INTEGRATORS, MujocoSettings

__all__ = [
    "INTEGRATORS",
    "ContactMapping",
    "MujocoPlant",
    "MujocoSettings",
    "import_mujoco",
    "map_contact",
]
