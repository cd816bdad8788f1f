"""Checks for URDF defects that Pinocchio accepts silently.

Pinocchio parses a non-numeric ``<mass value="abc"/>`` as 0 and keeps a negative mass;
the only trace is a line on C stderr. These checks read the XML first and raise.
"""

from __future__ import annotations

import logging
import math
from pathlib import Path
from xml.etree import ElementTree

import numpy as np

from ._urdf_graph import check_tree, read_urdf
from .exceptions import RobotModelError

logger = logging.getLogger(__name__)
MAX_OFFSET = 1e3  # [m]: no joint or link origin of an arm is a kilometre from its frame

_INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
_RANGE = ("lower", "upper")


def _number(text: str | None, where: str) -> float:
    if text is None:
        raise RobotModelError(f"{where}: missing; expected a number")
    try:
        value = float(text)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise RobotModelError(f"{where}: expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise RobotModelError(f"{where}: expected a finite number, got {text!r}")
    return value


def _vector(text: str | None, where: str) -> list[float]:
    parts = (text or "").split()
    if len(parts) != 3:
        raise RobotModelError(f"{where}: expected 3 numbers, got {text!r}")
    return [_number(p, where) for p in parts]


def _static_links(root: ElementTree.Element) -> set[str]:
    """The links that no moving joint carries: rigidly attached to the fixed root.

    Their inertias never enter the dynamics of a fixed-base arm.
    """
    parent = {}  # child link -> (parent link, joint type)
    for joint in root.findall("joint"):
        child, up = joint.find("child"), joint.find("parent")
        if child is not None and up is not None:
            parent[child.get("link")] = (up.get("link"), joint.get("type"))
    static = set()
    for link in root.findall("link"):
        name, chain = link.get("name"), []
        while name in parent and parent[name][1] == "fixed":
            chain.append(name)
            name = parent[name][0]
        if name not in parent:  # reached the root through fixed joints only
            static.update(chain + [name])
    return static


def _check_inertia(matrix: np.ndarray, link: str, path: Path) -> None:
    """Positive semi-definite, and its principal moments obey the triangle inequality.

    I_1 ≤ I_2 + I_3 for every ordering of the principal moments holds for every rigid body
    (I_xx = ∫(y² + z²) dm ≤ ∫(x² + z²) dm + ∫(x² + y²) dm); the tolerance is 1e-6 of the
    trace, for inertias rounded in the file (a thin plate has I_3 = I_1 + I_2 exactly).
    """
    scale = max(1.0, float(np.abs(matrix).max()))
    moments = np.linalg.eigvalsh(matrix)
    if moments[0] < -1e-12 * scale:
        raise RobotModelError(
            f"{path}: link {link!r} inertia is not positive semi-definite "
            f"(smallest eigenvalue {moments[0]:.3g} kg m^2)"
        )
    excess = moments[2] - moments[1] - moments[0]
    if excess > 1e-6 * max(float(moments.sum()), 1e-300):
        raise RobotModelError(
            f"{path}: link {link!r} inertia violates the triangle inequality of a rigid body: "
            f"principal moments {moments[0]:.6g}, {moments[1]:.6g}, {moments[2]:.6g} kg m^2, "
            f"{moments[2]:.6g} > {moments[0]:.6g} + {moments[1]:.6g} (no mass distribution "
            "has it: check the <inertia> entries)"
        )


def check_urdf(path: Path) -> ElementTree.Element:
    """Raise `RobotModelError` if the URDF at ``path`` has a defect Pinocchio would hide.

    Checked: the file is safe XML with a ``<robot>`` root whose links and joints form one
    tree (see `pp_pin._urdf_graph`); every mass is a finite number
    >= 0 [kg]; every inertia entry is a finite number and the inertia matrix of every link a
    joint moves is positive semi-definite with principal moments that obey the triangle
    inequality [kg m^2]; every origin and axis holds three finite numbers; the axes of
    moving joints are non-zero; joint damping and friction are finite numbers >= 0; joint
    limits are finite, lower <= upper, effort and velocity >= 0 (see `check_limits`).

    Returns:
        The ``<robot>`` element.
    """
    root = read_urdf(path)
    check_tree(root, path)
    static = _static_links(root)
    for link in root.iter("link"):
        name = link.get("name", "?")
        inertial = link.find("inertial")
        if inertial is None:
            continue
        mass = inertial.find("mass")
        if mass is not None:
            value = _number(mass.get("value"), f"{path}: link {name!r} <mass value>")
            if value < 0:
                raise RobotModelError(
                    f"{path}: link {name!r} has mass {value} kg; a mass must be >= 0"
                )
        inertia = inertial.find("inertia")
        if inertia is not None:
            i = {
                k: _number(inertia.get(k, "0"), f"{path}: link {name!r} <inertia {k}>")
                for k in _INERTIA_KEYS
            }
            matrix = np.array(
                [
                    [i["ixx"], i["ixy"], i["ixz"]],
                    [i["ixy"], i["iyy"], i["iyz"]],
                    [i["ixz"], i["iyz"], i["izz"]],
                ]
            )
            if name not in static:
                _check_inertia(matrix, name, path)
    for element in root.iter("origin"):
        for key in ("xyz", "rpy"):
            if element.get(key) is not None:
                values = _vector(element.get(key), f"{path}: <origin {key}>")
                if key == "xyz" and max(map(abs, values)) > MAX_OFFSET:
                    raise RobotModelError(
                        f'{path}: <origin xyz="{element.get(key)}">: an offset beyond '
                        f"{MAX_OFFSET:g} m is no arm's (valid: |x|, |y|, |z| <= {MAX_OFFSET:g})"
                    )
    for joint in root.iter("joint"):
        axis = joint.find("axis")
        if axis is not None and axis.get("xyz") is not None:  # urdfdom's default: 1 0 0
            xyz = _vector(axis.get("xyz"), f"{path}: joint {joint.get('name')!r} <axis xyz>")
            if not any(xyz) and joint.get("type") not in ("fixed", "floating"):  # axis unused
                raise RobotModelError(f"{path}: joint {joint.get('name')!r} has a zero axis")
        dynamics = joint.find("dynamics")
        for key in ("damping", "friction") if dynamics is not None else ():
            if dynamics.get(key) is not None:
                where = f"{path}: joint {joint.get('name')!r} <dynamics {key}>"
                if _number(dynamics.get(key), where) < 0:
                    raise RobotModelError(f"{where} is {dynamics.get(key)}; it must be >= 0")
    check_limits(root, path)
    return root


def check_limits(root: ElementTree.Element, path: Path) -> None:
    """Raise `RobotModelError` for a ``<limit>`` that is not finite, inverted or negative.

    Pinocchio keeps an inverted range (lower > upper) as it is: every q0 is then "outside
    its limits".
    """
    for joint in root.findall("joint"):
        limit = joint.find("limit")
        if limit is None:
            continue
        where = f"{path}: joint {joint.get('name')!r} <limit"
        values = {
            key: _number(limit.get(key), f"{where} {key}>")
            for key in ("lower", "upper", "effort", "velocity")
            if limit.get(key) is not None
        }
        for key in ("effort", "velocity"):
            if values.get(key, 0.0) < 0:
                raise RobotModelError(f"{where} {key}> is {values[key]:g}; it must be >= 0")
            if values.get(key) == 0 and joint.get("type") not in ("fixed", None):
                logger.warning(
                    '%s %s="0">: read as no %s limit (the run does not check this joint\'s %s)',
                    where,
                    key,
                    key,
                    "speed" if key == "velocity" else "torque",
                )
        lower, upper = values.get("lower", 0.0), values.get("upper", 0.0)
        if joint.get("type") != "continuous" and lower > upper:
            shown = {k: f"{values[k]:g}" if k in values else "0 (not given)" for k in _RANGE}
            raise RobotModelError(
                f"{where}>: lower {shown['lower']} > upper {shown['upper']}: the limits are "
                "inverted"
            )
