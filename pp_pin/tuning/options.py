"""How to tune: the options of `tune` and of ``pp-pin tune``."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..exceptions import PPPinError
from .screen import MODES

TARGET = 0.8  # default margin target: max |ξ| ≤ 0.8 of every bound


@dataclass(frozen=True)
class TuneOptions:
    """How to tune.

    Attributes:
        period: T_s [s] (None: the scenario's, or 1e-3 for a continuous-time scenario).
        mode: "twin" or "model-free" (see `pp_pin.tuning.screen`).
        target: λ: every |ξ| must stay within this fraction of its bound.
        workers: Processes for the simulations (None: all cores).
        horizon: The simulated time of every run and of the tuned scenario [s] (None: the
            scenario's, rounded to a whole number of periods).
        rounds: Simulation rounds of the envelope search.
        chains: How many of the best gain sets the search simulates.
        corners: Extra plant corners the result must hold on besides the scenario's plant
            (default: the nominal plant when the scenario has a perturbation).
    """

    period: float | None = None
    mode: str = "twin"
    target: float = TARGET
    workers: int | None = None
    horizon: float | None = None
    rounds: int = 8
    chains: int = 4
    corners: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise PPPinError(f"tune --mode must be one of {', '.join(MODES)}, got {self.mode!r}")
        if not 0.0 < self.target < 1.0:
            raise PPPinError(f"tune --target must be in (0, 1), got {self.target!r}")
        for name in ("period", "horizon"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value > 0):
                raise PPPinError(f"tune --{name} must be a finite number > 0 s, got {value!r}")
        for name in ("rounds", "chains"):
            if getattr(self, name) < 1:
                raise PPPinError(f"tune {name} must be >= 1, got {getattr(self, name)!r}")
