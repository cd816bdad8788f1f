"""Sweeps: KEY=SPEC parsing, grids and seeded samples, failed runs as rows, the commands."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from pp_pin.exceptions import ScenarioError, SweepError
from pp_pin.sweep import (
    Sweep,
    Variation,
    grid,
    load_campaign,
    parse_parameter,
    plot_summary,
    random_samples,
    run_all,
    run_variation,
)
from pp_pin.sweep.runner import check_variations

HORIZON = "simulation.horizon=0.05"  # [s]: a few hundred ms of wall per run
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
Q0 = "[0.7853981633974483, 0.7849, 1.5707963267948966]"


def pp_pin(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "pp_pin.cli", *args], capture_output=True, text=True, timeout=300
    )


def read_csv(path: Path) -> list[dict]:
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


# --- KEY=SPEC ------------------------------------------------------------------------------


def test_values_are_toml_literals_and_arrays_keep_their_commas():
    p = parse_parameter("robot.q0=[0.1, 0.2, 0.3],[1,2,3]")
    assert p.values == ([0.1, 0.2, 0.3], [1, 2, 3])
    assert parse_parameter("contact.friction.law=none,coulomb").values == ("none", "coulomb")
    assert parse_parameter('a.b="x:y",2.5e3').values == ("x:y", 2500.0)


def test_grid_ranges_and_the_cartesian_product():
    k = parse_parameter("contact.normal_force.stiffness=500:50000:3:log")
    assert k.grid_values() == pytest.approx([500.0, 5000.0, 50000.0])
    mu = parse_parameter("contact.friction.mu=0:1:3")
    assert mu.grid_values() == [0.0, 0.5, 1.0]
    points = grid([k, mu])
    assert len(points) == 9
    assert points[1] == {"contact.normal_force.stiffness": 500.0, "contact.friction.mu": 0.5}


def test_random_samples_are_seeded_and_stay_in_their_ranges():
    params = [
        parse_parameter("contact.normal_force.stiffness=500:50000:log"),
        parse_parameter("contact.friction.mu=0:1"),
        parse_parameter("contact.friction.law=coulomb,viscous"),
    ]
    first, again = random_samples(params, 50, 7), random_samples(params, 50, 7)
    assert first == again
    assert first != random_samples(params, 50, 8)
    k = np.array([s["contact.normal_force.stiffness"] for s in first])
    mu = np.array([s["contact.friction.mu"] for s in first])
    assert np.all((k >= 500) & (k <= 50000)) and np.all((mu >= 0) & (mu <= 1))
    # log-uniform: about half the draws below the geometric midpoint 5000, not ~9 %
    assert 0.3 < np.mean(k < 5000) < 0.7
    assert {s["contact.friction.law"] for s in first} == {"coulomb", "viscous"}


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("mu", "--set 'mu': expected KEY=SPEC, e.g. contact.friction.mu=0,0.5,1"),
        ("a=1,,2", "--set 'a=1,,2': empty value in the list"),
        ("a=2:1", "--set a=2:1: expected lo <= hi, got 2 > 1"),
        ("a=0:1:log", "--set a=0:1:log: a log range needs lo > 0, got 0"),
        ("a=0:1:x5", "--set a=0:1:x5: the count N of lo:hi:N must be an integer >= 1"),
    ],
)
def test_bad_specs_say_what_is_valid(text, message):
    with pytest.raises(SweepError) as info:
        parse_parameter(text)
    assert str(info.value) == message


def test_a_range_needs_random_and_a_count_needs_a_grid():
    with pytest.raises(SweepError) as info:
        grid([parse_parameter("a=0:1")])
    assert str(info.value) == (
        "--set a: 0:1 is a range to sample (--random N); a grid needs values v1,v2,... "
        "or lo:hi:N[:log]"
    )
    with pytest.raises(SweepError) as info:
        random_samples([parse_parameter("a=0:1:4")], 2, 0)
    assert str(info.value) == (
        "--set a: lo:hi:N is a grid of N values; with --random give lo:hi or lo:hi:log"
    )
    with pytest.raises(SweepError, match=r"^--set a: given more than once$"):
        grid([parse_parameter("a=1"), parse_parameter("a=2")])


# --- runs and rows -------------------------------------------------------------------------


def test_a_run_is_a_row_of_its_metrics():
    row = run_variation(Variation(3, "paper", {"simulation.horizon": 0.05, "plant.payload": 0.1}))
    assert row["run"] == 3 and row["plant.payload"] == 0.1
    assert row["status"] == "finished" and row["holds"] is True and row["inside_envelope"]
    assert row["t_end"] == pytest.approx(0.05)
    for signal in ("x", "y", "f"):
        assert row[f"min_margin_{signal}"] > 0
    # the paper's envelopes' sides: e_x(0), e_y(0) < 0 bound ξ in (−1, 0), e_f(0) > 0 in (0, 1)
    assert -1 < row["xi_min_x"] < row["xi_max_x"] < 0 and -1 < row["xi_min_y"] < row["xi_max_y"] < 0
    assert 0 < row["xi_min_f"] < row["xi_max_f"] < 1
    assert row["min_margin_f"] == pytest.approx(min(row["xi_min_f"], 1 - row["xi_max_f"]))
    assert row["min_normal_force"] > 0 and row["contact_lost"] is False
    assert all(row[f"peak_torque_j{j}"] > 0 for j in (1, 2, 3))
    assert all(row[f"peak_torque_raw_j{j}"] > 0 for j in (1, 2, 3))  # the labelled diagnostic
    assert row["peak_command_j1"] == row["peak_torque_j1"]  # no drive compensation
    assert row["first_limit_crossing_kind"] is None
    assert row["first_violation_t"] is None and row["run_wall_s"] >= row["wall_time_s"] > 0


def test_holds_is_the_verdict_a_torque_the_drives_cannot_deliver_fails():
    """Every envelope holds, but the motor torque passes a 1 N m effort limit."""
    overrides = {
        "simulation.horizon": 0.05,
        "simulation.startup_window": 0.0,
        "actuators.effort_limit": 1.0,
    }
    row = run_variation(Variation(0, "paper", overrides))
    assert row["inside_envelope"] is True and row["contact_lost"] is False
    assert row["status"] == "effort_exceeded" and row["holds"] is False
    assert row["first_limit_crossing_kind"] == "effort"
    assert row["first_limit_crossing_t"] == pytest.approx(0.0, abs=1e-3)
    assert row["message"].startswith(f"joint '{row['first_limit_crossing_joint']}' torque |")


def test_a_failing_run_is_a_row_with_its_error():
    row = run_variation(Variation(0, "paper", {"robot.q0": [9.0, 0.7849, 1.5708]}))
    assert row["status"] == "error" and row["holds"] is False
    assert row["message"] == (
        "ScenarioError: robot.q0: joint 'turret_joint' = 9 is outside its limits "
        "[-3.14159, 3.14159]"
    )


def test_invalid_variations_are_rows_unless_all_are_invalid():
    mixed = [
        Variation(0, "paper", {"contact.normal_force.stiffness": -5.0}),
        Variation(1, "paper", {"contact.normal_force.stiffness": 5000.0}),
    ]
    rows = check_variations(mixed)
    assert rows == [
        {
            "run": 0,
            "contact.normal_force.stiffness": -5.0,
            "status": "error",
            "holds": False,
            "message": "ScenarioError: contact.normal_force.stiffness: must be > 0, got -5.0",
        }
    ]
    with pytest.raises(ScenarioError) as info:
        check_variations([Variation(0, "paper", {"contact.normal_force.stifness": 1.0})])
    assert str(info.value) == (
        "contact.normal_force.stifness: unknown key (did you mean 'stiffness'? valid here: "
        "exponent, law, stiffness)"
    )


def test_local_dask_cluster_gives_the_rows_of_the_process_pool():
    pytest.importorskip("dask.distributed")
    variations = Sweep(
        "paper",
        (parse_parameter("contact.friction.mu=0,1"),),
        fixed=(("simulation.horizon", 0.05),),
    ).variations()
    local = run_all(variations, workers=2)
    dask = run_all(variations, workers=2, scheduler="local")
    assert [r["run"] for r in dask] == [0, 1]
    for a, b in zip(local, dask):
        assert a["status"] == b["status"] == "finished"
        # dask pins BLAS to one thread in its workers: equal up to round-off, not bit for bit
        for key in ("t_end", "xi_max_f", "min_normal_force", "peak_torque_j2"):
            assert a[key] == pytest.approx(b[key], rel=1e-6), key


def test_summary_plot_of_one_and_of_several_keys(tmp_path):
    rng = np.random.default_rng(1)
    rows = [
        {
            "k": float(k),
            "law": law,
            "m": float(m),
            "status": "finished" if k < 3e4 else "error",
            "holds": bool(k < 1e4),
            "min_margin_f": float(k) / 1e5,
        }
        for k, law, m in zip(rng.uniform(500, 5e4, 12), ["a", "b"] * 6, rng.uniform(0.5, 2, 12))
    ]
    for keys in (["k"], ["k", "law", "m"]):
        path = plot_summary(rows, keys, tmp_path / f"{len(keys)}.png", "test", frozenset("k"))
        assert path.read_bytes()[:8] == PNG_MAGIC


# --- the command line ----------------------------------------------------------------------


def test_sweep_command_writes_table_plot_and_record(tmp_path):
    out = tmp_path / "sweep"
    done = pp_pin(
        "sweep", "paper", "--set", HORIZON, "--set", "contact.friction.mu=0,1",
        "--set", f"robot.q0={Q0},[9, 0.7849, 1.5708]", "--out", str(out), "--workers", "2",
    )  # fmt: skip
    assert done.returncode == 1, done.stderr  # some runs are errors (q0 outside its limits)
    summary = json.loads(done.stdout)
    assert {k: summary[k] for k in ("runs", "held", "failed", "errors")} == {
        "runs": 4, "held": 2, "failed": 0, "errors": 2,
    }  # fmt: skip
    rows = read_csv(out / "runs.csv")
    assert [r["run"] for r in rows] == ["0", "1", "2", "3"]
    assert [r["contact.friction.mu"] for r in rows] == ["0", "0", "1", "1"]
    assert [r["status"] for r in rows] == ["finished", "error"] * 2
    assert rows[1]["message"].startswith(
        "ScenarioError: robot.q0: joint 'turret_joint' = 9 is outside"
    )
    assert rows[0]["holds"] == "True" and float(rows[0]["t_end"]) == pytest.approx(0.05)
    assert (out / "summary.png").read_bytes()[:8] == PNG_MAGIC
    record = json.loads((out / "sweep.json").read_text())
    assert record["mode"] == "grid" and record["runs"] == 4 and record["errors"] == 2


def test_random_sweep_is_seeded_and_keeps_results(tmp_path):
    out = tmp_path / "random"
    spec = "contact.friction.mu=0:1"
    done = pp_pin(
        "sweep", "paper", "--set", HORIZON, "--set", spec, "--random", "3", "--seed", "11",
        "--out", str(out), "--workers", "2", "--keep-results",
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    expected = random_samples([parse_parameter(HORIZON), parse_parameter(spec)], 3, 11)
    rows = read_csv(out / "runs.csv")
    assert [float(r["contact.friction.mu"]) for r in rows] == [
        s["contact.friction.mu"] for s in expected
    ]
    for i in range(3):
        kept = json.loads((out / "runs" / f"{i:04d}" / "metrics.json").read_text())
        assert kept["status"] == rows[i]["status"]
        assert (out / "runs" / f"{i:04d}" / "result.npz").is_file()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ["--set", "contact.normal_force.stifness=1,2"],
            "contact.normal_force.stifness: unknown key (did you mean 'stiffness'? valid here: "
            "exponent, law, stiffness)",
        ),
        (
            ["--set", "contact.normal_force.stiffness=-5,abc"],
            "contact.normal_force.stiffness: must be > 0, got -5",
        ),
        (
            ["--set", "contact.friction.mu=0:1"],
            "--set contact.friction.mu: 0:1 is a range to sample (--random N); a grid needs "
            "values v1,v2,... or lo:hi:N[:log]",
        ),
        (
            ["--set", "contact.friction.mu=0", "--table", "runs.xlsx"],
            "--table runs.xlsx: the name must end in .csv or .parquet",
        ),
    ],
)
def test_sweep_errors_exit_2_with_the_message(tmp_path, args, message):
    done = pp_pin("sweep", "paper", *args, "--out", str(tmp_path / "out"))
    assert done.returncode == 2
    assert done.stdout == ""
    assert done.stderr == f"pp-pin: error: {message}\n"
    assert not (tmp_path / "out" / "runs.csv").exists()


def test_parquet_needs_pyarrow(tmp_path):
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        done = pp_pin(
            "sweep", "paper", "--set", HORIZON, "--out", str(tmp_path), "--table", "runs.parquet"
        )
        assert done.returncode == 2
        assert done.stderr == (
            "pp-pin: error: --table runs.parquet: writing Parquet needs pyarrow "
            "(pip install pyarrow), or give a name ending in .csv\n"
        )
    else:
        import pyarrow.parquet as pq

        done = pp_pin(
            "sweep", "paper", "--set", HORIZON, "--out", str(tmp_path), "--table", "runs.parquet"
        )
        assert done.returncode == 0, done.stderr
        assert pq.read_table(tmp_path / "runs.parquet").num_rows == 1


def test_bundled_campaign_and_its_command(tmp_path):
    campaign = load_campaign("robustness")
    assert campaign.scenario == "paper" and campaign.samples == 200 and campaign.seed == 2010
    keys = {p.key: p for p in campaign.parameters}
    assert (
        keys["contact.normal_force.stiffness"].low,
        keys["contact.normal_force.stiffness"].high,
    ) == (500, 50000)
    assert keys["contact.normal_force.stiffness"].log and not keys["contact.friction.mu"].log
    assert dict(campaign.fixed) == {"simulation.horizon": 2.0}
    out = tmp_path / "campaign"
    done = pp_pin(
        "campaign", "robustness", "--samples", "2", "--set", HORIZON, "--out", str(out),
        "--workers", "2",
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    rows = read_csv(out / "runs.csv")
    assert len(rows) == 2 and all(r["simulation.horizon"] == "0.05" for r in rows)
    first = campaign.variations()[0].overrides
    assert float(rows[0]["plant.payload"]) == first["plant.payload"]
    assert all(math.isfinite(float(r["min_margin_f"])) for r in rows)


def test_unknown_campaign_lists_the_bundled_ones(tmp_path):
    done = pp_pin("campaign", "robustnes", "--out", str(tmp_path))
    assert done.returncode == 2
    assert done.stderr == (
        "pp-pin: error: campaign 'robustnes' is neither a file nor bundled (robustness)\n"
    )
