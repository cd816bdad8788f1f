"""Scenarios on MuJoCo: bundled ones, an arm no bundled scenario uses, and what is refused."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from pp_pin.exceptions import ScenarioError, ScenarioRobotError
from pp_pin.scenario import build, load_scenario, run_scenario
from pp_pin.simulation import SimulationResult
from pp_pin.simulation.verdict import STATUSES

pytest.importorskip("mujoco")

MUJOCO = {"plant.engine": "mujoco"}
REPO = Path(__file__).resolve().parent.parent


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
    assert 'engine = "mujoco"' in (out / "scenario.toml").read_text()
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
    """A massless turret (its child links carry the inertia): Pinocchio takes it, MuJoCo's
    compiler refuses a moving body without mass, and says which body."""
    text = (REPO / "urdf" / "paper_arm.urdf").read_text()
    turret = text.index('<link name="turret">')
    inertial = slice(text.index("<mass ", turret), text.index("</inertial>", turret))
    urdf = tmp_path / "massless_turret.urdf"
    urdf.write_text(
        text[: inertial.start]
        + '<mass value="0" /><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0" />'
        + text[inertial.stop :]
    )
    build(load_scenario("paper_sampled", {"robot.urdf": str(urdf)}))  # pp_pin's plant takes it
    with pytest.raises(
        ScenarioRobotError, match=r"robot\.urdf: MuJoCo's compiler rejects .*turret"
    ):
        build(load_scenario("paper_sampled", {**MUJOCO, "robot.urdf": str(urdf)}))


def test_a_sweep_varies_the_engine_like_any_key(tmp_path):
    """``pp-pin sweep --set plant.engine=pinocchio,mujoco``: one row per engine; the kept
    results say which engine made them."""
    from pp_pin.sweep.runner import Variation, run_variation

    rows = []
    for i, engine in enumerate(("pinocchio", "mujoco")):
        overrides = {"plant.engine": engine, "simulation.horizon": 0.3}
        rows.append(run_variation(Variation(i, "panda_1khz", overrides, str(tmp_path / engine))))
    assert [(r["plant.engine"], r["status"]) for r in rows] == [
        ("pinocchio", "finished"),
        ("mujoco", "finished"),
    ]
    assert rows[0]["xi_max_f"] != rows[1]["xi_max_f"]  # two worlds
    for engine in ("pinocchio", "mujoco"):
        kept = SimulationResult.load(tmp_path / engine)
        assert kept.metrics["engine"] == engine
