import csv
import dataclasses
import subprocess
import sys

import numpy as np
import pytest

from pp_pin.comparison import (
    COLUMNS,
    compare,
    for_controller,
    with_stiffness_scale,
    write_markdown,
)
from pp_pin.exceptions import ScenarioError
from pp_pin.scenario import build, load_scenario


def _pp_pin(*args):
    return subprocess.run(
        [sys.executable, "-m", "pp_pin.cli", *args], capture_output=True, text=True, timeout=300
    )


def test_compare_command_writes_table_csv_and_plot(tmp_path):
    out = tmp_path / "cmp"
    done = _pp_pin("compare", "paper", "--horizon", "0.2", "--out", str(out))
    assert done.returncode == 0, done.stderr
    with (out / "comparison.csv").open() as stream:
        rows = list(csv.DictReader(stream))
    assert [r["controller"] for r in rows] == ["ppc", "pd_pi", "impedance"]
    assert [r["model_information"] for r in rows] == ["none", "gravity", "gravity"]
    assert all(r["status"] == "finished" and r["contact_lost"] == "False" for r in rows)
    for r in rows:
        assert float(r["t_end"]) == pytest.approx(0.2)
        # every controller starts from the same state: 0.2 m along the plane, e_f(0) = 2 N
        assert float(r["peak_position"]) == pytest.approx(0.2, rel=1e-6)
        assert float(r["peak_force"]) == pytest.approx(2.0, rel=1e-6)
        assert 0 < float(r["rms_position"]) < 0.2 and float(r["min_normal_force"]) > 0
    table = (out / "comparison.md").read_text().splitlines()
    body = [line for line in table if line.startswith("|")]
    assert len(body) == 5
    cells = {line.replace("\\|", "").count("|") for line in body}
    assert cells == {len(COLUMNS) + 1}  # no cell is split by an unescaped |
    assert (out / "comparison.png").stat().st_size > 10_000
    assert (out / "pd_pi" / "result.npz").is_file() and (out / "ppc" / "metrics.json").is_file()
    # the terminal gets the main columns, at most 80 characters wide
    assert max(len(line) for line in done.stdout.splitlines()) <= 80, done.stdout
    assert [line.split()[:2] for line in done.stdout.splitlines() if "finished" in line] == [
        ["ppc", "finished"],
        ["pd_pi", "finished"],
        ["impedance", "finished"],
    ]
    assert not (out / "comparison.json").exists()


def test_compare_writes_the_formats_asked_for(tmp_path):
    import json

    out = tmp_path / "cmp"
    done = _pp_pin("compare", "paper", "--horizon", "0.05", "--controllers", "ppc",
                   "--format", "json", "--out", str(out))  # fmt: skip
    assert done.returncode == 0, done.stderr
    rows = json.loads((out / "comparison.json").read_text())
    assert [r["controller"] for r in rows] == ["ppc"] and set(rows[0]) == {k for k, _ in COLUMNS}
    assert not (out / "comparison.md").exists() and not (out / "comparison.csv").exists()
    bad = _pp_pin("compare", "paper", "--format", "xml", "--out", str(out))
    assert bad.returncode == 2 and "expected formats among markdown, csv, json" in bad.stderr


def test_compare_command_rejects_an_unknown_controller(tmp_path):
    done = _pp_pin("compare", "paper", "--controllers", "ppc,lqr", "--out", str(tmp_path))
    assert done.returncode == 2
    message = "--controllers: 'lqr' is not one of ppc, pd_pi, impedance"
    assert done.stderr == f"pp-pin: error: {message}\n"
    assert not (tmp_path / "comparison.csv").exists()


def test_stiffness_scale(paper_scenario):
    stiffer = with_stiffness_scale(paper_scenario, 10.0)
    law, base = stiffer.contact.normal_law, paper_scenario.contact.normal_law
    assert law.stiffness_coefficient == 10 * base.stiffness_coefficient
    assert law.exponent == base.exponent
    setup = build(stiffer)  # the plane is placed again: f(0) stays 3 N at the same q0
    state = setup.dynamics.contact_state(stiffer.q0, stiffer.dq0)
    assert state.normal_force == pytest.approx(3.0)
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ScenarioError, match="--stiffness-scale must be finite and > 0"):
            with_stiffness_scale(paper_scenario, bad)


def test_ppc_needs_a_ppc_scenario(paper_scenario):
    baseline = for_controller(paper_scenario, "impedance")
    assert baseline.controller == "impedance"
    with pytest.raises(ScenarioError, match="the PPC takes its gains from the scenario"):
        for_controller(baseline, "ppc")


def test_compare_runs_the_same_initial_state(paper_scenario, tmp_path):
    simulation = dataclasses.replace(paper_scenario.simulation, horizon=0.05)
    scenario = dataclasses.replace(paper_scenario, simulation=simulation)
    runs = compare(scenario, ("pd_pi", "impedance"))
    starts = [result["q"][0] for _, result, _ in runs]
    np.testing.assert_array_equal(starts[0], starts[1])
    np.testing.assert_array_equal(starts[0], paper_scenario.q0)
    rows = [row for row, _, _ in runs]
    path = write_markdown(rows, tmp_path / "t.md")
    assert "| impedance | gravity | finished | 0.05 |" in path.read_text()


def test_the_docs_compare_commands_parse():
    """The commands that made the baselines page's tables are valid `pp-pin compare` lines."""
    import re
    from pathlib import Path

    from pp_pin.cli import parser

    page = (Path(__file__).parents[1] / "docs" / "baselines.md").read_text()
    block = re.search(r"<!-- compare-command -->\n```bash\n(.*?)\n```", page, re.DOTALL)
    lines = block.group(1).splitlines()
    scales = []
    for line in lines:
        words = line.split()
        assert words[:2] == ["pp-pin", "compare"]
        args = parser().parse_args(words[1:])
        assert args.controllers == "ppc,pd_pi,impedance" and args.horizon is None
        scales.append(args.stiffness_scale)
    assert scales == [1.0, 10.0]


def test_a_baseline_runs_without_the_drives_gravity_compensation():
    """A baseline adds the nominal g(q) itself: the drive's compensation would add it twice."""
    scenario = load_scenario("panda_1khz")
    assert scenario.actuators.gravity_compensation == "drive"
    for kind in ("pd_pi", "impedance"):
        baseline = for_controller(scenario, kind)
        assert baseline.controller == kind
        assert baseline.actuators.gravity_compensation == "none"
        # the drives' limits stay as they were
        np.testing.assert_equal(baseline.actuators.effort_limit, scenario.actuators.effort_limit)
