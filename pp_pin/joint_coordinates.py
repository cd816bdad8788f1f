"""Joint coordinates θ (one angle or length per joint) and Pinocchio's configuration q.

Everything in pp_pin (a scenario's q0, the measured q the controller gets, the recorded q,
the simulators' states) uses θ: one number per degree of freedom, nv of them. Pinocchio
stores a continuous joint (a revolute joint without limits) as (cos θ, sin θ), so its q has
nq > nv entries. At the Pinocchio boundary q = integrate(model, neutral(model), θ), exact for
revolute, prismatic and continuous joints (neutral is 0 for the first two, (1, 0) for the
third), and θ = difference(model, neutral(model), q). Integrating θ̇ in θ is then the same as
Pinocchio's integration on the joint's manifold. When nq = nv the two coincide: θ is q.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ._compiled import native

JOINT_TYPES = tuple(native.joint_types())
"""Pinocchio's joint types that have one coordinate θ (the compiled core builds them)."""
CONTINUOUS_JOINTS = tuple(native.continuous_joint_types())
"""Those of them that are revolute joints without limits (nq = 2: cos θ, sin θ)."""


def has_one_coordinate(joint: pin.JointModel) -> bool:
    """A revolute or prismatic joint, or a continuous one: θ is one number."""
    return joint.shortname() in JOINT_TYPES


def unsupported_joints(model: pin.Model) -> list[str]:
    """'name' (type, nq, nv) of every joint that has not exactly one coordinate θ."""
    found = []
    for joint_id in range(1, model.njoints):
        joint = model.joints[joint_id]
        kind = joint.shortname()
        if not has_one_coordinate(joint):
            found.append(f"{model.names[joint_id]!r} ({kind}, nq = {joint.nq}, nv = {joint.nv})")
    return found


def position_limits(model: pin.Model) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper limits per degree of freedom [rad or m] from the model's q limits.

    −inf/inf for a continuous joint (and for any joint without exactly one coordinate).
    """
    lower, upper = np.full(model.nv, -np.inf), np.full(model.nv, np.inf)
    for joint_id in range(1, model.njoints):
        joint = model.joints[joint_id]
        if joint.nq == joint.nv == 1:
            lower[joint.idx_v] = model.lowerPositionLimit[joint.idx_q]
            upper[joint.idx_v] = model.upperPositionLimit[joint.idx_q]
    return lower, upper


class JointCoordinates:
    """θ ↔ q for one model whose joints each have one coordinate.

    Args:
        model: The Pinocchio model (only its joint types are used; it is not kept).
    """

    def __init__(self, model: pin.Model):
        self._model = pin.Model(model) if model.nq != model.nv else None
        self._neutral = pin.neutral(model)
        self.nv = model.nv

    @property
    def identity(self) -> bool:
        """θ and q are the same vector (no continuous joint)."""
        return self._model is None

    def configuration(self, theta: np.ndarray) -> np.ndarray:
        """Pinocchio's q for the joint coordinates θ (θ itself when nq = nv)."""
        if self._model is None:
            return theta
        return pin.integrate(self._model, self._neutral, np.asarray(theta, dtype=float))

    def coordinates(self, q: np.ndarray) -> np.ndarray:
        """The joint coordinates θ of Pinocchio's q (q itself when nq = nv)."""
        if self._model is None:
            return q
        return pin.difference(self._model, self._neutral, np.asarray(q, dtype=float))
