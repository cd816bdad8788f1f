"""``[robot]``: the arm, its tip and its start."""

from __future__ import annotations

from ...dynamics import FRICTION_VELOCITY, MAX_FRICTION_VELOCITY
from ._keys import Numbers, Offset3, Table, key


# ------------------------------------------------------------------ [robot]
class RobotTable(Table):
    """``[robot]``: the arm and its initial state."""

    urdf: str = key(
        doc="the arm",
        valid="a `.urdf` path (relative: from the scenario's folder), a bundled name "
        "(`paper_arm`) or an example-robot-data name (`ur5`, `panda`, …)",
    )
    tip_frame: str = key(
        doc="the frame of the tip centre, or of `tip_offset`",
        valid="a frame of the URDF (an unknown one lists the frames)",
    )
    q0: Numbers = key(
        doc="initial joint coordinates θ(0)",
        unit="[rad] ([m] for a prismatic joint)",
        valid="one per joint (a continuous joint too: its angle), inside the URDF's joint limits",
    )
    dq0: Numbers | None = key(
        None,
        doc="initial joint velocities",
        unit="[rad/s] ([m/s] prismatic)",
        valid="one per joint",
        absent="zeros",
    )
    joint_damping: float | None = key(
        None,
        doc="viscous joint damping B of the plant",
        unit="[N m s/rad]",
        absent="the URDF's `<dynamics damping>`",
        ge=0.0,
    )
    friction_velocity: float = key(
        FRICTION_VELOCITY,
        doc="v of the joints' Coulomb friction F_c tanh(q̇/v) (F_c: the URDF's `<dynamics "
        "friction>`), in the plant and in the drives' compensation",
        unit="[rad/s]",
        gt=0,
        le=MAX_FRICTION_VELOCITY,
    )
    tip_offset: Offset3 | None = key(
        None, doc="the tip centre in `tip_frame`", unit="[m]", absent="none (the frame's origin)"
    )
    locked_joints: dict[str, float] | None = key(
        None,
        doc="URDF joints that are not part of the arm (e.g. fingers), fixed at a value "
        "[rad] or [m]",
        valid="joints of the URDF",
        absent="none",
        type_name="table of numbers",
    )
