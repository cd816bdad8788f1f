"""Write the README's "same controller in another world" table, and check that it still does.

Every bundled sampled scenario runs on pp_pin's plant (Pinocchio, pp_pin's contact laws,
RK4) and on MuJoCo's (``--set plant.engine=mujoco``), with nothing else changed, and once more
on MuJoCo with its own default contact impedance (d = 0.9, a near-rigid contact). Per run the
table gives the verdict, the peak task errors over the last second, the minimum normal force,
the peak motor torque after 0.05 s, the smoothness figures of the metrics
(``metrics["smoothness"]``, when the verdict measures them) and the wall time.
docs/engine_table.json holds the runs' numbers; the README's table, between
``<!--engine-table-->`` and ``<!--/engine-table-->``, is rendered from it. ``--check``
renders the JSON and compares it with the README without running anything
(tests/test_engine_table.py).

Usage: ``python scripts/engine_table.py [--scenarios a,b] [--check]`` (all four: ≈ 1 min on
the 2-core machine).
"""

import argparse
import json
import re
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
README = REPO / "README.md"
TABLE = REPO / "docs" / "engine_table.json"
MARKER = re.compile(r"(<!--engine-table-->)(.*?)(<!--/engine-table-->)", re.DOTALL)
ENGINES = {
    "pinocchio": {"plant.engine": "pinocchio"},
    "mujoco": {"plant.engine": "mujoco"},
    # MuJoCo's own default impedance: a near-rigid contact (docs/mujoco.md)
    "mujoco d=0.9": {"plant.engine": "mujoco", "plant.mujoco": {"impedance": 0.9}},
}
"""The plants each scenario runs on: the keys that make them."""
SETTLED = 1.0
"""The peak errors are over the run's last second [s] (the envelopes' steady state)."""


def sampled_scenarios() -> list[str]:
    from pp_pin.scenario import list_scenarios, load_scenario

    return [name for name in list_scenarios() if load_scenario(name).sampling is not None]


def smoothness(metrics: dict) -> str:
    """The worst joint's reversal share in a 0.1 s window and peak command rate (— unchecked)."""
    figures = metrics.get("smoothness") or {}
    if not figures.get("checked"):
        return "—"
    shares, rates = figures["max_reversal_share"], figures["peak_rate"]
    worst = max(range(len(shares)), key=shares.__getitem__)
    return f"{shares[worst]:.0%} reversals ({figures['joints'][worst]}), {max(rates):.3g} N m/s"


def row_of(result) -> dict:
    """The table's numbers of one run."""
    m, a = result.metrics, result.arrays
    errors = {}
    if "e" in a:
        settled = a["t"] >= a["t"][-1] - SETTLED
        for i, name in enumerate(m["errors"]):
            errors[name] = float(np.abs(a["e"][settled, i]).max())
    peaks = m["peak_torque"]["after_0.05s"] or m["peak_torque"]["all"]
    return {
        "status": m["status"],
        "t_end": float(m["t_end"]),
        "horizon": float(m["horizon"]),
        "peak_error": errors,
        "min_force": float(m["min_normal_force"]),
        "peak_torque": float(max(peaks)),
        "smoothness": smoothness(m),
        "wall_time_s": float(m["wall_time_s"]),
    }


def run(names: list[str]) -> dict:
    from pp_pin.scenario import load_scenario, run_scenario

    table = {}
    for name in names:
        table[name] = {}
        for engine, overrides in ENGINES.items():
            result = run_scenario(load_scenario(name, overrides))
            table[name][engine] = row_of(result)
            print(f"{name} on {engine}: {table[name][engine]['status']}", file=sys.stderr)
    return table


def _errors(errors: dict) -> str:
    def unit(name: str) -> str:
        return " N" if name == "f" else (" mrad" if name.startswith("o") else " mm")

    def scale(name: str) -> float:
        return 1.0 if name == "f" else 1e3

    return ", ".join(f"{k} {scale(k) * v:.3g}{unit(k)}" for k, v in sorted(errors.items()))


def render(table: dict) -> str:
    """The Markdown table and the verdicts that transfer, from the JSON's numbers."""
    lines = [
        "| scenario | plant | verdict | peak errors, last 1 s | min f [N] | peak torque [N m] "
        "| smoothness | wall time [s] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    same, differ = [], []
    for name, runs in table.items():
        for engine in ENGINES:
            r = runs[engine]
            whole = r["t_end"] >= r["horizon"]
            verdict = r["status"] if whole else f"{r['status']} at {r['t_end']:.2g} s"
            errors = _errors(r["peak_error"]) if whole else "— (stopped)"
            lines.append(
                f"| `{name}` | {engine} | {verdict} | {errors} "
                f"| {r['min_force']:.3g} | {r['peak_torque']:.3g} | {r['smoothness']} "
                f"| {r['wall_time_s']:.2f} |"
            )
        for engine in ENGINES:
            if engine == "pinocchio":
                continue
            transfers = runs[engine]["status"] == runs["pinocchio"]["status"]
            (same if transfers else differ).append(f"`{name}` on {engine}")
    lines.append("")
    lines.append(f"The verdict on pp_pin's plant holds on: {', '.join(same) or 'none'}.")
    lines.append(f"It does not on: {', '.join(differ) or 'none'}.")
    return "\n" + "\n".join(lines) + "\n"


def check() -> list[str]:
    """What differs between the README's table and the JSON's."""
    if not TABLE.is_file():
        return [f"{TABLE.relative_to(REPO)} is missing: run scripts/engine_table.py"]
    found = MARKER.search(README.read_text())
    if not found:
        return ["README.md has no <!--engine-table--> ... <!--/engine-table--> section"]
    expected = render(json.loads(TABLE.read_text()))
    return [] if found[2] == expected else ["README.md's engine table differs from the JSON's"]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", help="comma-separated (default: every sampled one)")
    parser.add_argument("--check", action="store_true", help="compare only, run nothing")
    args = parser.parse_args()
    if args.check:
        problems = check()
        print("\n".join(problems) or "the README's engine table is the JSON's")
        return 1 if problems else 0
    names = args.scenarios.split(",") if args.scenarios else sampled_scenarios()
    table = json.loads(TABLE.read_text()) if TABLE.is_file() else {}
    table.update(run(names))
    TABLE.write_text(json.dumps(table, indent=1, ensure_ascii=False, sort_keys=True) + "\n")
    text = README.read_text()
    if not MARKER.search(text):
        print("README.md has no <!--engine-table--> section to write", file=sys.stderr)
        return 1
    README.write_text(MARKER.sub(lambda m: m[1] + render(table) + m[3], text))
    print(f"wrote {TABLE.relative_to(REPO)} and README.md's engine table")
    return 0


if __name__ == "__main__":
    sys.exit(main())
