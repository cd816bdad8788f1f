"""The base class of desired trajectories."""

from __future__ import annotations

import weakref

import numpy as np

from .._compiled import CompiledObject, native


class Trajectory(CompiledObject):
    """A smooth reference r(t) ∈ Rᵈ with analytic ṙ(t) and r̈(t).

    The bundled trajectories are evaluated by compiled code (`compiled`), which the
    controller and the envelope monitor call directly. A trajectory of one's own overrides
    `evaluate` (then the compiled loops call it back).
    """

    dim: int

    def compiled(self) -> native.Reference | None:
        """The compiled reference that evaluates this trajectory, or None (see `evaluate`)."""
        return None

    def _compile(self) -> native.Reference:
        """The reference the compiled loops evaluate: `compiled`, else `evaluate` called back."""
        reference = self.compiled()
        if reference is None:
            if type(self).evaluate is Trajectory.evaluate:
                raise TypeError(f"{type(self).__name__} must override evaluate() or compiled()")
            this = weakref.ref(self)  # no reference cycle through the compiled object
            reference = native.CallbackReference(self.dim, lambda t: this().evaluate(t))
        return reference

    def evaluate(self, t: float) -> np.ndarray:
        """Value, first and second time derivative at ``t`` [s], the rows of a (3, dim) array.

        ``r, dr, ddr = trajectory.evaluate(t)`` unpacks them.
        """
        return self.native.evaluate(float(t))

    def sample(self, times: np.ndarray) -> np.ndarray:
        """Values at several times, shape (len(times), dim)."""
        return self.native.sample(np.asarray(times, dtype=float).reshape(-1))
