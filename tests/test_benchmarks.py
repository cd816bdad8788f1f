import subprocess
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parent.parent / "benchmarks" / "bench.py"


def test_bench_prints_costs_next_to_their_floors():
    out = subprocess.run(
        [sys.executable, str(BENCH), "--quick"],
        capture_output=True,
        text=True,
        check=True,
        timeout=300,
    ).stdout
    lines = out.strip().splitlines()
    assert [line.split("  ")[0] for line in lines[:4]] == [
        "paper arm: controller step (Eqs. 16-28)",
        "paper arm: closed-loop right-hand side",
        "Panda 6-D task: controller step (Eqs. 16-28)",
        "Panda 6-D task: closed-loop right-hand side",
    ]
    assert all(" us | " in line and "ratio" in line and "goal <=" in line for line in lines[:4])
    assert lines[4].startswith("paper run 0-0.2 s:") and "status finished" in lines[4]
    assert (
        lines[5].startswith("result files of the paper run:") and "per simulated second" in lines[5]
    )
    assert lines[6].startswith("paper arm sampled at 1000 Hz (paper_sampled) 0-0.2 s:")
    assert lines[7].startswith("Panda sampled at 1000 Hz (panda_1khz) 0-0.2 s:")
    assert all("real-time factor" in line and "status " in line for line in lines[6:8])
    assert lines[8].startswith("panda_1khz on pinocchio 0-0.2 s:")
    assert lines[9].startswith("panda_1khz on mujoco    0-0.2 s:") and "goal >= 20x" in lines[9]
    assert lines[10].startswith("MuJoCo / Pinocchio speed:")
    assert lines[11].startswith("sweep worker (one paper run of 0.2 s, finished): peak resident")
    assert lines[12].startswith("this process: peak resident size")


@pytest.mark.slow
def test_latency_prints_each_command_next_to_its_goal():
    script = BENCH.parent / "latency.py"
    out = subprocess.run(
        [sys.executable, str(script), "--quick"], capture_output=True, text=True, check=True
    ).stdout.splitlines()
    assert out[0].startswith("load average ")
    assert [line.split(":")[0] for line in out[1:]] == [
        "pp-pin --help",
        "pp-pin check paper",
        "pp-pin run paper --no-figures",
        "pp-pin run paper (with figures)",
    ]
    assert all(" s wall (goal < " in line and " s CPU" in line for line in out[1:])
