"""The controller fed a log of measurements, as recorded on a real robot.

A log is a CSV with one row per sample: ``t`` [s], ``q1..qn`` [rad], ``dq1..dqn`` [rad/s],
``f`` [N] (and here the torque ``u1..un`` [N m] the controller commanded). This script makes
such a log from a short simulation of the paper's scenario, then reads it back as it would a
robot's, runs the controller on every row and checks that it commands the logged torques:
the controller needs nothing but the measurements to be evaluated offline.

    python examples/replay_log.py [--quick] [--log FILE]
"""

from __future__ import annotations

import argparse
import csv
import tempfile
from pathlib import Path

import numpy as np

from pp_pin.scenario import build, load_scenario


def write_log(path: Path, horizon: float) -> None:
    """Simulate the paper's scenario and write its measurements as a robot's log."""
    scenario = load_scenario("paper", {"simulation.horizon": horizon})
    result = build(scenario).simulator.run(scenario.q0, scenario.dq0)
    n = result["q"].shape[1]
    header = ["t", *(f"q{i}" for i in range(n)), *(f"dq{i}" for i in range(n)), "f"]
    header += [f"u{i}" for i in range(n)]
    with path.open("w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(header)
        columns = (result["t"][:, None], result["q"], result["dq"], result["f"][:, None])
        # u_raw: the controller's output (27)-(28) at the recorded states (u is the motor torque)
        for row in np.hstack([*columns, result["u_raw"]]):
            writer.writerow([repr(float(v)) for v in row])


def replay(path: Path) -> float:
    """Run the controller on the log; returns the largest difference to the logged torque."""
    rows = np.loadtxt(path, delimiter=",", skiprows=1)
    n = (rows.shape[1] - 2) // 3
    t, q, dq, f, u_logged = rows[:, 0], rows[:, 1 : 1 + n], rows[:, 1 + n : 1 + 2 * n], \
        rows[:, 1 + 2 * n], rows[:, 2 + 2 * n :]  # fmt: skip
    controller = build(load_scenario("paper")).controller
    controller.reset(q[0], dq[0], f[0], horizon=float(t[-1]))
    u = np.array([controller.torque(*sample) for sample in zip(t, q, dq, f)])
    return float(np.max(np.abs(u - u_logged)))


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a 0.05 s log instead of 0.5 s")
    parser.add_argument("--log", type=Path, help="replay this log instead of making one")
    args = parser.parse_args()
    log = args.log
    if log is None:
        log = Path(tempfile.mkdtemp()) / "measurements.csv"
        write_log(log, 0.05 if args.quick else 0.5)
    difference = replay(log)
    print(f"{log}: largest |u - u_logged| = {difference:.3g} N m")
    assert difference < 1e-6, "the controller did not reproduce the logged torques"
