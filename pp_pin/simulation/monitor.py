"""The envelope monitor: ξ of every error at every accepted step and output sample."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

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


class EnvelopeMonitor:
    """Tracks the envelope of a task independently of the controller.

    Args:
        task: The task whose errors are monitored.
        envelopes: The envelopes bound to their sides (from `ForcePositionTask.bind`).
    """

    def __init__(self, task: ForcePositionTask, envelopes: EnvelopeSet):
        self.task, self.envelopes = task, envelopes
        self.first_violation: Violation | None = None
        self.min_margin = np.full(len(envelopes.names), np.inf)
        self.max_xi = np.full(len(envelopes.names), -np.inf)
        self.min_xi = np.full(len(envelopes.names), np.inf)

    def normalized_errors(
        self, t: float, p: np.ndarray, f: float, rotation: np.ndarray | None = None
    ) -> tuple[np.ndarray, ...]:
        """e, ρ and ξ at one sample (tip position p [m], force f [N], tip orientation)."""
        e = self.task.errors(t, p, f, rotation)
        rho = self.envelopes.rho(t)[0]
        return e, rho, e / rho

    def violation(self, t: float, xi: np.ndarray) -> Violation | None:
        """The violation at one sample, if ξ is outside (nothing is recorded)."""
        env = self.envelopes
        outside = ~env.inside(xi) | ~np.isfinite(xi)
        if not outside.any():
            return None
        i = int(np.argmax(outside))
        return Violation(
            float(t), env.names[i], float(xi[i]), float(env.lower[i]), float(env.upper[i])
        )

    def check(self, t: float, xi: np.ndarray, interpolated: bool = False) -> Violation | None:
        """Record ξ at a recorded sample; return the violation if it is outside.

        Args:
            t: Time [s].
            xi: Normalised errors.
            interpolated: The sample is an output-grid point of the solver's dense output,
                not an accepted step.
        """
        env = self.envelopes
        margin = np.minimum(xi - env.lower, env.upper - xi)
        np.fmin(self.min_margin, margin, out=self.min_margin)  # fmin/fmax: NaN is reported
        np.fmax(self.max_xi, xi, out=self.max_xi)  # by violation(), not spread here
        np.fmin(self.min_xi, xi, out=self.min_xi)
        violation = self.violation(t, xi)
        if violation is not None and interpolated:
            violation = violation._replace(interpolated=True)
        if violation is not None and self.first_violation is None:
            self.first_violation = violation
        return violation
