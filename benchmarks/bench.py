"""Cost of the controller step and of the closed loop, next to the Pinocchio calls they need.

Prints, for the paper's 3-DOF arm: the controller step against its kinematics floor
(computeJointJacobiansTimeVariation + frame placement + J + J̇, i.e. FK, J and J̇q̇), the
closed-loop right-hand side against bare ABA, the compiled controller kernel against the
same kernel interpreted, and the wall time of the paper run 0–4 s.

Usage: ``python benchmarks/bench.py [--quick]`` (``--quick``: fewer repetitions, 0.2 s run).
"""

import argparse
import dataclasses
import itertools
import timeit

import numpy as np
import pinocchio as pin

from pp_pin.control._ppc_kernel import ppc_kernel
from pp_pin.scenario import build, load_scenario, run_scenario

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def per_call_us(function, number: int) -> float:
    """Best of 5 repetitions, in microseconds per call."""
    return min(timeit.repeat(function, number=number, repeat=5)) / number * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="few repetitions, short run")
    args = parser.parse_args()
    number = 500 if args.quick else 20000
    scenario = load_scenario("paper")
    setup = build(scenario)
    model, frame = setup.robot.model, setup.robot.tip_frame_id
    data = model.createData()
    q, dq, t = scenario.q0, np.array([0.1, -0.2, 0.05]), 0.01
    controller = setup.controller
    controller.reset(q, np.zeros(3), 3.0, scenario.simulation.horizon)
    f = 3.0 - 2.0 * np.cos(t) + 0.5
    u = controller.torque(t, q, dq, f)
    x = np.concatenate([q, dq])

    def kinematics_floor():
        pin.computeJointJacobiansTimeVariation(model, data, q, dq)
        pin.updateFramePlacement(model, data, frame)
        pin.getFrameJacobian(model, data, frame, LWA)
        pin.getFrameJacobianTimeVariation(model, data, frame, LWA) @ dq

    tip = setup.kinematics.evaluate(q, dq)
    kernel_args = (
        t,
        tip.jacobian[:3],
        tip.jacobian_dot[:3],
        tip.position,
        dq,
        f,
        controller.task.position.evaluate(t),
        controller.task.force.evaluate(t),
        controller._basis,
        controller._normal,
        controller._no_orientation,
        controller._no_orientation_rows,
        controller._no_orientation_rows,
        controller.envelopes.parameters,
        controller._gains,
        controller._damping,
        *controller._buffers,
    )
    # a new instant at every call, as in a real loop (the controller caches references per t)
    instants = itertools.cycle(t + 1e-6 * np.arange(1000))
    rows = [
        (
            "controller step (Eqs. 16-28)",
            per_call_us(lambda: controller.torque(next(instants), q, dq, f), number),
            "kinematics floor (FK + J + J̇q̇)",
            per_call_us(kinematics_floor, number),
        ),
        (
            "closed-loop right-hand side",
            per_call_us(lambda: setup.simulator._rhs(next(instants), x), number),
            "bare pin.aba",
            per_call_us(lambda: pin.aba(model, data, q, dq, u), number),
        ),
        (
            "controller kernel, compiled",
            per_call_us(lambda: ppc_kernel(*kernel_args), number),
            "same kernel, interpreted",
            per_call_us(lambda: ppc_kernel.py_func(*kernel_args), max(number // 20, 50)),
        ),
    ]
    for name, cost, floor_name, floor in rows:
        print(
            f"{name:32s} {cost:8.2f} us | {floor_name:32s} {floor:8.2f} us | "
            f"ratio {cost / floor:6.2f}"
        )
    horizon = 0.2 if args.quick else scenario.simulation.horizon
    run = dataclasses.replace(
        scenario, simulation=dataclasses.replace(scenario.simulation, horizon=horizon)
    )
    m = run_scenario(run).metrics
    print(
        f"paper run 0-{horizon:g} s: {m['wall_time_s']:.2f} s wall, {m['n_rhs']} right-hand "
        f"sides, {m['n_steps']} steps, status {m['status']} "
        f"({m['wall_time_s'] / m['n_rhs'] * 1e6:.1f} us per right-hand side incl. solver)"
    )


if __name__ == "__main__":
    main()
