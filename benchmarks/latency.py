"""The time to a first result: `pp-pin --help`, `check`, `run paper` with and without figures.

Each command runs as a user runs it (a fresh ``pp-pin`` process) ``--repeat`` times; the
median wall time is printed next to its goal, with the median CPU time of the process
(user + system, which the machine's load moves much less than the wall time) and the
machine's load. ``python -X importtime`` says where a start-up's time goes.

``--against PYTHON`` measures a second installation (another virtual environment's
interpreter, e.g. of an older commit) in the same run, its runs interleaved with this one's
so that both see the same load, and prints this one's wall and CPU time as ratios of it.

    python benchmarks/latency.py [--repeat N] [--quick] [--against PYTHON]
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


def run_once(python: str, args: list[str]) -> tuple[float, float]:
    """Wall and CPU time [s] of one fresh ``pp-pin ARGS`` process run by ``python``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run([python, "-m", "pp_pin.cli", *args], check=True, capture_output=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime


def measure(pythons: list[str], args: list[str], repeat: int) -> list[tuple[float, float]]:
    """Median wall and CPU time [s] of ``pp-pin ARGS`` for each of ``pythons``, interleaved."""
    times: list[list[tuple[float, float]]] = [[] for _ in pythons]
    for _ in range(repeat):
        for python, samples in zip(pythons, times):
            samples.append(run_once(python, args))
    return [
        (statistics.median(w for w, _ in samples), statistics.median(c for _, c in samples))
        for samples in times
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="runs of each command (5)")
    parser.add_argument("--quick", action="store_true", help="one run each, a 0.2 s paper run")
    parser.add_argument(
        "--against", metavar="PYTHON", help="an interpreter of another pp-pin installation"
    )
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
    pythons = [sys.executable] + ([args.against] if args.against else [])
    for name, command, goal in cases:
        (wall, cpu), *other = measure(pythons, command, repeat)
        line = f"{name}: {wall:.2f} s wall (goal < {goal:g} s), {cpu:.2f} s CPU"
        for other_wall, other_cpu in other:
            line += (
                f"; against {other_wall:.2f} s wall, {other_cpu:.2f} s CPU: "
                f"ratio {wall / other_wall:.2f} wall, {cpu / other_cpu:.2f} CPU"
            )
        print(line)


if __name__ == "__main__":
    main()
