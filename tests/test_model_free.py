"""The paper's central claim, made true by construction: the controller sees kinematics only.

Three proofs, each for the Python code and for the compiled core (src/native): static (what
the controller's sources can reach and name), bit-identical torques from arms and contacts
that differ in every dynamic parameter, and a runtime trap (every dynamics entry point
raising while the controller runs).
"""

import ast
import copy
import re
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from pp_pin._native.testing import trap_plant

import pp_pin
from pp_pin import (
    ContactModel,
    CoulombFriction,
    GroundTruthDynamics,
    KinematicModel,
    Plane,
    PowerLaw,
    PPCGains,
    PrescribedPerformanceController,
    load_robot,
)
from pp_pin._compiled import describe, native
from pp_pin._resources import scenario_dir
from pp_pin.scenario import build, parse_scenario

if sys.version_info >= (3, 11):
    import tomllib
else:
    import tomli as tomllib

PACKAGE = Path(pp_pin.__file__).parent
FORBIDDEN_MODULES = (
    "pp_pin.actuators",
    "pp_pin.dynamics",
    "pp_pin.perturbation",
    "pp_pin.contact",
    "pp_pin.simulation",
    "pp_pin.robot",
    "pp_pin.scenario",
    "pp_pin.cli",
    "pp_pin.baselines",
    "pp_pin.mujoco_plant",
)
DYNAMICS_FUNCTIONS = (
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
    "computeStaticTorque",
    "centerOfMass",
    "ccrba",
)
# the compiled core's plant side: the controller's Python code must not name it either
COMPILED_PLANT = {
    "Plant",
    "Dynamics",
    "ContactModel",
    "ClosedLoop",
    "simulate_continuous",
    "simulate_sampled",
    "inverse_dynamics",
    "mass_matrix",
    "Physics",
    "RungeKuttaPhysics",
    "MujocoPhysics",
    "MujocoAddresses",
}
FORBIDDEN_NAMES = (
    set(DYNAMICS_FUNCTIONS)
    | COMPILED_PLANT
    | {
        "inertias",
        "inertia",
        "mass",
        "gravity",
        "rotorInertia",
        "armature",
    }
)
# where kinematics.py zeroes the dynamic parameters, and where _compiled.py copies a model
# (the stripped one, for the controller: the compiled Kinematics refuses any other)
ALLOWED_FUNCTIONS = {"strip_dynamics", "describe"}
NATIVE = PACKAGE.parent / "src" / "native"
# the compiled controller: the law, its task and references, the kinematics it holds
CONTROLLER_SOURCES = (
    "prescribed_performance.hpp",
    "prescribed_performance.cpp",
    "controller.hpp",
    "task.hpp",
    "task.cpp",
    "references.hpp",
    "references.cpp",
    "envelope.hpp",
    "kinematics.hpp",
    "kinematics.cpp",
)
# what they may include besides each other: the model's description and builder, and
# Pinocchio's kinematics
ALLOWED_INCLUDES = {"description.hpp", "model.hpp"} | {
    f"pinocchio/{name}.hpp"
    for name in ("multibody", "algorithm/frames", "algorithm/jacobian", "algorithm/kinematics")
}
NATIVE_FORBIDDEN = re.compile(
    r"\b("
    + "|".join(sorted(set(DYNAMICS_FUNCTIONS) | COMPILED_PLANT))
    + r"|inertias|inertia|mass|gravity|armature|NormalForceLaw|FrictionLaw|contact)\b"
)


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


def _native_offenders(name: str) -> list[str]:
    """Includes and names in a compiled source that the controller must not have."""
    text = (NATIVE / name).read_text()
    code = re.sub(r"//[^\n]*|/\*.*?\*/", "", text, flags=re.S)  # without comments
    offenders = []
    for include in re.findall(r'#include\s*[<"]([^>"]+)[>"]', code):
        local = (NATIVE / include).exists()
        allowed = (
            include in CONTROLLER_SOURCES
            or include in ALLOWED_INCLUDES
            or (not local and not include.startswith("pinocchio/"))  # Eigen, the standard
        )
        if not allowed:
            offenders.append(f"{name}: #include {include}")
    offenders += [f"{name}: {m.group(0)}" for m in NATIVE_FORBIDDEN.finditer(code)]
    return offenders


def test_compiled_controller_sources_reach_no_dynamics():
    """The compiled law, its task, references and kinematics include no dynamics header and
    name no dynamics algorithm, plant class, contact law or dynamic parameter."""
    assert all((NATIVE / name).exists() for name in CONTROLLER_SOURCES)
    assert [o for name in CONTROLLER_SOURCES for o in _native_offenders(name)] == []


def test_the_compiled_static_check_would_catch_the_plant():
    """Not vacuous: the plant's sources are caught (includes and names)."""
    assert any("aba" in o for o in _native_offenders("dynamics.cpp"))
    assert any("#include dynamics.hpp" in o for o in _native_offenders("plant.hpp"))
    assert any(
        "#include pinocchio/algorithm/aba.hpp" in o for o in _native_offenders("dynamics.cpp")
    )


def test_compiled_kinematics_refuses_a_model_with_dynamics(paper_robot):
    """The compiled controller's kinematics are built from the stripped copy only."""
    full = describe(paper_robot.model, paper_robot.tip_frame_id)
    assert full.has_dynamic_parameters()
    with pytest.raises(ValueError, match="without dynamic parameters"):
        native.Kinematics(full)
    kinematics = KinematicModel(paper_robot.model, "fingertip")
    stripped = describe(kinematics._model, kinematics._model.getFrameId("fingertip"))
    assert not stripped.has_dynamic_parameters()


def test_the_static_check_would_catch_a_dynamics_import():
    """The checker is not vacuous: the modules that do reach the dynamics are found."""
    assert "pp_pin.dynamics" in _closure("pp_pin.simulation")
    assert "pp_pin.contact" in _closure("pp_pin.dynamics")


def _heavier_arm(tmp_path):
    """The paper arm with 3.4 times heavier links (a physical inertia: the two long links'
    I_xx = I_yy = 0.17 <= I_yy + I_zz) and Coulomb friction in every joint."""
    text = (PACKAGE.parent / "urdf" / "paper_arm.urdf").read_text()
    text = text.replace('<mass value="0.5" />', '<mass value="1.7" />')
    text = text.replace(
        'ixx="0.05" ixy="0.0" ixz="0.0" iyy="0.05" iyz="0.0" izz="0.001"',
        'ixx="0.17" ixy="0.0" ixz="0.0" iyy="0.17" iyz="0.0" izz="0.0034"',
    )
    text = text.replace('friction="0.0"', 'friction="1.5"')
    assert text != (PACKAGE.parent / "urdf" / "paper_arm.urdf").read_text()
    path = tmp_path / "heavy_arm.urdf"
    path.write_text(text)
    return load_robot(path, "fingertip")


def _variant(paper_data, paper_setup, urdf: str, law: dict, friction: dict, **tables):
    """The paper scenario on another arm and contact law, with the paper's plane."""
    data = copy.deepcopy(paper_data)
    data["robot"]["urdf"] = urdf
    data["contact"]["normal_force"] = law
    data["contact"]["friction"] = friction
    data["contact"]["plane"] = {
        "normal": [0.0, 0.0, -1.0],
        "point": paper_setup.plane.point.tolist(),
    }
    data.update(tables)
    return build(parse_scenario(data))


def test_identical_torques_for_different_inertias_drives_payloads_friction_and_contact_laws(
    paper_setup, tmp_path, rng
):
    """Two full builds that differ in every inertia, in the drives' model and compensation,
    in a tool at the tip the drives do not know, in the joint friction and in the contact
    law: the controllers they produce give bit-identical torques for identical
    measurements, while the plants and what the drives add differ."""
    paper_data = tomllib.loads((scenario_dir() / "paper.toml").read_text())
    heavy = _heavier_arm(tmp_path)
    other = _variant(
        paper_data,
        paper_setup,
        str(heavy.urdf_path),
        {"law": "hunt_crossley", "stiffness": 2e4, "exponent": 2.0, "damping": 1.0},
        {"law": "viscous", "coefficient": 3.0},
        actuators={"gravity_compensation": "drive", "friction_compensation": True},
        plant={
            "mass_scale": 1.3,
            "payload": 0.4,
            "payload_offset": [0.01, -0.02, 0.03],
            "payload_inertia": [2e-3, 3e-3, 4e-3],
            "friction_scale": 0.5,
        },
    )
    assert other.robot.model.inertias[3].mass != paper_setup.robot.model.inertias[3].mass
    assert type(other.dynamics.contact.normal_law) is not type(
        paper_setup.dynamics.contact.normal_law
    )
    # the plant: heavier again, the tool at the tip, half the URDF's friction
    plant_mass = sum(i.mass for i in other.dynamics.model.inertias)
    assert plant_mass == pytest.approx(1.3 * sum(i.mass for i in heavy.model.inertias) + 0.4)
    np.testing.assert_array_equal(other.dynamics.joint_friction, [0.75, 0.75, 0.75])
    # the drives compensate with the URDF as loaded, which knows neither of those
    drive = other.simulator.compensation
    assert drive is not None and paper_setup.simulator.compensation is None
    q0 = np.array([np.pi / 4, 0.7849, np.pi / 2])
    gravity = pin.computeGeneralizedGravity(heavy.model, heavy.model.createData(), q0)
    np.testing.assert_allclose(drive.torque(q0, np.zeros(3)), gravity, rtol=1e-12)
    plant_gravity = pin.computeGeneralizedGravity(
        other.dynamics.model, other.dynamics.model.createData(), q0
    )
    assert np.abs(plant_gravity - gravity).max() > 0.5  # the residual the controller absorbs
    controllers = [paper_setup.controller, other.controller]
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
        # the plants really differ: same command, different motion and measured force
        plants = (paper_setup.dynamics, other.dynamics)
        states = [p.contact_state(q, dq) for p in plants]
        assert abs(states[0].normal_force - states[1].normal_force) > 1e-3
        accelerations = [p.acceleration(q, dq, torques[0], s) for p, s in zip(plants, states)]
        assert np.abs(accelerations[0] - accelerations[1]).max() > 1e-3
        # and the drives add their model's friction (the URDF's 1.5 N m) to the command
        friction = drive.torque(q, dq) - drive.torque(q, np.zeros(3))
        np.testing.assert_allclose(friction, 1.5 * np.tanh(dq / 0.01), rtol=1e-12)
    assert compared >= 10


def test_controller_runs_with_every_dynamics_entry_point_disabled(paper_setup, monkeypatch, rng):
    """At run time: with Pinocchio's dynamics, the plant and the contact laws all raising,
    reset() and torque() still work."""

    def forbidden(*args, **kwargs):
        raise AssertionError("the controller called a dynamics function")

    for name in DYNAMICS_FUNCTIONS:
        if hasattr(pin, name):
            monkeypatch.setattr(pin, name, forbidden)
    for cls, names in (
        (
            GroundTruthDynamics,
            ("contact_state", "acceleration", "inverse_dynamics", "tip_position", "tip_rotation"),
        ),
        (ContactModel, ("evaluate", "penetration", "native")),
        (PowerLaw, ("force", "stiffness", "damping", "penetration", "native")),
        (CoulombFriction, ("force", "native")),
    ):
        for name in names:
            monkeypatch.setattr(cls, name, forbidden)
    with pytest.raises(AssertionError, match="dynamics function"):
        pin.aba(None)  # the trap is armed
    plant = paper_setup.dynamics.native
    q0 = np.array([np.pi / 4, 0.7849, np.pi / 2])
    trap_plant(True)  # and the compiled plant's: Pinocchio's C++ ABA/RNEA/CRBA, contact
    try:
        with pytest.raises(RuntimeError, match="trapped"):
            plant.contact_state(q0, np.zeros(3))
        controller = paper_setup.controller
        controller.reset(q0, np.zeros(3), 3.0, 4.0)
        u = controller.torque(0.01, q0 + 1e-4, rng.normal(size=3) * 0.1, 3.2)
        signals = controller.signals(0.02, q0 - 1e-4, rng.normal(size=3) * 0.1, 3.1)
    finally:
        trap_plant(False)
    assert np.all(np.isfinite(u)) and np.all(np.isfinite(signals.torque))
    assert np.all(np.isfinite(plant.contact_state(q0, np.zeros(3))[3]))  # disarmed again


def test_controller_holds_only_a_stripped_copy(paper_setup):
    kin = paper_setup.controller.kinematics
    assert isinstance(kin, KinematicModel)
    assert kin._model is not paper_setup.robot.model
    assert all(i.mass == 0 and np.all(i.inertia == 0) for i in kin._model.inertias)
    assert np.all(kin._model.gravity.vector == 0)
    assert sum(i.mass for i in paper_setup.robot.model.inertias) == pytest.approx(1.1)
    assert np.any(paper_setup.robot.model.gravity.vector != 0)  # the copy, not the model
    # the same kinematic tree: the tip where the full model puts it
    model, data = paper_setup.robot.model, paper_setup.robot.model.createData()
    q = np.array([0.3, 0.9, 1.2])
    pin.framesForwardKinematics(model, data, q)
    tip = data.oMf[paper_setup.robot.tip_frame_id].translation
    np.testing.assert_allclose(kin.tip_position(q), tip, rtol=0, atol=1e-15)


def test_identical_torques_on_the_panda_with_other_inertias(rng):
    """The same check on the 7-DoF Panda: every link's inertia scaled and shifted."""
    from arms import load_arm, wide_task

    panda, _, q0 = load_arm("panda")
    heavy_model = pin.Model(panda.model)
    for i in range(1, heavy_model.njoints):
        inertia = heavy_model.inertias[i]
        heavy_model.inertias[i] = pin.Inertia(
            2.5 * inertia.mass + 0.3,
            inertia.lever + rng.normal(scale=0.02, size=3),
            3.0 * inertia.inertia + 0.01 * np.eye(3),
        )
    assert heavy_model.inertias[4].mass != panda.model.inertias[4].mass
    kinematics = [KinematicModel(m, panda.tip_frame) for m in (panda.model, heavy_model)]
    task = wide_task(kinematics[0], q0)
    controllers = [PrescribedPerformanceController(k, task, PPCGains.paper()) for k in kinematics]
    for c in controllers:
        c.reset(q0, np.zeros(7), 3.0, 4.0)
    for _ in range(10):
        t = float(rng.uniform(0, 1))
        q, dq = q0 + rng.normal(scale=0.02, size=7), rng.normal(scale=0.3, size=7)
        f = 3 - np.cos(t) + float(rng.uniform(0.2, 3.0))
        torques = [c.torque(t, q, dq, f) for c in controllers]
        np.testing.assert_array_equal(torques[0], torques[1])
        assert np.abs(torques[0]).max() > 0


def test_every_compiled_plant_entry_point_refuses_while_trapped(paper_robot):
    """The trap that the test above relies on covers each entry point of the compiled plant
    on its own (forward kinematics of the tip, ABA, RNEA, CRBA, the drives' gravity and the
    contact laws), so that a controller calling any of them would be caught."""
    from pp_pin.actuators import Actuators

    contact = ContactModel(Plane([0, 0, 0.1], [0, 0, -1]), PowerLaw(5000.0), None, 0.05)
    free = GroundTruthDynamics(paper_robot, None)  # contact_state is the tip's kinematics
    drives = Actuators(gravity_compensation="drive").compensation(paper_robot.model, 0.05)
    q, zero = np.array([np.pi / 4, 0.7849, np.pi / 2]), np.zeros(3)
    calls = {
        "tip kinematics": lambda: free.native.contact_state(q, zero),
        "ABA": lambda: free.native.acceleration(q, zero, zero, 0.0, zero, zero),
        "RNEA": lambda: free.inverse_dynamics(q, zero, zero),
        "CRBA": lambda: free.mass_matrix(q),
        "the drives' gravity": lambda: drives.torque(q, zero),
        "the contact law": lambda: contact.native.evaluate(zero, zero, zero),
    }
    for name, call in calls.items():
        call()  # disarmed: it works
        native.testing.trap_plant(True)
        try:
            call()
        except RuntimeError as exc:
            assert "trapped" in str(exc), name
        else:
            pytest.fail(f"{name} ran while the plant was trapped")
        finally:
            native.testing.trap_plant(False)
