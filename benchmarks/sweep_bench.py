"""Speed-up of 2 local sweep workers over 1, and the same sweep on a local dask cluster.

The sweep: the paper scenario over a grid of friction coefficients (every run the same
length). Each timed sweep includes starting its own worker processes (spawned: importing
pp_pin, paid once per worker, in parallel for 2 workers); one untimed run first warms the
file cache.

Usage: ``python benchmarks/sweep_bench.py [--quick] [--runs N] [--horizon H]``
(``--quick``: 4 runs of 0.02 s).
"""

import argparse
import math
import os
import time

from pp_pin.sweep import Sweep, parse_parameter, run_all


def timed(variations, workers, scheduler=None):
    start = time.perf_counter()
    rows = run_all(variations, workers=workers, scheduler=scheduler)
    return time.perf_counter() - start, rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="4 runs of 0.02 s")
    parser.add_argument("--runs", type=int, default=16, help="runs in the sweep")
    parser.add_argument("--horizon", type=float, default=2.0, help="simulated time per run [s]")
    args = parser.parse_args()
    runs, horizon = (4, 0.02) if args.quick else (args.runs, args.horizon)
    sweep = Sweep(
        "paper",
        (parse_parameter(f"contact.friction.mu=0:1:{runs}"),),
        fixed=(("simulation.horizon", horizon),),
    )
    variations = sweep.variations()
    timed(variations[:1], 1)  # warms the file cache; not timed
    one, rows = timed(variations, 1)
    two, _ = timed(variations, 2)
    per_run = sum(r["run_wall_s"] for r in rows) / len(rows)
    statuses = sorted({r["status"] for r in rows})
    print(
        f"sweep of {runs} runs (paper, {horizon:g} s each, {per_run:.2f} s wall per run): "
        f"1 worker {one:.2f} s | 2 workers {two:.2f} s | speed-up {one / two:.2f}x "
        f"({os.cpu_count()} cores; statuses {', '.join(statuses)})"
    )
    try:
        import dask.distributed  # noqa: F401
    except ImportError:
        print("local dask cluster: skipped (pip install 'pp-pin[dask]')")
        return
    on_dask, dask_rows = timed(variations, 2, "local")
    same = all(
        a["status"] == b["status"] and math.isclose(a["xi_max_f"], b["xi_max_f"], rel_tol=1e-6)
        for a, b in zip(rows, dask_rows)
    )
    print(
        f"local dask cluster (2 workers): {on_dask:.2f} s for {len(dask_rows)} runs, "
        f"cluster start included; same results as the process pool (to 1e-6): {same}"
    )


if __name__ == "__main__":
    main()
