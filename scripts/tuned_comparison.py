"""The tuned PPC against the pd_pi and impedance baselines on each bundled tuned arm.

Per arm (its tuned scenario: loop rate, sensors, drives' limits, an unknown payload in the
plant): the tightest envelopes each controller holds at the scenario's payload (the PPC:
its tuned envelopes, verified; a baseline: what its errors fit with the same margin 0.8,
ρ0 and decay; its stiffness the best of BASELINE_STIFFNESS there), then a payload sweep
0…2 kg with those gains (docs/tuned_payload_sweep.png). Prints the Markdown table that
README.md quotes (scripts/readme_numbers.py --sections tuned runs this script).

Usage: python scripts/tuned_comparison.py [--workers N] [--arms panda_1khz,...]
[--payloads 0,0.5,1,1.5,2]
"""

import argparse
import math
import os
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from pp_pin.scenario import load_scenario  # noqa: E402
from pp_pin.tuning.baseline_comparison import BASELINE_STIFFNESS, run_row, score  # noqa: E402

ARMS = {"panda_1khz": "Panda, 1 kHz", "ur5_500hz": "UR5, 500 Hz", "xarm7_1khz": "xArm7, 1 kHz"}
CONTROLLERS = {"ppc": "none", "pd_pi": "gravity", "impedance": "gravity"}  # → model information
PAYLOADS = (0.0, 0.5, 1.0, 1.5, 2.0)  # [kg]
PLOT = Path(__file__).resolve().parent.parent / "docs" / "tuned_payload_sweep.png"


def cell(value: float, unit: str) -> str:
    if math.isinf(value):
        return "—"
    return f"{value:.3g} {unit}" if value > 0 else f"any ({unit}: the errors fit ρ0's decay)"


def table(arms, payload, at_payload, sweep) -> str:
    lines = [
        "| arm, loop | controller | model information | verdict, payload as tuned | tightest "
        "ρ_p∞ held | tightest ρ_f∞ held | first failing payload of 0…2 kg |",
        "|---|---|---|---|---|---|---|",
    ]
    for arm in arms:
        for c, info in CONTROLLERS.items():
            row = at_payload[arm, c]
            failed = [r for r in sweep[arm, c] if r.status != "finished"]
            first = f"{failed[0].payload:g} kg ({failed[0].status})" if failed else "none"
            held = f"{cell(row.position, 'm')} | {cell(row.force, 'N')}"
            lines.append(
                f"| {ARMS[arm]} | {c} ({row.gains}) | {info} | {row.status} at "
                f"{payload[arm]:g} kg | {held} | {first} |"
            )
    return "\n".join(lines) + "\n"


def plot(arms, sweep) -> None:
    figure, axes = plt.subplots(2, len(arms), figsize=(4.2 * len(arms), 6), squeeze=False)
    for j, arm in enumerate(arms):
        for i, (field, unit) in enumerate((("position", "m"), ("force", "N"))):
            ax = axes[i, j]
            for c in CONTROLLERS:
                rows = sweep[arm, c]
                held = [(r.payload, getattr(r, field)) for r in rows if r.status == "finished"]
                line = ax.semilogy(*zip(*held), "o-", label=c)[0] if held else None
                for r in rows:
                    if r.status != "finished":
                        ax.axvline(r.payload, color=line.get_color() if line else "k", ls=":", lw=1)
            ax.set_title(f"{ARMS[arm]}: {field}")
            ax.set_xlabel("unknown payload [kg]")
            ax.set_ylabel(f"tightest ρ∞ held [{unit}]")
    axes[0, 0].legend()
    figure.suptitle("Tightest envelopes held (margin 0.8) vs payload; dotted: the run failed")
    figure.tight_layout()
    figure.savefig(PLOT, dpi=110)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=os.cpu_count())
    parser.add_argument("--arms", default=",".join(ARMS))
    parser.add_argument("--payloads", default=",".join(f"{p:g}" for p in PAYLOADS), help="[kg]")
    args = parser.parse_args()
    arms = args.arms.split(",")
    payloads = [float(p) for p in args.payloads.split(",")]
    source = {arm: load_scenario(arm).source for arm in arms}
    payload = {arm: load_scenario(arm).plant.payload for arm in arms}
    with ProcessPoolExecutor(args.workers) as pool:
        grid = [
            (a, c, k) for a in arms for c in CONTROLLERS if c != "ppc" for k in BASELINE_STIFFNESS
        ]
        grid += [(a, "ppc", None) for a in arms]
        rows = pool.map(run_row, [(source[a], c, payload[a], k) for a, c, k in grid])
        at_payload, stiffness = {}, {}
        for (a, c, k), row in zip(grid, rows):
            if (a, c) not in at_payload or score(row) < score(at_payload[a, c]):
                at_payload[a, c], stiffness[a, c] = row, k
        jobs = [(a, c, p) for a in arms for c in CONTROLLERS for p in payloads]
        done = pool.map(run_row, [(source[a], c, p, stiffness[a, c]) for a, c, p in jobs])
        sweep = {}
        for (a, c, _), row in zip(jobs, done):
            sweep.setdefault((a, c), []).append(row)
    plot(arms, sweep)
    print(table(arms, payload, at_payload, sweep), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
