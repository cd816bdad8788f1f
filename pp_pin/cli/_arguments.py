"""Argument types of the ``pp-pin`` command line: each value checked, its valid range named.

argparse calls these on the text of an option; an `argparse.ArgumentTypeError` becomes
``pp-pin CMD: error: argument --NAME: MESSAGE`` with exit code 2, before any work.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from pathlib import Path

MAX_WORKERS = 256
MAX_COUNT = 100_000  # random samples, bisection steps: far beyond any useful value


def number(
    low: float | None = None, high: float | None = None, strict: bool = True
) -> Callable[[str], float]:
    """A finite number in (low, high] (``strict``) or [low, high]; None: no bound."""
    lower = "" if low is None else f"> {low:g}" if strict else f">= {low:g}"

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        wanted = " and ".join(
            part
            for part in (None if low is None else lower, None if high is None else f"<= {high:g}")
            if part
        )
        too_low = low is not None and (value <= low if strict else value < low)
        if not math.isfinite(value) or too_low or (high is not None and value > high):
            raise argparse.ArgumentTypeError(
                f"expected a finite number{' ' + wanted if wanted else ''}, got {text}"
            )
        return value

    return parse


def duration(low: float = 0.0, high: float | None = None) -> Callable[[str], float]:
    """A time [s] in (low, high]: seconds, or a number with a unit (``2s``, ``1ms``, ``500us``)."""
    from .._units import parse_duration

    wanted = f"> {low:g} s" + ("" if high is None else f" and <= {high:g} s")

    def parse(text: str) -> float:
        value = parse_duration(text)
        if not (math.isfinite(value) and value > low and (high is None or value <= high)):
            raise argparse.ArgumentTypeError(
                f"expected a duration {wanted}, in seconds or with a unit (e.g. 1e-3, 1ms, "
                f"500us, 2s), got {text!r}"
            )
        return value

    return parse


def integer(low: int, high: int) -> Callable[[str], int]:
    """An integer in [low, high]."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(
                f"expected an integer from {low} to {high}, got {value}"
            )
        return value

    return parse


MAX_VALUES = 100
"""The most values of one comma-separated list argument (e.g. the advisor's grid axes)."""


def numbers(item: Callable[[str], float]) -> Callable[[str], list[float]]:
    """Comma-separated values, each checked by ``item`` (e.g. `number`), none twice."""

    def parse(text: str) -> list[float]:
        parts = [part for part in text.split(",") if part.strip()]
        if not parts:
            raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}")
        if len(parts) > MAX_VALUES:
            raise argparse.ArgumentTypeError(f"{len(parts)} values; at most {MAX_VALUES} are taken")
        try:
            values = [item(part) for part in parts]
        except argparse.ArgumentTypeError as exc:
            raise argparse.ArgumentTypeError(f"in {text!r}: {exc}") from None
        if len(set(values)) != len(values):
            raise argparse.ArgumentTypeError(f"a value is given twice in {text!r}")
        return values

    return parse


def names(choices: tuple[str, ...]) -> Callable[[str], tuple[str, ...]]:
    """Comma-separated names, each one of ``choices``, at least one, none twice."""

    def parse(text: str) -> tuple[str, ...]:
        items = tuple(item.strip() for item in text.split(","))
        valid = ", ".join(choices)
        if not any(items):
            raise argparse.ArgumentTypeError(f"expected at least one of {valid}, got {text!r}")
        for item in items:
            if item not in choices:
                raise argparse.ArgumentTypeError(f"{item!r} is not one of {valid}")
            if items.count(item) > 1:
                raise argparse.ArgumentTypeError(f"{item!r} is given twice")
        return items

    return parse


def path(text: str) -> Path:
    """A file or directory name (not empty: an empty one would mean the current directory)."""
    if not text.strip():
        raise argparse.ArgumentTypeError(f"expected a file or directory name, got {text!r}")
    return Path(text)
