"""pp_pin.visualization without a browser: server lifetime and binding, recording, errors."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
import umsgpack

from pp_pin._output_dir import OutputDirectory
from pp_pin.exceptions import ResultDirectoryError, VisualizationError
from pp_pin.simulation import SimulationResult
from pp_pin.simulation.result import SCENARIO_FILE
from pp_pin.visualization import (
    MeshcatServer,
    frame_indices,
    load_replay,
    record_scene,
    static_html,
)

HORIZON = 0.2  # [s]


@pytest.fixture(scope="session")
def paper_result(tmp_path_factory):
    """A short ``pp-pin run paper`` result directory."""
    out = tmp_path_factory.mktemp("viz") / "paper"
    done = subprocess.run(
        [sys.executable, "-m", "pp_pin.cli", "run", "paper", "--out", str(out)]
        + ["--horizon", str(HORIZON), "--no-figures"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    return out


def listening_addresses(port: int) -> set[str]:
    """Local addresses (hex, as in /proc/net/tcp*) of the sockets listening on ``port``."""
    found = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        with open(table) as lines:
            for line in list(lines)[1:]:
                fields = line.split()
                address, hex_port = fields[1].split(":")
                if int(hex_port, 16) == port and fields[3] == "0A":  # 0A: LISTEN
                    found.add(address)
    return found


def test_import_pp_pin_does_not_import_meshcat():
    code = "import sys, pp_pin, pp_pin.cli, pp_pin.scenario; print('meshcat' in sys.modules)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "False"


def test_server_listens_on_localhost_only_and_stops():
    with MeshcatServer() as server:
        pid = server.pid
        assert server.web_url.startswith("http://127.0.0.1:")
        assert server.zmq_url.startswith("tcp://127.0.0.1:")
        for url in (server.web_url, server.zmq_url):
            port = int(url.split(":")[2].split("/")[0])
            assert listening_addresses(port) == {"0100007F"}, url  # 127.0.0.1 only
        assert os.path.exists(f"/proc/{pid}")
    assert server.pid is None
    assert not os.path.exists(f"/proc/{pid}")  # stopped and reaped: no orphan, no zombie


def test_server_stops_when_the_block_raises():
    with pytest.raises(KeyError), MeshcatServer() as server:
        pid = server.pid
        raise KeyError("boom")
    assert not os.path.exists(f"/proc/{pid}")


def test_frame_indices_subsample_to_the_frame_rate():
    t = np.linspace(0.0, 1.0, 1001)
    indices = frame_indices(t, 30.0)
    assert indices.size == 31
    assert indices[0] == 0 and indices[-1] == 1000
    np.testing.assert_allclose(t[indices], np.arange(31) / 30.0, atol=5e-4)
    with pytest.raises(VisualizationError, match="fps must be a finite number > 0, got 0"):
        frame_indices(t, 0.0)
    with pytest.raises(VisualizationError) as info:
        frame_indices(t, 1e5)
    assert str(info.value) == (
        "1 s at 100000 frames per second makes 100001 frames; at most 100000 are drawn: lower fps"
    )


def animation_tracks(commands) -> dict[str, dict[str, list]]:
    (command,) = [c for c in commands if c.type == "set_animation"]
    lowered = umsgpack.unpackb(command.data)
    return {
        a["path"]: {
            track["name"]: [k["value"] for k in track["keys"]] for track in a["clip"]["tracks"]
        }
        for a in lowered["animations"]
    }


def test_recorded_animation_has_no_constant_track(paper_result):
    replay = load_replay(paper_result)
    commands = record_scene(replay, fps=50).commands
    tracks = animation_tracks(commands)
    assert tracks, "nothing is animated"
    for path, properties in tracks.items():
        for name, values in properties.items():
            assert len(values) == 11, (path, name)  # 0.2 s at 50 fps
            assert any(v != values[0] for v in values), f"constant track {path}{name}"
    # the arrow head moves with the tip but never turns: its rotation is not animated, it
    # is set once (a constant track zeroed by meshcat would lose it)
    head = "/meshcat/force/head"
    assert set(tracks[head]) == {".position"}
    (placed,) = [c for c in commands if c.type == "set_transform" and c.path == head]
    matrix = np.array(umsgpack.unpackb(placed.data)["matrix"]).reshape(4, 4).T
    np.testing.assert_allclose(matrix[:3, 1], -replay.plane.normal)  # along the force
    # the joints turn, the arrow's length follows the force
    assert ".quaternion" in tracks["/meshcat/robot/visuals/upper_arm_0"]
    assert ".scale" in tracks["/meshcat/force/shaft"]


def test_static_html_is_self_contained(paper_result):
    html = static_html(record_scene(load_replay(paper_result)).commands)
    assert "MeshCat.Viewer" in html
    assert "http://" not in html.split("<script>")[0] and "src=" not in html.split("</style>")[0]


def test_missing_result_directory(tmp_path):
    with pytest.raises(VisualizationError, match="is not a directory"):
        load_replay(tmp_path / "nothing")


def test_result_without_scenario_copy(paper_result, tmp_path):
    copy = tmp_path / "result"
    loaded = SimulationResult.load(paper_result)
    loaded.scenario = None  # a result made in Python: no scenario to copy
    loaded.save(copy)
    with pytest.raises(ResultDirectoryError) as info:
        load_replay(copy)
    assert str(info.value) == f"{copy} holds no scenario.toml (write one with `pp-pin run`)"


def test_result_of_another_robot(paper_result, tmp_path):
    copy = tmp_path / "result"
    text = (paper_result / SCENARIO_FILE).read_text()
    with OutputDirectory(copy).transaction() as staging:  # written as pp-pin writes
        SimulationResult.load(paper_result).write(staging)
        (staging / SCENARIO_FILE).write_text(text + "\n[bogus]\n")
    with pytest.raises(VisualizationError, match=r"scenario.toml: bogus: unknown key"):
        load_replay(copy)


def test_unknown_geometry(paper_result):
    with pytest.raises(VisualizationError, match="geometry must be one of visual, collision"):
        load_replay(paper_result, "wireframe")


def test_the_messages_sent_to_meshcat_show_the_task(paper_result):
    """What the viewer is told, message by message: paths, grid, camera, animation tracks."""
    from pp_pin.visualization.scene import DESIRED_COLOR, DESIRED_LIFT

    replay = load_replay(paper_result)
    commands = record_scene(replay).commands
    messages = [umsgpack.unpackb(c.data) for c in commands]
    by_path = {}
    for m in messages:
        by_path.setdefault((m["type"], m["path"]), []).append(m)
    desired = by_path[("set_object", "/meshcat/desired_path")][0]["object"]
    assert desired["object"]["type"] == "Points"
    material = desired["materials"][0]
    assert material["size"] > 0.01 and material["color"] == DESIRED_COLOR
    position = np.frombuffer(
        desired["geometries"][0]["data"]["attributes"]["position"]["array"].data, dtype=np.float32
    ).reshape(-1, 3)
    # lifted out of the surface (normal -z: up) over the trace, in the plane's other axes
    np.testing.assert_allclose(position[:, 2], replay.p_d[0, 2] + DESIRED_LIFT, atol=1e-6)
    trace = by_path[("set_object", "/meshcat/tip_trace")][0]["object"]
    assert trace["object"]["type"] == "Line"
    grid = by_path[("set_property", "/Grid")][0]
    assert (grid["property"], grid["value"]) == ("visible", False)
    camera = by_path[("set_property", "/Cameras/default/rotated/<object>")][0]
    assert camera["property"] == "position" and np.linalg.norm(camera["value"]) > 1.0
    # meshcat orbits the origin: the scene is shifted to put the middle of arm and paths there
    (shift,) = by_path[("set_transform", "/meshcat")]
    centre = -np.array(shift["matrix"]).reshape(4, 4).T[:3, 3]
    points = np.concatenate([replay.p, replay.p_d, np.zeros((1, 3))])
    low, high = points.min(axis=0), points.max(axis=0)  # base at the origin, the circle
    assert np.all(low[:2] < centre[:2]) and np.all(centre[:2] < high[:2])
    assert 0 < centre[2] < 1.0  # the links above the table
    (animation,) = [m for m in messages if m["type"] == "set_animation"]
    tracks = {(a["path"], t["name"]) for a in animation["animations"] for t in a["clip"]["tracks"]}
    robot = {p for p, _ in tracks if p.startswith("/meshcat/robot/")}
    assert robot and all((p, ".quaternion") in tracks for p in robot)
    assert ("/meshcat/force/shaft", ".scale") in tracks


def test_a_replay_of_an_arm_with_continuous_joints(tmp_path):
    """kinova_line's recorded q are joint angles (6); the replay turns them into the full
    URDF model's configuration (cos, sin for each continuous joint), where the tip is."""
    import pinocchio as pin

    from pp_pin.scenario import load_scenario, run_scenario, with_overrides

    scenario = with_overrides(load_scenario("kinova_line"), {"simulation.horizon": 0.01})
    result = run_scenario(scenario)
    assert result["q"].shape[1] == 6
    replay = load_replay(result.save(tmp_path / "kinova"), "collision")
    assert replay.q.shape == (result["t"].size, replay.model.nq) and replay.model.nq > 6
    data = replay.model.createData()
    frame = replay.model.getFrameId("j2s6s200_end_effector")
    for q, p in zip(replay.q[::5], result["p"][::5]):
        pin.framesForwardKinematics(replay.model, data, q)
        tip = data.oMf[frame].act(np.array([0.0, 0.0, 0.03]))  # the scenario's tip offset
        np.testing.assert_allclose(tip, p, atol=1e-12)
