"""Write the numbers the README and the docs quote from runs, and check that they still do.

Every such number in README.md or a page of docs/ sits between ``<!--n:NAME-->`` and
``<!--/n-->`` (a table between the same markers); docs/readme_numbers.json holds NAME →
text. Running a section simulates what it quotes, updates the JSON and rewrites every
page that quotes it; ``--check`` compares the pages with the JSON without running anything
(tests/test_readme.py does that, and its slow test recomputes the paper section from the
paper run).

Usage: ``python scripts/readme_numbers.py [--sections paper,bundled,compare,variant,
robustness,tuned] [--check]`` (``--sections`` runs only those and keeps every other number;
``variant`` and ``robustness`` rerun each quoted run `CHECK_RUNS` times perturbed, as
``pp-pin run --check-verdict`` does, and run the paper's two loops past their horizon;
``tuned`` runs scripts/tuned_comparison.py, ≈ 1 min).
"""

import argparse
import json
import re
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
README = REPO / "README.md"
DOCS = REPO / "docs"
NUMBERS = REPO / "docs" / "readme_numbers.json"
MARKER = re.compile(r"<!--n:([\w.-]+)-->(.*?)<!--/n-->", re.DOTALL)
BUNDLED = (
    "ur5_line",
    "panda_tilted_circle",
    "paper_sampled",
    "panda_1khz",
    "kinova_line",
    "ur5_500hz",
    "xarm7_1khz",
    "fr3_table",
)


def g(value: float, digits: int = 3) -> str:
    return f"{value:.{digits}g}"


def paper_numbers(result) -> dict[str, str]:
    """The paper run's numbers (Section V table and the bullets under it)."""
    a, m = result.arrays, result.metrics
    late = a["consistent_t"] >= 0.05
    motor = a["consistent_u"][late]
    raw_late = a["t"] >= 0.05
    raw = np.abs(a["u_raw"][raw_late]).max(axis=1)
    i = int(np.argmax(raw))
    xi_f = a["step_xi"][:, -1]
    j = int(np.argmax(xi_f))
    return {
        "paper.status": m["status"],
        "paper.samples": str(a["t"].size),
        "paper.steps": str(m["n_steps"]),
        "paper.e_x": g(m["steady_state_error"]["x"]),
        "paper.e_y": g(m["steady_state_error"]["y"]),
        "paper.e_f": g(m["steady_state_error"]["f"]),
        "paper.min_f": g(m["min_normal_force"]),
        "paper.motor_min": g(motor.min()),
        "paper.motor_max": g(motor.max(), 2),
        "paper.spike": " / ".join(f"{v:.0f}" for v in m["peak_torque"]["all"]),
        "paper.raw_peak": g(raw[i], 2),
        "paper.raw_peak_t": g(a["t"][raw_late][i]),
        "paper.raw_gain": g(float(a["robust_gain"][raw_late][i]), 2),
        "paper.rejected": str(m["n_rhs_rejected"]),
        "paper.xi_f_max": g(xi_f[j], 4),
        "paper.xi_f_t": g(a["step_t"][j]),
        "paper.xi_f_margin": g(100 * (1 - xi_f[j]), 2),
    }


def paper() -> dict[str, str]:
    from pp_pin.scenario import load_scenario, run_scenario

    return paper_numbers(run_scenario(load_scenario("paper")))


def _row(name: str, m: dict) -> str:
    peaks = m["peak_torque"]["after_0.05s"] or m["peak_torque"]["all"]
    limits = m["effort_limit"]
    xi = max(abs(m["xi_max"]["f"]), abs(m["xi_min"]["f"]))
    torque = " / ".join(g(p, 2) for p in peaks)
    limit = " / ".join(f"{v:g}" for v in limits)
    sampled = m.get("mode") == "sampled"
    extra = f", {m['n_effort_limited']} torque-limited samples" if sampled else ""
    return (
        f"| `{name}` | {m['status']} 0–{m['t_end']:g} s, max ξ_f {xi:.2f}, min f "
        f"{m['min_normal_force']:.2f} N{extra} | {torque} (limits {limit}) |"
    )


def _largest_xi(m: dict) -> float:
    return max(abs(v) for k in ("xi_max", "xi_min") for v in m[k].values())


def bundled() -> dict[str, str]:
    from pp_pin.scenario import load_scenario, run_scenario

    lines = ["| scenario | verdict | peak motor torque after 50 ms per joint [N m] |"]
    lines.append("|---|---|---|")
    numbers = {}
    for name in BUNDLED:
        m = run_scenario(load_scenario(name)).metrics
        lines.append(_row(name, m))
        if name == "panda_1khz":
            numbers.update(
                {
                    "panda_1khz.status": m["status"],
                    "panda_1khz.effort_limited": str(m["n_effort_limited"]),
                    "panda_1khz.loop_gain": g(m["max_loop_gain_ratio"], 2),
                    "panda_1khz.xi_max": g(_largest_xi(m), 2),
                    "panda_1khz.command": g(max(m["peak_command"]["all"]), 2),
                    "panda_1khz.drive": g(max(m["peak_drive"]["all"]), 2),
                }
            )
    numbers["bundled.table"] = "\n" + "\n".join(lines) + "\n"
    return numbers


def compare() -> dict[str, str]:
    from pp_pin.comparison import compare as run
    from pp_pin.comparison import markdown, with_stiffness_scale
    from pp_pin.scenario import load_scenario

    numbers = {}
    for name in ("paper", "paper_sampled"):
        for scale in (1.0, 10.0):
            scenario = load_scenario(name)
            if scale != 1.0:
                scenario = with_stiffness_scale(scenario, scale)
            rows = [row for row, _, _ in run(scenario)]
            for row in rows:
                row["wall_time_s"] = None  # machine-dependent: not a number from the run
            numbers[f"compare.{name}.k{scale:g}"] = "\n" + markdown(rows)
    return numbers


CHECK_RUNS = 7
"""Perturbed reruns of each quoted run (`pp_pin.verdict_check`)."""
LONG_HORIZON = {"paper": 10.0, "paper_sampled": 12.0}
"""[s] How far `robustness` runs the paper's two loops to see how long they hold."""
SPLIT = 10.0
"""Peak torques that spread by more than this factor over a check's runs are two outcomes."""


def _late_torques(check: dict) -> list[float]:
    """The peak motor torque after 50 ms [N m] of a check's nominal and perturbed runs."""
    runs = [check["nominal"], *check["perturbed"]]
    return [r["peak_torque_late"] for r in runs if r.get("peak_torque_late") is not None]


def variant() -> dict[str, str]:
    import subprocess
    import tempfile

    script = REPO / "scripts" / "sampled_variant.py"
    with tempfile.TemporaryDirectory() as folder:
        numbers = Path(folder) / "checks.json"
        command = [sys.executable, str(script), "--check", str(CHECK_RUNS), "--numbers", numbers]
        table = subprocess.run(command, capture_output=True, text=True)
        if table.returncode != 0:
            raise RuntimeError(f"{script} failed: {table.stderr}")
        checks = json.loads(numbers.read_text())
    torques = _late_torques(checks["paper c=2 zeta_r=1"])
    low, high = min(torques), max(torques)
    caught = sum(v > (low * high) ** 0.5 for v in torques) if high > SPLIT * low else 0
    return {
        "variant.table": "\n" + table.stdout,
        "variant.c2.runs": str(len(torques)),
        "variant.c2.caught": str(caught),
        "variant.c2.low": g(low),
        "variant.c2.high": g(high),
    }


def _held(name: str, horizon: float) -> tuple[str, dict]:
    """How long the bundled ``name`` holds when run to ``horizon`` [s], and its metrics."""
    from pp_pin.scenario import load_scenario, run_scenario
    from pp_pin.simulation.verdict import holds

    m = run_scenario(load_scenario(name, {"simulation.horizon": horizon})).metrics
    if holds(m):
        return f"holds to {horizon:g} s", m
    return f"ends `{m['status']}` at t = {g(m['t_end'])} s", m


def robustness() -> dict[str, str]:
    """The paper's two loops: their verdict checks and how long they hold."""
    from pp_pin.verdict_check import check_verdict

    numbers = {}
    for name, horizon in LONG_HORIZON.items():
        check = check_verdict(name, CHECK_RUNS)
        numbers[f"robustness.{name}.check"] = f"{check.agreeing} of {CHECK_RUNS}"
        numbers[f"robustness.{name}.long"], m = _held(name, horizon)
        numbers[f"robustness.{name}.horizon"] = f"{horizon:g}"
        if "max_loop_gain_ratio" in m:
            numbers[f"robustness.{name}.loop_gain"] = g(m["max_loop_gain_ratio"])
    return numbers


def tuned() -> dict[str, str]:
    import subprocess

    script = REPO / "scripts" / "tuned_comparison.py"
    table = subprocess.run([sys.executable, str(script)], capture_output=True, text=True)
    if table.returncode != 0:
        raise RuntimeError(f"{script} failed: {table.stderr}")
    return {"tuned.table": "\n" + table.stdout}


SECTIONS = {
    "paper": paper,
    "bundled": bundled,
    "compare": compare,
    "variant": variant,
    "robustness": robustness,
    "tuned": tuned,
}


def pages() -> list[Path]:
    """The files that may quote numbers: the README and every Markdown page of docs/."""
    return [README, *sorted(DOCS.glob("*.md"))]


def quoted(files: list[Path]) -> dict[str, list[tuple[Path, str]]]:
    """NAME → every (file, text) that quotes it."""
    found: dict[str, list[tuple[Path, str]]] = {}
    for path in files:
        for name, text in MARKER.findall(path.read_text()):
            found.setdefault(name, []).append((path, text))
    return found


def drift(files: list[Path], numbers: dict[str, str]) -> list[str]:
    """What differs between the pages' marked numbers and ``numbers``."""
    quotes = quoted(files)
    problems = [
        f"{k}: {path.relative_to(REPO)} has {text!r}, the runs {numbers[k]!r}"
        for k, found in quotes.items()
        if k in numbers
        for path, text in found
        if text != numbers[k]
    ]
    problems += [f"{k}: quoted nowhere" for k in numbers if k not in quotes]
    problems += [f"{k}: quoted, not written by this script" for k in quotes if k not in numbers]
    return problems


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sections", default=",".join(SECTIONS), help="comma-separated")
    parser.add_argument("--check", action="store_true", help="compare only, run nothing")
    args = parser.parse_args()
    numbers = json.loads(NUMBERS.read_text()) if NUMBERS.is_file() else {}
    if args.check:
        problems = drift(pages(), numbers)
        print("\n".join(problems) or "every page quotes every number as the runs wrote it")
        return 1 if problems else 0
    for name in args.sections.split(","):
        if name not in SECTIONS:
            parser.error(f"--sections: unknown section {name!r} (valid: {', '.join(SECTIONS)})")
    for name in args.sections.split(","):
        numbers = {k: v for k, v in numbers.items() if not k.startswith(f"{name}.")}
        numbers.update(SECTIONS[name]())
    NUMBERS.write_text(json.dumps(numbers, indent=1, ensure_ascii=False, sort_keys=True) + "\n")
    for path in pages():
        text = path.read_text()
        new = MARKER.sub(lambda m: f"<!--n:{m[1]}-->{numbers.get(m[1], m[2])}<!--/n-->", text)
        if new != text:
            path.write_text(new)
    print("\n".join(drift(pages(), numbers)) or f"wrote {NUMBERS} and the pages that quote it")
    return 0


if __name__ == "__main__":
    sys.exit(main())
