"""Validation of gain values, with messages that name the gain and the value received."""

from __future__ import annotations

import math
import numbers

from ..exceptions import InfeasibleSpecificationError


def check_gain(
    controller: str, name: str, value, positive: bool = False, infinite: bool = False
) -> None:
    """Raise unless ``value`` is a real number that is ≥ 0 (> 0 when ``positive``).

    Args:
        controller: The controller's name, for the message.
        name: The gain's name.
        value: The value received.
        positive: Require > 0 instead of ≥ 0.
        infinite: Accept +inf (no limit).
    """
    real = isinstance(value, numbers.Real) and not isinstance(value, bool)
    finite = real and (math.isfinite(value) or (infinite and value == math.inf))
    if not (finite and (value > 0 if positive else value >= 0)):
        bound = "> 0" if positive else ">= 0"
        kind = "a number" if infinite else "finite"
        raise InfeasibleSpecificationError(
            f"{controller} gain {name} must be {kind} and {bound}, got {value!r}"
        )
