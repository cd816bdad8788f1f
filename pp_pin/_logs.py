"""pp_pin's warnings held back where a run's verdict is data (a sweep's row, a trial)."""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Iterator


@contextlib.contextmanager
def quiet() -> Iterator[None]:
    """Within the block, pp_pin logs errors only (no ``warning:`` line per run)."""
    logger = logging.getLogger("pp_pin")
    level = logger.level
    logger.setLevel(logging.ERROR)
    try:
        yield
    finally:
        logger.setLevel(level)
