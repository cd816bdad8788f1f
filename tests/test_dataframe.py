"""`SimulationResult.to_dataframe` (`pp_pin.simulation.dataframe`): one column per signal."""

from __future__ import annotations

import builtins
import dataclasses

import numpy as np
import pytest

from pp_pin.scenario import load_scenario, run_scenario


@pytest.fixture(scope="module")
def result():
    scenario = load_scenario("paper")
    short = dataclasses.replace(scenario.simulation, horizon=0.02, startup_window=0.0)
    return run_scenario(dataclasses.replace(scenario, simulation=short))


def test_one_column_per_error_joint_and_signal(result):
    pytest.importorskip("pandas")
    table = result.to_dataframe()
    a = result.arrays
    assert table.index.name == "t" and np.array_equal(table.index, a["t"])
    for name in ("e", "rho", "xi", "lower", "upper"):
        for i, error in enumerate(result.metrics["errors"]):  # x, y, f
            np.testing.assert_array_equal(table[f"{name}[{error}]"], a[name][:, i])
    for i in range(3):
        np.testing.assert_array_equal(table[f"q[{i}]"], a["q"][:, i])
        np.testing.assert_array_equal(table[f"u[{i}]"], a["u"][:, i])
    np.testing.assert_array_equal(table["p[z]"], a["p"][:, 2])
    np.testing.assert_array_equal(table["f"], a["f"].ravel())
    assert not [c for c in table.columns if c.startswith(("step_", "consistent_"))]


def test_joint_names_name_the_joint_columns(result):
    pytest.importorskip("pandas")
    names = ["turret_joint", "shoulder_joint", "elbow_joint"]
    table = result.to_dataframe(names)
    assert {"q[turret_joint]", "dq[elbow_joint]", "u_command[shoulder_joint]"} <= set(table)
    with pytest.raises(ValueError, match="joint_names must have 3 names, one per joint, got 1"):
        result.to_dataframe(["one"])


def test_without_pandas_the_error_names_the_extra(result, monkeypatch):
    real_import = builtins.__import__

    def no_pandas(name, *args, **kwargs):
        if name == "pandas":
            raise ImportError("No module named 'pandas'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_pandas)
    with pytest.raises(ImportError, match=r"pip install 'pp-pin\[examples\]'"):
        result.to_dataframe()
