"""Write the numbers the README and the docs quote from runs, and check that they still do.

Every such number in README.md or a page of docs/ sits between ``<!--n:NAME-->`` and
``<!--/n-->`` (a table between the same markers); docs/readme_numbers.json holds NAME →
text. Running a section simulates what it quotes, updates the JSON and rewrites every
page that quotes it; ``--check`` compares the pages with the JSON without running anything
(tests/test_readme.py does that, and its slow test recomputes the paper section from the
paper run).

Usage: ``python scripts/readme_numbers.py [--sections paper,bundled,compare,variant,tuned]
[--check]`` (all but ``tuned``: ≈ 2 min on the idle 2-core machine; ``tuned`` runs
scripts/tuned_comparison.py, ≈ 1 min).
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


def variant() -> dict[str, str]:
    import subprocess

    script = REPO / "scripts" / "sampled_variant.py"
    table = subprocess.run([sys.executable, str(script)], capture_output=True, text=True)
    return {"variant.table": "\n" + table.stdout}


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
