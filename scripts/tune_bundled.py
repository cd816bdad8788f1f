"""Remake the bundled tuned scenarios with `pp-pin tune` from pp_pin/scenarios/untuned/.

    python scripts/tune_bundled.py [--names panda_1khz,ur5_500hz,xarm7_1khz] [--workers 2]

Each input is tuned (``results/tune_NAME/``, its report and figures there); the tuned
scenario, with the schema line and where it came from on top, replaces
``pp_pin/scenarios/NAME.toml``. Prints each tune's wall time line. A tune that does not hold
leaves the bundled file as it was and makes the script exit 1. Then re-record the reference
outputs (scripts/record_reference_outputs.py) and the README's tuned table
(scripts/tuned_comparison.py, scripts/readme_numbers.py --sections tuned).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
NAMES = ("panda_1khz", "ur5_500hz", "xarm7_1khz")


def bundled_text(name: str, tuned: str) -> str:
    """The bundled file: the schema line, the tuner's header, where its input is, the rest."""
    made_by, *rest = tuned.splitlines(keepends=True)
    origin = (
        f"# The tuner's output for {name} (gains, envelopes, sampled loop), verified on the\n"
        "# scenario's plant (its unknown payload) and on the nominal arm; its input and comments\n"
        f"# are pp_pin/scenarios/untuned/{name}.toml, its report is what the command writes.\n"
    )
    return "#:schema ./schema/scenario.json\n" + made_by + origin + "".join(rest)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--names", default=",".join(NAMES))
    parser.add_argument("--workers", default="2")
    args = parser.parse_args()
    failed = []
    for name in args.names.split(","):
        out = f"results/tune_{name}"
        source = f"pp_pin/scenarios/untuned/{name}.toml"
        pp_pin = str(Path(sys.executable).with_name("pp-pin"))  # the venv's
        command = [pp_pin, "tune", source, "--out", out, "--workers", args.workers]
        done = subprocess.run(command, cwd=REPO, capture_output=True, text=True)
        print(f"{name}: {done.stdout.strip() or done.stderr.strip().splitlines()[-1]}")
        if done.returncode != 0:
            failed.append(name)
            print(done.stderr, file=sys.stderr)
            continue
        tuned = (REPO / out / "tuned.toml").read_text()
        (REPO / "pp_pin" / "scenarios" / f"{name}.toml").write_text(bundled_text(name, tuned))
    if failed:
        print(f"not held (bundled files kept): {', '.join(failed)}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
