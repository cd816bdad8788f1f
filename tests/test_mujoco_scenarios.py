"""Scenarios on MuJoCo: bundled ones, an arm no bundled scenario uses, and what is refused."""

import json
import subprocess
import sys

import pytest

from pp_pin.exceptions import ScenarioError, ScenarioRobotError
from pp_pin.scenario import build, load_scenario, run_scenario
from pp_pin.simulation import SimulationResult
from pp_pin.simulation.verdict import STATUSES

pytest.importorskip("mujoco")

MUJOCO = {"plant.engine": "mujoco"}


def test_the_default_engine_is_pinocchio():
    scenario = load_scenario("panda_1khz")
    assert scenario.mujoco is None
    assert build(scenario).simulator.engine is None


@pytest.mark.slow
def test_pp_pin_run_on_mujoco_writes_the_usual_result_with_its_engine(tmp_path):
    out = tmp_path / "run"
    done = subprocess.run(
        [
            sys.executable, "-m", "pp_pin.cli", "run", "panda_1khz",
            "--set", "plant.engine=mujoco", "--set", "simulation.horizon=0.5",
            "--out", str(out), "--no-figures",
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["engine"] == "mujoco" and metrics["status"] in STATUSES
    assert "engine = \"mujoco\"" in (out / "scenario.toml").read_text()
    loaded = SimulationResult.load(out)  # the result readers accept it
    assert loaded.metrics["solver"]["engine"]["integrator"] == "implicitfast"


@pytest.mark.slow
@pytest.mark.parametrize(
    "source, overrides",
    [
        # continuous joints (Pinocchio's q is (cos, sin) for them; θ and MuJoCo: one angle)
        ("kinova_line", {"simulation.mode": "sampled", "simulation.horizon": 0.5}),
        # an arm no bundled scenario uses: example-robot-data's UR10 on the UR5's task
        ("ur5_500hz", {"robot.urdf": "ur10", "simulation.horizon": 0.5}),
    ],
)
def test_other_arms_run_on_mujoco_to_a_defined_verdict(source, overrides):
    result = run_scenario(load_scenario(source, {**MUJOCO, **overrides}))
    assert result.metrics["engine"] == "mujoco"
    assert result.metrics["status"] in STATUSES
    assert result.metrics["t_end"] > 0


def test_the_continuous_loop_is_refused_on_mujoco():
    with pytest.raises(ScenarioError, match=r"simulation\.mode: plant\.engine = \"mujoco\""):
        build(load_scenario("kinova_line", MUJOCO))


def test_viscous_friction_is_refused_naming_its_key():
    overrides = {**MUJOCO, "contact.friction": {"law": "viscous", "coefficient": 2.0}}
    with pytest.raises(ScenarioError, match=r"contact\.friction\.law: 'viscous'"):
        build(load_scenario("panda_1khz", overrides))


def test_mujoco_settings_need_the_mujoco_engine():
    with pytest.raises(ScenarioError, match=r"plant\.mujoco"):
        load_scenario("panda_1khz", {"plant.mujoco": {"integrator": "rk4"}})


def test_a_urdf_mujoco_rejects_is_refused_naming_the_element(tmp_path):
    """An inertia that breaks the triangle inequality: Pinocchio takes it, MuJoCo does not."""
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(
        """<robot name="arm">
  <link name="base"/>
  <link name="upper"><inertial><mass value="1"/><origin xyz="0 0 0.2"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.05" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="tip"><inertial><mass value="0.5"/><origin xyz="0 0 0.1"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="50" velocity="2"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="tip"/>
    <origin xyz="0 0 0.4"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="50" velocity="2"/></joint>
</robot>"""
    )
    scenario = tmp_path / "arm.toml"
    scenario.write_text(
        f"""description = "two links"
[robot]
urdf = "{urdf}"
tip_frame = "tip"
q0 = [0.3, 0.5]
[simulation]
mode = "sampled"
horizon = 0.1
[plant]
engine = "mujoco"
"""
    )
    with pytest.raises(ScenarioRobotError, match=r"robot\.urdf: MuJoCo's compiler rejects"):
        build(load_scenario(scenario))
