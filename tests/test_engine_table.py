"""scripts/engine_table.py: the README's two-engine table is what its runs wrote."""

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
SCRIPT = REPO / "scripts" / "engine_table.py"


def script():
    spec = importlib.util.spec_from_file_location("engine_table", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_readme_quotes_the_table_its_script_wrote():
    done = subprocess.run([sys.executable, str(SCRIPT), "--check"], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr


def test_every_bundled_sampled_scenario_is_in_the_table_on_both_engines():
    table = json.loads((REPO / "docs" / "engine_table.json").read_text())
    assert set(table) == set(script().sampled_scenarios())
    for runs in table.values():
        assert set(runs) == set(script().ENGINES)


def test_the_check_finds_a_changed_number(tmp_path, monkeypatch):
    module = script()
    table = json.loads(module.TABLE.read_text())
    name = sorted(table)[0]
    table[name]["mujoco"]["min_force"] += 1.0
    changed = tmp_path / "engine_table.json"
    changed.write_text(json.dumps(table))
    monkeypatch.setattr(module, "TABLE", changed)
    assert module.check() == ["README.md's engine table differs from the JSON's"]


def test_smoothness_is_read_from_the_metrics_when_they_hold_it():
    module = script()
    assert module.smoothness({}) == "—"
    assert module.smoothness({"smoothness": {"checked": False}}) == "—"
    figures = {
        "checked": True,
        "joints": ["a", "b"],
        "max_reversal_share": [0.02, 0.25],
        "peak_rate": [900.0, 120.0],
    }
    assert module.smoothness({"smoothness": figures}) == "25% reversals (b), 900 N m/s"


@pytest.mark.slow
def test_a_row_is_what_a_run_gives_now():
    """panda_1khz on MuJoCo again: the same verdict, errors and forces (not the wall time)."""
    module = script()
    table = json.loads(module.TABLE.read_text())
    now = module.run(["panda_1khz"])["panda_1khz"]["mujoco"]
    written = table["panda_1khz"]["mujoco"]
    assert now["status"] == written["status"]
    for key in ("t_end", "min_force", "peak_torque"):
        assert now[key] == pytest.approx(written[key], rel=1e-9), key
    assert now["peak_error"] == pytest.approx(written["peak_error"], rel=1e-9)
