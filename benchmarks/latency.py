"""The time to a first result: `pp-pin --help`, `check`, `run paper` with and without figures.

Each command runs as a user runs it (a fresh ``pp-pin`` process) ``--repeat`` times; the
median wall time is printed next to its goal, with the median CPU time of the process
(user + system, which the machine's load moves much less than the wall time) and the
machine's load. ``python -X importtime`` says where a start-up's time goes.

    python benchmarks/latency.py [--repeat N] [--quick]
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PP_PIN = [sys.executable, "-m", "pp_pin.cli"]


def measure(args: list[str], repeat: int) -> tuple[float, float]:
    """Median wall and CPU time [s] of ``pp-pin ARGS`` over ``repeat`` fresh processes."""
    walls, cpus = [], []
    for _ in range(repeat):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        subprocess.run([*PP_PIN, *args], check=True, capture_output=True)
        walls.append(time.perf_counter() - start)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpus.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
    return statistics.median(walls), statistics.median(cpus)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="runs of each command (5)")
    parser.add_argument("--quick", action="store_true", help="one run each, a 0.2 s paper run")
    args = parser.parse_args()
    repeat = 1 if args.quick else args.repeat
    out = Path(tempfile.mkdtemp())
    horizon = ["--horizon", "0.2"] if args.quick else []
    cases = [
        ("pp-pin --help", ["--help"], 0.3),
        ("pp-pin check paper", ["check", "paper", "--brief"], 1.0),
        ("pp-pin run paper --no-figures", ["run", "paper", "--out", str(out / "a"),
                                           "--no-figures", *horizon], 1.0),
        ("pp-pin run paper (with figures)", ["run", "paper", "--out", str(out / "b"),
                                             *horizon], 2.0),
    ]  # fmt: skip
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; {repeat} runs each")
    for name, command, goal in cases:
        wall, cpu = measure(command, repeat)
        print(f"{name}: {wall:.2f} s wall (goal < {goal:g} s), {cpu:.2f} s CPU")


if __name__ == "__main__":
    main()
