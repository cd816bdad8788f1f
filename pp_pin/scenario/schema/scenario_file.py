"""A scenario file: its tables and the checks across them."""

from __future__ import annotations

from pydantic import ConfigDict

from ._keys import Table, domain_check, invalid, key
from .actuators import ActuatorsTable
from .contact import ContactTable
from .controller import ControllerTable
from .plant import PlantTable
from .robot import RobotTable
from .sensors import SensorsTable
from .simulation import SimulationTable
from .task import TaskTable


# ------------------------------------------------------------------ the file
class ScenarioFile(Table):
    """A scenario file: the robot, the contact, the task, the controller and the integration."""

    model_config = ConfigDict(
        title="pp_pin scenario",
        json_schema_extra={
            "allOf": [
                {"if": {"required": ["task"]}, "then": {"required": ["contact"]}},
                {
                    "if": {
                        "properties": {"controller": {"properties": {"type": {"const": "passive"}}}}
                    },
                    "else": {"required": ["task", "contact"]},
                },
                {  # the continuous-time loop has exact measurements and no rate limiter
                    "if": {
                        "not": {
                            "required": ["simulation"],
                            "properties": {
                                "simulation": {
                                    "required": ["mode"],
                                    "properties": {"mode": {"const": "sampled"}},
                                }
                            },
                        }
                    },
                    "then": {
                        "not": {"required": ["sensors"]},
                        "properties": {"actuators": {"not": {"required": ["rate_limit"]}}},
                    },
                },
            ]
        },
    )

    description: str = key("", doc="one line, shown by `pp-pin list`", valid="any")
    robot: RobotTable = key(doc="the arm")
    contact: ContactTable | None = key(
        None,
        doc="the plane and the contact laws; needed by a `[task]`",
        absent="none (free motion)",
    )
    task: TaskTable | None = key(
        None,
        doc='references and envelopes; needed by `controller.type = "ppc"`',
        valid="needs `[contact]`",
        absent="none",
    )
    controller: ControllerTable = key(doc="the controller and its gains")
    simulation: SimulationTable = key(SimulationTable(), doc="the integration", type_name="table")
    sensors: SensorsTable | None = key(
        None,
        doc="the measurement models",
        valid='needs `simulation.mode = "sampled"`',
        absent="none (exact measurements)",
    )
    actuators: ActuatorsTable | None = key(
        None,
        doc="the drives: what they add to the command, their torque (and, sampled, "
        "torque-rate) limits",
        absent="no compensation, the URDF's torque limits",
    )
    plant: PlantTable | None = key(
        None,
        doc="how the ground-truth arm differs from its URDF; the controller never sees it",
        absent="none (the URDF's arm)",
    )

    @domain_check
    def _check(self) -> None:
        if self.task is not None and self.contact is None:
            raise invalid("a [task] tracks a force on a plane and needs a [contact]", "task")
        kind = self.controller.type
        if kind != "passive" and (self.task is None or self.contact is None):
            raise invalid(f"{kind!r} needs a [task] and a [contact]", "controller.type")
        if self.simulation.mode != "sampled":
            if self.sensors is not None:
                raise invalid(
                    'measurement models need simulation.mode = "sampled" (the '
                    "continuous-time loop is the paper's: exact measurements)",
                    "sensors",
                )
            if self.actuators is not None and self.actuators.rate_limit is not None:
                raise invalid(
                    'only for a sampled loop; add mode = "sampled" to [simulation] (in '
                    "continuous time the torque is checked, not limited)",
                    "actuators.rate_limit",
                )
        damping = getattr(self.controller, "damping", None)
        if kind == "ppc" and isinstance(damping, list) and len(damping) != len(self.robot.q0):
            raise invalid(
                f"expected {len(self.robot.q0)} numbers, got {len(damping)}", "controller.damping"
            )
