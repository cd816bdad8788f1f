"""The paper's law (18) against the sampled-data-safe variant ḟ_r² + c², side by side.

At 1 kHz (the bundled ``paper_sampled`` scenario: sensor noise, URDF torque limits,
practical envelopes) for ζ_r ∈ {0.4, 1} and c ∈ {0, 2} N/s, and in continuous time (the
bundled ``paper`` scenario, the paper's envelopes) for c ∈ {0, 2} N/s. Each row is also
rerun N times perturbed (`pp_pin.verdict_check`: tolerances in continuous time, sensor
seeds and the physics step at 1 kHz): how many of them reach the row's status, and the
range of the peak motor torque after 50 ms over the row's runs. Prints a Markdown table;
``--numbers FILE`` also writes each row's check as JSON. Usage:
``python scripts/sampled_variant.py [--horizon H] [--check N] [--numbers FILE]``.
"""

import argparse
import json
from pathlib import Path

from pp_pin.scenario import load_scenario, run_scenario
from pp_pin.simulation.verdict import holds
from pp_pin.verdict_check import check_verdict


def torque_range(check) -> str:
    """The peak motor torque after 50 ms [N m] over the nominal and the perturbed runs."""
    found = [check.nominal["peak_torque_late"]]
    found += [run.get("peak_torque_late") for run in check.runs]
    found = [v for v in found if v is not None]
    if not found:
        return "—"
    low, high = min(found), max(found)
    return f"{low:.3g}" if f"{low:.3g}" == f"{high:.3g}" else f"{low:.3g} … {high:.3g}"


def row(label: str, name: str, overrides: dict, runs: int) -> tuple[str, dict]:
    """The table row of one case and its check (`VerdictCheck.to_dict`)."""
    result = run_scenario(load_scenario(name, overrides))
    m = result.metrics
    check = check_verdict(name, runs, overrides, nominal=result)
    held = holds(m)
    ended = "held" if held else f"{m['status']}: {m['message'].split(' (')[0]}"
    ended = ended.replace("|", "\\|")  # a | would end the Markdown cell

    def peak(key: str) -> str:
        values = (m.get(key) or {}).get("after_0.05s")
        return f"{max(values):.3g}" if held and values else "—"

    steady = m["steady_state_error"] if held else {}
    xi_f = max(m["xi_max"]["f"], -m["xi_min"]["f"])
    c, zeta_r = overrides["controller.force_rate_floor"], overrides["controller.zeta_r"]
    text = (
        f"| {label} | {c:g} | {zeta_r:g} | {ended} | {m['t_end']:.3g} | {xi_f:.3f} | "
        + " | ".join(f"{steady[k]:.2e}" if k in steady else "—" for k in ("x", "f"))
        + f" | {peak('peak_torque')} | {peak('peak_torque_raw')} "
        + f"| {check.agreeing} of {runs} | {torque_range(check)} |"
    )
    return text, check.to_dict()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--horizon", type=float, default=4.0, help="simulated time [s]")
    parser.add_argument("--check", type=int, default=7, help="perturbed runs per row")
    parser.add_argument("--numbers", type=Path, help="write each row's check here (JSON)")
    args = parser.parse_args()
    print(
        "| loop | c [N/s] | ζ_r | result | t_end [s] | max \\|ξ_f\\| | final \\|e_x\\| [m] "
        "| final \\|e_f\\| [N] | peak motor \\|τ\\| after 0.05 s [N m] "
        f"| peak \\|u_raw\\| after 0.05 s [N m] | of {args.check} perturbed runs, same result "
        "| peak motor \\|τ\\| after 0.05 s over all runs [N m] |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    checks = {}
    for name, label, cases in (
        ("paper_sampled", "1 kHz, noise", ((0.0, 0.4), (2.0, 0.4), (0.0, 1.0), (2.0, 1.0))),
        ("paper", "continuous", ((0.0, 1.0), (2.0, 1.0))),
    ):
        for c, zeta_r in cases:
            overrides = {
                "simulation.horizon": args.horizon,
                "controller.force_rate_floor": c,
                "controller.zeta_r": zeta_r,
            }
            text, checks[f"{name} c={c:g} zeta_r={zeta_r:g}"] = row(
                label, name, overrides, args.check
            )
            print(text, flush=True)
    if args.numbers is not None:
        args.numbers.write_text(json.dumps(checks, indent=1) + "\n")


if __name__ == "__main__":
    main()
