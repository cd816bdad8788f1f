"""The URDF as MuJoCo's URDF compiler gets it: the arm's kinematics and inertias only.

pp_pin's MuJoCo plant needs the links, joints and inertias of the URDF, a sphere at the tip
and a plane: every ``<visual>`` and ``<collision>`` of the URDF is dropped (their meshes are
never loaded, so a mesh MuJoCo cannot read does not matter; `PreparedUrdf.dropped` says what
went), and every locked joint becomes a fixed joint whose origin holds its locked value, as
Pinocchio's reduced model does.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path
from xml.etree import ElementTree

import pinocchio as pin

from ..exceptions import ScenarioRobotError

logger = logging.getLogger(__name__)

COMPILER = {"fusestatic": "false", "discardvisual": "true", "balanceinertia": "false"}
"""MuJoCo's URDF compiler options: every link stays a body (the tip frame's link is found by
name), nothing else is changed."""


@dataclass(frozen=True)
class PreparedUrdf:
    """The URDF text for MuJoCo and what was taken out of it.

    Attributes:
        text: The URDF.
        dropped: Counts of the elements dropped ("visual", "collision", "transmission").
    """

    text: str
    dropped: dict[str, int]


def _lock(joint: ElementTree.Element, placement: pin.SE3) -> None:
    """Make ``joint`` fixed at ``placement`` in its parent link (its origin and motion)."""
    for child in list(joint):
        if child.tag in ("origin", "axis", "limit", "dynamics", "mimic", "safety_controller"):
            joint.remove(child)
    rpy = pin.rpy.matrixToRpy(placement.rotation)
    ElementTree.SubElement(
        joint,
        "origin",
        xyz=" ".join(repr(float(v)) for v in placement.translation),
        rpy=" ".join(repr(float(v)) for v in rpy),
    )
    joint.set("type", "fixed")


def prepare_urdf(path: Path, locked: tuple[str, ...], model: pin.Model) -> PreparedUrdf:
    """The URDF at ``path`` for MuJoCo: geometry dropped, the ``locked`` joints fixed.

    A locked joint is fixed where Pinocchio's reduced ``model`` holds it: its frame (a fixed
    joint's, named after it) in its parent link's.

    Raises:
        ScenarioRobotError: The URDF cannot be read, naming ``robot.urdf``.
    """
    try:
        root = ElementTree.parse(path).getroot()
    except (OSError, ElementTree.ParseError) as exc:
        raise ScenarioRobotError(f"robot.urdf: {path}: {exc}") from None
    dropped = {"visual": 0, "collision": 0, "transmission": 0}
    for link in root.iter("link"):
        for child in list(link):
            if child.tag in ("visual", "collision"):
                link.remove(child)
                dropped[child.tag] += 1
    for child in list(root):
        if child.tag in ("transmission", "gazebo", "mujoco"):
            root.remove(child)
            dropped["transmission"] += child.tag == "transmission"
    joints = {joint.get("name"): joint for joint in root.iter("joint")}
    for name in locked:
        parent = model.frames[model.getFrameId(joints[name].find("parent").get("link"))]
        _lock(
            joints[name],
            parent.placement.inverse() * model.frames[model.getFrameId(name)].placement,
        )
    ElementTree.SubElement(ElementTree.SubElement(root, "mujoco"), "compiler", COMPILER)
    logger.info(
        "%s for MuJoCo: %d visual and %d collision elements dropped (the plant needs only the "
        "tip sphere and the plane)",
        path,
        dropped["visual"],
        dropped["collision"],
    )
    return PreparedUrdf(ElementTree.tostring(root, encoding="unicode"), dropped)
