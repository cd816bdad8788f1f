"""The envelope monitor: ξ of every error at every accepted step and output sample."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .._compiled import CompiledObject, native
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
        """One line for humans (the compiled loops' message: `native.Violation.describe`)."""
        return native.Violation(*self).describe()

    @classmethod
    def of(cls, found: native.Violation | None) -> Violation | None:
        """The violation the compiled monitor found, or None."""
        if found is None:
            return None
        return cls(found.t, found.signal, found.xi, found.lower, found.upper, found.interpolated)


class EnvelopeMonitor(CompiledObject):
    """Tracks the envelope of a task independently of the controller.

    The compiled monitor (`native`) is the one the simulators run, at every accepted step
    and output sample.

    Args:
        task: The task whose errors are monitored.
        envelopes: The envelopes bound to their sides (from `ForcePositionTask.bind`).
    """

    def __init__(self, task: ForcePositionTask, envelopes: EnvelopeSet):
        self.task, self.envelopes = task, envelopes

    def _compile(self) -> native.EnvelopeMonitor:
        """The compiled monitor (it holds the smallest margins and the first violation)."""
        envelopes = self.envelopes
        return native.EnvelopeMonitor(self.task.native, envelopes.parameters, list(envelopes.names))

    @property
    def first_violation(self) -> Violation | None:
        """The first recorded sample outside the envelope."""
        return Violation.of(self.native.first_violation)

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
        return Violation.of(self.native.violation(float(t), xi))

    def check(self, t: float, xi: np.ndarray, interpolated: bool = False) -> Violation | None:
        """Record ξ at a recorded sample; return the violation if it is outside.

        Args:
            t: Time [s].
            xi: Normalised errors.
            interpolated: The sample is an output-grid point of the solver's dense output,
                not an accepted step.
        """
        return Violation.of(self.native.check(float(t), xi, interpolated))
