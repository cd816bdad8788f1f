"""The ``pp-pin`` command line (short horizons: a few seconds in all).

Runs that write files, the console script and what a pipe sees run as a subprocess; usage
errors, help and listings run in this process (`in_process`): the same `main`, without
paying a Python start-up each.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from result_files import ARRAYS, METRICS

from pp_pin._resources import scenario_dir
from pp_pin.cli import parser
from pp_pin.scenario import list_scenarios

HORIZON = 0.05  # [s]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
CONSOLE_SCRIPT = Path(sys.executable).parent / "pp-pin"


def pp_pin(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "pp_pin.cli", *args],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=cwd,
    )


def in_process(capsys, *args: str) -> subprocess.CompletedProcess:
    """``pp-pin ARGS`` through `pp_pin.cli.main` in this process, as a finished process."""
    from pp_pin.cli import main

    capsys.readouterr()
    try:
        code = main(list(args))
    except SystemExit as exited:  # argparse: usage errors and --help
        code = exited.code
    out = capsys.readouterr()
    return subprocess.CompletedProcess(list(args), code, out.out, out.err)


def subcommands() -> list[str]:
    actions = [a for a in parser()._actions if isinstance(a, argparse._SubParsersAction)]
    assert len(actions) == 1
    return list(actions[0].choices)


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory):
    """``pp-pin run paper`` over a short horizon, without figures."""
    out = tmp_path_factory.mktemp("run") / "paper"
    done = pp_pin("run", "paper", "--out", str(out), "--horizon", str(HORIZON), "--no-figures")
    assert done.returncode == 0, done.stderr
    pngs = sorted(p.name for p in out.glob("*.png"))
    return done, out, pngs


# --- list ------------------------------------------------------------------------------------


def test_list_prints_the_bundled_scenarios(capsys):
    done = in_process(capsys, "list")
    assert done.returncode == 0, done.stderr
    names = [line.split()[0] for line in done.stdout.splitlines()]
    assert "paper" in names
    assert names == list_scenarios()
    assert done.stderr == ""


def test_console_script():
    assert CONSOLE_SCRIPT.is_file(), f"{CONSOLE_SCRIPT} is not installed"
    done = subprocess.run(
        [str(CONSOLE_SCRIPT), "list"], capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout == pp_pin("list").stdout
    assert "paper" in done.stdout.split()


# --- run -------------------------------------------------------------------------------------


def test_run_writes_result_and_metrics(paper_run):
    done, out, pngs = paper_run
    assert (out / "result.npz").is_file()
    assert (out / "metrics.json").is_file()
    assert pngs == []  # --no-figures
    assert done.stderr.splitlines()[-1] == f"wrote {out}"
    summary = json.loads(done.stdout)
    metrics = json.loads((out / "metrics.json").read_text())
    assert {k: metrics[k] for k in summary} == summary


def test_run_metrics(paper_run):
    _, out, _ = paper_run
    metrics = json.loads((out / "metrics.json").read_text())
    assert set(METRICS) <= set(metrics), sorted(set(METRICS) - set(metrics))
    assert metrics["status"] == "finished"
    assert metrics["t_end"] == pytest.approx(HORIZON)
    assert metrics["inside_envelope"] is True
    assert metrics["first_violation"] is None
    assert metrics["contact_lost"] is False
    assert metrics["min_normal_force"] > 0
    assert metrics["n_rhs"] > 0
    assert isinstance(metrics["wall_time_s"], float)  # a number, never compared to a clock
    with np.load(out / "result.npz") as data:
        t, u_raw = data["t"], data["u_raw"]
        consistent_t, consistent_u = data["consistent_t"], data["consistent_u"]
    # the peaks are those of the written torques, over the whole run and after 50 ms: the motor
    # torque at every accepted step, the raw output of (27)-(28) on the output grid
    for name, times, torques in (
        ("peak_torque", consistent_t, consistent_u),
        ("peak_torque_raw", t, u_raw),
    ):
        peak = metrics[name]
        assert set(peak) == {"all", "after_0.05s"}, peak
        np.testing.assert_allclose(peak["all"], np.abs(torques).max(axis=0), rtol=1e-12)
        late = np.abs(torques[times >= 0.05]).max(axis=0)
        np.testing.assert_allclose(peak["after_0.05s"], late, rtol=1e-12)
        assert np.any(np.array(peak["all"]) > late)  # the start-up spike is in "all" only
    assert set(metrics["steady_state_error"]) == set(metrics["errors"])


def test_run_arrays(paper_run):
    _, out, _ = paper_run
    metrics = json.loads((out / "metrics.json").read_text())
    with np.load(out / "result.npz") as data:
        missing = set(ARRAYS) - set(data.files)
        assert not missing, sorted(missing)
        arrays = {k: data[k] for k in ARRAYS}
    n = arrays["t"].shape[0]
    assert n > 1
    assert {k: a.shape[0] for k, a in arrays.items()} == dict.fromkeys(ARRAYS, n)
    assert arrays["t"][0] == 0.0
    assert arrays["t"][-1] == pytest.approx(HORIZON)
    assert np.all(np.diff(arrays["t"]) > 0)
    nq = arrays["q"].shape[1]
    assert arrays["dq"].shape == arrays["u"].shape == (n, nq)
    assert arrays["p"].shape == arrays["p_d"].shape == (n, 3)
    names = metrics["errors"]
    assert len(names) == len(set(names)) > 0
    for key in ("e", "rho", "xi"):
        assert arrays[key].shape == (n, len(names)), key
    assert np.all(np.isfinite(arrays["xi"]))


def test_run_unknown_scenario(tmp_path, capsys):
    done = in_process(capsys, "run", "no_such_scenario", "--out", str(tmp_path / "out"))
    assert done.returncode == 2
    assert done.stdout == ""
    assert done.stderr == (
        "pp-pin: error: scenario 'no_such_scenario' is neither a file nor a bundled scenario "
        f"({', '.join(list_scenarios())})\n"
    )
    assert not (tmp_path / "out").exists()


def test_run_malformed_scenario_names_the_key(tmp_path, capsys):
    text = (scenario_dir() / "paper.toml").read_text()
    assert "\n[controller]\n" in text
    scenario = tmp_path / "typo.toml"
    scenario.write_text(text.replace("\n[controller]\n", "\n[controller]\ngain_typo = 1.0\n"))
    done = in_process(capsys, "run", str(scenario), "--out", str(tmp_path / "out"), "--no-figures")
    assert done.returncode == 2
    assert done.stdout == ""
    assert done.stderr == (
        "pp-pin: error: controller.gain_typo: unknown key "
        "(valid here: alpha, beta, damping, force_rate_floor, jacobian_damping, "
        "saturation_margin, type, zeta_f, zeta_r)\n"
    )


def test_run_writes_no_progress_into_a_log(paper_run):
    done, out, _ = paper_run  # stderr is a pipe here, as in CI or `2> log`
    assert done.stderr == f"wrote {out}\n"


def test_run_a_users_file_with_a_piecewise_force(tmp_path):
    text = (scenario_dir() / "paper.toml").read_text()
    start, end = text.index("[task.force]"), text.index("# Each envelope")
    piecewise = (
        '[task.force]\ntype = "piecewise"\ntimes = [0.0, 0.2, 0.5]  # [s]\n'
        "values = [1.0, 1.0, 3.0]  # [N]\n\n"
    )
    scenario = tmp_path / "mine.toml"
    scenario.write_text(text[:start] + piecewise + text[end:])
    out = tmp_path / "out"
    done = pp_pin("run", str(scenario), "--out", str(out), "--horizon", "0.3", "--no-figures")
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["status"] == "finished"
    with np.load(out / "result.npz") as data:
        t, f_d = data["t"], data["f_d"].ravel()
    np.testing.assert_array_equal(f_d[t <= 0.2], 1.0)  # the hold
    ramp = t > 0.2
    assert ramp.sum() == 100
    assert np.all(np.diff(f_d[ramp]) > 0) and np.all((f_d[ramp] > 1.0) & (f_d[ramp] < 3.0))


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ["run", "paper", "--out", "x", "--horizon", "soon"],
            "argument --horizon: expected a duration > 0 s, in seconds or with a unit (e.g. "
            "1e-3, 1ms, 500us, 2s), got 'soon'",
        ),
        (["run", "paper"], "the following arguments are required: --out"),
        (["list", "paper"], "unrecognized arguments: paper"),
        (["plot"], "the following arguments are required: result"),
        (["fly"], "argument command: invalid choice: 'fly'"),
    ],
)
def test_usage_errors_go_to_stderr_with_exit_2(args, message, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    done = in_process(capsys, *args)
    assert done.returncode == 2
    assert done.stdout == ""
    assert done.stderr.startswith("usage: pp-pin") and message in done.stderr, done.stderr
    assert list(tmp_path.iterdir()) == []


# --- plot ------------------------------------------------------------------------------------


def test_plot_writes_the_figures(paper_run, tmp_path):
    _, out, _ = paper_run
    result = tmp_path / "result"
    shutil.copytree(out, result)
    done = pp_pin("plot", str(result))
    assert done.returncode == 0, done.stderr
    written = [Path(line) for line in done.stdout.splitlines()]
    assert sorted(written) == sorted(result.glob("*.png"))
    # the paper's Figs 4-7
    assert sorted(p.name.split("_")[0] for p in written) == ["fig4", "fig5", "fig6", "fig7"]
    for path in written:
        assert path.read_bytes()[:8] == PNG_MAGIC, path


def test_plot_empty_directory(tmp_path, capsys):
    done = in_process(capsys, "plot", str(tmp_path))
    assert done.returncode == 2
    assert done.stdout == ""
    assert done.stderr == (
        f"pp-pin: error: {tmp_path} holds no result.npz (write one with `pp-pin run`)\n"
    )


# --- help ------------------------------------------------------------------------------------


def test_top_level_help(capsys):
    done = in_process(capsys, "--help")
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("usage: pp-pin")
    for command in subcommands():
        assert command in done.stdout


# the subcommands whose --help is tested
HELPED = (
    "run list robot check plot compare view export-html sweep campaign advise schema tune "
    "deploy twin"
).split()


@pytest.mark.parametrize("command", HELPED)
def test_subcommand_help(command, capsys):
    done = in_process(capsys, command, "--help")
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith(f"usage: pp-pin {command}")


def test_every_subcommand_has_a_help_test():
    assert sorted(subcommands()) == sorted(HELPED)


def test_no_command_is_a_usage_error(capsys):
    done = in_process(capsys)
    assert done.returncode == 2
    assert done.stdout == ""
    assert "usage: pp-pin" in done.stderr
