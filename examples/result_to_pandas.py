"""A result in pandas and matplotlib: the errors, their envelopes and the force as a table.

Reads a result directory written by ``pp-pin run`` (or makes a short one), puts the grid
arrays into a pandas DataFrame indexed by time (one column per error, bound and joint),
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
import pandas as pd  # noqa: E402

from pp_pin.simulation import SimulationResult  # noqa: E402


def frame(result: SimulationResult) -> pd.DataFrame:
    """The grid arrays as one DataFrame indexed by t [s]."""
    a, names = result.arrays, result.metrics["errors"]
    columns = {"f": a["f"], "f_d": a["f_d"]}
    for i in range(a["q"].shape[1]):
        columns[f"q{i}"] = a["q"][:, i]
        columns[f"u{i}"] = a["u"][:, i]
    for i, name in enumerate(names):
        for key in ("e", "lower", "upper", "xi"):
            columns[f"{key}_{name}"] = a[key][:, i]
    return pd.DataFrame(columns, index=pd.Index(a["t"], name="t"))


def main(directory: Path | None, horizon: float, png: Path) -> None:
    if directory is None:
        directory = Path(tempfile.mkdtemp()) / "paper"
        subprocess.run(
            [sys.executable, "-m", "pp_pin.cli", "run", "paper", "--out", str(directory),
             "--horizon", str(horizon), "--no-figures"],
            check=True, capture_output=True,
        )  # fmt: skip
    result = SimulationResult.load(directory)
    table = frame(result)
    names = result.metrics["errors"]
    print(table[[f"xi_{n}" for n in names]].abs().describe().loc[["mean", "max"]].round(4))
    figure, axes = plt.subplots(len(names), 1, sharex=True, figsize=(6, 2 * len(names)))
    for ax, name in zip(axes, names):
        table[[f"lower_{name}", f"upper_{name}"]].plot(ax=ax, color="grey", legend=False)
        table[f"e_{name}"].plot(ax=ax, color="C3")
        ax.set_ylabel(f"e_{name}")
    figure.savefig(png, dpi=100)
    print(f"{len(table)} samples; wrote {png}")
    assert (table[[f"xi_{n}" for n in names]].abs() < 1).all().all(), "outside an envelope"


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("result", nargs="?", type=Path, help="a `pp-pin run` directory")
    parser.add_argument("--quick", action="store_true", help="a 0.1 s run instead of 1 s")
    parser.add_argument("--png", type=Path, default=Path(tempfile.mkdtemp()) / "errors.png")
    args = parser.parse_args()
    main(args.result, 0.1 if args.quick else 1.0, args.png)
