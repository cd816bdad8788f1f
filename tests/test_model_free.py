"""The paper's central claim, made true by construction: the controller sees kinematics only."""

import ast
from pathlib import Path

import numpy as np
import pytest

import pp_pin
from pp_pin import (
    ContactModel,
    CoulombFriction,
    GroundTruthDynamics,
    HuntCrossley,
    KinematicModel,
    PowerLaw,
    PrescribedPerformanceController,
    load_robot,
)

PACKAGE = Path(pp_pin.__file__).parent
FORBIDDEN_MODULES = (
    "pp_pin.dynamics",
    "pp_pin.contact",
    "pp_pin.simulation",
    "pp_pin.robot",
    "pp_pin.scenario",
    "pp_pin.cli",
)
FORBIDDEN_NAMES = {
    "aba",
    "rnea",
    "crba",
    "computeMinverse",
    "nonLinearEffects",
    "computeGeneralizedGravity",
    "computeCoriolisMatrix",
    "forwardDynamics",
    "computeAllTerms",
    "computeKineticEnergy",
    "computePotentialEnergy",
    "inertias",
    "mass",
    "gravity",
    "rotorInertia",
    "armature",
    "damping_model",
}
ALLOWED_FUNCTIONS = {"strip_dynamics"}  # where kinematics.py zeroes the dynamic parameters


def _module_file(name):
    relative = Path(*name.split(".")[1:])
    package = PACKAGE / relative / "__init__.py"
    return package if package.exists() else PACKAGE / relative.with_suffix(".py")


def _imports(name):
    """pp_pin modules imported by module ``name`` (and by the packages that contain them)."""
    path = _module_file(name)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            base = package.split(".")
            if node.level:
                base = base[: len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module
            if target.startswith("pp_pin"):
                found.add(target)
                for alias in node.names:
                    candidate = f"{target}.{alias.name}"
                    if _module_file(candidate).exists():
                        found.add(candidate)
        elif isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("pp_pin")}
    parents = {".".join(m.split(".")[:i]) for m in found for i in range(2, m.count(".") + 1)}
    return found | parents


def _closure(root):
    seen, todo = set(), [root]
    while todo:
        name = todo.pop()
        if name in seen or name == "pp_pin":
            continue
        seen.add(name)
        todo.extend(_imports(name))
    return seen


def test_control_package_imports_no_dynamics():
    closure = _closure("pp_pin.control")
    assert "pp_pin.kinematics" in closure and "pp_pin.control.prescribed_performance" in closure
    leaked = sorted(m for m in closure if m.startswith(FORBIDDEN_MODULES))
    assert leaked == [], f"the controller can reach {leaked}"


def test_control_code_names_no_dynamics():
    offenders = []
    for name in sorted(_closure("pp_pin.control")):
        tree = ast.parse(_module_file(name).read_text())
        allowed = {
            id(n)
            for f in ast.walk(tree)
            if isinstance(f, ast.FunctionDef) and f.name in ALLOWED_FUNCTIONS
            for n in ast.walk(f)
        }
        for node in ast.walk(tree):
            word = (
                node.attr
                if isinstance(node, ast.Attribute)
                else node.id
                if isinstance(node, ast.Name)
                else None
            )
            if word in FORBIDDEN_NAMES and id(node) not in allowed:
                offenders.append(f"{name}:{node.lineno}: {word}")
    assert offenders == []


def test_the_static_check_would_catch_a_dynamics_import(tmp_path, monkeypatch):
    """The checker is not vacuous: a module that imports the simulator is flagged."""
    assert "pp_pin.dynamics" in _closure("pp_pin.simulation")
    assert "pp_pin.contact" in _closure("pp_pin.dynamics")


def _heavier_arm(tmp_path):
    text = (PACKAGE.parent / "urdf" / "paper_arm.urdf").read_text()
    text = text.replace('<mass value="0.5" />', '<mass value="1.7" />')
    text = text.replace('ixx="0.05"', 'ixx="0.31"').replace('izz="0.001"', 'izz="0.02"')
    assert text != (PACKAGE.parent / "urdf" / "paper_arm.urdf").read_text()
    path = tmp_path / "heavy_arm.urdf"
    path.write_text(text)
    return load_robot(path, "fingertip")


def test_identical_torques_for_different_inertias_and_contact_laws(paper_setup, tmp_path, rng):
    paper = paper_setup.robot
    heavy = _heavier_arm(tmp_path)
    assert heavy.model.inertias[3].mass != paper.model.inertias[3].mass
    task, gains = paper_setup.task, paper_setup.controller.gains
    controllers = [
        PrescribedPerformanceController(KinematicModel(r.model, "fingertip"), task, gains)
        for r in (paper, heavy)
    ]
    # the plants differ too (inertia and contact law); the controllers cannot tell
    plants = [
        GroundTruthDynamics(
            paper, ContactModel(task.plane, PowerLaw(5000.0), CoulombFriction(0.5), 0.05)
        ),
        GroundTruthDynamics(
            heavy, ContactModel(task.plane, HuntCrossley(2e4, 2.0, 1.0), None, 0.05)
        ),
    ]
    q0 = np.array([np.pi / 4, 0.7849, np.pi / 2])
    for c in controllers:
        c.reset(q0, np.zeros(3), 3.0, 4.0)
    compared = 0
    for _ in range(20):
        t = float(rng.uniform(0, 0.05))
        q, dq = q0 + rng.normal(scale=1e-3, size=3), rng.normal(scale=0.3, size=3)
        f = 3 - 2 * np.cos(t) + float(rng.uniform(0.01, 1.0))
        try:
            torques = [c.torque(t, q, dq, f) for c in controllers]
        except pp_pin.exceptions.OutsideDomainError:
            continue
        compared += 1
        np.testing.assert_array_equal(torques[0], torques[1])
        accelerations = [p.acceleration(q, dq, torques[0], p.contact_state(q, dq)) for p in plants]
        assert np.abs(accelerations[0] - accelerations[1]).max() > 1e-3  # the plants do differ
    assert compared >= 10


def test_controller_holds_only_a_stripped_copy(paper_setup):
    kin = paper_setup.controller.kinematics
    assert isinstance(kin, KinematicModel)
    assert kin._model is not paper_setup.robot.model
    assert all(i.mass == 0 for i in kin._model.inertias)
    assert all(i.mass == 0 for i in paper_setup.controller.kinematics._model.inertias)
    assert sum(i.mass for i in paper_setup.robot.model.inertias) == pytest.approx(1.1)
