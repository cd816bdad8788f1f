"""pp_pin's compiled core (`pp_pin._native`) and the description of a model that it takes.

The core is built at install time against the Pinocchio C++ library of the installed ``pin``
wheel (``libpinocchio``). It rebuilds each Pinocchio model from the Python one — joint by
joint, the same joint types, placements and inertias, the tip frame — so that the locked
joints, the added tip frame, the stripped kinematic copy or the perturbed plant carry over
exactly, and no URDF is parsed twice.

Every Python object that owns a compiled object does it one way (`CompiledObject`): a
``native`` attribute, built once on first use and rebuilt, not pickled, in another
process.
"""

from __future__ import annotations

import functools

import numpy as np
import pinocchio as pin  # loads Pinocchio's libraries, which the compiled core links

from . import exceptions

try:
    from . import _native
except ImportError as exc:  # pragma: no cover - a broken installation
    raise ImportError(
        f"pp_pin's compiled core cannot be loaded ({exc}); it is built when pp-pin is "
        "installed (a C++17 compiler is needed): reinstall with pip install -e ."
    ) from exc

# the version of the Pinocchio library that the installed ``pin`` binds, which its wheel
# pins to the installed ``libpinocchio`` (read from the binding: importlib.metadata is slow)
_installed = pin.__version__
if _installed != _native.pinocchio_version:  # pragma: no cover - a broken installation
    raise ImportError(
        f"pp_pin's compiled core was built against Pinocchio {_native.pinocchio_version}, "
        f"but Pinocchio {_installed} is installed: reinstall pp-pin (pip install -e .)"
    )

native = _native
# the errors a Python controller raises at an inadmissible state, which the compiled loops
# turn into a run's status (any other error propagates)
native.register_errors(
    outside_domain=exceptions.OutsideDomainError,
    singular_jacobian=exceptions.SingularJacobianError,
    inadmissible_state=exceptions.InadmissibleStateError,
)


class CompiledObject:
    """The owner of one compiled object: `native`, built by `_compile` on first use.

    The compiled object is not pickled: a copy in another process builds its own. A class
    whose compiled object checks its input builds it in its constructor (``self.native``).
    """

    def _compile(self):
        """Build the compiled object (called once)."""
        raise NotImplementedError

    @functools.cached_property
    def native(self):
        """The compiled object (built once; then an attribute: the controller's step reads it)."""
        return self._compile()

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state.pop("native", None)  # rebuilt, not pickled
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)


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
