"""The envelope search of one gain set over rounds of simulations."""

from __future__ import annotations

import dataclasses
import math

from .candidate import Candidate, EnvelopeChoice
from .damping import slower
from .preparation import BELOW_RHO0
from .screen import Screen
from .trial_run import Trial

CONVERGED = 0.05  # a round that moves no ρ∞ by more than this fraction ends the search
LOOSEN = 2.0  # after a failure with nothing held yet, the failing ρ∞ times this
TIGHTEN = 4.0  # an accepted trial's next ρ∞ is at most this many times tighter
CALMER = 2.0  # after a trial that rang, ζ_f divided by this
MIN_ZETA_F = 0.01  # [m s/N] ζ_f is not lowered below this


def calmer(candidate: Candidate) -> Candidate:
    """The candidate with its force-loop gain ζ_f divided by `CALMER`, after ringing."""
    zeta_f = float(f"{candidate.zeta_f / CALMER:.3g}")
    return dataclasses.replace(candidate, zeta_f=zeta_f, label=f"{candidate.label}, ζ_f/{CALMER:g}")


class Chain:
    """The envelope search of one gain set: its current envelopes, what held, what failed."""

    def __init__(self, candidate: Candidate, screen: Screen, floors: dict[str, float]):
        self.current, self.screen, self.floors = candidate, screen, floors
        self.held: Trial | None = None
        self.failed: dict[str, float] = {}  # family → the loosest ρ∞ that failed
        self.done = False

    def update(self, trial: Trial) -> None:
        """Move the envelopes after a trial (see the module docstring)."""
        envelopes = dict(self.current.envelopes)
        if trial.accepted:
            if self.held is None or tightness(trial.candidate) < tightness(self.held.candidate):
                self.held = trial
            proposal = {k: self._tighter(k, c, trial) for k, c in envelopes.items()}
            moved = max(
                abs(proposal[k].rho_inf / envelopes[k].rho_inf - 1)
                + abs(proposal[k].decay / envelopes[k].decay - 1)
                for k in envelopes
            )
            self.done = moved < CONVERGED
        elif trial.too_fast:  # a joint's loop rang: lower its velocity gain, not the envelopes
            self.current = slower(self.current, trial, self.screen.setup.robot.joint_names)
            return
        else:
            proposal = dict(envelopes)
            held = dict(self.held.candidate.envelopes) if self.held is not None else None
            for kind in trial.failing or tuple(envelopes):
                rho = envelopes[kind].rho_inf
                self.failed[kind] = max(self.failed.get(kind, 0.0), rho)
                if held is not None:
                    back = held[kind]
                    target = math.sqrt(rho * back.rho_inf)
                    if abs(target / rho - 1) < CONVERGED:
                        target = back.rho_inf
                    proposal[kind] = dataclasses.replace(back, rho_inf=target)
                    continue
                target = max(rho * LOOSEN, trial.fitted.get(kind, 0.0))
                limit = BELOW_RHO0 * self.screen.rho0(kind)
                proposal[kind] = dataclasses.replace(envelopes[kind], rho_inf=min(target, limit))
            if trial.rang and self.current.zeta_f > MIN_ZETA_F:
                # a force step that rings: the force loop's gain too, not only the envelopes
                self.current = calmer(self.current)
            elif proposal == envelopes:
                self.done = True
        self.current = self.current.with_envelopes(proposal)

    def _tighter(self, kind: str, choice: EnvelopeChoice, trial: Trial) -> EnvelopeChoice:
        """The next envelope of one family after an accepted trial.

        Its fit, not below the floor, at most `TIGHTEN` times tighter, and after a failure
        at most halfway (geometrically) from this ρ∞ to the one that failed; a faster decay
        when it costs less than 10 % of ρ∞.
        """
        lowest = max(1.05 * self.floors[kind], choice.rho_inf / TIGHTEN)
        if kind in self.failed:  # bisect between what failed and what holds, at most
            lowest = max(lowest, math.sqrt(self.failed[kind] * choice.rho_inf))
        rho = min(max(trial.fitted.get(kind, choice.rho_inf), lowest), choice.rho_inf)
        decay = choice.decay
        for factor, value in sorted((trial.faster.get(kind) or {}).items()):
            if value <= 1.1 * trial.fitted.get(kind, math.inf):
                decay = choice.decay * factor
        if kind in self.failed and decay != choice.decay:
            decay = choice.decay  # a failure happened with this decay's neighbours: keep it
        return dataclasses.replace(choice, rho_inf=rho, decay=decay)


def tightness(candidate: Candidate) -> float:
    """Σ log ρ∞ over the candidate's envelopes: lower is tighter."""
    return sum(math.log(e.rho_inf) for _, e in candidate.envelopes)
