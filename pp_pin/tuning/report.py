"""The tuner's output files: the tuned scenario, the Markdown report, the verification figures."""

from __future__ import annotations

import math
from collections import Counter
from pathlib import Path

from ..scenario.writing import scenario_toml
from ..simulation import SimulationResult
from .search import tightness
from .trial_run import RATE_LIMITED_SHARE

ASSUMPTIONS = {
    "twin": (
        "The **twin** mode uses the simulator with the scenario's plant as a digital twin: "
        "M(θ) and the full dynamics of the URDF's inertias with the `[plant]` perturbation "
        "(payload, mass scale, friction), the contact law and its stiffness ∂f/∂χ, and the "
        "drives' compensation model. The screen's linearised loop, its predicted ρ∞, the "
        "ladder of D (T_s D_j / M_jj(q0)) and the sampling-period bound read them; every "
        "simulation runs on that plant. The controller it tunes stays model-free."
    ),
    "model-free": (
        "The **model-free** mode chooses and screens its candidates with what a user knows "
        "without a dynamic model: the kinematics (J and the task's rows at q0), the loop "
        "period T_s, the sensors' specs (noise, quantisation, bias, filter, latency), the "
        "drives' effort and velocity limits (the datasheet ladder D_j = κ τ_max,j / "
        "θ̇_max,j), and the controller itself (its torque and its derivatives with respect "
        "to its measurements at q0). It reads no inertia, no gravity, no contact law, and "
        "leaves half of every effort limit to the drives' compensation, which it cannot "
        "compute. α = β = max(5, 3 l) 1/s, ζ_r = 0.01, ζ_f = 0.5 and c = max(c_scenario or "
        "2, β k σ_f) are rules, not fits. Its trials stand in for trials on the arm: in "
        "pp_pin they run on the simulator, so their outcome depends on its plant as a real "
        "trial depends on the real arm; nothing in choosing or ordering the candidates "
        "reads that plant."
    ),
}


def _cell(text: str) -> str:
    """Text for a Markdown table cell: a | (as in max |z|) escaped, not ending the cell."""
    return text.replace("|", "\\|")


def _value(x: float) -> str:
    return "—" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.3g}"


def _gains(c) -> str:
    d = "/".join(f"{v:.3g}" for v in c.damping)
    return (
        f"D {d}; ζ_r {c.zeta_r:g}; α {c.alpha:g}; β {c.beta:g}; ζ_f {c.zeta_f:g}; "
        f"c {c.force_rate_floor:g}"
    )


def _envelopes(c) -> str:
    return ", ".join(f"{k} {e.rho_inf:.3g}" for k, e in c.envelopes)


def report_text(result, figures: bool = False) -> str:
    """The Markdown report of a `TuneResult` (``figures``: link the verification figures)."""
    o, s = result.options, result.scenario
    period = s.sampling.control_period
    lines = [
        f"# pp-pin tune: `{s.name}` at T_s = {period:g} s ({o.mode} mode)",
        "",
        f"Command: `{result.command}`" if result.command else "",
        "",
        "## Verdict",
        "",
    ]
    if result.held:
        lines.append(
            f"**Held** on every plant corner ({', '.join(t.corner for t in result.verification)}) "
            f"over {s.simulation.horizon:g} s: finished, every |ξ| ≤ {o.target:g} of its "
            "bound at every physics step, smooth (no `ringing`), no torque limit active and "
            f"the rate limit on at most {RATE_LIMITED_SHARE:.1%} of the samples. `tuned.toml` "
            "is that scenario."
        )
    else:
        lines.append(f"**Not held.** {failure_summary(result)}")
    t = result.timings
    n_screen = len(result.screened)
    per = 1e3 * t["screen"] / max(n_screen, 1)
    lines += [
        "",
        f"Wall time: {t['total']:.1f} s — screen {t['screen']:.2f} s ({n_screen} candidates, "
        f"{per:.1f} ms each incl. setup), search {t['search']:.1f} s "
        f"({len(result.trials)} runs, each candidate on every plant corner), on "
        f"{o.workers or 'all'} workers.",
        "",
        "## What this mode uses",
        "",
        ASSUMPTIONS[o.mode],
        "",
    ]
    if result.candidate is not None:
        lines += _chosen(result)
    lines += _floor(result)
    lines += _bound(result)
    lines += _tradeoff_table(result)
    lines += _screen_table(result)
    lines += _trial_table(result)
    if figures:
        lines += [
            "## Figures of the verification run (the scenario's plant)",
            "",
            "![tracking](verification/fig4_tracking.png)",
            "![errors](verification/fig5_errors.png)",
            "![torques](verification/fig7_torques.png)",
            "",
        ]
    return "\n".join(lines) + "\n"


def failure_summary(result) -> str:
    """Why tuning did not succeed: the best candidate's failure, or the screen's reasons."""
    failed = [t for t in result.trials if not t.accepted]
    if failed:
        best = max(failed, key=lambda t: (t.t_end, -sum(t.usage.values() or [0])))
        return (
            f"No simulated candidate held with the margin on every plant corner; the one "
            f"that went furthest ({_gains(best.candidate)}; ρ∞ {_envelopes(best.candidate)}) "
            f"failed on {best.corner}: {best.failure}"
        )
    counts = Counter(r.kind for r in result.screened)
    best = best_rejected(result.screened)
    reasons = ", ".join(f"{k}: {n}" for k, n in counts.most_common())
    detail = (
        f" The best ({_gains(best.candidate)}) failed the {best.kind} check: {best.reason}"
        if best
        else ""
    )
    return f"No candidate passed the screen ({reasons}).{detail}"


ORDER = (
    "range",
    "kinematics",
    "noise floor",
    "start",
    "torque limit",
    "rate limit",
    "chatter",
    "loop gain",
)


def best_rejected(screened):
    """The rejected candidate that passed the most checks (the last check failing)."""
    rejected = [r for r in screened if not r.passed]
    if not rejected:
        return None
    return max(
        rejected,
        key=lambda r: (ORDER.index(r.kind), r.gain_margin if r.gain_margin == r.gain_margin else 0),
    )


def _chosen(result) -> list[str]:
    c = result.candidate
    original = result.scenario.gains
    lines = [
        "## Gains and envelopes",
        "",
        "| | scenario | tuned |",
        "|---|---|---|",
        f"| D [N m s/rad] | {original.damping} | {', '.join(f'{v:.3g}' for v in c.damping)} |",
        f"| ζ_r | {original.zeta_r:g} | {c.zeta_r:g} |",
        f"| ζ_f [m s/N] | {original.zeta_f:g} | {c.zeta_f:g} |",
        f"| α [1/s] | {original.alpha:g} | {c.alpha:g} |",
        f"| β [1/s] | {original.beta:g} | {c.beta:g} |",
        f"| c [N/s] | {original.force_rate_floor:g} | {c.force_rate_floor:g} |",
    ]
    task = result.scenario.task
    originals = {"position": task.position_envelopes[0], "force": task.force_envelope}
    if task.orientation is not None:
        originals["orientation"] = task.orientation.envelope
    for kind, e in c.envelopes:
        o = originals[kind]
        lines.append(
            f"| {kind}: ρ∞, l, M | {o.rho_inf:.3g}, {o.decay:g}, {o.overshoot:g} | "
            f"{e.rho_inf:.3g}, {e.decay:g}, {e.overshoot:g} |"
        )
    lines += ["", "Verification (every physics step of the full horizon):", ""]
    lines += ["| plant corner | status | t_end [s] | max ξ / bound per error | failure |"]
    lines += ["|---|---|---|---|---|"]
    for t in result.verification:
        usage = ", ".join(f"{k} {v:.2f}" for k, v in t.usage.items())
        lines.append(f"| {t.corner} | {t.status} | {t.t_end:g} | {usage} | {t.failure or '—'} |")
    return [*lines, ""]


def _floor(result) -> list[str]:
    f = result.floor
    samples = result.scenario.simulation.horizon / result.scenario.sampling.control_period
    lines = [
        "## Noise floor",
        "",
        f"The measured error bound |n| of each error from the sensors' specs (k = {f.k:.2f} "
        f"standard deviations: {samples:.0f} samples, 1 % chance that one exceeds it) and "
        f"the smallest ρ∞ = |n| / (1 − "
        f"{f.target:g}) the margin target permits:",
        "",
        "| error | sensor bound | smallest ρ∞ |",
        "|---|---|---|",
    ]
    lines += [f"| {n} | {b:.3g} | {r:.3g} |" for n, b, r in zip(f.names, f.bound, f.rho_inf)]
    return [*lines, ""]


def _bound(result) -> list[str]:
    b = result.bound
    if b is None:
        return [
            "## Sampling-period bound",
            "",
            "Not computed in this mode: it needs M(θ) (a dynamic model).",
            "",
        ]
    period = result.scenario.sampling.control_period
    held = "holds" if result.held else "was tried"
    free = 2.0 / b.rate_max
    return [
        "## Sampling-period bound (sufficient, linearised velocity loop)",
        "",
        f"- With the scenario's plant: {b.describe()}.",
        f"- Drift-free (no payload, no reference acceleration): T_s ≤ 2/λ_max(M⁻¹K) = "
        f"{free:.3g} s.",
        f"- Empirically the twin {held} at T_s = {period:g} s"
        + (
            f": the bound is {period / b.period:.2g}x below it."
            if b.period > 0
            else ": the bound certifies no period here."
        ),
        "",
        "Assumptions (see docs/tuning.md): M, K and ∂f frozen at q0; the velocity loop "
        "alone carries the static torque residual (the PPC's position term Jᵀϑε carries "
        "part of it too); the worst drift direction at every instant; exact measurements. "
        "It is the argument of sampled-data funnel control (Lanza et al., arXiv 2303.00523, "
        "2402.05688) applied to this loop, with constants derived here.",
        "",
    ]


def _screen_table(result) -> list[str]:
    counts = Counter(r.kind or "passed" for r in result.screened)
    lines = [
        "## Screen",
        "",
        "Every candidate, in the order screened: "
        + ", ".join(f"{n} {k}" for k, n in counts.items())
        + ".",
        "",
        "| candidate | gains | result | loop gain T_s λ_max | gain margin | predicted ρ∞ | why |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in result.screened:
        predicted = ", ".join(f"{v:.2g}" for v in r.predicted) or "—"
        lines.append(
            f"| {r.candidate.label} | {_gains(r.candidate)} | {r.kind or 'passed'} | "
            f"{_value(r.loop_gain)} | {_value(r.gain_margin)} | {predicted} | "
            f"{_cell(r.reason or '—')} |"
        )
    return [*lines, ""]


def _tradeoff_table(result) -> list[str]:
    """Each simulated gain set and envelope: how tight against which plant corners it held."""
    tried: dict[tuple[str, str], list] = {}
    for t in result.trials:
        tried.setdefault((_gains(t.candidate), _envelopes(t.candidate)), []).append(t)
    corners = list(dict.fromkeys(t.corner for t in result.trials))
    lines = [
        "## Trade-off: tightness against robustness",
        "",
        "Each gain set and envelope simulated, tightest first: the plant corners it held on "
        f"(of {', '.join(corners)}) and its worst max |ξ| / bound there (its margin is "
        "1 − that). A set that holds on fewer corners with tighter envelopes trades "
        "robustness (payload, contact stiffness, the unperturbed arm) for tightness; "
        "`tuned.toml` is the tightest that held on all of them.",
        "",
        "| gains | ρ∞ | held on | failed on | worst max ξ / bound (held) |",
        "|---|---|---|---|---|",
    ]

    for key in sorted(tried, key=lambda key: tightness(tried[key][0].candidate)):
        trials = tried[key]
        held = [t for t in trials if t.accepted]
        failed = [f"{t.corner} ({t.status})" for t in trials if not t.accepted]
        worst = max((max(t.usage.values()) for t in held if t.usage), default=math.nan)
        lines.append(
            f"| {key[0]} | {key[1]} | {', '.join(t.corner for t in held) or '—'} | "
            f"{', '.join(failed) or '—'} | {_value(worst)} |"
        )
    return [*lines, ""]


def _trial_table(result) -> list[str]:
    lines = [
        "## Simulated trials",
        "",
        "| # | gains | ρ∞ | plant | status | accepted | max ξ / bound | fitted ρ∞ | why not "
        "| wall [s] |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for i, t in enumerate(result.trials, 1):
        usage = max(t.usage.values()) if t.usage else math.nan
        fitted = ", ".join(f"{k} {v:.3g}" for k, v in t.fitted.items()) or "—"
        lines.append(
            f"| {i} | {_gains(t.candidate)} | {_envelopes(t.candidate)} | {t.corner} | "
            f"{t.status} | {'yes' if t.accepted else 'no'} | {_value(usage)} | {fitted} | "
            f"{_cell(t.failure or '—')} | {t.wall:.1f} |"
        )
    return [*lines, ""]


def toml_text(data: dict, command: str, description: str) -> str:
    """The tuned scenario as TOML, the command that made it in a comment at the top."""
    header = [f"Made by: {command}" if command else "Made by pp_pin.tune"]
    return scenario_toml(data, header + description.splitlines())


def write_outputs(result, directory: Path) -> list[Path]:
    """Write tuned.toml (or best_tried.toml when nothing held), report.md, the figures."""
    directory.mkdir(parents=True, exist_ok=True)
    name = "tuned.toml" if result.held else "best_tried.toml"
    what = (
        "Verified by the tuner on every plant corner."
        if result.held
        else "NOT verified: see report.md for what failed."
    )
    paths = [directory / name]
    paths[0].write_text(toml_text(result.data, result.command, what))
    verification = directory / "verification"
    if (verification / "result.npz").is_file():
        from ..plotting import plot_result

        paths += plot_result(SimulationResult.load(verification), verification)
    report = directory / "report.md"
    report.write_text(report_text(result, len(paths) > 1))
    paths.append(report)
    return paths
