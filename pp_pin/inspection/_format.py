"""Numbers as the inspection reports print and store them."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def floats(values: np.ndarray) -> tuple[float, ...]:
    """The values as Python floats (a report's fields, JSON-ready)."""
    return tuple(float(v) for v in values)


def numbers(values: Sequence[float]) -> str:
    """``[a, b, c]`` with four significant digits each."""
    return "[" + ", ".join(f"{v:.4g}" for v in values) + "]"
