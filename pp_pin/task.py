"""The force/position task: what to track, along which directions, within which envelopes."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._compiled import CompiledObject, native
from .exceptions import ContactGuaranteeError, InfeasibleSpecificationError
from .orientation import AXES, OrientationTarget
from .performance import Envelope, EnvelopeSet
from .plane import Plane
from .trajectories import Trajectory

_AXES = {"x": np.eye(3)[0], "y": np.eye(3)[1], "z": np.eye(3)[2]}


def _axis_name(direction: np.ndarray, fallback: str) -> str:
    for name, axis in _AXES.items():
        if np.allclose(direction, axis, atol=1e-12):
            return name
    return fallback


@dataclass(frozen=True)
class ForcePositionTask(CompiledObject):
    """Track a path on the plane and a normal force (paper Sec. IV).

    The position error is e_p = Eᵀ(p − p_d) with E = [o a] the plane's tangent basis (so
    every component is a real degree of freedom; for the paper's table it equals
    Q(p − p_d)); optionally the orientation error e_o = log3(R_dᵀ R) (selected components,
    see `pp_pin.orientation`); the force error is e_f = f − f_d. The errors are ordered
    [e_p; e_o; e_f].

    Attributes:
        plane: The contact surface.
        position: Desired tip position p_d(t) [m] (world; its normal part is ignored).
        force: Desired normal force f_d(t) [N] (dimension 1).
        position_envelopes: One `Envelope` per tangent axis (o, a) [m].
        force_envelope: The `Envelope` of the force error [N].
        orientation: A constant desired orientation, or None for a position-only task.
    """

    plane: Plane
    position: Trajectory
    force: Trajectory
    position_envelopes: tuple[Envelope, Envelope]
    force_envelope: Envelope
    orientation: OrientationTarget | None = None

    def __post_init__(self) -> None:
        if self.position.dim != 3:
            raise InfeasibleSpecificationError(
                f"desired position must be 3-D, got dimension {self.position.dim}"
            )
        if self.force.dim != 1:
            raise InfeasibleSpecificationError(
                f"desired force must be scalar, got dimension {self.force.dim}"
            )
        if len(self.position_envelopes) != 2:
            raise InfeasibleSpecificationError(
                f"need 2 position envelopes (one per tangent axis), "
                f"got {len(self.position_envelopes)}"
            )
        object.__setattr__(self, "position_envelopes", tuple(self.position_envelopes))

    def _compile(self) -> native.Task:
        """The compiled task the controller and the envelope monitor evaluate."""
        target = self.orientation
        return native.Task(
            self.plane.basis,
            self.plane.normal,
            self.position.native,
            self.force.native,
            None if target is None else target.rotation,
            [] if target is None else [AXES.index(c) for c in target.components],
        )

    @property
    def error_names(self) -> tuple[str, ...]:
        """Names of the errors: tangent axes (``x``/``y`` if aligned), ``rx``…, and ``f``."""
        basis = self.plane.basis
        turns = (
            () if self.orientation is None else tuple(f"r{c}" for c in self.orientation.components)
        )
        return (_axis_name(basis[:, 0], "t1"), _axis_name(basis[:, 1], "t2"), *turns, "f")

    @property
    def envelopes(self) -> tuple[Envelope, ...]:
        """All envelopes, in the order of `error_names`."""
        turns = () if self.orientation is None else self.orientation.envelopes
        return (*self.position_envelopes, *turns, self.force_envelope)

    def errors(
        self, t: float, p: np.ndarray, f: float, rotation: np.ndarray | None = None
    ) -> np.ndarray:
        """The errors [e_p; e_o; e_f] at ``t`` [s].

        Args:
            t: Time [s].
            p: Tip position [m].
            f: Normal force [N].
            rotation: Tip orientation (needed with an orientation target).
        """
        rotation = np.eye(3) if rotation is None else rotation
        return self.native.errors(float(t), p, float(f), rotation)

    def tangent_errors(
        self, t: float, position: np.ndarray, velocity: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """e_p = Eᵀ(p − p_d) [m] and ė_p = Eᵀ(v − ṗ_d) [m/s] at ``t`` [s], Eq. (14).

        Args:
            t: Time [s].
            position: Tip position p [m].
            velocity: Tip velocity v [m/s].
        """
        p, v = np.asarray(position, dtype=float), np.asarray(velocity, dtype=float)
        return self.native.tangent_errors(float(t), p, v)

    def tangent_rows(self, jacobian: np.ndarray) -> np.ndarray:
        """Eᵀ J_v (2 × nv): the tangent rows of the task matrix, from J (its first 3 rows)."""
        return self.native.tangent_rows(np.asarray(jacobian, dtype=float))

    def force_row(self, jacobian: np.ndarray) -> np.ndarray:
        """nᵀ J_v (nv): the force row of the task matrix (χ̇ per q̇), from J (first 3 rows)."""
        return self.native.force_row(np.asarray(jacobian, dtype=float))

    def bind(
        self, p0: np.ndarray, f0: float, horizon: float, rotation0: np.ndarray | None = None
    ) -> EnvelopeSet:
        """Choose each envelope's side from e(0) and check the whole specification.

        Time starts at t = 0, where ρ(0) = ρ0.

        Args:
            p0: Initial tip position [m].
            f0: Initial normal force [N].
            horizon: Length of the run [s], over which contact must be guaranteed.
            rotation0: Initial tip orientation (with an orientation target).

        Raises:
            EnvelopeError: e(0) is not strictly inside its bounds.
            ContactGuaranteeError: The force envelope lets f reach 0 (cases A/B).
        """
        envelopes = EnvelopeSet(
            self.envelopes, self.error_names, self.errors(0.0, p0, f0, rotation0)
        )
        self.check_contact_guarantee(envelopes, horizon)
        return envelopes

    def check_contact_guarantee(
        self, envelopes: EnvelopeSet, horizon: float, resolution: float = 1e-3
    ) -> None:
        """Check the paper's case A (M_f ρ_f(t) < f_d(t)) or case B (ρ_f(t) < f_d(t)).

        Checked on a grid of spacing ``resolution`` [s] over [0, horizon], of at most 10⁶
        intervals (a longer horizon is checked more coarsely).
        """
        intervals = min(int(np.ceil(horizon / resolution)), 1_000_000)
        times = np.linspace(0.0, horizon, max(2, intervals + 1))
        fd = self.force.sample(times)[:, 0]
        lower = envelopes.bounds(times)[0][:, -1]
        failing = np.flatnonzero(-lower >= fd)
        if failing.size:
            i = failing[0]
            case = (
                "case A: M_f rho_f(t) < f_d(t)"
                if envelopes.positive[-1]
                else "case B: rho_f(t) < f_d(t)"
            )
            raise ContactGuaranteeError(float(times[i]), case, float(-lower[i]), float(fd[i]))
