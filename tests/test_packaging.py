"""The wheel: built from the checkout, it carries its data files and works outside the checkout.

Building uses build isolation, so it downloads the build requirements (scikit-build-core,
nanobind, libpinocchio, cmeel-eigen) from the package index, and compiles pp_pin._native in
a build folder of its own (the checkout's build/ is left to the editable install).
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
DATA_FILES = ("pp_pin/urdf/paper_arm.urdf", "pp_pin/scenarios/paper.toml", "pp_pin/py.typed")


def run(command: list[str], timeout: float = 600, **kwargs) -> subprocess.CompletedProcess:
    done = subprocess.run(command, capture_output=True, text=True, timeout=timeout, **kwargs)
    assert done.returncode == 0, f"{command} failed:\n{done.stdout}\n{done.stderr}"
    return done


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    outdir = tmp_path_factory.mktemp("dist")
    build_dir = tmp_path_factory.mktemp("build")
    run(
        [
            sys.executable,
            "-m",
            "build",
            "--wheel",
            "--outdir",
            str(outdir),
            f"--config-setting=build-dir={build_dir}",
        ],
        timeout=1800,  # it compiles the core
        cwd=REPO,
    )
    wheels = list(outdir.glob("pp_pin-*.whl"))
    assert len(wheels) == 1, wheels
    return wheels[0]


def test_wheel_contains_the_data_files(wheel):
    with zipfile.ZipFile(wheel) as archive:
        names = set(archive.namelist())
        assert set(DATA_FILES) <= names, sorted(names)
        urdf = archive.read("pp_pin/urdf/paper_arm.urdf").decode()
        scenario = archive.read("pp_pin/scenarios/paper.toml").decode()
        entry_points = next(n for n in names if n.endswith(".dist-info/entry_points.txt"))
        console = archive.read(entry_points).decode()
    assert urdf == (REPO / "urdf" / "paper_arm.urdf").read_text()
    assert scenario == (REPO / "pp_pin" / "scenarios" / "paper.toml").read_text()
    assert "pp-pin = pp_pin.cli:main" in console.splitlines()


def test_installed_wheel_works_outside_the_checkout(wheel, tmp_path):
    assert not tmp_path.resolve().is_relative_to(REPO)
    site = tmp_path / "site"
    run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "--quiet",
            "--disable-pip-version-check",
            "--no-deps",
            "--no-index",
            "--target",
            str(site),
            str(wheel),
        ]
    )
    script = textwrap.dedent(f"""
        from pathlib import Path
        import pp_pin
        from pp_pin import load_robot
        from pp_pin.scenario import load_scenario

        site = Path({str(site)!r}).resolve()
        assert Path(pp_pin.__file__).resolve().is_relative_to(site), pp_pin.__file__
        robot = load_robot("paper_arm", "fingertip")
        assert robot.urdf_path.resolve().is_relative_to(site), robot.urdf_path
        assert robot.nq == 3
        scenario = load_scenario("paper")
        assert scenario.robot == "paper_arm", scenario.robot
        print("OK")
    """)
    # without site (-S): the checkout's editable install, an import hook that a .pth file
    # installs, must not serve pp_pin; the other installed packages stay on the path
    paths = [str(site)] + [p for p in sys.path if p and Path(p).resolve() != REPO]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(paths)}
    done = run([sys.executable, "-S", "-c", script], cwd=tmp_path, env=env)
    assert done.stdout == "OK\n"
