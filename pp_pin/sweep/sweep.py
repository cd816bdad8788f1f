"""A sweep: one scenario, the keys it varies, how (grid or seeded random), and its outputs."""

from __future__ import annotations

import contextlib
import dataclasses
import json
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

from pydantic import ConfigDict

from .._output_dir import OutputDirectory
from .._signals import Terminated, deferred, handled, signal_name
from .._text import read_toml
from ..exceptions import SweepError
from ..scenario.reading import validate
from ..scenario.schema import MAX_SEED, Table, Whole, key, kind_of, one_of
from .plot import plot_summary
from .runner import (
    RUNS_FOLDER,
    Variation,
    check_scheduler,
    check_variations,
    check_workers,
    dispatch,
    keep_dir,
)
from .spec import MAX_RUNS, Parameter, grid, parse_parameter, random_samples
from .table import check_table_name, check_table_path, write_table

TABLE_FILE = "runs.csv"
JOURNAL_FILE = "runs.jsonl"
"""One JSON row per line, appended as each run finishes (the table is written at the end)."""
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
        plot: The summary PNG (None when no run finished).
        wall_time_s: Wall time of the whole sweep [s].
    """

    rows: list[dict]
    table: Path
    plot: Path | None
    wall_time_s: float


def run_sweep(
    sweep: Sweep,
    out: str | Path,
    workers: int | None = None,
    scheduler: str | None = None,
    keep_results: bool = False,
    table: str = TABLE_FILE,
    progress: Callable[[float], None] | None = None,
    force: bool = False,
) -> SweepOutcome:
    """Run every variation and write ``out/<table>``, ``out/summary.png`` and ``out/sweep.json``.

    Every variation is parsed and ``out`` checked before any run (see
    `pp_pin._output_dir`). Each row is appended to ``out/runs.jsonl`` (and flushed to disk)
    as its run finishes. A KeyboardInterrupt or `pp_pin._signals.Terminated` (or an
    exception, e.g. a lost dask scheduler) stops the workers and drops the runs not started;
    the table, plot and record of the runs that finished are still written (``sweep.json``
    says why under ``"interrupted"``), then the exception is raised again.

    Args:
        sweep: What to run.
        out: Output directory (created).
        workers: Local processes, default ``os.cpu_count()``.
        scheduler: None (local processes), ``"local"`` (a dask LocalCluster) or the
            address of a dask.distributed scheduler.
        keep_results: Also save each run's result files in ``out/runs/NNNN``.
        table: Table file name: ``.csv``, or ``.parquet`` (needs pyarrow).
        progress: Called with the number of finished runs.
        force: Overwrite files in ``out`` that pp_pin did not write.
    """
    out = Path(out)
    check_table_name(table)
    check_table_path(out / table)
    workers = check_workers(workers)
    sweep.variations(None)  # a spec that makes no runs, or too many, refused before any folder
    output = OutputDirectory(out, force, kind="sweep")
    with output.claimed((table, JOURNAL_FILE, PLOT_FILE, SPEC_FILE, RUNS_FOLDER)):
        # everything is staged (the journal and the kept runs too) and committed at the end,
        # after an interruption too: a sweep into a folder replaces what an earlier one left
        with output.transaction() as staging:
            variations = sweep.variations(staging if keep_results else None)
            rows = check_variations(variations)
            bad = {r["run"] for r in rows}
            check_scheduler(scheduler)
            start = time.perf_counter()
            stop: BaseException | None = None
            with (staging / JOURNAL_FILE).open("w") as journal:

                def finished(row: dict) -> None:
                    journal.write(json.dumps(row, default=str) + "\n")
                    journal.flush()
                    os.fsync(journal.fileno())
                    if progress is not None:
                        progress(len(rows))

                for row in rows:
                    finished(row)
                stream = dispatch([v for v in variations if v.index not in bad], workers, scheduler)
                try:
                    with contextlib.closing(stream):
                        for row in stream:
                            with deferred():  # in the journal and the table, or in neither
                                rows.append(row)
                                finished(row)
                except (KeyboardInterrupt, Terminated, Exception) as exc:  # the table still comes
                    handled(exc)
                    stop = exc
            wall = time.perf_counter() - start
            rows.sort(key=lambda r: r["run"])
            record = {
                "scenario": sweep.scenario,
                "set": [dataclasses.asdict(p) for p in sweep.parameters],
                "fixed": dict(sweep.fixed),
                "mode": "grid" if sweep.samples is None else "random",
                "samples": sweep.samples,
                "seed": sweep.seed,
                "planned": len(variations),
                "runs": len(rows),
                "held": sum(bool(r.get("holds")) for r in rows),
                "errors": sum(r.get("status") == "error" for r in rows),
                "crashed": sum(r.get("status") == "crashed" for r in rows),
                "interrupted": None if stop is None else _reason(stop),
                "workers": workers,
                "scheduler": scheduler,
                "wall_time_s": wall,
            }
            # a second signal does not cut the table of an interrupted sweep in two
            with deferred() if stop is not None else contextlib.nullcontext():
                write_table(rows, staging / table)
                if rows:
                    keys = [p.key for p in sweep.parameters]
                    logs = frozenset(p.key for p in sweep.parameters if p.log)
                    plot_summary(rows, keys, staging / PLOT_FILE, sweep.name, logs)
                (staging / SPEC_FILE).write_text(json.dumps(record, indent=2, default=str) + "\n")
    if stop is not None:
        raise stop
    return SweepOutcome(rows, out / table, out / PLOT_FILE if rows else None, wall)


def _reason(stop: BaseException) -> str:
    """The signal name ("SIGINT", "SIGTERM", ...) or the exception that stopped the sweep."""
    if isinstance(stop, (KeyboardInterrupt, Terminated)):
        return signal_name(stop)
    return f"{type(stop).__name__}: {stop}"


class CampaignFile(Table):
    """A campaign file: a sweep of one scenario, run by ``pp-pin campaign``."""

    model_config = ConfigDict(title="pp_pin campaign")

    description: str = key("", doc="one line: what the campaign asks")
    scenario: str = key(doc="the scenario: a bundled name, or a file (relative: from here)")
    samples: Whole | None = key(
        None, doc="number of seeded random samples", absent="the grid", ge=1, le=MAX_RUNS
    )
    seed: Whole = key(0, doc="seed of the random samples", ge=0, lt=MAX_SEED)
    set: dict[str, one_of(kind_of, __keyword=str, __number=float)] = key(
        doc='the swept keys: dotted scenario key = "SPEC" (v1,v2,... | lo:hi[:N][:log])',
        type_name="table of strings",
    )
    fixed: dict[str, Any] = key(
        {}, doc="keys set in every run: dotted scenario key = value", type_name="table"
    )


def load_campaign(source: str | Path) -> Sweep:
    """A sweep from a campaign file: a path, or a bundled name (``pp_pin/scenarios/campaigns``).

    The file holds ``scenario``, optional ``description``, ``samples`` (random; omit for a
    grid) and ``seed``, a ``[set]`` table of KEY = "SPEC" (see `pp_pin.sweep.spec`) and an
    optional ``[fixed]`` table of KEY = value set in every run (see `CampaignFile`).
    """
    from .._resources import scenario_dir

    path = Path(source)
    if not path.is_file():
        folder = scenario_dir() / "campaigns"
        path = folder / f"{source}.toml"
        if not path.is_file():
            names = ", ".join(sorted(p.stem for p in folder.glob("*.toml")))
            raise SweepError(f"campaign {str(source)!r} is neither a file nor bundled ({names})")
    data = read_toml(path, SweepError)
    try:
        campaign = validate(CampaignFile, data, SweepError)
    except SweepError as exc:
        raise SweepError(f"{path.name}: {exc}") from None
    scenario = campaign.scenario
    if (path.parent / scenario).is_file():
        scenario = str((path.parent / scenario).resolve())
    return Sweep(
        scenario,
        tuple(parse_parameter(f"{k}={v}") for k, v in campaign.set.items()),
        campaign.samples,
        campaign.seed,
        tuple(campaign.fixed.items()),
        path.stem,
    )
