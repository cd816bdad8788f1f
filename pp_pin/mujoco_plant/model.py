"""MuJoCo's model of a pp_pin plant, compiled from the same URDF (`prepare_urdf`) with MjSpec.

What MuJoCo gets, and from where:

- links, joints, inertias: the URDF through MuJoCo's URDF compiler, the locked joints fixed
  at their values; ``[plant]`` ``mass_scale`` scales every body's mass and inertia and
  ``payload`` is a body welded to the tip's link (as `pp_pin.perturbation` does in Pinocchio);
- per joint: ``damping`` = the plant's B, ``frictionloss`` = its F_c (MuJoCo's dry friction
  is a soft constraint, not F_c tanh(θ̇/v): a mapping), ``armature`` = the Pinocchio model's;
  no joint limits (pp_pin's plant has none: the loop checks them and stops);
- gravity: the Pinocchio model's;
- the tip: a sphere of ``contact.tip_radius`` at the tip point, a touch sensor on a site
  around it (MuJoCo's normal contact force: the sum of ``mj_contactForce``'s normal
  components of the tip's contacts), the plane a plane geom; the two collide only with each
  other (an explicit pair, `pp_pin.mujoco_plant.contact_mapping`), with an elliptic cone.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..dynamics import GroundTruthDynamics
from ..exceptions import ScenarioRobotError
from ..perturbation import PlantPerturbation
from ..plane import Plane
from ..robot import Robot
from .contact_mapping import ContactMapping
from .urdf import PreparedUrdf, prepare_urdf

TIP_GEOM, PLANE_GEOM, TOUCH_SITE, PAYLOAD_BODY = (
    "pp_pin_tip_sphere",
    "pp_pin_plane",
    "pp_pin_touch",
    "pp_pin_payload",
)


@dataclass(frozen=True)
class CompiledPlant:
    """MuJoCo's compiled model and what pp_pin needs to drive it.

    Attributes:
        model: The ``mujoco.MjModel``.
        qpos_index: θ_i's entry in ``qpos`` (pp_pin's joint order).
        dof_index: θ̇_i's entry in ``qvel`` and ``qfrc_applied``.
        force_index: The touch sensor's entry in ``sensordata``, or -1 without contact.
        inverse_weight: Â of the tip body [1/kg] (MuJoCo's ``body_invweight0``).
        urdf: The URDF MuJoCo compiled, and what was dropped from it.
    """

    model: object
    qpos_index: tuple[int, ...]
    dof_index: tuple[int, ...]
    force_index: int
    inverse_weight: float
    urdf: PreparedUrdf


def _tip_link(robot: Robot) -> tuple[str, pin.SE3]:
    """The URDF link that carries the tip frame and the tip's placement in it."""
    model = robot.model
    tip = model.frames[robot.tip_frame_id]
    links = [
        f for f in model.frames if f.type == pin.FrameType.BODY and f.parentJoint == tip.parentJoint
    ]
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    link = links[0]
    placement = data.oMf[model.getFrameId(link.name)].actInv(data.oMf[robot.tip_frame_id])
    return link.name, placement


def _quat(rotation: np.ndarray) -> np.ndarray:
    """MuJoCo's quaternion (w, x, y, z) of a rotation matrix."""
    q = pin.Quaternion(np.asarray(rotation, dtype=float))
    return np.array([q.w, q.x, q.y, q.z])


def _plane_frame(plane: Plane) -> np.ndarray:
    """A rotation whose z axis is MuJoCo's plane normal (out of the surface: −n_s)."""
    z = -np.asarray(plane.normal, dtype=float)
    x = np.cross([0.0, 1.0, 0.0], z) if abs(z[1]) < 0.9 else np.cross([1.0, 0.0, 0.0], z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def compile_plant(
    mujoco,
    robot: Robot,
    dynamics: GroundTruthDynamics,
    perturbation: PlantPerturbation | None,
    contact: tuple[Plane, float, ContactMapping] | None,
    integrator: str,
    timestep: float,
) -> CompiledPlant:
    """MuJoCo's model of the plant (see the module's docstring).

    Args:
        mujoco: The ``mujoco`` module.
        robot: The robot as loaded (the URDF, locked joints, tip; not perturbed).
        dynamics: The plant: its joint damping and friction, armature and gravity.
        perturbation: ``[plant]``'s mass scale and payload, or None.
        contact: The plane, the tip radius [m] and the contact mapping, or None.
        integrator: One of `pp_pin.mujoco_plant.settings.INTEGRATORS`.
        timestep: MuJoCo's step [s] (the loop's physics step).

    Raises:
        ScenarioRobotError: MuJoCo's compiler rejects the URDF (its message names the
            element), or its joints are not pp_pin's.
    """
    urdf = prepare_urdf(
        robot.urdf_path, tuple(name for name, _ in robot.locked_joints), robot.model
    )
    try:
        spec = mujoco.MjSpec.from_string(urdf.text)
    except ValueError as exc:
        raise ScenarioRobotError(
            f"robot.urdf: MuJoCo's URDF compiler rejects {robot.urdf_path}: {exc}"
        ) from None
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.option.timestep = timestep
    spec.option.integrator = {
        "euler": mujoco.mjtIntegrator.mjINT_EULER,
        "rk4": mujoco.mjtIntegrator.mjINT_RK4,
        "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    }[integrator]
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.gravity = np.asarray(dynamics.robot.model.gravity.linear, dtype=float)
    names = robot.joint_names
    armature = np.asarray(dynamics.robot.model.armature, dtype=float)
    for joint in spec.joints:
        if joint.name not in names:
            raise ScenarioRobotError(
                f"robot.urdf: joint {joint.name!r} moves in MuJoCo's model of "
                f"{robot.urdf_path} but is not one of pp_pin's joints ({', '.join(names)}); "
                "lock it (robot.locked_joints)"
            )
        joint.limited = mujoco.mjtLimited.mjLIMITED_FALSE
    scale = 1.0 if perturbation is None else perturbation.mass_scale
    for body in spec.bodies[1:]:
        body.mass *= scale
        body.inertia = scale * np.asarray(body.inertia)
        if np.all(np.isfinite(body.fullinertia)):
            body.fullinertia = scale * np.asarray(body.fullinertia)
    link, tip = _tip_link(robot)
    tip_body = spec.body(link)
    if tip_body is None:  # pragma: no cover - every URDF link is a body (fusestatic off)
        raise ScenarioRobotError(f"robot.tip_frame: MuJoCo's model has no body {link!r}")
    if perturbation is not None and perturbation.payload > 0:
        axes = tip.rotation
        tip_body.add_body(
            name=PAYLOAD_BODY,
            pos=tip.act(np.asarray(perturbation.payload_offset, dtype=float)),
            quat=_quat(axes),
            mass=perturbation.payload,
            ipos=np.zeros(3),
            inertia=np.asarray(perturbation.payload_inertia, dtype=float),
            explicitinertial=True,
        )
    if contact is not None:
        plane, radius, mapping = contact
        sphere = mujoco.mjtGeom.mjGEOM_SPHERE
        tip_body.add_geom(
            name=TIP_GEOM,
            type=sphere,
            size=[radius, 0, 0],
            pos=tip.translation,
            contype=0,
            conaffinity=0,
            mass=0,
        )
        tip_body.add_site(
            name=TOUCH_SITE, type=sphere, size=[2 * radius, 0, 0], pos=tip.translation
        )
        spec.worldbody.add_geom(
            name=PLANE_GEOM,
            type=mujoco.mjtGeom.mjGEOM_PLANE,
            size=[0, 0, 1],
            pos=np.asarray(plane.point, dtype=float),
            quat=_quat(_plane_frame(plane)),
            contype=0,
            conaffinity=0,
            mass=0,
        )
        spec.add_pair(
            geomname1=TIP_GEOM,
            geomname2=PLANE_GEOM,
            condim=mapping.condim,
            friction=list(mapping.friction),
            solimp=list(mapping.solimp()),
        )
        spec.add_sensor(
            type=mujoco.mjtSensor.mjSENS_TOUCH, objtype=mujoco.mjtObj.mjOBJ_SITE, objname=TOUCH_SITE
        )
    try:
        model = spec.compile()
    except ValueError as exc:
        raise ScenarioRobotError(
            f"robot.urdf: MuJoCo's compiler rejects {robot.urdf_path}: {exc}"
        ) from None
    if not model.nq == model.nv == model.njnt == len(names):
        raise ScenarioRobotError(  # pragma: no cover - every MuJoCo joint is checked above
            f"robot.urdf: MuJoCo's model has {model.njnt} joints, pp_pin's {len(names)}"
        )
    ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name) for name in names]
    dofs = [int(model.jnt_dofadr[j]) for j in ids]
    # on the compiled model: these fields are the same in every MuJoCo 3.x (MjSpec's differ)
    model.dof_damping[dofs] = dynamics.joint_damping
    model.dof_frictionloss[dofs] = dynamics.joint_friction
    model.dof_armature[dofs] = armature
    mujoco.mj_setConst(model, mujoco.MjData(model))  # the inverse weights with the armature
    tip_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, link)
    weight = float(model.body_invweight0[tip_id, 0])
    force_index = -1
    if contact is not None:
        model.pair_solref[0] = contact[2].solref(weight)
        force_index = int(model.sensor_adr[0])
    return CompiledPlant(
        model,
        tuple(int(model.jnt_qposadr[j]) for j in ids),
        tuple(dofs),
        force_index,
        weight,
        urdf,
    )
