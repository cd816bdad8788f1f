"""Several envelopes bound to their sides, evaluated together (Remark 2 of the paper)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .._compiled import native
from ..exceptions import EnvelopeError
from .envelope import Envelope
from .functions import performance, transformation


class EnvelopeSet:
    """The envelopes of an error vector e ∈ Rᵏ, each on the side given by the sign of e_i(0).

    A positive side (e_i(0) > 0, or e_i(0) = 0 with M_i > 0) maps ξ ∈ (−M, 1) onto R; a
    negative side maps ξ ∈ (−1, M). With lower and upper limits a < b of ξ, every
    transformation is T(ξ) = c ln((ξ − a)/(b − ξ)).

    Args:
        envelopes: One `Envelope` per error component.
        names: The name of each error (used in messages and results).
        initial_error: e(0), which selects the sides and must lie strictly inside.

    Raises:
        EnvelopeError: If e_i(0) is not strictly inside its bounds at t = 0, or
            e_i(0) = 0 with M_i = 0 (the start would lie on the bound).
    """

    def __init__(
        self, envelopes: Sequence[Envelope], names: Sequence[str], initial_error: np.ndarray
    ):
        e0 = np.asarray(initial_error, dtype=float)
        if not len(envelopes) == len(names) == e0.size:
            raise ValueError(
                f"{len(envelopes)} envelopes, {len(names)} names and "
                f"{e0.size} initial errors: they must agree"
            )
        self.envelopes = tuple(envelopes)
        self.names = tuple(names)
        self.rho0 = np.array([v.rho0 for v in envelopes])
        self.rho_inf = np.array([v.rho_inf for v in envelopes])
        self.decay = np.array([v.decay for v in envelopes])
        self.scale = np.array([v.scale for v in envelopes])
        overshoot = np.array([v.overshoot for v in envelopes])
        for name, e, env in zip(self.names, e0, envelopes):
            if e == 0 and env.overshoot == 0:
                raise EnvelopeError(
                    name,
                    e,
                    0.0,
                    env.rho0,
                    "e(0) = 0 needs an overshoot M > 0 (with M = 0 the start lies on the bound): "
                    "set overshoot = 1 for the symmetric bounds -rho < e < rho; with M < 1 the "
                    "bounds are -M rho < e < rho and the error settles at their centre "
                    "(1 - M) rho/2, not at 0",
                )
        self.positive = (e0 > 0) | ((e0 == 0) & (overshoot > 0))
        self.lower = np.where(self.positive, -overshoot, -1.0)
        self.upper = np.where(self.positive, 1.0, overshoot)
        self.parameters = np.vstack(
            [self.rho0, self.rho_inf, self.decay, self.lower, self.upper, self.scale]
        )
        inside = self.inside(e0 / self.rho0)
        for i, name in enumerate(self.names):
            if not inside[i]:
                side = (
                    "e(0) >= 0 needs -M rho0 < e(0) < rho0"
                    if self.positive[i]
                    else "e(0) < 0 needs -rho0 < e(0) < M rho0"
                )
                raise EnvelopeError(
                    name,
                    float(e0[i]),
                    self.lower[i] * self.rho0[i],
                    self.upper[i] * self.rho0[i],
                    side,
                )

    def rho(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """ρ(t), ρ̇(t), ρ̈(t), one entry per error."""
        return performance(float(t), self.rho0, self.rho_inf, self.decay)

    def bounds(self, t: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of e at time(s) ``t`` (shape ``t.shape + (k,)``)."""
        times = np.asarray(t, dtype=float)
        rho = performance(times, self.rho0, self.rho_inf, self.decay)[0]
        return self.lower * rho, self.upper * rho

    def inside(self, xi: np.ndarray) -> np.ndarray:
        """Whether each normalised error ξ = e/ρ lies strictly inside the domain of its T."""
        return native.inside_domain(np.asarray(xi, dtype=float), self.lower, self.upper)

    def transform(self, xi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """T(ξ), T'(ξ), T''(ξ). ξ must lie inside the domain (see `inside`)."""
        return transformation(np.asarray(xi, dtype=float), self.lower, self.upper, self.scale)
