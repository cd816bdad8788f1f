"""The base class of normal force laws f(χ, χ̇) (paper Eq. (6))."""

from __future__ import annotations

import weakref
from abc import ABC, abstractmethod

from .._compiled import CompiledObject, native


class NormalForceLaw(CompiledObject, ABC):
    """Normal force magnitude f [N] as a function of penetration χ [m] and its rate χ̇ [m/s].

    f = 0 for χ ≤ 0 (no contact) and f ≥ 0 always (the surface only pushes). The bundled
    laws and their derivatives are evaluated by compiled code (`native`); a law of one's own
    implements `force`, `stiffness` and `damping`, which the compiled plant then calls back.
    """

    def _compile(self) -> native.NormalForceLaw:
        """The compiled law the plant evaluates: this one's methods, called back."""
        return native.CallbackNormalForceLaw(weakref.proxy(self))  # no cycle through `native`

    @abstractmethod
    def force(self, chi: float, chi_dot: float = 0.0) -> float:
        """Normal force f [N]."""

    @abstractmethod
    def stiffness(self, chi: float, chi_dot: float = 0.0) -> float:
        """∂f/∂χ [N/m]."""

    @abstractmethod
    def damping(self, chi: float, chi_dot: float = 0.0) -> float:
        """∂f/∂χ̇ [N s/m]."""

    @abstractmethod
    def penetration(self, force: float) -> float:
        """The static penetration χ > 0 [m] at which f(χ, 0) = ``force`` [N] (> 0)."""
