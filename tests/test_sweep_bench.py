import re
import subprocess
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parent.parent / "benchmarks" / "sweep_bench.py"


def test_sweep_bench_prints_the_speed_up_and_the_dask_time():
    pytest.importorskip("dask.distributed")
    out = subprocess.run(
        [sys.executable, str(BENCH), "--quick"],
        capture_output=True,
        text=True,
        check=True,
        timeout=300,
    ).stdout
    lines = out.strip().splitlines()
    assert len(lines) == 2, out
    assert re.fullmatch(
        r"sweep of 4 runs \(paper, 0\.05 s each, [\d.]+ s wall per run\): 1 worker [\d.]+ s \| "
        r"2 workers [\d.]+ s \| speed-up [\d.]+x \(\d+ cores; statuses finished\)",
        lines[0],
    ), lines[0]
    assert re.fullmatch(
        r"local dask cluster \(2 workers\): [\d.]+ s for 4 runs, cluster start included; "
        r"same results as the process pool \(to 1e-6\): True",
        lines[1],
    ), lines[1]
