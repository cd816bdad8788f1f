"""A plane of any pose: the kinematically known contact surface (paper Sec. III)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .exceptions import InfeasibleSpecificationError


def _vector3(value, name: str) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if array.shape != (3,) or not np.all(np.isfinite(array)):
        raise InfeasibleSpecificationError(
            f"plane {name} must be 3 finite numbers, got {np.asarray(value).tolist()}"
        )
    return array


@dataclass(frozen=True)
class Plane:
    """A plane through ``point`` with unit ``normal`` pointing into the surface.

    The tangent basis (o, a) spans the plane; (o, a, -normal) is right-handed, so for the
    paper's table (normal = -z) and the default tangent, o = x and a = y.

    Attributes:
        point: A point of the surface, p_s [m] (world frame).
        normal: Unit normal n_s pointing into the surface (given vectors are normalised).
        tangent: Direction of the first tangent axis o; projected onto the plane.
            Default: world x, or world y when x is (nearly) normal to the plane.
    """

    point: np.ndarray
    normal: np.ndarray
    tangent: np.ndarray | None = None
    basis: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        point = _vector3(self.point, "point")
        normal = _vector3(self.normal, "normal")
        length = float(np.linalg.norm(normal))
        if length < 1e-12:
            raise InfeasibleSpecificationError(
                f"plane normal must be 3 finite numbers, not zero, got {normal.tolist()}"
            )
        normal = normal / length
        candidates = [] if self.tangent is None else [_vector3(self.tangent, "tangent")]
        candidates += [np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])]
        for direction in candidates:
            o = direction - normal * (normal @ direction)
            if np.linalg.norm(o) > 1e-6 * np.linalg.norm(direction):
                break
        if self.tangent is not None and direction is not candidates[0]:
            raise InfeasibleSpecificationError(
                f"plane tangent {candidates[0].tolist()} is parallel to the normal"
            )
        o = o / np.linalg.norm(o)
        a = np.cross(o, normal)
        for name, value in (("point", point), ("normal", normal)):
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        basis = np.column_stack([o, a])
        basis.setflags(write=False)
        object.__setattr__(self, "basis", basis)

    def signed_distance(self, p: np.ndarray) -> float:
        """Distance of ``p`` inside the surface along the normal, n_sᵀ(p − p_s) [m]."""
        return float(self.normal @ (np.asarray(p) - self.point))

    @classmethod
    def horizontal(cls, height: float) -> Plane:
        """A table top at z = ``height`` [m], normal pointing down into the table."""
        return cls(np.array([0.0, 0.0, height]), np.array([0.0, 0.0, -1.0]))
