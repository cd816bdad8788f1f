"""A tuning candidate: the PPC's gains and envelopes, as objects and as scenario keys."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from ..control import PPCGains
from ..performance import Envelope
from ..task import ForcePositionTask

KINDS = ("position", "orientation", "force")
"""The envelope families of a task: both tangent axes, every orientation row, the force."""


@dataclass(frozen=True)
class EnvelopeChoice:
    """ρ∞, decay and overshoot of one envelope family (ρ0 and the scale stay the scenario's).

    Attributes:
        rho_inf: ρ∞ [m, rad or N].
        decay: l [1/s].
        overshoot: M in [0, 1].
    """

    rho_inf: float
    decay: float
    overshoot: float

    def scaled(self, factor: float) -> EnvelopeChoice:
        """The same envelope with ρ∞ multiplied by ``factor``."""
        return dataclasses.replace(self, rho_inf=self.rho_inf * factor)


@dataclass(frozen=True)
class Candidate:
    """One set of gains and envelopes to try.

    Attributes:
        damping: D per joint [N m s/rad].
        zeta_r: ζ_r, the robustifying gain of (28).
        zeta_f: ζ_f, the force-loop gain of (18) [m s/N].
        alpha: α, the position errors' decay in (17) [1/s].
        beta: β, the force error's decay in (19) [1/s].
        force_rate_floor: c of ḟ_r² + c² in (18) [N/s].
        envelopes: (kind, choice) per family of `KINDS` present in the task.
        label: A short name for the report.
    """

    damping: tuple[float, ...]
    zeta_r: float
    zeta_f: float
    alpha: float
    beta: float
    force_rate_floor: float
    envelopes: tuple[tuple[str, EnvelopeChoice], ...]
    label: str = ""

    def envelope(self, kind: str) -> EnvelopeChoice | None:
        """The choice for one family, or None if the task has none."""
        return dict(self.envelopes).get(kind)

    def with_envelopes(self, envelopes: dict[str, EnvelopeChoice]) -> Candidate:
        """The same gains with other envelopes."""
        return dataclasses.replace(self, envelopes=tuple(envelopes.items()))

    def gains(self) -> PPCGains:
        """The controller's gains."""
        return PPCGains(
            alpha=self.alpha,
            beta=self.beta,
            zeta_f=self.zeta_f,
            zeta_r=self.zeta_r,
            damping=self.damping,
            force_rate_floor=self.force_rate_floor,
        )

    def describe(self) -> str:
        """One line: the gains and the envelopes."""
        d = "/".join(f"{v:.3g}" for v in self.damping)
        envelopes = ", ".join(
            f"{kind} {e.rho_inf:.3g} (l {e.decay:g}, M {e.overshoot:g})"
            for kind, e in self.envelopes
        )
        return (
            f"D {d}, zeta_r {self.zeta_r:g}, zeta_f {self.zeta_f:g}, alpha {self.alpha:g}, "
            f"beta {self.beta:g}, c {self.force_rate_floor:g}; rho_inf {envelopes}"
        )

    def overrides(self, data: dict) -> dict[str, object]:
        """The dotted scenario keys (`pp_pin.scenario.apply_overrides`) that set this candidate.

        ``data`` is the scenario's TOML data: a position envelope given as a list of two
        tables gets both set.
        """
        keys: dict[str, object] = {
            "controller.damping": [float(v) for v in self.damping],
            "controller.zeta_r": self.zeta_r,
            "controller.zeta_f": self.zeta_f,
            "controller.alpha": self.alpha,
            "controller.beta": self.beta,
            "controller.force_rate_floor": self.force_rate_floor,
        }
        tables = {
            "position": ["task.envelope.position"],
            "force": ["task.envelope.force"],
            "orientation": ["task.orientation.envelope"],
        }
        position = data.get("task", {}).get("envelope", {}).get("position")
        if isinstance(position, list):
            tables["position"] = [f"task.envelope.position.{i}" for i in range(len(position))]
        for kind, choice in self.envelopes:
            for table in tables[kind]:
                keys[f"{table}.rho_inf"] = choice.rho_inf
                keys[f"{table}.decay"] = choice.decay
                keys[f"{table}.overshoot"] = choice.overshoot
        return keys


def envelope_choices(task: ForcePositionTask) -> dict[str, EnvelopeChoice]:
    """The task's own envelopes as choices (the first of each family)."""
    families = {"position": task.position_envelopes[0], "force": task.force_envelope}
    if task.orientation is not None:
        families["orientation"] = task.orientation.envelopes[0]
    return {
        kind: EnvelopeChoice(e.rho_inf, e.decay, e.overshoot)
        for kind, e in families.items()
        if kind in KINDS
    }


def apply_envelopes(
    task: ForcePositionTask, envelopes: dict[str, EnvelopeChoice], settled: bool = False
) -> ForcePositionTask:
    """The task with these envelopes (ρ0 and the scale of each stay the task's).

    ``settled``: ρ0 is replaced by ρ∞ (1 + 1e-6), so that ρ(t) ≈ ρ∞ from t = 0: the loop
    as it is once the envelopes have decayed.
    """

    def replaced(envelope: Envelope, choice: EnvelopeChoice | None) -> Envelope:
        if choice is None:
            return envelope
        rho0 = choice.rho_inf * (1.0 + 1e-6) if settled else envelope.rho0
        return dataclasses.replace(
            envelope,
            rho0=rho0,
            rho_inf=choice.rho_inf,
            decay=choice.decay,
            overshoot=choice.overshoot,
        )

    position = envelopes.get("position")
    changed = dataclasses.replace(
        task,
        position_envelopes=tuple(replaced(e, position) for e in task.position_envelopes),
        force_envelope=replaced(task.force_envelope, envelopes.get("force")),
    )
    if task.orientation is not None:
        turns = envelopes.get("orientation")
        orientation = dataclasses.replace(
            task.orientation,
            envelopes=tuple(replaced(e, turns) for e in task.orientation.envelopes),
        )
        changed = dataclasses.replace(changed, orientation=orientation)
    return changed


def kind_of(name: str, names: tuple[str, ...]) -> str:
    """The envelope family of the task error ``name`` (errors ordered [e_p; e_o; e_f])."""
    index = names.index(name)
    if index < 2:
        return "position"
    return "force" if index == len(names) - 1 else "orientation"
