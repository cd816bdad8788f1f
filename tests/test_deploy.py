"""``pp-pin deploy`` against franky-sim on loopback: a MuJoCo FR3 that speaks libfranka.

Each test starts its own server (tests/franka/table_server.py: a table in the MuJoCo scene,
the contact force reported as the robot's ``O_F_ext_hat_K``) in its own process group and
stops it in teardown (SIGTERM, then SIGKILL); a pytest-xdist worker serves on its own
loopback address, so that workers never share a server. The server prints a line at each
milestone of a run (``torque``, ``contact``, ``pressing``, ``released``): a test that
signals or kills a process in a given phase waits for that line, not for a guessed delay.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

try:
    import franky_sim  # noqa: F401
    import pylibfranka  # noqa: F401
except ImportError:  # CI installs the franka extra (with .[dev]): there it is a failure
    if os.environ.get("CI") == "true":
        raise
    pytest.skip(
        "the franka extra is not installed: pip install -e '.[franka]'", allow_module_level=True
    )

from pp_pin.deployment import DeployOptions, deploy  # noqa: E402
from pp_pin.exceptions import RobotConnectionError  # noqa: E402
from pp_pin.kinematics import KinematicModel  # noqa: E402
from pp_pin.scenario import load_scenario  # noqa: E402
from pp_pin.simulation import SimulationResult  # noqa: E402

SERVER = Path(__file__).resolve().parent / "franka" / "table_server.py"
TIMEOUT = 300.0  # [s] for any one wait: generous for a loaded machine, never reached
GAP = 0.01  # [m] the table's top this far under the tip at the start
FAST = ["--approach-speed", "0.02", "--retreat", "0.01", "--horizon", "1.5"]
"""A short run: 0.5 s of approach, a 1.5 s task, 0.5 s of retreat (franky-sim runs slower
than real time)."""


def _host() -> str:
    """This xdist worker's loopback address (gw3 → 127.0.23.1; no xdist: 127.0.19.1)."""
    worker = os.environ.get("PYTEST_XDIST_WORKER", "gw-1")
    return f"127.0.{20 + int(worker[2:])}.1"


class Server:
    """A franky-sim table server in its own process group."""

    def __init__(self, table_top: float | None):
        args = [sys.executable, str(SERVER), "--host", _host()]
        if table_top is not None:
            args += ["--table-top", repr(table_top)]
        self.process = subprocess.Popen(
            args,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            start_new_session=True,
            text=True,
        )
        self.lines: list[str] = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        self.host = self.wait_for("ready").split()[1]

    def _read(self) -> None:
        for line in self.process.stdout:
            self.lines.append(line.strip())

    def wait_for(self, word: str, timeout: float = TIMEOUT) -> str:
        deadline = time.monotonic() + timeout
        while True:
            for line in self.lines:
                if line.split()[:1] == [word]:
                    return line
            if time.monotonic() > deadline or self.process.poll() is not None:
                raise AssertionError(f"the server never said {word!r}: {self.lines}")
            time.sleep(0.02)

    def kill(self) -> None:
        """SIGKILL the server's process group (the simulator dies mid-run)."""
        os.killpg(self.process.pid, signal.SIGKILL)
        self.process.wait(TIMEOUT)

    def stop(self) -> None:
        if self.process.poll() is None:
            os.killpg(self.process.pid, signal.SIGTERM)
            try:
                self.process.wait(10)
            except subprocess.TimeoutExpired:
                os.killpg(self.process.pid, signal.SIGKILL)
                self.process.wait(TIMEOUT)
        self._reader.join(TIMEOUT)
        self.process.stdout.close()


@pytest.fixture(scope="module")
def scenario():
    return load_scenario("fr3_table")


@pytest.fixture()
def table_top(scenario):
    """The table's height [m]: GAP under the tip at the server's start pose (the scenario's q0)."""
    kinematics = KinematicModel(
        __import__("pp_pin.scenario", fromlist=["build"]).build(scenario).robot.model,
        scenario.tip_frame,
    )
    tip = kinematics.tip_position(scenario.q0)
    return float(tip[2]) - scenario.contact.tip_radius - GAP


@pytest.fixture()
def servers():
    started: list[Server] = []

    def start(table_top: float | None) -> Server:
        started.append(Server(table_top))
        return started[-1]

    yield start
    for server in started:
        server.stop()


def _cli(*args: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "pp_pin.cli", *args],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,
        text=True,
    )


def _deploy(host: str, out, *args: str) -> subprocess.Popen:
    """``pp-pin deploy fr3_table --robot HOST --out OUT ARGS...`` in its own process group."""
    return _cli("deploy", "fr3_table", "--robot", host, "--out", str(out), *args)


def _finish(process: subprocess.Popen) -> tuple[int, str, str]:
    try:
        stdout, stderr = process.communicate(timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        raise
    return process.returncode, stdout, stderr


def test_a_full_run_tracks_the_force_inside_its_envelopes(servers, table_top, tmp_path):
    server = servers(table_top)
    out = tmp_path / "robot"
    code, stdout, stderr = _finish(_deploy(server.host, str(out), *FAST))
    summary = json.loads(stdout)
    assert code == 0, (summary, stderr)
    assert summary["status"] == "finished" and summary["inside_envelope"] is True
    log = SimulationResult.load(out)
    phase, t, f = log["phase"], log["t"], log["f"]
    assert set(np.unique(phase)) == {0, 1, 2}  # approach, task, retreat, in that order
    assert np.all(np.diff(phase) >= 0)
    task = phase == 1
    assert t[task][0] == 0.0 and t[task][-1] == pytest.approx(1.5, abs=2e-3)
    # the force reached the contact force, then followed f_d inside its envelope
    assert f[task][0] >= 3.0
    assert np.all(np.abs(log["e"][task, -1]) <= np.abs(log["upper"][task, -1]) + 1e-9)
    # the table's top where the approach found it, within the contact law's depth
    assert log.metrics["plane_point"][2] == pytest.approx(table_top, abs=5e-3)
    # the arm left the table: the last force is about zero, the tip above where it pressed
    assert abs(f[-1]) < 0.5 and log["p"][-1, 2] > log["p"][task][-1, 2] + 5e-3
    # every cycle's own compute time and libfranka's period are logged; the torque rate held
    assert np.all(log["cycle_time"] > 0) and np.all(log["period"][1:] > 0)
    rate = np.abs(np.diff(log["u"], axis=0)) / 1e-3
    assert rate.max() <= 1000.0
    assert np.array_equal(log["u"], log["u_limited"])  # sent: the command after the rate limit
    # the robot's log opens as a simulated run's: plot, and the viewer's replay
    code, _, stderr = _finish(_cli("plot", str(out)))
    assert code == 0, stderr
    assert (out / "fig4_tracking.png").is_file()
    from pp_pin.visualization import load_replay

    replay = load_replay(out, "collision")
    assert replay is not None
    # its simulated twin: the same scenario with the plane where the approach found it
    twin_dir = tmp_path / "twin"
    code, stdout, stderr = _finish(_cli("twin", str(out), "--out", str(twin_dir)))
    assert code == 0, stderr
    assert (twin_dir / "twin.png").is_file()
    assert json.loads(stdout)["max_force_gap"] < 0.5  # [N] the robot's force and the twin's
    twin = SimulationResult.load(twin_dir)
    assert twin.metrics["status"] == "finished"
    assert np.allclose(twin.scenario["contact"]["plane"]["point"], log.metrics["plane_point"])


def test_a_dry_run_commands_zero_torque_and_logs_the_commands(servers, table_top, tmp_path):
    server = servers(table_top)
    out = tmp_path / "dry"
    code, stdout, stderr = _finish(
        _deploy(server.host, str(out), "--dry-run", "--reach", "0.005", "--approach-speed", "0.02")
    )
    summary = json.loads(stdout)
    assert code == 1 and summary["dry_run"] is True
    assert summary["status"] == "no_surface"  # nothing moved, so no contact was found
    log = SimulationResult.load(out)
    assert np.all(log["u"] == 0.0)
    assert np.abs(log["u_command"]).max() > 0.1  # the guarded move's torque, not sent
    assert np.abs(np.diff(log["u_limited"], axis=0)).max() / 1e-3 <= 1000.0  # would be sent
    assert np.abs(log["q"] - log["q"][0]).max() < 2e-3


def test_an_unreachable_host_fails_within_the_timeout(scenario, tmp_path):
    started = time.monotonic()
    with pytest.raises(RobotConnectionError, match="no robot answered on TCP port 1337"):
        # a TEST-NET-1 address (RFC 5737): nothing answers, the connect attempt times out
        deploy(scenario, "192.0.2.1", tmp_path / "out", DeployOptions(connect_timeout=1.0))
    assert time.monotonic() - started < 30.0
    assert not (tmp_path / "out").exists()


def test_the_cli_says_when_the_robot_is_unreachable(tmp_path):
    code, _, stderr = _finish(
        _cli(
            "deploy",
            "fr3_table",
            "--robot",
            "127.0.99.1",
            "--timeout",
            "1",
            "--out",
            str(tmp_path / "out"),
        )  # fmt: skip
    )
    assert code == 2
    assert "pp-pin: error: --robot 127.0.99.1: no robot answered" in stderr


def test_a_urdf_that_is_not_the_robot_is_refused_before_any_motion(servers, table_top, tmp_path):
    server = servers(table_top)
    from pp_pin.robot import resolve_urdf

    urdf = resolve_urdf("fr3")[0]
    text = urdf.read_text()
    # the same joints, but the forearm 5 cm longer: not this robot
    joint = text.index('<joint name="fr3_joint5"')
    origin = text.index('xyz="', joint) + len('xyz="')
    values = text[origin : text.index('"', origin)].split()
    values[0] = repr(float(values[0]) + 0.05)
    wrong = tmp_path / "fr3.urdf"
    wrong.write_text(text[:origin] + " ".join(values) + text[text.index('"', origin) :])
    for mesh in ("meshes",):
        (tmp_path / mesh).symlink_to(urdf.parent / mesh)
    code, _, stderr = _finish(
        _deploy(server.host, str(tmp_path / "out"), "--set", f"robot.urdf={wrong}")
    )
    assert code == 2
    assert "robot.urdf:" in stderr and "is not this robot's" in stderr
    assert "torque" not in server.lines  # no motion started


def test_no_surface_within_reach_ends_the_approach(servers, tmp_path):
    server = servers(None)  # no table
    out = tmp_path / "out"
    code, stdout, _ = _finish(
        _deploy(server.host, str(out), "--reach", "0.01", "--approach-speed", "0.02")
    )
    assert code == 1 and json.loads(stdout)["status"] == "no_surface"
    log = SimulationResult.load(out)
    assert log.metrics["message"].startswith("no contact within the approach's reach")
    # the tip moved the reach down, then held (the motion ended cleanly)
    assert log["p"][0, 2] - log["p"][-1, 2] == pytest.approx(0.01, abs=3e-3)


def test_the_simulator_killed_mid_run_is_communication_lost(servers, table_top, tmp_path):
    server = servers(table_top)
    out = tmp_path / "out"
    process = _deploy(server.host, str(out), *FAST, "--horizon", "3")  # killed in it
    server.wait_for("pressing")
    server.kill()
    code, stdout, stderr = _finish(process)
    assert code == 1, stderr
    summary = json.loads(stdout)
    assert summary["status"] == "communication_lost"
    assert "during the task" in summary["message"]
    assert SimulationResult.load(out).metrics["status"] == "communication_lost"


def test_an_envelope_violated_on_the_robot_stops_the_run(servers, table_top, tmp_path):
    server = servers(table_top)
    out = tmp_path / "out"
    code, stdout, _ = _finish(
        _deploy(
            server.host,
            str(out),
            *FAST,
            "--set",
            "task.envelope.force.rho_inf=0.01",
            "--set",
            "task.envelope.force.decay=40",
        )
    )
    summary = json.loads(stdout)
    assert code == 1 and summary["status"] == "envelope_violated"
    assert summary["first_violation"]["signal"] == "f"
    log = SimulationResult.load(out)
    assert 2 not in set(log["phase"])  # stopped at once: no retreat
    assert log["phase"][-1] == 1 and log.metrics["t_end"] < 1.5
    server.wait_for("finished", timeout=30.0)  # the motion ended with motion_finished


@pytest.mark.parametrize(
    "milestone, phase, slower",
    [  # each phase lasts at least 1.5 s after its milestone
        pytest.param("torque", "approach", ["--approach-speed", "0.005"], id="approach"),
        pytest.param("pressing", "task", [], id="task"),
        pytest.param("released", "retreat", ["--retreat", "0.03"], id="retreat"),
    ],
)
def test_ctrl_c_in_each_phase_stops_cleanly_and_keeps_the_log(
    servers, table_top, tmp_path, milestone, phase, slower
):
    server = servers(table_top)
    out = tmp_path / "out"
    process = _deploy(server.host, str(out), *FAST, *slower)
    server.wait_for(milestone)
    os.killpg(process.pid, signal.SIGINT)
    code, stdout, stderr = _finish(process)
    assert code == 130, stderr
    assert "pp-pin: stopped by SIGINT" in stderr
    summary = json.loads(stdout)
    assert summary["status"] == "stopped"
    assert summary["message"] == f"stopped by SIGINT during the {phase}"
    log = SimulationResult.load(out)
    assert log.metrics["status"] == "stopped"
    # the motion was ended cleanly (motion_finished), and the robot takes the next one
    server.wait_for("finished", timeout=30.0)  # [s] long after pp-pin sent it and exited
    code, stdout, stderr = _finish(
        _deploy(server.host, tmp_path / "next", "--dry-run", "--reach", "0.002")
    )
    assert code == 1 and json.loads(stdout)["status"] == "no_surface", stderr
