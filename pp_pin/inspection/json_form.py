"""A report of `pp_pin.inspection` as JSON."""

import math
from typing import Any

import numpy as np


def jsonable(value: Any) -> Any:
    """A report (NamedTuples, tuples, numpy numbers) as JSON values; ±inf as None."""
    if hasattr(value, "_asdict"):
        return {k: jsonable(v) for k, v in value._asdict().items()}
    if isinstance(value, dict):
        return {k: jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    return value
