"""The base class of desired trajectories."""

from __future__ import annotations

import weakref

import numpy as np

from .._compiled import native


class Trajectory:
    """A smooth reference r(t) ∈ Rᵈ with analytic ṙ(t) and r̈(t).

    The bundled trajectories are evaluated by compiled code (`compiled`), which the
    controller and the envelope monitor call directly. A trajectory of one's own overrides
    `evaluate` (then the compiled loops call it back).
    """

    dim: int

    def compiled(self) -> native.Reference | None:
        """The compiled reference that evaluates this trajectory, or None (see `evaluate`)."""
        return None

    @property
    def native(self) -> native.Reference:
        """The reference the compiled loops evaluate (built once)."""
        reference = self.__dict__.get("_native")
        if reference is None:
            reference = self.compiled()
            if reference is None:
                if type(self).evaluate is Trajectory.evaluate:
                    raise TypeError(f"{type(self).__name__} must override evaluate() or compiled()")
                this = weakref.ref(self)  # no reference cycle through the compiled object
                reference = native.CallbackReference(self.dim, lambda t: this().evaluate(t))
            self.__dict__["_native"] = reference
        return reference

    def evaluate(self, t: float) -> np.ndarray:
        """Value, first and second time derivative at ``t`` [s], the rows of a (3, dim) array.

        ``r, dr, ddr = trajectory.evaluate(t)`` unpacks them.
        """
        return self.native.evaluate(float(t))

    def sample(self, times: np.ndarray) -> np.ndarray:
        """Values at several times, shape (len(times), dim)."""
        return self.native.sample(np.asarray(times, dtype=float).reshape(-1))

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state.pop("_native", None)  # compiled objects are rebuilt, not pickled
        return state
