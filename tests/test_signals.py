"""Real signals to real ``pp-pin`` processes: run, sweep, view; no process or file left behind.

Each command runs in its own session with stderr on a pseudo-terminal, so that its progress
bar shows when the work has started: the signal is sent then, not after a guessed delay.
"""

from __future__ import annotations

import json
import os
import pty
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from pp_pin._manifest import MANIFEST

psutil = pytest.importorskip("psutil")

HOOK = Path(__file__).resolve().parent / "crash_hook"
TIMEOUT = 300.0  # [s] for any one wait: generous for a loaded machine, never reached


class Command:
    """A ``pp-pin`` process in its own session; stdout piped, stderr on a pseudo-terminal.

    A thread keeps reading the terminal (rich redraws its progress bar ten times a second:
    a terminal nobody reads fills up and blocks the process).
    """

    def __init__(self, *args: str, env: dict | None = None):
        master, slave = pty.openpty()
        self.process = subprocess.Popen(
            [sys.executable, "-m", "pp_pin.cli", *args],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=slave,
            start_new_session=True,
            env={**os.environ, **(env or {})},
        )
        os.close(slave)
        self.master, self.stderr = master, b""
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        while True:
            try:
                chunk = os.read(self.master, 4096)
            except OSError:  # the process closed the terminal
                return
            if not chunk:
                return
            self.stderr += chunk

    def wait_for(self, text: bytes) -> None:
        """Wait until ``text`` appears on stderr; the process is killed if it never does."""
        deadline = time.monotonic() + TIMEOUT
        while text not in self.stderr:
            if time.monotonic() > deadline or not self._reader.is_alive():
                self.process.kill()
                raise AssertionError(f"no {text!r} in: {self.stderr.decode(errors='replace')}")
            time.sleep(0.05)

    def descendants(self) -> list:
        return psutil.Process(self.process.pid).children(recursive=True)

    def finish(self) -> tuple[int, str, str]:
        """Wait for the exit; the exit code, stdout and the whole stderr."""
        with self.process.stdout:
            stdout = self.process.stdout.read().decode()
        code = self.process.wait(TIMEOUT)
        self._reader.join(TIMEOUT)
        os.close(self.master)
        return code, stdout, self.stderr.decode(errors="replace")


def assert_gone(processes) -> None:
    """Each process has exited (the same pid may be reused: is_running checks start time)."""
    deadline = time.monotonic() + 10.0
    while any(p.is_running() and p.status() != psutil.STATUS_ZOMBIE for p in processes):
        assert time.monotonic() < deadline, [p for p in processes if p.is_running()]
        time.sleep(0.1)


def lines(stderr: str) -> list[str]:
    """The lines of a terminal's text, its control sequences (rich's cursor) removed."""
    return re.sub(r"\x1b\[[0-9;?]*[A-Za-z]", "", stderr).replace("\r", "\n").splitlines()


def last_line(stderr: str) -> str:
    return [line for line in lines(stderr) if line.strip()][-1]


# --- run -------------------------------------------------------------------------------------

# a run still running seconds after it started: paper_sampled, whose envelopes hold to
# 10.3 s, with a physics step 18x finer than it needs (9 s of wall time on the 2-core machine)
LONG_RUN = ("paper_sampled", "--set", "simulation.physics_dt=1e-5")


@pytest.mark.parametrize(
    ("sig", "code", "earlier"),
    [(signal.SIGINT, 130, False), (signal.SIGTERM, 143, True)],
    ids=["ctrl-c-new-directory", "sigterm-over-an-earlier-result"],
)
def test_a_signal_during_a_run_leaves_the_directory_as_it_was(tmp_path, sig, code, earlier):
    out = tmp_path / "out"
    if earlier:
        first = Command("run", "paper", "--out", str(out), "--horizon", "0.05", "--no-figures")
        assert first.finish()[0] == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()} if earlier else None
    command = Command("run", *LONG_RUN, "--out", str(out), "--horizon", "60", "--no-figures")
    command.wait_for(b" / 60 s")  # the progress bar: the simulation runs
    (os.killpg if sig == signal.SIGINT else os.kill)(command.process.pid, sig)
    exit_code, stdout, stderr = command.finish()
    assert exit_code == code, stderr
    assert "Traceback" not in stderr
    assert last_line(stderr) == f"pp-pin: stopped by {sig.name}"
    assert stdout == ""
    if earlier:  # untouched, still complete
        assert {p.name: p.read_bytes() for p in out.iterdir()} == before
        assert json.loads((out / MANIFEST).read_text())["complete"] is True
    else:  # nothing was written, not even the directory
        assert list(tmp_path.iterdir()) == []


def test_a_stop_that_some_code_swallowed_still_stops_the_run(tmp_path):
    """tests/crash_hook swallows the SIGTERM's exception as the scenario loads: the run's
    first step raises it again, and nothing is written."""
    command = Command(
        "run", "paper", "--out", str(tmp_path / "out"), "--horizon", "0.05", "--no-figures",
        env={"PYTHONPATH": str(HOOK), "PP_PIN_TEST_SWALLOWED_STOP": "1"},
    )  # fmt: skip
    exit_code, stdout, stderr = command.finish()
    assert exit_code == 143, stderr
    assert "Traceback" not in stderr
    assert last_line(stderr) == "pp-pin: stopped by SIGTERM"
    assert stdout == "" and list(tmp_path.iterdir()) == []


def test_the_program_ends_without_the_interpreter_s_teardown(tmp_path):
    """The teardown restores the default signal dispositions first (a signal there would end
    pp-pin without a word): the program skips it. tests/crash_hook's atexit hook, which
    would send SIGTERM, never runs."""
    command = Command("--version", env={"PYTHONPATH": str(HOOK), "PP_PIN_TEST_SIGNAL_AT_EXIT": "1"})
    exit_code, stdout, stderr = command.finish()
    assert exit_code == 0 and stdout.startswith("pp-pin "), stderr
    assert "stopped by" not in stderr


def test_ctrl_c_while_a_forked_process_draws_figures_stops_both(tmp_path):
    """The figures' processes die with the run: 130.

    One is forked as the run starts, to draw the figures; it forks the second, which
    tests/crash_hook hangs.
    """
    out = tmp_path / "out"
    command = Command(
        "run", "paper", "--out", str(out), "--horizon", "0.05",
        env={"PYTHONPATH": str(HOOK), "PP_PIN_TEST_FORKED_FIGURE": "slow"},
    )  # fmt: skip
    command.wait_for(b"drawing slowly")
    children = command.descendants()
    assert len(children) == 2
    os.killpg(command.process.pid, signal.SIGINT)
    exit_code, stdout, stderr = command.finish()
    assert exit_code == 130, stderr
    assert "Traceback" not in stderr
    assert last_line(stderr) == "pp-pin: stopped by SIGINT"
    assert stdout == ""
    assert list(tmp_path.iterdir()) == []
    assert_gone(children)


def test_a_crashed_figure_process_costs_nothing_but_time(tmp_path):
    """Its figure is drawn again by the run itself: the same files as a run in one process."""
    forked, alone = tmp_path / "forked", tmp_path / "alone"
    command = Command(
        "run", "paper", "--out", str(forked), "--horizon", "0.05",
        env={"PYTHONPATH": str(HOOK), "PP_PIN_TEST_FORKED_FIGURE": "crash"},
    )  # fmt: skip
    exit_code, _, stderr = command.finish()
    assert exit_code == 0, stderr
    assert Command("run", "paper", "--out", str(alone), "--horizon", "0.05").finish()[0] == 0
    figures = sorted(p.name for p in alone.glob("*.png"))
    assert len(figures) == 4
    for name in figures:
        assert (forked / name).read_bytes() == (alone / name).read_bytes(), name


FREE_ARM = """
[robot]
urdf = "paper_arm"
tip_frame = "fingertip"
q0 = [0.7, 0.7, 1.5]
[controller]
type = "passive"
[simulation]
horizon = 1500.0
limits = "report"
"""


@pytest.mark.parametrize("mode", ["continuous", "sampled"])
def test_a_signal_stops_a_compiled_run_without_a_progress_callback(tmp_path, mode):
    """The compiled loops run Python's signal handlers at every step (no waiting for the end).

    The controller's reset (called as the run starts) has another thread send SIGINT to
    this one 0.2 s later; a 1500 s run of a falling arm raises KeyboardInterrupt inside
    `run`, not after it.
    """
    from pp_pin.scenario import build, load_scenario

    (tmp_path / "free.toml").write_text(FREE_ARM)
    more = {
        "continuous": {"simulation.max_step": 1e-3, "simulation.output_dt": 0.1},
        "sampled": {"simulation.mode": "sampled", "simulation.physics_dt": 2e-4},
    }[mode]
    scenario = load_scenario(str(tmp_path / "free.toml"), more)
    setup = build(scenario)
    main = threading.get_ident()
    reset = setup.controller.reset

    def reset_and_interrupt(*args):
        reset(*args)
        threading.Timer(0.2, signal.pthread_kill, (main, signal.SIGINT)).start()

    setup.controller.reset = reset_and_interrupt
    returned = False
    with pytest.raises(KeyboardInterrupt):
        setup.simulator.run(scenario.q0)
        returned = True
    assert not returned


# --- start-up ----------------------------------------------------------------------------------


IMPORTS_AFTER_START = """
import importlib, json, sys
from pp_pin.cli import main
from pp_pin.cli.run import RUN_IMPORTS

for module in RUN_IMPORTS:  # what pp-pin run loads while a signal ends it at once
    importlib.import_module(module)
loaded = set(sys.modules)
main(["run", *sys.argv[1:]])
print(json.dumps(sorted(set(sys.modules) - loaded)), file=sys.__stderr__)
"""


@pytest.mark.parametrize("scenario", ["paper", "paper_sampled"])
def test_a_run_imports_nothing_once_started(tmp_path, scenario):
    """A module loading while a signal arrives may swallow its exception: the run goes on."""
    args = [scenario, "--horizon", "0.02", "--no-figures", "--out", str(tmp_path / "out")]
    done = subprocess.run(
        [sys.executable, "-c", IMPORTS_AFTER_START, *args], capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stderr.splitlines()[-1]) == []


@pytest.mark.parametrize("delay", [0.2, 0.5, 1.0, 1.5])  # [s] after the process started
def test_ctrl_c_while_pp_pin_starts_is_one_line_and_130(tmp_path, delay):
    """SIGINT at any moment of the start (the imports, the parser, the scenario) or of the
    run after it: one line, 130, and no folder."""
    command = Command("run", *LONG_RUN, "--horizon", "100", "--no-figures", "--out",
                      str(tmp_path / "out"))  # fmt: skip
    time.sleep(delay)
    os.killpg(command.process.pid, signal.SIGINT)
    exit_code, stdout, stderr = command.finish()
    assert "Traceback" not in stderr
    assert exit_code == 130, stderr
    assert last_line(stderr) == "pp-pin: stopped by SIGINT"
    assert not (tmp_path / "out").exists()


# --- sweep -----------------------------------------------------------------------------------

SWEEP = ("sweep", "paper", "--set", "simulation.horizon=0.05", "--workers", "2")


@pytest.mark.parametrize(
    ("sig", "group", "code"),
    [(signal.SIGINT, True, 130), (signal.SIGTERM, False, 143)],
    ids=["ctrl-c-to-the-group", "sigterm-to-the-parent"],
)
def test_a_signal_stops_a_sweep_and_writes_what_finished(tmp_path, sig, group, code):
    out = tmp_path / "sweep"
    command = Command(*SWEEP, "--set", "contact.friction.mu=0:1:40", "--out", str(out))
    deadline = time.monotonic() + TIMEOUT
    while not any(j.read_text().strip() for j in out.glob(".pp_pin-staging-*/runs.jsonl")):
        # a row is appended to the staged journal as each run finishes
        assert time.monotonic() < deadline, command.stderr.decode(errors="replace")
        time.sleep(0.05)
    workers = command.descendants()
    assert len(workers) >= 2
    (os.killpg if group else os.kill)(command.process.pid, sig)
    exit_code, stdout, stderr = command.finish()
    assert exit_code == code, stderr
    assert "Traceback" not in stderr
    assert_gone(workers)
    record = json.loads((out / "sweep.json").read_text())
    assert record["interrupted"] == sig.name
    assert 1 <= record["runs"] < record["planned"] == 40
    assert last_line(stderr) == f"pp-pin: stopped by {sig.name}"
    assert (
        f"pp-pin: sweep interrupted: {record['runs']} of 40 runs finished; wrote {out / 'runs.csv'}"
    ) in lines(stderr)
    table = (out / "runs.csv").read_text().splitlines()
    journal = (out / "runs.jsonl").read_text().splitlines()
    assert len(table) == 1 + record["runs"] and len(journal) == record["runs"]
    assert all(json.loads(line)["status"] == "finished" for line in journal)
    assert json.loads((out / MANIFEST).read_text())["complete"] is True


def test_a_crashed_worker_costs_only_its_row(tmp_path):
    """A worker killed by SIGSEGV (the test's hook, tests/crash_hook) is one row; exit 1."""
    out = tmp_path / "sweep"
    command = Command(
        *SWEEP, "--set", "contact.friction.mu=0.1,0.25,0.3,0.4", "--out", str(out),
        env={"PYTHONPATH": str(HOOK), "PP_PIN_TEST_CRASH_MU": "0.25"},
    )  # fmt: skip
    exit_code, stdout, stderr = command.finish()
    assert exit_code == 1, stderr
    summary = json.loads(stdout)
    assert (summary["runs"], summary["held"], summary["crashed"]) == (4, 3, 1)
    rows = [json.loads(line) for line in (out / "runs.jsonl").read_text().splitlines()]
    crashed = [r for r in rows if r["status"] == "crashed"]
    assert crashed == [
        {
            "run": 1,
            "simulation.horizon": 0.05,
            "contact.friction.mu": 0.25,
            "status": "crashed",
            "holds": False,
            "message": "the worker process was killed by SIGSEGV (signal 11)",
        }
    ]
    assert sorted(r["run"] for r in rows if r["status"] == "finished") == [0, 2, 3]


def test_a_urdf_whose_joints_form_a_loop_is_a_row_not_a_crash(tmp_path):
    """The URDF that segfaulted Pinocchio and broke the whole pool: now one error row."""
    text = (Path(__file__).resolve().parent.parent / "urdf" / "paper_arm.urdf").read_text()
    loop = tmp_path / "loop.urdf"
    loop.write_text(
        text.replace(
            "</robot>",
            '<joint name="loop" type="revolute"><parent link="fingertip"/>'
            '<child link="upper_arm"/><axis xyz="0 0 1"/>'
            '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>',
        )
    )
    out = tmp_path / "sweep"
    urdfs = f"robot.urdf=paper_arm,{json.dumps(str(loop))}"
    command = Command(*SWEEP, "--set", urdfs, "--out", str(out))
    exit_code, stdout, stderr = command.finish()
    assert exit_code == 1, stderr
    rows = [json.loads(line) for line in (out / "runs.jsonl").read_text().splitlines()]
    assert {r["run"]: r["status"] for r in rows} == {0: "finished", 1: "error"}
    (error,) = [r["message"] for r in rows if r["status"] == "error"]
    assert error == (
        f"ScenarioError: robot: {loop}: link 'upper_arm' is the child of two joints, "
        "'shoulder_joint' and 'loop'; in a URDF each link has at most one parent joint (a tree)"
    )


# --- view ------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    out = tmp_path_factory.mktemp("signals") / "paper"
    command = Command("run", "paper", "--out", str(out), "--horizon", "0.1", "--no-figures")
    assert command.finish()[0] == 0
    return out


def listening(port: int, processes) -> bool:
    """One of ``processes`` listens on ``port`` (another test's server may take it next)."""
    pids = {p.pid for p in processes}
    return any(
        c.laddr and c.laddr.port == port and c.status == psutil.CONN_LISTEN and c.pid in pids
        for c in psutil.net_connections("tcp")
    )


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP, signal.SIGINT])
def test_view_stops_its_server_on_a_signal(result, sig):
    command = Command("view", str(result))
    command.wait_for(b"Ctrl-C stops")
    servers = command.descendants()
    assert servers, "no meshcat server process"
    ports = {c.laddr.port for p in servers for c in p.net_connections() if c.status == "LISTEN"}
    assert ports, "the meshcat server listens on no port"
    os.kill(command.process.pid, sig)
    exit_code, stdout, stderr = command.finish()
    assert exit_code == 128 + sig, stderr  # as every command stopped by a signal
    assert "Traceback" not in stderr
    assert last_line(stderr) == f"pp-pin: stopped by {sig.name}"
    assert stdout.startswith("http://127.0.0.1:")
    assert_gone(servers)
    assert not any(listening(port, servers) for port in ports)


def test_the_server_exits_when_view_is_killed(result):
    """SIGKILL cannot be handled: the server notices that its parent is gone."""
    command = Command("view", str(result))
    command.wait_for(b"Ctrl-C stops")
    servers = command.descendants()
    os.kill(command.process.pid, signal.SIGKILL)
    assert command.finish()[0] == -signal.SIGKILL
    assert_gone(servers)
