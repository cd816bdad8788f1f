"""Commands that share a folder, fail half-way or are refused: nothing another wrote is lost.

One test (or a few) per root cause: A, a command writing into a folder of another kind or
over a file edited since pp-pin wrote it; B, a failed command leaves the folder as it was
(a folder it created is removed); C, the tuner's workers; E, names matplotlib or UTF-8
cannot take; F, files written where they must not be; H, the viewer's Host check, the
tuner's forced keys, repeated corners and forged result folders. The commands run in this
process (`pp_pin.cli.main`): what is tested is the command, not the interpreter start.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import psutil
import pytest

from pp_pin._manifest import MANIFEST
from pp_pin._output_dir import OutputDirectory
from pp_pin.cli import main

# a short run that finishes (paper_sampled past its ringing start, tests/test_sampled.py)
SHORT = ("--set", "simulation.horizon=0.05", "--set", "simulation.startup_window=0.05")
HOOK = Path(__file__).parent / "crash_hook"


def pp_pin(capsys, *args: str) -> tuple[int, str, str]:
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def manifest(folder: Path) -> dict:
    return json.loads((folder / MANIFEST).read_text())


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("shared") / "run"
    assert main(["run", "paper_sampled", "--out", str(out), "--no-figures", *SHORT]) == 0
    return out


def copy_of(folder: Path, tmp_path: Path) -> Path:
    target = tmp_path / folder.name
    shutil.copytree(folder, target)
    return target


def files_of(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


# --- A: another kind's folder, an edited file -------------------------------------------


@pytest.mark.parametrize(
    "command",
    [
        ("tune", "paper_sampled", "--rounds", "1"),
        ("sweep", "paper_sampled", "--set", "contact.friction.mu=0.1,0.2"),
        ("compare", "paper_sampled", "--controllers", "ppc"),
    ],
    ids=lambda c: c[0],
)
def test_a_command_refuses_a_folder_another_kind_wrote(capsys, run_folder, tmp_path, command):
    run = copy_of(run_folder, tmp_path)
    before = files_of(run)
    code, out, err = pp_pin(capsys, *command, "--out", run)
    assert code == 2 and out == ""
    assert f"{run} holds a `pp-pin run` result (its manifest.json says kind 'run')" in err
    assert "pass --force to overwrite it (which removes metrics.json, result.npz" in err
    assert files_of(run) == before


def test_a_run_refuses_a_tune_folder_and_force_says_what_it_replaces(capsys, tmp_path):
    tune = tmp_path / "tune"
    with OutputDirectory(tune, kind="tune").transaction() as staging:
        (staging / "tuned.toml").write_text("# tuned\n")
        (staging / "report.md").write_text("# report\n")
    code, _, err = pp_pin(capsys, "run", "paper_sampled", "--out", tune, "--no-figures", *SHORT)
    assert code == 2 and "holds a `pp-pin tune` output" in err
    assert (tune / "tuned.toml").read_text() == "# tuned\n"
    code, _, err = pp_pin(
        capsys, "run", "paper_sampled", "--out", tune, "--no-figures", "--force", *SHORT
    )
    assert code == 0
    assert "warning: --force: replacing the `pp-pin tune` output in" in err
    assert "(report.md, tuned.toml)" in err
    assert not (tune / "tuned.toml").exists() and manifest(tune)["kind"] == "run"


def test_a_file_edited_since_pp_pin_wrote_it_is_not_replaced_without_force(
    capsys, run_folder, tmp_path
):
    run = copy_of(run_folder, tmp_path)
    (run / "metrics.json").write_text('{"status": "mine"}\n')
    code, _, err = pp_pin(capsys, "run", "paper_sampled", "--out", run, "--no-figures", *SHORT)
    assert code == 2
    assert f"{run / 'metrics.json'} was changed after pp-pin wrote it" in err
    assert (run / "metrics.json").read_text() == '{"status": "mine"}\n'
    assert pp_pin(capsys, "run", "paper_sampled", "--out", run, "--no-figures", "--force",
                  *SHORT)[0] == 0  # fmt: skip
    assert json.loads((run / "metrics.json").read_text())["status"] == "finished"


def test_a_second_sweep_replaces_the_runs_the_first_kept(capsys, tmp_path):
    out = tmp_path / "sweep"
    keep = ("--keep-results", "--workers", "1", "--out", out)
    pp_pin(capsys, "sweep", "paper", *SHORT, "--set", "contact.friction.mu=0.1,0.2,0.3", *keep)
    assert sorted(p.name for p in (out / "runs").iterdir()) == ["0000", "0001", "0002"]
    code, _, _ = pp_pin(capsys, "sweep", "paper", *SHORT, "--set", "contact.friction.mu=0.4",
                        *keep)  # fmt: skip
    assert code == 0
    assert sorted(p.name for p in (out / "runs").iterdir()) == ["0000"]
    assert len((out / "runs.csv").read_text().splitlines()) == 2
    assert manifest(out)["files"]["runs"] == {"folder": None}


def test_a_folder_being_written_is_refused_to_a_second_writer(capsys, tmp_path):
    out = tmp_path / "busy"
    with OutputDirectory(out, kind="sweep").claimed(["runs.csv"]):
        code, _, err = pp_pin(capsys, "run", "paper", "--out", out, "--no-figures", *SHORT)
    assert code == 2
    assert f"{out} is being written by another pp-pin command" in err
    assert not out.exists()  # the claim created it and nothing was committed


# --- B: a failed command leaves the folder as it was ------------------------------------


def test_a_tune_that_fails_on_its_input_leaves_no_folder(capsys, tmp_path):
    out = tmp_path / "new" / "tune"
    code, _, err = pp_pin(capsys, "tune", "paper_sampled", "--out", out, "--set",
                          "controller.alpha=-1")  # fmt: skip
    assert code == 2 and "controller.alpha" in err
    assert not (tmp_path / "new").exists()


def test_a_tune_that_fails_leaves_an_earlier_tune_complete(capsys, tmp_path):
    out = tmp_path / "tune"
    with OutputDirectory(out, kind="tune").transaction() as staging:
        (staging / "tuned.toml").write_text("# the earlier tune\n")
    before = files_of(out)
    code, _, _ = pp_pin(capsys, "tune", "paper_sampled", "--out", out, "--set", "robot.q0=[1]")
    assert code == 2
    assert files_of(out) == before and manifest(out)["complete"] is True


def test_a_compare_that_fails_half_way_leaves_no_run_of_it(capsys, tmp_path, monkeypatch):
    from pp_pin import comparison_plot

    def broken(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(comparison_plot, "plot_comparison", broken)
    monkeypatch.setattr("pp_pin.cli.compare.plot_comparison", broken, raising=False)
    out = tmp_path / "compare"
    code, _, err = pp_pin(capsys, "compare", "paper_sampled", "--controllers", "ppc",
                          "--horizon", "0.05", "--out", out)  # fmt: skip
    assert code == 2 and "No space left on device" in err
    assert not out.exists()


# --- C: the tuner's workers --------------------------------------------------------------


def test_a_tuning_trial_whose_worker_dies_fails_alone_naming_the_signal(monkeypatch):
    from pp_pin.scenario import load_scenario
    from pp_pin.tuning import TuneOptions
    from pp_pin.tuning.candidate import envelope_choices
    from pp_pin.tuning.preparation import own_candidate, prepare
    from pp_pin.tuning.screen import Screen
    from pp_pin.tuning.tuner import _map

    scenario = load_scenario("paper_sampled", {"simulation.horizon": 0.05})
    data, _, _ = prepare(scenario, TuneOptions())
    screen = Screen(load_scenario("paper_sampled", {"simulation.horizon": 0.05}), "twin", 0.8)
    candidate = own_candidate(scenario, screen, envelope_choices(screen.setup.task))
    monkeypatch.setenv("PYTHONPATH", str(HOOK))
    monkeypatch.setenv("PP_PIN_TEST_CRASH_CORNER", "nominal")
    jobs = [(data, "paper", candidate, corner, 0.8, None) for corner in ("plant", "nominal")]
    plant, nominal = _map(jobs, 2, lambda done: None)
    assert plant.status != "crashed"
    assert (nominal.status, nominal.accepted) == ("crashed", False)
    assert nominal.failure == "crashed: the worker process was killed by SIGSEGV (signal 11)"


def test_workers_exit_when_their_parent_is_killed():
    parent = subprocess.Popen(
        [sys.executable, "-c",
         "import time\nfrom pp_pin._pool import imap_unordered\n"
         "list(imap_unordered(time.sleep, [60, 60], 2))"],
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 60
        while len(psutil.Process(parent.pid).children()) < 2:
            assert time.monotonic() < deadline, "the workers did not start"
            time.sleep(0.1)
        workers = psutil.Process(parent.pid).children()
        parent.send_signal(signal.SIGKILL)
        parent.wait()
        gone, alive = psutil.wait_procs(workers, timeout=60)  # once imported, within 0.5 s
        assert alive == []
    finally:
        parent.kill()
        parent.wait()


# --- E: names matplotlib and UTF-8 cannot take -------------------------------------------


def test_a_scenario_named_like_mathtext_is_plotted_as_it_is_named(capsys, tmp_path):
    from pp_pin._resources import scenario_dir

    scenario = tmp_path / "a $x_{1}$ b.toml"
    shutil.copy(scenario_dir() / "paper.toml", scenario)
    code, _, err = pp_pin(capsys, "sweep", scenario, *SHORT, "--set", "contact.friction.mu=0.1",
                          "--workers", "1", "--out", tmp_path / "s")  # fmt: skip
    assert code == 0, err
    assert (tmp_path / "s" / "summary.png").stat().st_size > 0


@pytest.mark.skipif(sys.platform != "linux", reason="file names are bytes on Linux")
def test_an_output_path_that_is_not_utf8_works(tmp_path):
    out = bytes(tmp_path) + b"/r\xff"
    try:  # a process of its own: its stdout prints the path back as the bytes it was given
        done = subprocess.run(
            [sys.executable, "-m", "pp_pin.cli", "run", "paper", "--out", out, "--no-figures",
             *SHORT],
            capture_output=True,
        )  # fmt: skip
        assert done.returncode == 0, done.stderr
        assert done.stderr.splitlines()[-1] == b"wrote " + out
        assert json.loads((Path(os.fsdecode(out)) / MANIFEST).read_text())["complete"] is True
    finally:
        shutil.rmtree(out, ignore_errors=True)  # pytest's clean-up wants UTF-8 names


def test_a_visual_mesh_that_is_no_mesh_is_a_clear_error(capsys, tmp_path):
    pytest.importorskip("meshcat")
    urdf = (Path(__file__).resolve().parent.parent / "urdf" / "paper_arm.urdf").read_text()
    (tmp_path / "not_a_mesh.stl").write_text("solid x\nfacet normal 0 0 1\n garbage\n")
    visual = '<visual><geometry><mesh filename="not_a_mesh.stl"/></geometry></visual>'
    (tmp_path / "arm.urdf").write_text(urdf.replace("<visual>", visual + "<visual>", 1))
    out = tmp_path / "run"
    code, _, err = pp_pin(capsys, "run", "paper", "--out", out, "--no-figures", *SHORT,
                          "--set", f"robot.urdf={tmp_path / 'arm.urdf'}")  # fmt: skip
    assert code == 0, err
    code, _, err = pp_pin(capsys, "export-html", out, "-o", tmp_path / "replay.html")
    assert code == 2
    assert "its visual geometry cannot be loaded" in err and "try --geometry collision" in err


# --- F: files written where they must not be --------------------------------------------


def test_export_html_refuses_to_write_over_a_results_file(capsys, run_folder, tmp_path):
    run = copy_of(run_folder, tmp_path)
    before = files_of(run)
    code, _, err = pp_pin(capsys, "export-html", run, "-o", run / "result.npz")
    assert code == 2
    assert f"{run / 'result.npz'} is part of the pp-pin output in {run}" in err
    assert files_of(run) == before


def test_advise_out_names_the_markdown_and_a_device_gets_no_json(capsys, tmp_path):
    code, _, err = pp_pin(capsys, "advise", "paper_sampled", "--out", tmp_path / "adv.json")
    assert code == 2
    assert "--out" in err and "names the Markdown table" in err and "adv.md" in err
    assert list(tmp_path.iterdir()) == []


def test_a_newline_in_the_out_path_stays_in_one_comment_line():
    import tomllib

    from pp_pin.scenario.writing import scenario_toml
    from pp_pin.tuning.report import toml_text

    data = tomllib.loads((Path(__file__).parent / "scenarios" / "z1_line.toml").read_text())
    text = toml_text(data, "pp-pin tune x --out 'a\nb\udcff'", "Verified.")
    assert tomllib.loads(text) == tomllib.loads(scenario_toml(data))
    assert text.splitlines()[0] == "# Made by: pp-pin tune x --out 'a\\nb\\udcff'"


# --- H: the viewer, the tuner's keys, corners, forged folders ----------------------------


def test_the_viewer_answers_loopback_names_only():
    pytest.importorskip("meshcat")
    import http.client
    from urllib.parse import urlsplit

    from pp_pin.visualization import MeshcatServer

    with MeshcatServer() as server:
        port = urlsplit(server.web_url).port
        statuses = {}
        for host in (f"127.0.0.1:{port}", f"localhost:{port}", f"evil.example:{port}"):
            connection = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
            connection.request("GET", "/static/", headers={"Host": host})
            statuses[host.partition(":")[0]] = connection.getresponse().status
            connection.close()
    assert statuses == {"127.0.0.1": 200, "localhost": 200, "evil.example": 403}


def test_a_websocket_from_another_origin_is_refused():
    from pp_pin.visualization._bridge import is_loopback

    assert is_loopback("http://127.0.0.1:7000") and is_loopback("localhost:7000")
    assert is_loopback("http://[::1]:7000")
    assert not is_loopback("http://evil.example:7000") and not is_loopback(None)
    assert not is_loopback("http://127.0.0.1.evil.example:7000")


def test_the_tuned_scenario_keeps_the_limits_policy_the_user_set():
    from pp_pin.scenario import load_scenario
    from pp_pin.tuning import TuneOptions
    from pp_pin.tuning.preparation import as_written, prepare

    scenario = load_scenario("paper_sampled", {"simulation.limits": "report"})
    data, _, _ = prepare(scenario, TuneOptions())
    assert data["simulation"]["limits"] == "stop"  # every trial stops at a limit
    written = as_written(data, scenario.source)
    assert written["simulation"]["limits"] == "report"
    own = scenario.source["simulation"]
    assert written["simulation"].get("envelope_policy") == own.get("envelope_policy")
    del data["simulation"]["limits"]  # absent from the file: absent from the tuned one
    bare = {**scenario.source, "simulation": {**own}}
    del bare["simulation"]["limits"]
    assert "limits" not in as_written(data, bare)["simulation"]


def test_a_corner_given_twice_is_refused(capsys):
    with pytest.raises(SystemExit) as info:
        main(["tune", "paper_sampled", "--out", "x", "--corners", "nominal,nominal"])
    assert info.value.code == 2
    assert "nominal given twice in 'nominal,nominal'" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda m, a: m.update(status="banana"), "\"status\" is 'banana', none of the statuses"),
        (lambda m, a: m.update(t_end=float("nan")), '"t_end" is nan, expected a time >= 0 [s]'),
        (lambda m, a: a.update(f=a["f"] > 0), "array 'f' has dtype bool; expected floats"),
    ],
    ids=["unknown-status", "nan-t_end", "boolean-force"],
)
def test_a_forged_but_consistent_result_folder_is_refused(
    capsys, run_folder, tmp_path, change, message
):
    run = copy_of(run_folder, tmp_path)
    metrics = json.loads((run / "metrics.json").read_text())
    with np.load(run / "result.npz") as archive:
        arrays = dict(archive)
    change(metrics, arrays)
    files = {"metrics.json", "result.npz"}
    with OutputDirectory(run).transaction(replaces=files) as staging:  # checksums recomputed
        (staging / "metrics.json").write_text(json.dumps(metrics))
        np.savez(staging / "result.npz", **arrays)
    code, _, err = pp_pin(capsys, "plot", run)
    assert code == 2 and message in err


def test_a_manifest_of_another_version_is_refused(capsys, run_folder, tmp_path):
    run = copy_of(run_folder, tmp_path)
    data = manifest(run)
    (run / MANIFEST).write_text(json.dumps({**data, "version": 999}))
    code, _, err = pp_pin(capsys, "plot", run)
    assert code == 2
    assert "is not a pp-pin manifest (format version '999'; this pp-pin reads version 1)" in err
