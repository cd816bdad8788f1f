"""Running a sweep's variations: one row of metrics per run, on local processes or dask."""

from __future__ import annotations

import contextlib
import os
import re
import socket
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import NamedTuple

from .._logs import quiet
from .._pool import Crash, imap_unordered
from ..exceptions import PPPinError, ScenarioError, SweepError
from ..scenario import load_scenario
from ..simulation.verdict import holds


class Variation(NamedTuple):
    """One run of a sweep.

    Attributes:
        index: Run number (0-based; the row order of the table).
        source: Scenario file path or bundled name.
        overrides: Dotted key → value, applied before parsing.
        keep: Directory to save this run's result files in, or None.
    """

    index: int
    source: str
    overrides: dict
    keep: str | None = None


def metrics_row(metrics: dict) -> dict:
    """The flat table row of a run's ``metrics`` (see `pp_pin.simulation.Simulator`)."""
    violation = metrics.get("first_violation") or {}
    row = {
        "status": metrics["status"],
        "holds": holds(metrics),
        "message": metrics.get("message") or "",
        "t_end": metrics["t_end"],
        "inside_envelope": metrics.get("inside_envelope"),
        "first_violation_t": violation.get("t"),
        "first_violation_signal": violation.get("signal"),
        "min_normal_force": metrics.get("min_normal_force"),
        "contact_lost": metrics.get("contact_lost"),
        "contact_lost_at": metrics.get("contact_lost_at"),
    }
    crossing = (metrics.get("limit_crossings") or [{}])[0]
    row.update(
        first_limit_crossing_kind=crossing.get("kind"),
        first_limit_crossing_t=crossing.get("t"),
        first_limit_crossing_joint=crossing.get("joint"),
    )
    for name in ("xi_max", "xi_min", "min_margin", "steady_state_error"):
        for signal, value in (metrics.get(name) or {}).items():
            row[f"{name}_{signal}"] = value
    for name in ("peak_torque", "peak_command", "peak_torque_raw"):
        for j, value in enumerate((metrics.get(name) or {}).get("all") or [], start=1):
            row[f"{name}_j{j}"] = value
    row["over_effort_limit"] = any(metrics.get("over_effort_limit") or [])
    for name in ("wall_time_s", "n_rhs", "n_steps", "n_rhs_rejected"):
        row[name] = metrics.get(name)
    return row


def run_variation(variation: Variation) -> dict:
    """Simulate one variation; any failure becomes the row's status and message.

    Returns:
        The row: ``run``, the overridden values, the metrics (`metrics_row`) or
        ``status = "error"`` with the exception as ``message``, ``run_wall_s`` [s] (load,
        build and simulation) and ``worker`` (host:pid).
    """
    from ..scenario import run_scenario

    start = time.perf_counter()
    row: dict = {"run": variation.index, **variation.overrides}
    try:
        with quiet():  # e.g. effort-limit warnings: they are columns of the row
            result = run_scenario(load_scenario(variation.source, variation.overrides))
        if variation.keep is not None:
            result.save(variation.keep)
        row.update(metrics_row(result.metrics))
    except Exception as exc:  # a failing run is a row, it never ends the sweep
        row.update(status="error", holds=False, message=f"{type(exc).__name__}: {exc}")
    row["run_wall_s"] = time.perf_counter() - start
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return row


def check_variations(variations: list[Variation]) -> list[dict]:
    """Parse every variation before any run: rows for the invalid ones.

    Raises:
        ScenarioError: When no variation is valid (e.g. an unknown key), with the first
            variation's message.
    """
    invalid, first = [], None
    for v in variations:
        try:
            load_scenario(v.source, v.overrides)
        except ScenarioError as exc:
            first = first or exc
            invalid.append(
                {
                    "run": v.index,
                    **v.overrides,
                    "status": "error",
                    "holds": False,
                    "message": f"ScenarioError: {exc}",
                }
            )
    if variations and len(invalid) == len(variations):
        raise first
    return invalid


def warm_worker() -> None:
    """Import the simulator in a fresh worker before its first run is timed."""
    import pp_pin.scenario  # noqa: F401


@contextlib.contextmanager
def one_blas_thread() -> Iterator[None]:
    """One BLAS/OpenMP thread in the workers spawned meanwhile (as dask does).

    Each run's linear algebra is tiny; with a multi-threaded BLAS per worker, two workers
    on two cores oversubscribe them and run slower than one. A value the user set wins.
    """
    names = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
    added = [n for n in names if n not in os.environ]
    os.environ.update(dict.fromkeys(added, "1"))
    try:
        yield
    finally:
        for name in added:
            os.environ.pop(name, None)


def run_local(variations: list[Variation], workers: int) -> Iterator[dict]:
    """Rows in completion order, from ``workers`` processes (spawned, not forked).

    A worker that dies costs only its run: a row with status ``"crashed"`` naming the
    signal (see `pp_pin._pool`).
    """
    with one_blas_thread():
        outcomes = imap_unordered(run_variation, variations, workers, warm_worker)
        with contextlib.closing(outcomes):
            for variation, outcome in outcomes:
                yield outcome if isinstance(outcome, dict) else _crash_row(variation, outcome)


def _crash_row(variation: Variation, crash: Crash) -> dict:
    return {
        "run": variation.index,
        **variation.overrides,
        "status": "crashed",
        "holds": False,
        "message": crash.describe(),
    }


SCHEDULER_ADDRESS = re.compile(r"((tcp|tls|ws|wss|ucx)://)?(\[[0-9A-Fa-f:.]+\]|[\w.-]+):(\d{1,5})")
"""A dask.distributed scheduler's address: [scheme://]host:port (an IPv6 host in brackets)."""


def check_scheduler(scheduler: str | None) -> None:
    """Fail before any run: ``scheduler`` is no address, or dask.distributed is missing."""
    if scheduler is None:
        return
    found = SCHEDULER_ADDRESS.fullmatch(scheduler)
    if scheduler != "local" and (found is None or not 0 < int(found.group(4)) < 65536):
        raise PPPinError(
            f"--scheduler {scheduler!r} is not a scheduler address: give tcp://HOST:PORT "
            "(e.g. tcp://127.0.0.1:8786, an IPv6 host in brackets) or 'local'"
        )
    try:
        import dask.distributed  # noqa: F401
    except ImportError as exc:
        raise PPPinError("--scheduler needs dask.distributed: pip install 'pp-pin[dask]'") from exc


def run_dask(variations: list[Variation], scheduler: str, workers: int) -> Iterator[dict]:
    """Rows in completion order, from a dask.distributed scheduler at ``scheduler``.

    ``scheduler = "local"`` starts a LocalCluster of ``workers`` single-threaded processes
    on 127.0.0.1 (no dashboard) for the duration of the sweep.
    """
    check_scheduler(scheduler)
    from dask.distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler == "local":
        cluster = LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
        )
    try:
        try:
            client = Client(cluster if cluster is not None else scheduler, timeout=10)
        except (OSError, TimeoutError) as exc:
            raise PPPinError(f"--scheduler {scheduler}: cannot connect ({exc})") from exc
        with client:
            # pure=False: two variations with equal overrides are still two runs
            futures = client.map(run_variation, variations, pure=False)
            by_key = {f.key: v for f, v in zip(futures, variations)}
            for future in as_completed(futures):
                yield _row_of(future, by_key[future.key])
    finally:
        if cluster is not None:
            cluster.close()


def _row_of(future, variation: Variation) -> dict:
    """The future's row; a worker that died (dask's KilledWorker) is a "crashed" row."""
    try:
        return future.result()
    except Exception as exc:
        return {
            "run": variation.index,
            **variation.overrides,
            "status": "crashed" if type(exc).__name__ == "KilledWorker" else "error",
            "holds": False,
            "message": f"{type(exc).__name__}: {exc}",
        }


def check_workers(workers: int | None) -> int:
    """The number of processes: ``workers``, or ``os.cpu_count()`` when None.

    Raises:
        SweepError: ``workers`` < 1.
    """
    workers = workers if workers is not None else os.cpu_count() or 1
    if workers < 1:
        raise SweepError(f"--workers: expected >= 1, got {workers}")
    return workers


def dispatch(
    variations: list[Variation], workers: int, scheduler: str | None = None
) -> Iterator[dict]:
    """The rows of valid ``variations`` in completion order (see `run_all`).

    Close the iterator to stop early: the runs not started are dropped and the workers
    stopped.
    """
    if not variations:
        return
    if scheduler is None:
        yield from run_local(variations, min(workers, len(variations)))
    else:
        yield from run_dask(variations, scheduler, workers)


def run_all(
    variations: list[Variation],
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Callable[[float], None] | None = None,
) -> list[dict]:
    """All rows, in run order; invalid variations are rows without being dispatched.

    Args:
        variations: The runs.
        workers: Local processes (default ``os.cpu_count()``); with ``scheduler="local"``
            the LocalCluster's workers.
        scheduler: None for local processes, ``"local"`` or a dask scheduler address.
        progress: Called with the number of finished runs.
    """
    workers = check_workers(workers)
    rows = check_variations(variations)
    bad = {r["run"] for r in rows}
    if progress is not None:
        progress(len(rows))
    stream = dispatch([v for v in variations if v.index not in bad], workers, scheduler)
    with contextlib.closing(stream):
        for row in stream:
            rows.append(row)
            if progress is not None:
                progress(len(rows))
    return sorted(rows, key=lambda r: r["run"])


RUNS_FOLDER = "runs"
"""The folder of a sweep's directory where ``--keep-results`` keeps each run's result."""


def keep_dir(out: Path, index: int) -> str:
    """Where run ``index`` keeps its result files under the sweep's output directory."""
    return str(out / RUNS_FOLDER / f"{index:04d}")
