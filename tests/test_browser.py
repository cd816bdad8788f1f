"""Headless Chromium (WebGL by SwiftShader) draws the live viewer and the exported HTML.

Needs the Debian package ``chromium`` (.ci/run installs it): missing, these tests fail in
CI (CI=true) and are skipped elsewhere.
"""

from __future__ import annotations

import io
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from pp_pin.visualization import MeshcatServer, load_replay, record_scene, static_html
from pp_pin.visualization.scene import DESIRED_PATH, PLANE, PLANE_COLOR, ROBOT

pytestmark = pytest.mark.browser
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--enable-unsafe-swiftshader", "--use-angle=swiftshader"]
ROBOT_GREY = (153, 153, 166)  # paper_arm.urdf: rgba 0.6 0.6 0.65
TIMEOUT = 60_000  # [ms], page loads only; never compared to a measured time

if not Path(CHROMIUM).is_file():
    if os.environ.get("CI") == "true":
        pytest.fail(f"chromium not found at {CHROMIUM}: .ci/run must install it", pytrace=False)
    pytest.skip("chromium is not installed (apt-get install chromium)", allow_module_level=True)


def run(tmp_path_factory, name: str, horizon: float) -> Path:
    out = tmp_path_factory.mktemp("browser") / name
    done = subprocess.run(
        [sys.executable, "-m", "pp_pin.cli", "run", name, "--out", str(out)]
        + ["--horizon", str(horizon), "--no-figures"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    return out


@pytest.fixture(scope="module")
def paper_result(tmp_path_factory):
    return run(tmp_path_factory, "paper", 0.5)


@pytest.fixture(scope="module")
def panda_result(tmp_path_factory):
    return run(tmp_path_factory, "panda_tilted_circle", 1.0)


@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright

    before = chromium_pids()
    with sync_playwright() as playwright:
        chromium = playwright.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        assert chromium_pids() - before, "no chromium process started"
        yield chromium
        chromium.close()
    for _ in range(50):  # closing is asynchronous in the processes' own time
        if not chromium_pids() - before:
            break
        time.sleep(0.1)
    assert chromium_pids() - before == set(), "chromium processes left behind"


def chromium_pids() -> set[int]:
    """Process ids of the running chromium processes."""
    done = subprocess.run(["ps", "-o", "pid=,ppid=,comm=", "-e"], capture_output=True, text=True)
    rows = [line.split(None, 2) for line in done.stdout.splitlines()]
    return {int(pid) for pid, _, comm in rows if "chrom" in comm}


def pixels(page) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(page.screenshot())).convert("RGB")).astype(int)


def hidden_difference(page, node: str) -> tuple[int, np.ndarray]:
    """Pixels that change when ``node`` is hidden, and their median colour when shown."""
    shown = pixels(page)
    toggle = (
        "(v) => {{ viewer.scene_tree.find(['meshcat', '{}']).object.visible = v; "
        "viewer.set_dirty(); }}"
    )
    page.evaluate(toggle.format(node), False)
    page.wait_for_timeout(300)
    hidden = pixels(page)
    page.evaluate(toggle.format(node), True)
    page.wait_for_timeout(300)
    changed = np.abs(shown - hidden).sum(axis=-1) > 30
    return int(changed.sum()), np.median(shown[changed], axis=0) if changed.any() else None


def seek(page, t: float) -> np.ndarray:
    page.evaluate(f"viewer.animator.pause(); viewer.animator.seek({t})")
    page.wait_for_timeout(300)  # a few frames to render; not a measurement
    return pixels(page)


def check_drawn_and_animated(page, empty: np.ndarray, grey: tuple | None = ROBOT_GREY) -> None:
    start = seek(page, 0.0)
    assert (np.abs(start - empty).sum(axis=-1) > 30).mean() > 0.01, "same as an empty scene"
    robot, robot_colour = hidden_difference(page, ROBOT)
    assert robot > 500, f"hiding the robot changes {robot} pixels"
    if grey is not None:
        assert np.abs(robot_colour - grey).max() < 60, robot_colour  # its grey links
    path, path_colour = hidden_difference(page, DESIRED_PATH)
    assert path > 100, f"hiding the desired path changes {path} pixels"
    red, green, blue = path_colour
    assert green > red + 20 and green > blue + 20, path_colour  # green, shaded or not
    plane, plane_colour = hidden_difference(page, PLANE)
    assert plane > 500, f"hiding the plane changes {plane} pixels"
    blue = ((PLANE_COLOR >> 16) & 255, (PLANE_COLOR >> 8) & 255, PLANE_COLOR & 255)
    assert np.abs(plane_colour - blue).max() < 60, plane_colour
    later = seek(page, 0.5)
    changed = np.abs(start - later).sum(axis=-1) > 30
    assert changed.sum() > 100, "the picture does not change over the animation"


@pytest.fixture(scope="module")
def empty_scene(browser, tmp_path_factory):
    path = tmp_path_factory.mktemp("empty") / "empty.html"
    path.write_text(static_html([]))
    page = browser.new_page(viewport={"width": 640, "height": 480})
    page.goto(path.as_uri())
    page.wait_for_function("window.ppPinReady === true", timeout=TIMEOUT)
    image = pixels(page)
    page.close()
    return image


def test_exported_html_draws_robot_and_plane(browser, paper_result, empty_scene, tmp_path):
    path = tmp_path / "replay.html"
    path.write_text(static_html(record_scene(load_replay(paper_result)).commands))
    page = browser.new_page(viewport={"width": 640, "height": 480})
    requests = []
    page.on("request", lambda r: requests.append(r.url))
    page.goto(path.as_uri())
    page.wait_for_function("window.ppPinReady === true", timeout=TIMEOUT)
    check_drawn_and_animated(page, empty_scene)
    assert [u for u in requests if not u.startswith(("file:", "data:", "blob:"))] == []
    page.close()


def test_exported_panda_draws_robot_plane_and_path(browser, panda_result, empty_scene, tmp_path):
    """The Panda: meshes of example-robot-data (collision geometry), a tilted plane."""
    path = tmp_path / "panda.html"
    path.write_text(static_html(record_scene(load_replay(panda_result, "collision")).commands))
    page = browser.new_page(viewport={"width": 640, "height": 480})
    page.goto(path.as_uri())
    page.wait_for_function("window.ppPinReady === true", timeout=TIMEOUT)
    check_drawn_and_animated(page, empty_scene, grey=None)
    page.close()


def test_live_viewer_draws_robot_and_plane(browser, paper_result, empty_scene):
    commands = record_scene(load_replay(paper_result)).commands
    with MeshcatServer() as server:
        pid = server.pid
        server.send(commands)
        page = browser.new_page(viewport={"width": 640, "height": 480})
        page.goto(server.web_url)
        page.wait_for_function(
            "typeof viewer !== 'undefined' && viewer.animator.actions.length > 0",
            timeout=TIMEOUT,
        )
        check_drawn_and_animated(page, empty_scene)
        page.close()
    assert not os.path.exists(f"/proc/{pid}")
