"""franky-sim's MuJoCo FR3 with a table, serving libfranka's protocol (test scaffolding).

The robot reports the contact force as its external-wrench estimate: ``O_F_ext_hat_K`` is
filled from MuJoCo's contact forces between the arm and the table (franky-sim reports
zeros), in libfranka's convention, the force the robot exerts on its environment.

Run: python table_server.py --host 127.0.x.y [--table-top Z] [--q0 Q1,...,Q7]; it prints
``ready HOST`` once it serves, then one line as the run passes each milestone (the first
torque command ``torque``, the first contact ``contact``, the force above ``PRESSING`` N
for ``PRESSING_TICKS`` ticks ``pressing``, the tip off the table again ``released``) so
that a test can act in a given phase, ``finished`` when a command ends the motion
(``motion_finished``), and runs until SIGTERM or SIGINT.
"""

from __future__ import annotations

import argparse
import signal
import sys
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
from franky_sim import SimulationServer, simulation_server
from franky_sim.franka_robot_protocol import UDPCommand
from franky_sim.franka_robot_server import FrankaRobotServer
from franky_sim.mujoco_simulator import FrankaMujocoRobot, MujocoSimulator

TABLE = "table"
PROBE = "probe"
PROBE_RADIUS = 0.01  # [m] the scenario's contact.tip_radius
TCP_OFFSET = 0.1034  # [m] fr3_hand_tcp from the hand (franka_description)


CONTACT_FORCE = 0.5  # [N] above it the tip touches the table
PRESSING = 2.0  # [N] and PRESSING_TICKS ticks in a row above it: the task has started (the
PRESSING_TICKS = 100  # approach ends within a few ticks of the first contact, at 3 N)
RELEASED_TICKS = 50  # ticks without a force after a contact: the tip left the table


def say(line: str) -> None:
    print(line, flush=True)


class ContactEstimatingRobot(FrankaMujocoRobot):
    """The FR3 whose state carries the table's contact force as ``O_F_ext_hat_K``."""

    table_geom = -1
    milestones: set = set()
    free_ticks = 0
    pressing_ticks = 0

    holding = False

    def joint_position_control(self, target_q, has_new_command: bool = True):
        """The server's own hold between motions (it ends in `torque_control`)."""
        self.holding = True
        try:
            super().joint_position_control(target_q, has_new_command)
        finally:
            self.holding = False

    def torque_control(self, torques, has_new_command: bool = True):
        if not self.holding and has_new_command and "torque" not in self.milestones:
            self.milestones.add("torque")
            say("torque")
        super().torque_control(torques, has_new_command)

    def _post_step(self):
        super()._post_step()
        pressing = self.contact_force()[2] < -CONTACT_FORCE
        if pressing and "contact" not in self.milestones:
            self.milestones.add("contact")
            say("contact")
        self.pressing_ticks = self.pressing_ticks + 1 if -self.contact_force()[2] > PRESSING else 0
        if self.pressing_ticks >= PRESSING_TICKS and "pressing" not in self.milestones:
            self.milestones.add("pressing")
            say("pressing")
        self.free_ticks = 0 if pressing else self.free_ticks + 1
        if "contact" in self.milestones and self.free_ticks >= RELEASED_TICKS:
            if "released" not in self.milestones:
                self.milestones.add("released")
                say("released")

    def contact_force(self) -> np.ndarray:
        """The force the arm exerts on the table [N], world frame (= franky-sim's base)."""
        model, data = self.model, self.data
        total = np.zeros(3)
        if model is None or self.table_geom < 0:
            return total
        wrench = np.zeros(6)
        for i in range(data.ncon):
            contact = data.contact[i]
            if self.table_geom not in (contact.geom1, contact.geom2):
                continue
            mujoco.mj_contactForce(model, data, i, wrench)
            # the force geom1 exerts on geom2, along the contact frame's rows
            force = contact.frame.reshape(3, 3).T @ wrench[:3]
            total += force if contact.geom2 == self.table_geom else -force
        return total

    @property
    def state(self):
        state = super().state
        return state.replace(O_F_ext_hat_K=(*self.contact_force(), 0.0, 0.0, 0.0))


class MotionEndServer(FrankaRobotServer):
    """The robot's server, which says ``finished`` when a command ends the motion."""

    def _handle_udp_command(self, command_data: bytes):
        command = UDPCommand.from_bytes(command_data)
        if command.message_id > 0 and (
            command.motion_generation_finished or command.torque_command_finished
        ):
            say("finished")
        super()._handle_udp_command(command_data)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--host", required=True, help="the loopback address to serve on")
    parser.add_argument("--table-top", type=float, default=None, help="[m]; none: no table")
    parser.add_argument("--table-x", type=float, default=0.5, help="the table's centre [m]")
    parser.add_argument("--friction", type=float, default=0.2)
    parser.add_argument(
        "--time-constant",
        type=float,
        default=0.02,
        help="the table's contact time constant (MuJoCo's solref) [s]: a compliant top",
    )
    parser.add_argument(
        "--friction-residual",
        type=float,
        default=0.2,
        help="the share of the joints' friction the robot's compensation leaves",
    )
    parser.add_argument("--q0", type=lambda s: [float(v) for v in s.split(",")], default=None)
    args = parser.parse_args()
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))
    with MujocoSimulator() as sim:
        if args.table_top is not None:
            half = 0.05
            ET.SubElement(
                sim.worldbody,
                "geom",
                name=TABLE,
                type="box",
                size=f"0.3 0.4 {half}",
                pos=f"{args.table_x} 0 {args.table_top - half}",
                friction=f"{args.friction} 0.005 0.0001",
                solref=f"{args.time_constant} 1",
                # the impedance rises from 0 at the surface to its full value 5 mm deep:
                # the force grows from 0 with the depth, as the scenario's contact law's
                solimp="0.01 0.95 0.005 0.5 2",
                priority="1",  # its friction and solref, not the fingers' (MuJoCo's max)
                rgba="0.6 0.45 0.3 1",
                contype="2",
                conaffinity="2",
            )
        robot = sim.add_robot() if args.q0 is None else sim.add_robot(initial_q=args.q0)
        hand = next(b for b in sim.worldbody.iter("body") if b.get("name", "").endswith("hand"))
        ET.SubElement(  # the scenario's tool: a massless sphere at the TCP, the only geom
            hand,  # that touches the table (the fingers' boxes chatter on it when sliding)
            "geom",
            name=PROBE,
            type="sphere",
            size=repr(PROBE_RADIUS),
            pos=f"0 0 {TCP_OFFSET}",
            mass="0",
            contype="2",
            conaffinity="2",
            rgba="0.8 0.2 0.2 1",
        )
        robot.__class__ = ContactEstimatingRobot
        robot.milestones = set()
        server = SimulationServer(sim, hostname_candidates=[args.host])
        simulation_server.FrankaRobotServer = MotionEndServer  # the one init() creates
        with server:
            # the robot compensates its joints' friction (libfranka's torque excludes it):
            # what is left of franky-sim's frictionloss is the compensation's residual
            for dof in robot._dof_addrs:
                sim.model.dof_frictionloss[dof] *= args.friction_residual
            if args.table_top is not None:
                robot.table_geom = mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_GEOM, TABLE)
            say(f"ready {robot.hostname}")
            try:
                server.run_forever()
            except KeyboardInterrupt:
                pass


if __name__ == "__main__":
    main()
