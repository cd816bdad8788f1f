"""``[plant]``: how the ground-truth arm differs from its URDF."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from ...mujoco_plant.settings import (
    DEFAULT_IMPEDANCE,
    MAX_IMPEDANCE,
    MIN_IMPEDANCE,
    MujocoSettings,
)
from ...perturbation import FRICTION_SCALE_RANGE, PlantPerturbation
from ._keys import Offset3, Table, domain_check, invalid, key


class MujocoTable(Table):
    """``[plant.mujoco]``: how MuJoCo integrates the arm and how soft its contact is."""

    integrator: Literal["implicitfast", "euler", "rk4"] = key(
        "implicitfast",
        doc="MuJoCo's integrator for the physics step (`simulation.physics_dt`)",
    )
    impedance: float = key(
        DEFAULT_IMPEDANCE,
        doc="MuJoCo's contact impedance d (solimp, constant): the share of a change of the "
        "applied forces that the contact force takes up at once (pp_pin's spring contact: "
        "none, so the smallest d MuJoCo takes); the static stiffness is mapped whatever d",
        ge=MIN_IMPEDANCE,
        le=MAX_IMPEDANCE,
    )

    def make(self) -> MujocoSettings:
        """The settings."""
        return MujocoSettings(self.integrator, self.impedance)


class PlantTable(Table):
    """``[plant]``: how the ground-truth arm differs from its URDF; the controller never sees it."""

    mass_scale: float = key(
        1.0,
        doc="every link's mass and rotational inertia of the plant are multiplied by this",
        gt=0,
    )
    payload: float = key(
        0.0,
        doc="the mass of a tool or load held at the tip (unknown to the drives)",
        unit="[kg]",
        ge=0.0,
    )
    payload_offset: Offset3 = key(
        [0.0, 0.0, 0.0], doc="its centre of mass, in the tip frame", unit="[m]"
    )
    payload_inertia: Annotated[
        list[Annotated[float, Field(ge=0.0)]], Field(min_length=3, max_length=3)
    ] = key(
        [0.0, 0.0, 0.0],
        doc="its principal moments of inertia about its centre of mass, along the tip "
        "frame's axes (zeros: a point mass)",
        unit="[kg m²]",
        valid="each ≥ 0, the triangle inequality; needs `payload` > 0",
        type_name="list of 3 numbers",
    )
    friction_scale: float = key(
        1.0,
        doc="the plant's joint Coulomb friction is the URDF's times this (the drives keep "
        "the URDF's)",
        ge=FRICTION_SCALE_RANGE[0],
        le=FRICTION_SCALE_RANGE[1],
    )

    engine: Literal["pinocchio", "mujoco"] = key(
        "pinocchio",
        doc="the physics engine of the plant: pp_pin's (Pinocchio's ABA, pp_pin's contact "
        "laws, RK4) or MuJoCo's (the same URDF, MuJoCo's soft contact and integrator; "
        "sampled runs only)",
    )
    mujoco: MujocoTable | None = key(
        None,
        doc='MuJoCo\'s settings (with engine = "mujoco")',
        absent="implicitfast, impedance 0.0001",
    )

    def settings(self) -> MujocoSettings | None:
        """MuJoCo's settings when the engine is MuJoCo, else None."""
        if self.engine != "mujoco":
            return None
        return MujocoSettings() if self.mujoco is None else self.mujoco.make()

    def make(self) -> PlantPerturbation:
        """The perturbation."""
        return PlantPerturbation(
            self.mass_scale,
            self.payload,
            tuple(self.payload_offset),
            tuple(self.payload_inertia),
            self.friction_scale,
        )

    @domain_check
    def _check(self) -> None:
        self.make()
        if self.mujoco is not None and self.engine != "mujoco":
            raise invalid('[plant.mujoco] needs engine = "mujoco"', "mujoco")
