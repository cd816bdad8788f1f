"""Record the outputs of every bundled scenario, downsampled, as regression references.

Writes ``tests/data/reference_<scenario>.npz``: every ``--every``-th output sample of t, q,
dq, p, f, u, e and xi, the accepted steps' count and the run's status. tests/
test_reference_outputs.py compares today's runs against them: within 1e-6 m, 1e-5 rad and
1e-5 N where the integration differs from the one that recorded them, to 1e-12 for the
sampled loops. Regenerate them (``python scripts/record_reference_outputs.py``) only when
a change of the results is intended, and say why in the commit.
"""

import argparse
from pathlib import Path

import numpy as np

from pp_pin.scenario import list_scenarios, load_scenario, run_scenario

DATA = Path(__file__).resolve().parent.parent / "tests" / "data"
SIGNALS = ("t", "q", "dq", "p", "f", "u", "e", "xi")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--every", type=int, default=10, help="keep every n-th output sample")
    parser.add_argument("names", nargs="*", help="scenarios (default: every bundled one)")
    args = parser.parse_args()
    DATA.mkdir(parents=True, exist_ok=True)
    for name in args.names or list_scenarios():
        result = run_scenario(load_scenario(name))
        arrays = {key: result[key][:: args.every] for key in SIGNALS}
        arrays["status"] = np.array(result.metrics["status"])
        path = DATA / f"reference_{name}.npz"
        np.savez_compressed(path, **arrays)
        print(f"{name}: {result.metrics['status']}, {arrays['t'].size} samples -> {path}")


if __name__ == "__main__":
    main()
