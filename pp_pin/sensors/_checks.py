"""Validation shared by the sensor and actuator settings."""

from __future__ import annotations

import math
import numbers

from ..exceptions import InfeasibleSpecificationError


def check_number(owner: str, name: str, value, *, positive: bool = False, inf: bool = False):
    """Raise unless ``value`` is a real number ≥ 0 (> 0 if ``positive``; inf allowed if ``inf``)."""
    real = isinstance(value, numbers.Real) and not isinstance(value, bool)
    ok = real and not math.isnan(value) and (value > 0 if positive else value >= 0)
    if ok and not inf:
        ok = math.isfinite(value)
    if not ok:
        bound = "> 0" if positive else ">= 0"
        kind = "a number" if inf else "a finite number"
        raise InfeasibleSpecificationError(f"{owner} {name} must be {kind} {bound}, got {value!r}")
