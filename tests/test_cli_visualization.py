"""``pp-pin view`` and ``pp-pin export-html`` as subprocesses."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

HORIZON = 0.1  # [s]


def pp_pin(*args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "pp_pin.cli", *args], capture_output=True, text=True, timeout=timeout
    )


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli_viz") / "paper"
    done = pp_pin("run", "paper", "--out", str(out), "--horizon", str(HORIZON), "--no-figures")
    assert done.returncode == 0, done.stderr
    return out


def test_run_writes_the_scenario_as_run(result):
    """scenario.toml is the bundled file's data with the --horizon override applied."""
    import tomllib

    from pp_pin._resources import scenario_dir

    written = tomllib.loads((result / "scenario.toml").read_text())
    bundled = tomllib.loads((scenario_dir() / "paper.toml").read_text())
    assert written["simulation"].pop("horizon") == HORIZON
    assert bundled["simulation"].pop("horizon") == 4.0
    assert written == bundled


def test_a_replay_puts_the_plane_where_the_run_had_it(tmp_path):
    """--set on the plane's initial force moves the plane; the replay rebuilds that plane."""
    from pp_pin.scenario import build, load_scenario
    from pp_pin.visualization import load_replay

    out = tmp_path / "stiff"
    done = pp_pin(
        "run", "paper", "--out", str(out), "--horizon", "0.05", "--no-figures",
        "--set", "contact.plane.initial_force=4.0",
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    ran = build(load_scenario("paper", {"contact.plane.initial_force": 4.0})).plane
    default = build(load_scenario("paper")).plane
    assert abs(ran.point[2] - default.point[2]) > 1e-3  # the override moved the plane
    replayed = load_replay(out, "collision").plane
    np.testing.assert_array_equal(replayed.point, ran.point)
    np.testing.assert_array_equal(replayed.normal, ran.normal)


def test_export_html(result, tmp_path):
    out = tmp_path / "sub" / "replay.html"
    done = pp_pin("export-html", str(result), "-o", str(out), "--fps", "20")
    assert done.returncode == 0, done.stderr
    assert done.stdout == ""
    size = out.stat().st_size
    assert done.stderr == f"wrote {out} ({size / 1e6:.2f} MB)\n"
    text = out.read_text()
    assert text.startswith("<!DOCTYPE html>") and "MeshCat.Viewer" in text


def test_view_serves_then_exits_and_stops_its_server(result):
    done = pp_pin("view", str(result), "--duration", "1")
    assert done.returncode == 0, done.stderr
    (url,) = done.stdout.split()
    assert url.startswith("http://127.0.0.1:") and url.endswith("/static/")
    port = url.split(":")[2].split("/")[0]
    listening = subprocess.run(["ss", "-ltnH", f"sport = :{port}"], capture_output=True, text=True)
    if listening.returncode == 0:
        assert listening.stdout.strip() == "", "the meshcat server outlived `pp-pin view`"
    assert orphaned_bridges() == [], "a meshcat server process is left"


def orphaned_bridges() -> list:
    """meshcat server processes whose parent is gone (adopted by init): left behind.

    Those of tests running in parallel still have their parent, and are not counted.
    """
    psutil = pytest.importorskip("psutil")
    return [
        process.pid
        for process in psutil.process_iter(["cmdline", "ppid"])
        if "pp_pin.visualization._bridge" in " ".join(process.info["cmdline"] or [])
        and process.info["ppid"] == 1
    ]


@pytest.mark.parametrize("command", [["view"], ["export-html", "-o", "x.html"]])
def test_missing_result_directory(command, tmp_path):
    missing = tmp_path / "nothing"
    done = pp_pin(command[0], str(missing), *command[1:])
    assert done.returncode == 2
    assert done.stdout == ""
    assert done.stderr == (
        f"pp-pin: error: {missing} is not a directory (write one with `pp-pin run`)\n"
    )


def test_result_without_scenario_copy(result, tmp_path):
    from pp_pin.simulation import SimulationResult

    copy = tmp_path / "old"
    loaded = SimulationResult.load(result)
    loaded.scenario = None  # a result made in Python: no scenario to copy
    loaded.save(copy)
    done = pp_pin("export-html", str(copy), "-o", str(tmp_path / "x.html"))
    assert done.returncode == 2
    assert done.stderr == (
        f"pp-pin: error: {copy} holds no scenario.toml (write one with `pp-pin run`)\n"
    )
    assert not (tmp_path / "x.html").exists()


def test_bad_fps(result):
    done = pp_pin("export-html", str(result), "-o", "x.html", "--fps", "0")
    assert done.returncode == 2
    assert "argument --fps: expected a finite number > 0 and <= 1000, got 0" in done.stderr
