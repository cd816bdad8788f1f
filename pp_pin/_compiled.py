"""pp_pin's compiled core (`pp_pin._native`) and the description of a model that it takes.

The core is built at install time against the Pinocchio C++ library of the installed ``pin``
wheel (``libpinocchio``). It rebuilds each Pinocchio model from the Python one — joint by
joint, the same joint types, placements and inertias, the tip frame — so that the locked
joints, the added tip frame, the stripped kinematic copy or the perturbed plant carry over
exactly, and no URDF is parsed twice.
"""

from __future__ import annotations

import importlib.metadata

import numpy as np
import pinocchio as pin  # loads Pinocchio's libraries, which the compiled core links

try:
    from . import _native
except ImportError as exc:  # pragma: no cover - a broken installation
    raise ImportError(
        f"pp_pin's compiled core cannot be loaded ({exc}); it is built when pp-pin is "
        "installed (a C++17 compiler is needed): reinstall with pip install -e ."
    ) from exc

_installed = importlib.metadata.version("libpinocchio")
if _installed != _native.pinocchio_version:  # pragma: no cover - a broken installation
    raise ImportError(
        f"pp_pin's compiled core was built against Pinocchio {_native.pinocchio_version}, "
        f"but Pinocchio {_installed} is installed: reinstall pp-pin (pip install -e .)"
    )

native = _native


def describe(model: pin.Model, frame_id: int) -> _native.ModelDescription:
    """The joints, inertias, armature and gravity of ``model`` and its frame ``frame_id``."""
    description = _native.ModelDescription()
    joints = []
    for i in range(1, model.njoints):
        joint = _native.JointDescription()
        joint.type = model.joints[i].shortname()
        joint.name = model.names[i]
        joint.parent = model.parents[i]
        placement = model.jointPlacements[i]
        joint.rotation, joint.translation = placement.rotation, placement.translation
        if joint.type.endswith("Unaligned"):
            joint.axis = np.asarray(model.joints[i].extract().axis, dtype=float)
        inertia = model.inertias[i]
        joint.mass, joint.lever, joint.rotational = inertia.mass, inertia.lever, inertia.inertia
        joints.append(joint)
    description.joints = joints
    description.armature = np.asarray(model.armature, dtype=float)
    description.gravity = np.asarray(model.gravity.linear, dtype=float)
    frame = model.frames[frame_id]
    description.tip_parent = frame.parentJoint
    description.tip_rotation = frame.placement.rotation
    description.tip_translation = frame.placement.translation
    return description
