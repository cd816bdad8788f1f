"""The controller in your own loop: a 1 kHz zero-order-hold loop around your own plant.

Here the plant is the scenario's ground truth (Pinocchio's ABA with the contact force),
stepped by this script's own RK4; on a robot, ``measure()`` reads the sensors and the
torque goes to the drives. The controller is given only kinematics and measurements:
``reset()`` once with the first measurement, then ``torque(t, q, dq, f)`` at every tick.

    python examples/own_loop.py [--quick]
"""

from __future__ import annotations

import argparse

import numpy as np

from pp_pin.scenario import build, load_scenario

PERIOD = 1e-3  # [s] the control period T_s
SUBSTEPS = 8  # RK4 steps of the plant per period (the contact is stiff)


def main(horizon: float) -> None:
    scenario = load_scenario("paper_sampled")  # the paper's task, gains for a 1 kHz loop
    setup = build(scenario)
    plant, controller, task = setup.dynamics, setup.controller, setup.task

    def acceleration(q, dq, u):
        return plant.acceleration(q, dq, u, plant.contact_state(q, dq))

    def measure(q, dq):
        """What the robot's sensors would deliver: joint positions, velocities, normal force."""
        return q.copy(), dq.copy(), plant.contact_state(q, dq).normal_force

    q, dq = scenario.q0.copy(), scenario.dq0.copy()
    controller.reset(*measure(q, dq), horizon)  # binds and checks the envelopes
    worst = 0.0  # the largest |e / rho| over the run: < 1 means inside the envelopes
    h = PERIOD / SUBSTEPS
    for k in range(round(horizon / PERIOD)):
        t = k * PERIOD
        q_m, dq_m, f_m = measure(q, dq)
        u = controller.torque(t, q_m, dq_m, f_m)  # held until the next tick
        for _ in range(SUBSTEPS):  # the plant between two ticks
            k1 = dq, acceleration(q, dq, u)
            k2 = dq + h / 2 * k1[1], acceleration(q + h / 2 * k1[0], dq + h / 2 * k1[1], u)
            k3 = dq + h / 2 * k2[1], acceleration(q + h / 2 * k2[0], dq + h / 2 * k2[1], u)
            k4 = dq + h * k3[1], acceleration(q + h * k3[0], dq + h * k3[1], u)
            q = q + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            dq = dq + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        signals = controller.signals(t, q_m, dq_m, f_m)
        worst = max(worst, float(np.max(np.abs(signals.xi))))
    p, f = plant.tip_position(), plant.contact_state(q, dq).normal_force
    e = task.errors(horizon, p, f)
    print(f"{round(horizon / PERIOD)} ticks of {PERIOD * 1e3:g} ms: final errors {e.round(5)} "
          f"[m, m, N], largest |xi| {worst:.3f} (inside the envelopes: {worst < 1})")  # fmt: skip
    assert worst < 1 and f > 0, "left the envelope or lost contact"


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="0.05 s instead of 1 s")
    main(0.05 if parser.parse_args().quick else 1.0)
