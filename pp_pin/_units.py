"""Times written with a unit (``2s``, ``1ms``, ``500us``), for the command line and the advisor."""

from __future__ import annotations

import math
import re

SECONDS = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "µs": 1e-6}
"""The units a duration may carry, in seconds; none means seconds."""

_DURATION = re.compile(r"([0-9.eE+-]+)\s*(s|ms|us|µs)?")


def parse_duration(text: str) -> float:
    """A time [s] from ``text``: a number in seconds or a number and a unit of `SECONDS`.

    Returns NaN for text that is not one (the caller says what it expected).
    """
    match = _DURATION.fullmatch(text.strip())
    if not match:
        return math.nan
    try:
        return float(match[1]) * SECONDS[match[2] or "s"]
    except ValueError:
        return math.nan
