"""Plant-only perturbations: the ground-truth arm differs from the URDF, the controller never knows.

The controller is model-free (it holds a `pp_pin.kinematics.KinematicModel` whose dynamic
parameters are zeroed), so a perturbation of the plant's inertias tests the paper's claim
that no knowledge of the dynamics is needed. Nothing in `pp_pin.control` may import this.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .exceptions import InfeasibleSpecificationError
from .robot import Robot

MASS_SCALE_RANGE = (1e-3, 1e3)
"""The factors on the links' masses a plant may differ by (beyond them: a typo, not an arm)."""
FRICTION_SCALE_RANGE = (0.0, 1e3)
"""The factors on the joints' Coulomb friction a plant may differ by (0: none)."""
MAX_PAYLOAD_RATIO = 1e3
"""The heaviest payload, as a multiple of the arm's mass."""


@dataclass(frozen=True)
class PlantPerturbation:
    """How the ground-truth arm differs from its URDF.

    Attributes:
        mass_scale: Factor on every link's mass and rotational inertia (about its centre
            of mass; the centres stay where they are) [-], in `MASS_SCALE_RANGE`.
        payload: The mass of a body rigidly held at the tip (a tool or a load) [kg], >= 0,
            at most `MAX_PAYLOAD_RATIO` times the arm's mass.
        payload_offset: Where its centre of mass sits in the tip frame [m] (3 numbers); the
            tip centre by default.
        payload_inertia: Its principal moments of inertia about its centre of mass, along the
            tip frame's axes [kg m²] (3 numbers, >= 0, obeying the triangle inequality);
            zeros: a point mass.
        friction_scale: Factor on every joint's Coulomb friction [-], in
            `FRICTION_SCALE_RANGE`.
    """

    mass_scale: float = 1.0
    payload: float = 0.0
    payload_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    payload_inertia: tuple[float, float, float] = (0.0, 0.0, 0.0)
    friction_scale: float = 1.0

    def __post_init__(self) -> None:
        low, high = MASS_SCALE_RANGE
        if not (math.isfinite(self.mass_scale) and low <= self.mass_scale <= high):
            raise InfeasibleSpecificationError(
                f"mass_scale must be a number from {low:g} to {high:g} (a factor on every "
                f"link's mass and inertia), got {self.mass_scale!r}"
            )
        if not (math.isfinite(self.payload) and self.payload >= 0):
            raise InfeasibleSpecificationError(
                f"payload must be a finite number >= 0 kg, got {self.payload!r}"
            )
        offset = np.asarray(self.payload_offset, dtype=float)
        if offset.shape != (3,) or not np.all(np.isfinite(offset)):
            raise InfeasibleSpecificationError(
                f"payload_offset must be 3 finite numbers [m], got {self.payload_offset!r}"
            )
        moments = np.asarray(self.payload_inertia, dtype=float)
        if moments.shape != (3,) or not (np.all(np.isfinite(moments)) and np.all(moments >= 0)):
            raise InfeasibleSpecificationError(
                f"payload_inertia must be 3 finite numbers >= 0 [kg m^2], got "
                f"{self.payload_inertia!r}"
            )
        largest = int(np.argmax(moments))
        if moments[largest] > (moments.sum() - moments[largest]) * (1 + 1e-9):
            raise InfeasibleSpecificationError(
                f"payload_inertia {self.payload_inertia!r} kg m^2 violates the triangle "
                f"inequality of a rigid body ({moments[largest]:g} > the sum of the other two)"
            )
        if self.payload == 0 and moments.any():
            raise InfeasibleSpecificationError(
                "payload_inertia needs a payload mass > 0 (a body without mass has no inertia)"
            )
        low, high = FRICTION_SCALE_RANGE
        if not (math.isfinite(self.friction_scale) and low <= self.friction_scale <= high):
            raise InfeasibleSpecificationError(
                f"friction_scale must be a number from {low:g} to {high:g} (a factor on every "
                f"joint's Coulomb friction), got {self.friction_scale!r}"
            )

    @property
    def is_identity(self) -> bool:
        """True when the perturbation leaves the arm as its URDF says."""
        return self.mass_scale == 1.0 and self.payload == 0.0 and self.friction_scale == 1.0

    def apply(self, robot: Robot) -> Robot:
        """A copy of ``robot`` whose model carries the perturbed inertias.

        ``robot`` itself is not changed: give the copy to the plant
        (`pp_pin.dynamics.GroundTruthDynamics`) only.
        """
        arm = sum(inertia.mass for inertia in robot.model.inertias)
        if self.payload > MAX_PAYLOAD_RATIO * arm:
            raise InfeasibleSpecificationError(
                f"payload = {self.payload:g} kg is more than {MAX_PAYLOAD_RATIO:g} times the "
                f"arm's mass ({arm:.4g} kg): valid: 0 to {MAX_PAYLOAD_RATIO * arm:.4g} kg"
            )
        model = pin.Model(robot.model)
        s = self.mass_scale
        for i in range(1, model.njoints):
            body = model.inertias[i]
            model.inertias[i] = pin.Inertia(s * body.mass, body.lever, s * body.inertia)
        if self.payload > 0:
            tip = model.frames[robot.tip_frame_id]
            where = tip.placement.act(np.asarray(self.payload_offset, dtype=float))
            axes = tip.placement.rotation  # the tip frame's axes in the parent joint's frame
            rotational = axes @ np.diag(self.payload_inertia) @ axes.T
            body = pin.Inertia(self.payload, where, rotational)
            model.inertias[tip.parentJoint] = model.inertias[tip.parentJoint] + body
        model.friction = self.friction_scale * np.asarray(model.friction)
        return dataclasses.replace(robot, model=model)
