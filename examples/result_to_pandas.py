"""A result in pandas and matplotlib: the errors, their envelopes and the force as a table.

Reads a result directory written by ``pp-pin run`` (or makes a short one), puts the grid
arrays into a pandas DataFrame indexed by time (`SimulationResult.to_dataframe`: one
column per error, bound, joint and signal),
prints a summary and draws each error inside its envelope to a PNG.

    python examples/result_to_pandas.py [RESULT_DIR] [--quick] [--png FILE]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no window

import matplotlib.pyplot as plt  # noqa: E402

from pp_pin.simulation import SimulationResult  # noqa: E402


def main(directory: Path | None, horizon: float, png: Path) -> None:
    if directory is None:
        directory = Path(tempfile.mkdtemp()) / "paper"
        subprocess.run(
            [sys.executable, "-m", "pp_pin.cli", "run", "paper", "--out", str(directory),
             "--horizon", str(horizon), "--no-figures"],
            check=True, capture_output=True,
        )  # fmt: skip
    result = SimulationResult.load(directory)
    table = result.to_dataframe()  # indexed by t; columns e[x], xi[f], q[0], f, ...
    names = result.metrics["errors"]
    xi = table[[f"xi[{n}]" for n in names]]
    print(xi.abs().describe().loc[["mean", "max"]].round(4))
    figure, axes = plt.subplots(len(names), 1, sharex=True, figsize=(6, 2 * len(names)))
    for ax, name in zip(axes, names):
        table[[f"lower[{name}]", f"upper[{name}]"]].plot(ax=ax, color="grey", legend=False)
        table[f"e[{name}]"].plot(ax=ax, color="C3")
        ax.set_ylabel(f"e_{name}")
    figure.savefig(png, dpi=100)
    print(f"{len(table)} samples; wrote {png}")
    assert (xi.abs() < 1).all().all(), "outside an envelope"


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("result", nargs="?", type=Path, help="a `pp-pin run` directory")
    parser.add_argument("--quick", action="store_true", help="a 0.1 s run instead of 1 s")
    parser.add_argument("--png", type=Path, default=Path(tempfile.mkdtemp()) / "errors.png")
    args = parser.parse_args()
    main(args.result, 0.1 if args.quick else 1.0, args.png)
