"""Gain candidates, generated and screened stage by stage, ranked for the search."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence

from .candidate import Candidate, EnvelopeChoice
from .damping import DATASHEET_LEVELS, TWIN_LEVELS, damping_of, damping_shapes
from .preparation import BELOW_RHO0, largest_per_family
from .screen import Screen, ScreenResult

ZETA_R = (1e-3, 3e-3, 1e-2)  # larger: the bracket of (28) holds ‖q̇‖², a sampled runaway
RATES = ((2.5, 2.5), (5.0, 5.0), (10.0, 10.0), (10.0, 2.5), (2.5, 10.0))  # (α, β) [1/s]
FORCE_LOOPS = ((0.25, 2.0), (0.5, 2.0), (1.0, 2.0), (0.5, 1.0), (0.25, 4.0))  # (ζ_f, c)
KEEP = 2  # survivors kept from each screening stage


def _score(
    screen: Screen, base: dict[str, EnvelopeChoice], result: ScreenResult
) -> tuple[float, float]:
    """(how far the predicted ρ∞ exceed the widest envelope, how tight they are): lower is better.

    The first term is Σ log(predicted ρ∞ / (`BELOW_RHO0` ρ0)) over the families whose
    prediction no envelope below ρ0 can hold (0 when every family fits): a candidate that
    trades a force loop that cannot hold for a tighter position one ranks after every one
    that fits. The second is Σ log(predicted ρ∞ / the scenario's ρ∞).
    """
    predicted = largest_per_family(screen, result.predicted)
    excess = sum(
        max(0.0, math.log(predicted[k] / (BELOW_RHO0 * screen.rho0(k)))) for k in predicted
    )
    return excess, sum(math.log(predicted[k] / base[k].rho_inf) for k in predicted)


def generate(
    screen: Screen,
    base: dict[str, EnvelopeChoice],
    floor_c: float,
    own: Candidate,
    screened_one: Callable[[int], None] = lambda count: None,
):
    """Screen the candidates stage by stage; returns (every result, the ranked survivors).

    The scenario's own gains (``own``, with c > 0) are screened first and, if they pass,
    simulated first. ``screened_one`` is called with the count screened so far after each
    candidate (for progress lines).
    """
    results: list[ScreenResult] = []
    survived: list[ScreenResult] = []

    def screened(candidates: Sequence[Candidate]) -> list[ScreenResult]:
        """The candidates that pass (see below when none does).

        If none passes and the twin's linearised loop alone rejected some (every other
        check passed), those, best gain margin first: the loop is a model frozen at points
        of the path, and the simulations decide.
        """
        out = []
        for candidate in candidates:
            out.append(screen.screen(candidate))
            screened_one(len(results) + len(out))
        results.extend(out)
        passed = [r for r in out if r.passed]
        if not passed and screen.twin:
            passed = sorted((r for r in out if r.kind == "loop gain"), key=lambda r: -r.gain_margin)
        survived.extend(passed)
        return passed

    def best(survivors: list[ScreenResult], n: int) -> list[Candidate]:
        if screen.twin:
            survivors = sorted(survivors, key=lambda r: (*_score(screen, base, r), -r.gain_margin))
        return [r.candidate for r in survivors[:n]]

    envelopes = tuple(base.items())
    if not screen.twin:
        rate = max(5.0, 3.0 * max(c.decay for c in base.values()))
        noise = screen.k * screen.sensors.force.noise_std
        ladder = [
            Candidate(
                damping_of(screen, level),
                1e-2,
                0.5,
                rate,
                rate,
                max(floor_c, rate * noise),
                envelopes,
                f"datasheet D x{level:g}",
            )
            for level in reversed(DATASHEET_LEVELS)
        ]
        first = screened([own])
        return results, [r.candidate for r in first] + [r.candidate for r in screened(ladder)]
    shapes = damping_shapes(screen, own)
    stage1 = [
        Candidate(
            damping_of(screen, level, shape),
            zr,
            0.5,
            5.0,
            5.0,
            floor_c,
            envelopes,
            f"{name} D, path loop gain {level:g}",
        )
        for name, shape in shapes.items()
        for level in TWIN_LEVELS
        for zr in ZETA_R
    ]
    passed = screened(stage1)
    kept = [
        c
        for name in shapes
        for c in best([r for r in passed if r.candidate.label.startswith(name)], 1)
    ]
    stage2 = [dataclasses.replace(c, alpha=a, beta=b) for c in kept for a, b in RATES]
    kept = best(screened(stage2), KEEP)
    stage3 = [
        dataclasses.replace(c, zeta_f=z, force_rate_floor=f) for c in kept for z, f in FORCE_LOOPS
    ]
    screened(stage3)
    survivors = list(survived)
    first = screened([own])
    return results, [r.candidate for r in first] + best(survivors, len(survivors))


def distinct(candidates: list[Candidate], n: int) -> list[Candidate]:
    """``n`` candidates: the first, then the best of each D shape, then distinct D's."""
    chosen: list[Candidate] = candidates[:1]
    for shape in ("critical", "inertia"):
        best = next((c for c in candidates if c.label.startswith(shape)), None)
        if best is not None and best not in chosen:
            chosen.append(best)
    seen = {c.damping for c in chosen}
    for c in candidates:
        if c.damping not in seen:
            seen.add(c.damping)
            chosen.append(c)
    rest = [c for c in candidates if c not in chosen]
    return (chosen + rest)[:n]
