"""Your own URDF arm, from scratch: write it, check it loads, and track a circle with it.

The arm: a turret and two 0.5 m links (revolute, z then y then y), 0.3-0.4 kg each, a
fingertip frame at the end. The task: a circle of 5 cm radius on a table under the tip,
starting at the tip (``origin = "initial_tip"``), with 3 N of normal force; the gains are
the paper's. Any URDF whose joints are revolute or prismatic works the same way.

    python examples/own_arm.py [--quick]
"""

from __future__ import annotations

import argparse
import math
import tempfile
from pathlib import Path

from pp_pin.robot import load_robot
from pp_pin.scenario import build, parse_scenario

LINKS = (("turret", 0.0, 0.2), ("upper_arm", 0.5, 0.4), ("forearm", 0.5, 0.3))  # [m], [kg]


def urdf() -> str:
    """The arm as URDF text: each link a solid cylinder of radius 2 cm along its z axis."""
    parts = ['<robot name="my_arm">', '  <link name="base"/>']
    parent, offset = "base", 0.0
    radius = 0.02  # [m]
    for (name, length, mass), axis in zip(LINKS, ("0 0 1", "0 1 0", "0 1 0")):
        height = max(length, 0.05)  # [m]
        across = mass * (3 * radius**2 + height**2) / 12  # [kg m^2] about its centre
        along = mass * radius**2 / 2  # [kg m^2] about its axis
        parts += [
            f'  <link name="{name}"><inertial><origin xyz="0 0 {length / 2}"/>'
            f'<mass value="{mass}"/><inertia ixx="{across}" iyy="{across}" izz="{along}" '
            f'ixy="0" ixz="0" iyz="0"/></inertial><visual><origin xyz="0 0 {length / 2}"/>'
            f'<geometry><cylinder radius="{radius}" length="{height}"/></geometry></visual>'
            "</link>",
            f'  <joint name="{name}_joint" type="revolute"><parent link="{parent}"/>'
            f'<child link="{name}"/><origin xyz="0 0 {offset}"/><axis xyz="{axis}"/>'
            f'<limit effort="100" velocity="5" lower="-3.14" upper="3.14"/></joint>',
        ]
        parent, offset = name, length
    parts += [
        '  <link name="fingertip"/>',
        f'  <joint name="fingertip_joint" type="fixed"><parent link="{parent}"/>'
        f'<child link="fingertip"/><origin xyz="0 0 {offset}"/></joint>',
        "</robot>",
    ]
    return "\n".join(parts)


ENVELOPE = {"rho0": 0.02, "rho_inf": 1e-3, "decay": 3.0, "overshoot": 1.0, "scale": 0.1}


def scenario_data(path: Path, horizon: float) -> dict:
    """A scenario (the TOML's tables as a dict) for the arm at ``path``."""
    return {
        "robot": {"urdf": str(path), "tip_frame": "fingertip", "q0": [0.0, 0.6, 1.2]},
        "contact": {
            "tip_radius": 0.02,
            "plane": {"normal": [0.0, 0.0, -1.0], "initial_force": 3.0},
            "normal_force": {"law": "power", "stiffness": 5000.0, "exponent": 1.5},
            "friction": {"law": "coulomb", "mu": 0.3},
        },
        "task": {
            "position": {
                "type": "circle",
                "origin": "initial_tip",
                "centre": [-0.05, 0, 0],
                "radius": 0.05,
                "frequency": math.pi,
                "ramp_time": 0.5,
            },
            "force": {"type": "constant", "value": 3.0},
            "envelope": {"position": ENVELOPE, "force": {**ENVELOPE, "rho0": 2.0, "rho_inf": 0.2}},
        },  # fmt: skip
        "controller": {
            "type": "ppc",
            "alpha": 5.0,
            "beta": 5.0,
            "zeta_f": 0.5,
            "zeta_r": 1.0,
            "damping": 5.0,
        },  # fmt: skip
        "simulation": {"horizon": horizon},
    }


def main(horizon: float) -> None:
    path = Path(tempfile.mkdtemp()) / "my_arm.urdf"
    path.write_text(urdf())
    robot = load_robot(path, "fingertip")  # checks the URDF; an unknown frame lists them
    print(f"{path.name}: {robot.nq} joints {list(robot.model.names[1:])}")
    scenario = parse_scenario(scenario_data(path, horizon), "my_arm")
    result = build(scenario).simulator.run(scenario.q0, scenario.dq0)
    m = result.metrics
    largest = max(m["xi_max"].values())
    print(f"status {m['status']}, inside the envelopes {m['inside_envelope']}, "
          f"min force {m['min_normal_force']:.3f} N, largest xi {largest:.3f}")  # fmt: skip
    assert m["status"] == "finished" and m["inside_envelope"], m["message"]


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="0.2 s instead of 2 s")
    main(0.2 if parser.parse_args().quick else 2.0)
