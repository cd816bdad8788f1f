"""The envelope monitor: ξ of every error at every accepted step and output sample."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .._compiled import native
from ..performance import EnvelopeSet
from ..task import ForcePositionTask


class Violation(NamedTuple):
    """The first committed sample outside the envelope.

    Attributes:
        t: Time [s].
        signal: Name of the error.
        xi: Its normalised error ξ = e/ρ.
        lower: Lower limit of ξ.
        upper: Upper limit of ξ.
        interpolated: Found at an output-grid point between accepted steps.
    """

    t: float
    signal: str
    xi: float
    lower: float
    upper: float
    interpolated: bool = False

    def describe(self) -> str:
        """One line for humans."""
        side = "lower" if self.xi <= self.lower else "upper"
        where = " (output sample between accepted steps)" if self.interpolated else ""
        return (
            f"xi_{self.signal} = {self.xi:.6g} crossed its {side} bound "
            f"({self.lower + 0.0:g}, {self.upper + 0.0:g}) at t = {self.t:.6g} s{where}"
        )


def _violation(found: dict | None) -> Violation | None:
    return None if found is None else Violation(**found)


class EnvelopeMonitor:
    """Tracks the envelope of a task independently of the controller.

    The compiled monitor (`native`) is the one the simulators run, at every accepted step
    and output sample.

    Args:
        task: The task whose errors are monitored.
        envelopes: The envelopes bound to their sides (from `ForcePositionTask.bind`).
    """

    def __init__(self, task: ForcePositionTask, envelopes: EnvelopeSet):
        self.task, self.envelopes = task, envelopes
        self.native = native.EnvelopeMonitor(
            task.native, envelopes.parameters, list(envelopes.names)
        )

    @property
    def first_violation(self) -> Violation | None:
        """The first recorded sample outside the envelope."""
        return _violation(self.native.first_violation)

    @property
    def min_margin(self) -> np.ndarray:
        """The smallest distance of each ξ to its limits over the recorded samples."""
        return self.native.min_margin

    @property
    def max_xi(self) -> np.ndarray:
        """The largest ξ of each error over the recorded samples."""
        return self.native.max_xi

    @property
    def min_xi(self) -> np.ndarray:
        """The smallest ξ of each error over the recorded samples."""
        return self.native.min_xi

    def normalized_errors(
        self, t: float, p: np.ndarray, f: float, rotation: np.ndarray | None = None
    ) -> tuple[np.ndarray, ...]:
        """e, ρ and ξ at one sample (tip position p [m], force f [N], tip orientation)."""
        rotation = np.eye(3) if rotation is None else rotation
        return self.native.normalized_errors(float(t), p, float(f), rotation)

    def violation(self, t: float, xi: np.ndarray) -> Violation | None:
        """The violation at one sample, if ξ is outside (nothing is recorded)."""
        return _violation(self.native.violation(float(t), xi))

    def check(self, t: float, xi: np.ndarray, interpolated: bool = False) -> Violation | None:
        """Record ξ at a recorded sample; return the violation if it is outside.

        Args:
            t: Time [s].
            xi: Normalised errors.
            interpolated: The sample is an output-grid point of the solver's dense output,
                not an accepted step.
        """
        return _violation(self.native.check(float(t), xi, interpolated))
