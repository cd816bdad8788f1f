"""Generate ``urdf/paper_arm.urdf``: the spatial 3-DOF arm of the paper's Section V.

Joint 1 turns the turret about the vertical axis; joints 2 and 3 pitch about the turret's
y axis, both measured from the vertical, so the radial reach is l2 sin q2 + l3 sin(q2 + q3).
Centres of mass are at mid-link, inertia axes have z along the link. The tip frame
``fingertip`` is the centre of the 0.05 m hemispherical fingertip at the end of link 3.
The paper gives no turret mass: the turret only spins about its own axis, so its mass
does not enter the dynamics; only Iz1 does.

Usage: ``python scripts/make_paper_arm.py`` (write) or ``--check`` (exit 1 if stale).
"""

import argparse
import sys
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
from yourdfpy import (
    URDF,
    Color,
    Cylinder,
    Dynamics,
    Geometry,
    Inertial,
    Joint,
    Limit,
    Link,
    Material,
    Robot,
    Sphere,
    Visual,
)

L2, L3 = 0.8, 0.8  # link lengths [m]
M2, M3 = 0.5, 0.5  # link masses [kg]
IZ1, IZ2, IZ3 = 1e-3, 1e-3, 1e-3  # inertias about the link axes [kg m^2]
IX2 = IY2 = IX3 = IY3 = 5e-2  # inertias across the links [kg m^2]
M1 = 0.1  # turret mass [kg]: not in the paper, has no effect (see above)
TIP_RADIUS = 0.05  # fingertip radius [m]
EFFORT, VELOCITY = 1000.0, 10.0  # not in the paper: loose limits [N m], [rad/s]
OUT = Path(__file__).resolve().parent.parent / "urdf" / "paper_arm.urdf"


def _origin(z: float = 0.0) -> np.ndarray:
    pose = np.eye(4)
    pose[2, 3] = z
    return pose


def _link(name: str, mass: float, diag: tuple, length: float, radius: float) -> Link:
    inertial = Inertial(origin=_origin(length / 2), mass=mass, inertia=np.diag(diag))
    look = Material(name="grey", color=Color(rgba=np.array([0.6, 0.6, 0.65, 1.0])))
    shape = Geometry(cylinder=Cylinder(radius=radius, length=max(length, 0.1)))
    return Link(name, inertial, [Visual(origin=_origin(length / 2), geometry=shape, material=look)])


def _revolute(name: str, parent: str, child: str, z: float, axis: list) -> Joint:
    limit = Limit(effort=EFFORT, velocity=VELOCITY, lower=-np.pi, upper=np.pi)
    return Joint(
        name,
        "revolute",
        parent,
        child,
        _origin(z),
        np.array(axis, float),
        dynamics=Dynamics(damping=0.0, friction=0.0),
        limit=limit,
    )


def build_urdf() -> str:
    """Return the paper arm's URDF as XML text."""
    tip_look = Material(name="rubber", color=Color(rgba=np.array([0.9, 0.4, 0.1, 1.0])))
    tip = Link(
        "fingertip",
        visuals=[Visual(geometry=Geometry(sphere=Sphere(radius=TIP_RADIUS)), material=tip_look)],
    )
    robot = Robot(
        name="paper_arm",
        links=[
            Link("base"),
            _link("turret", M1, (IZ1, IZ1, IZ1), 0.0, 0.06),
            _link("upper_arm", M2, (IX2, IY2, IZ2), L2, 0.03),
            _link("forearm", M3, (IX3, IY3, IZ3), L3, 0.025),
            tip,
        ],
        joints=[
            _revolute("turret_joint", "base", "turret", 0.0, [0, 0, 1]),
            _revolute("shoulder_joint", "turret", "upper_arm", 0.0, [0, 1, 0]),
            _revolute("elbow_joint", "upper_arm", "forearm", L2, [0, 1, 0]),
            Joint("fingertip_joint", "fixed", "forearm", "fingertip", _origin(L3)),
        ],
    )
    urdf = URDF(robot=robot, build_scene_graph=False, load_meshes=False)
    if not urdf.validate():
        raise RuntimeError("yourdfpy rejects the generated paper arm")
    tree = ElementTree.fromstring(urdf.write_xml_string())
    ElementTree.indent(tree)
    return '<?xml version="1.0"?>\n' + ElementTree.tostring(tree, encoding="unicode") + "\n"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="fail if the file is stale")
    args = parser.parse_args()
    text = build_urdf()
    if args.check:
        stale = not OUT.exists() or OUT.read_text() != text
        print(f"{OUT}: {'stale' if stale else 'up to date'}")
        return int(stale)
    OUT.write_text(text)
    print(f"wrote {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
