"""Scenario data for the tests: the paper scenario and variants that reach every table.

``VARIANTS`` are the paper scenario with tables replaced, one per branch of the schema
that no bundled scenario takes (tests/test_scenario.py loads each; tests/test_scenario_docs.py
checks the documented defaults and ranges on them and on the bundled scenarios).
"""

from __future__ import annotations

import copy
import sys

from pp_pin._resources import scenario_dir

if sys.version_info >= (3, 11):
    import tomllib
else:
    import tomli as tomllib


def mutate(data: dict, path: str, value) -> dict:
    """A copy of ``data`` with the dotted ``path`` set to ``value`` (``KeyError``: removed)."""
    data = copy.deepcopy(data)
    *parents, key = path.split(".")
    node = data
    for p in parents:
        node = node[p]
    if value is KeyError:
        del node[key]
    else:
        node[key] = value
    return data


def paper() -> dict:
    """The data of the bundled paper scenario."""
    return tomllib.loads((scenario_dir() / "paper.toml").read_text())


def variant(**changes) -> dict:
    """The paper scenario with tables replaced: ``variant(**{"task.force": {...}})``."""
    data = paper()
    for path, value in changes.items():
        data = mutate(data, path, KeyError if value is None else copy.deepcopy(value))
    return data


ENVELOPE = {"rho0": 0.05, "rho_inf": 1e-3, "decay": 3.0, "overshoot": 1.0, "scale": 0.1}
WIDE = {**ENVELOPE, "rho0": 0.2}  # holds the paper arm's e(0) of a sinusoid at t = 0
# variants that reach every branch of the parser (the bundled scenarios add the rest)
VARIANTS = [
    variant(**{"contact.normal_force": {"law": "hunt_crossley", "stiffness": 5e3, "exponent": 1.5,
                                        "damping": 0.3}}),
    variant(**{"contact.normal_force": {"law": "linear", "stiffness": 5e3}}),
    variant(**{"contact.friction": {"law": "viscous", "coefficient": 0.2}}),
    variant(**{"contact.friction": {"law": "none"}}),
    variant(**{"contact.plane": {"normal": [0, 0, -1], "point": [0, 0, -0.04],
                                 "tangent": [1, 1, 0]}}),
    variant(**{"task.position": {"type": "line", "start": [0.9, 0.9, 0], "end": [0.7, 0.9, 0],
                                 "duration": 1.0, "start_time": 0.1},
               "task.force": {"type": "smooth_step", "before": 1.0, "after": 3.0, "time": 0.2,
                              "duration": 0.3}}),
    variant(**{"task.position": {"type": "constant", "value": [0.8, 0.8, 0]},
               "task.force": {"type": "constant", "value": 3.0}}),
    variant(**{"task.position": {"type": "piecewise", "times": [0, 1],
                                 "values": [[0.8, 0.8, 0], [0.7, 0.8, 0]]},
               "task.force": {"type": "piecewise", "times": [0, 1, 2], "values": [3, 5, 4]}}),
    variant(**{"task.position": {"type": "sinusoid", "offset": [0.8, 0.8, 0],
                                 "amplitude": [0.1, 0, 0], "frequency": 1.0, "phase": 0.5},
               "task.envelope.position": [WIDE, WIDE]}),
    variant(**{"task.orientation": {"target": "rotation",
                                    "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
                                    "components": ["z"], "envelope": ENVELOPE}}),
    variant(**{"controller.damping": [5.0, 5.0, 5.0], "controller.jacobian_damping": 0.01,
               "simulation.max_step": 0.01}),
    variant(**{"task": None, "contact": None, "controller": {"type": "passive"}}),
    variant(**{"controller": {"type": "pd_pi"}}),
    variant(**{"controller": {"type": "impedance"}}),
    variant(**{"simulation": {"mode": "sampled", "physics_dt": 2.5e-4,
                              "envelope_policy": "saturate"},
               "controller.saturation_margin": 0.01,
               "sensors": {"force": {}, "encoders": {}},
               "actuators": {"effort_limit": 500.0, "rate_limit": 1e5}}),
    variant(**{"robot.friction_velocity": 0.05,
               "simulation.limits": "report", "simulation.startup_window": 0.05,
               "actuators": {"gravity_compensation": "drive", "friction_compensation": True,
                             "effort_limit": "none"},
               "plant": {"mass_scale": 1.1, "payload": 0.2, "payload_offset": [0, 0, 0.01],
                         "friction_scale": 0.5}}),
]  # fmt: skip
