"""MuJoCo as a sampled run's plant: the compiled loop's physics (`pp_pin._native.Physics`).

The sampled loop stays pp_pin's compiled loop (sensors, drives, limits, the verdict): MuJoCo
only advances the state and measures the normal force. It is driven from C++ through
libmujoco's own functions (``mj_forward``, ``mj_forwardSkip``, the integrator), whose addresses
come from the libmujoco that MuJoCo's Python bindings loaded, and through the arrays of
``mjData`` (``qpos``, ``qvel``, ``qfrc_applied``, ``sensordata``): no Python call per step, so
a step costs what MuJoCo's step costs.
"""

from __future__ import annotations

import copy
import ctypes
import importlib
import math
from pathlib import Path

import numpy as np

from .._compiled import native
from ..dynamics import GroundTruthDynamics
from ..exceptions import ScenarioError
from ..perturbation import PlantPerturbation
from ..robot import Robot
from .contact_mapping import ContactMapping
from .model import CompiledPlant, compile_plant
from .settings import MujocoSettings

SUPPORTED_MAJOR = 3
"""The MuJoCo major version the plant is written for (`pyproject.toml` pins it)."""


def import_mujoco():
    """The ``mujoco`` module; a clear error when it is missing or of another major version."""
    try:
        mujoco = importlib.import_module("mujoco")
    except ImportError:
        raise ScenarioError(
            "plant.engine = 'mujoco' needs the mujoco package: pip install 'pp-pin[mujoco]'"
        ) from None
    major = int(mujoco.__version__.split(".")[0])
    if major != SUPPORTED_MAJOR:
        raise ScenarioError(
            f"plant.engine = 'mujoco' is written for MuJoCo {SUPPORTED_MAJOR}.x, the installed "
            f"mujoco is {mujoco.__version__}: pip install 'pp-pin[mujoco]'"
        )
    return mujoco


def _library(mujoco) -> ctypes.CDLL:
    """The libmujoco that the Python bindings loaded (the same file: the same library)."""
    folder = Path(mujoco.__file__).parent
    for pattern in ("libmujoco.so*", "libmujoco*.dylib", "mujoco.dll"):
        found = sorted(folder.glob(pattern))
        if found:
            return ctypes.CDLL(str(found[0]))
    raise ScenarioError(  # pragma: no cover - every mujoco wheel ships it
        f"plant.engine = 'mujoco': no libmujoco in {folder}"
    )


def _address(function) -> int:
    return ctypes.cast(function, ctypes.c_void_p).value


class MujocoPlant:
    """MuJoCo's model of a pp_pin plant, compiled for each physics step it is asked for.

    Args:
        robot: The robot as loaded (the URDF, its locked joints and tip).
        dynamics: pp_pin's plant (joint damping, friction, armature, gravity, the contact).
        perturbation: ``[plant]``'s perturbation, or None.
        operating_force: f* of the contact mapping [N] (ignored without contact).
        settings: The integrator and the impedance.
    """

    def __init__(
        self,
        robot: Robot,
        dynamics: GroundTruthDynamics,
        perturbation: PlantPerturbation | None,
        operating_force: float,
        settings: MujocoSettings | None = None,
    ):
        from .contact_mapping import map_contact

        self.mujoco = import_mujoco()
        self.settings = settings or MujocoSettings()
        self.robot, self.dynamics, self.perturbation = robot, dynamics, perturbation
        self.mapping: ContactMapping | None = None
        contact = dynamics.contact
        if contact is not None:
            self.mapping = map_contact(contact, operating_force, self.settings.impedance)
            contact = (contact.plane, contact.tip_radius, self.mapping)
        # compiled once (the checks, before any run): nothing of it depends on the physics
        # step, which each run sets on its own copy of the model (`physics`)
        self.compiled: CompiledPlant = compile_plant(
            self.mujoco, robot, dynamics, perturbation, contact, self.settings.integrator, 1e-3
        )
        self.model = self.compiled.model  # the last run's, with its physics step

    def physics(self, timestep: float, q0: np.ndarray, dq0: np.ndarray) -> native.Physics:
        """The compiled loop's physics at ``timestep`` [s] for a run from q0 [rad], q̇0 [rad/s].

        At reset MuJoCo's forward pass holds the torque that gives q̈ = 0 there in pp_pin's
        plant, contact included: MuJoCo's contact force at a state depends on the forces
        applied (a constraint force), and a run starts from an arm held at rest in its
        initial contact. The loop's first held torque replaces it.
        """
        if not (math.isfinite(timestep) and timestep > 0):
            raise ValueError(f"the physics step must be > 0 s, got {timestep!r}")
        mujoco = self.mujoco
        compiled = self.compiled
        model = copy.copy(compiled.model)
        model.opt.timestep = timestep
        self.model = model
        data = mujoco.MjData(model)
        lib = _library(mujoco)
        a = native.MujocoAddresses()
        a.model, a.data = model._address, data._address
        a.forward, a.forward_skip = _address(lib.mj_forward), _address(lib.mj_forwardSkip)
        if self.settings.integrator == "rk4":
            a.runge_kutta = _address(lib.mj_RungeKutta)
        elif self.settings.integrator == "euler":
            a.integrate = _address(lib.mj_Euler)
        else:
            a.integrate = _address(lib.mj_implicit)
        a.qpos, a.qvel = data.qpos.ctypes.data, data.qvel.ctypes.data
        a.qfrc_applied = data.qfrc_applied.ctypes.data
        if compiled.force_index >= 0:
            a.sensordata = data.sensordata.ctypes.data
            a.force_index = compiled.force_index
        else:  # no contact: a sensor slot that reads 0 (the loop then never asks)
            a.sensordata = data.qfrc_applied.ctypes.data
            a.force_index = 0
        a.qpos_index, a.dof_index = list(compiled.qpos_index), list(compiled.dof_index)
        a.timestep = timestep
        hold = self.dynamics.inverse_dynamics(q0, dq0, np.zeros_like(dq0))
        a.hold = [float(v) for v in hold]
        return native.MujocoPhysics(a, (model, data, lib))

    def describe(self) -> dict:
        """The engine, its version, integrator, step and the contact mapping, for the metrics."""
        model = self.model
        out = {
            "engine": "mujoco",
            "version": self.mujoco.__version__,
            "integrator": self.settings.integrator,
            "timestep": float(model.opt.timestep),
            "cone": "elliptic",
            "dropped": dict(self.compiled.urdf.dropped),
        }
        if self.mapping is not None:
            out["contact"] = {
                **self.mapping.describe(),
                "inverse_weight": self.compiled.inverse_weight,
                "solref": [float(v) for v in model.pair_solref[0]],
                "solimp": [float(v) for v in model.pair_solimp[0]],
            }
        return out
