"""A sweep: one scenario, the keys it varies, how (grid or seeded random), and its outputs."""

from __future__ import annotations

import dataclasses
import json
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

from ..exceptions import SweepError
from .plot import plot_summary
from .runner import Variation, keep_dir, run_all
from .spec import Parameter, grid, parse_parameter, random_samples
from .table import check_table_path, write_table

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

TABLE_FILE = "runs.csv"
PLOT_FILE = "summary.png"
SPEC_FILE = "sweep.json"


@dataclass(frozen=True)
class Sweep:
    """What to run.

    Attributes:
        scenario: Scenario file path or bundled name.
        parameters: The swept keys.
        samples: Number of random samples, or None for the grid.
        seed: Seed of the random samples.
        fixed: Keys set in every run (dotted key → value), before the swept ones.
        name: Label of the sweep (figure title).
    """

    scenario: str
    parameters: tuple[Parameter, ...]
    samples: int | None = None
    seed: int = 0
    fixed: tuple[tuple[str, object], ...] = ()
    name: str = "sweep"

    def variations(self, out: Path | None = None) -> list[Variation]:
        """The runs: the grid, or ``samples`` seeded draws; ``out`` to keep their results."""
        if not self.parameters:
            raise SweepError("sweep: give at least one --set KEY=SPEC")
        params = list(self.parameters)
        points = (
            grid(params)
            if self.samples is None
            else random_samples(params, self.samples, self.seed)
        )
        return [
            Variation(
                i,
                self.scenario,
                {**dict(self.fixed), **p},
                None if out is None else keep_dir(out, i),
            )
            for i, p in enumerate(points)
        ]


class SweepOutcome(NamedTuple):
    """What a sweep wrote.

    Attributes:
        rows: One row per run, in run order.
        table: The table file.
        plot: The summary PNG.
        wall_time_s: Wall time of the whole sweep [s].
    """

    rows: list[dict]
    table: Path
    plot: Path
    wall_time_s: float


def run_sweep(
    sweep: Sweep,
    out: str | Path,
    workers: int | None = None,
    scheduler: str | None = None,
    keep_results: bool = False,
    table: str = TABLE_FILE,
    progress: Callable[[float], None] | None = None,
) -> SweepOutcome:
    """Run every variation and write ``out/<table>``, ``out/summary.png`` and ``out/sweep.json``.

    Args:
        sweep: What to run.
        out: Output directory (created).
        workers: Local processes, default ``os.cpu_count()``.
        scheduler: None (local processes), ``"local"`` (a dask LocalCluster) or the
            address of a dask.distributed scheduler.
        keep_results: Also save each run's result files in ``out/runs/NNNN``.
        table: Table file name: ``.csv``, or ``.parquet`` (needs pyarrow).
        progress: Called with the number of finished runs.
    """
    out = Path(out)
    table_path = out / table
    check_table_path(table_path)
    variations = sweep.variations(out if keep_results else None)
    start = time.perf_counter()
    rows = run_all(variations, workers, scheduler, progress)
    wall = time.perf_counter() - start
    write_table(rows, table_path)
    keys = [p.key for p in sweep.parameters]
    logs = frozenset(p.key for p in sweep.parameters if p.log)
    plot = plot_summary(rows, keys, out / PLOT_FILE, sweep.name, logs)
    record = {
        "scenario": sweep.scenario,
        "set": [dataclasses.asdict(p) for p in sweep.parameters],
        "fixed": dict(sweep.fixed),
        "mode": "grid" if sweep.samples is None else "random",
        "samples": sweep.samples,
        "seed": sweep.seed,
        "runs": len(rows),
        "held": sum(bool(r.get("holds")) for r in rows),
        "errors": sum(r.get("status") == "error" for r in rows),
        "workers": workers or os.cpu_count(),
        "scheduler": scheduler,
        "wall_time_s": wall,
    }
    (out / SPEC_FILE).write_text(json.dumps(record, indent=2, default=str) + "\n")
    return SweepOutcome(rows, table_path, plot, wall)


def load_campaign(source: str | Path) -> Sweep:
    """A sweep from a campaign file: a path, or a bundled name (``pp_pin/scenarios/campaigns``).

    The file holds ``scenario``, optional ``description``, ``samples`` (random; omit for a
    grid) and ``seed``, a ``[set]`` table of KEY = "SPEC" (see `pp_pin.sweep.spec`) and an
    optional ``[fixed]`` table of KEY = value set in every run.
    """
    from .._resources import scenario_dir

    path = Path(source)
    if not path.is_file():
        folder = scenario_dir() / "campaigns"
        path = folder / f"{source}.toml"
        if not path.is_file():
            names = ", ".join(sorted(p.stem for p in folder.glob("*.toml")))
            raise SweepError(f"campaign {str(source)!r} is neither a file nor bundled ({names})")
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise SweepError(f"{path}: not valid TOML ({exc})") from None
    known = {"description", "scenario", "samples", "seed", "set", "fixed"}
    unknown = sorted(set(data) - known)
    if unknown:
        raise SweepError(
            f"{path.name}: {unknown[0]}: unknown key (valid: {', '.join(sorted(known))})"
        )
    scenario = data.get("scenario")
    if not isinstance(scenario, str):
        raise SweepError(
            f"{path.name}: scenario: expected a scenario name or file, got {scenario!r}"
        )
    if (path.parent / scenario).is_file():
        scenario = str((path.parent / scenario).resolve())
    sets, fixed = data.get("set", {}), data.get("fixed", {})
    if not isinstance(sets, dict) or not all(
        isinstance(v, (str, int, float)) for v in sets.values()
    ):
        raise SweepError(f'{path.name}: set: expected a table of KEY = "SPEC"')
    if not isinstance(fixed, dict):
        raise SweepError(f"{path.name}: fixed: expected a table of KEY = value")
    samples, seed = data.get("samples"), data.get("seed", 0)
    for key, value in (("samples", samples), ("seed", seed)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, int)):
            raise SweepError(f"{path.name}: {key}: expected an integer, got {value!r}")
    return Sweep(
        scenario,
        tuple(parse_parameter(f"{k}={v}") for k, v in sets.items()),
        samples,
        seed,
        tuple(fixed.items()),
        path.stem,
    )
