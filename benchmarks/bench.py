"""Cost of the controller, the closed loop and whole runs, next to bare Pinocchio calls.

Every row is a ratio measured in this one run, through the public API only
(``setup = build(load_scenario(name))``, ``setup.controller.torque``, ``setup.simulator.rhs``
and ``setup.simulator.run``), against the Pinocchio calls a Python implementation would need
at the least: the kinematics floor (computeJointJacobiansTimeVariation, updateFramePlacement,
getFrameJacobian, getFrameJacobianTimeVariation times q̇, i.e. FK, J and J̇q̇) and, for the
closed loop's right-hand side, that floor plus ``pin.aba``. Then the wall time of the paper
run 0–4 s, the real-time factors of the 1 kHz sampled loops, a sweep worker's resident size
and the result files' size per simulated second, and panda_1khz on pp_pin's plant and on
MuJoCo's side by side.

Usage: ``python benchmarks/bench.py [--quick]`` (``--quick``: fewer repetitions, 0.2 s runs).
"""

import argparse
import dataclasses
import itertools
import resource
import subprocess
import sys
import tempfile
import timeit

import numpy as np
import pinocchio as pin

from pp_pin.scenario import build, load_scenario

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
GOALS = {"controller": 2.0, "rhs": 3.0}  # issue 11: at most this many times the floor


def per_call_us(function, number: int) -> float:
    """Best of 5 repetitions, in microseconds per call."""
    return min(timeit.repeat(function, number=number, repeat=5)) / number * 1e6


def row(name: str, cost: float, floor_name: str, floor: float, goal: float) -> None:
    ratio = cost / floor
    verdict = "met" if ratio <= goal else "NOT met"
    print(
        f"{name:40s} {cost:8.2f} us | {floor_name:28s} {floor:7.2f} us | "
        f"ratio {ratio:5.2f} (goal <= {goal:g}: {verdict})"
    )


def kinematics_floor_of(setup, q: np.ndarray, dq: np.ndarray):
    """The bare Pinocchio calls of the controller's kinematics (FK, J, J̇q̇) at (q, q̇)."""
    model, frame = setup.robot.model, setup.robot.tip_frame_id
    data = model.createData()

    def kinematics_floor():
        pin.computeJointJacobiansTimeVariation(model, data, q, dq)
        pin.updateFramePlacement(model, data, frame)
        pin.getFrameJacobian(model, data, frame, LWA)
        pin.getFrameJacobianTimeVariation(model, data, frame, LWA) @ dq

    return kinematics_floor


def bench_arm(scenario_name: str, label: str, number: int) -> None:
    scenario = load_scenario(scenario_name)
    setup = build(scenario)
    model, data = setup.robot.model, setup.robot.model.createData()
    q, nv = scenario.q0, setup.robot.nv
    dq = np.linspace(0.1, -0.2, nv)
    controller = setup.controller
    controller.reset(q, np.zeros(nv), 3.0, scenario.simulation.horizon)
    f = 3.2
    u = controller.torque(0.01, q, dq, f)
    x = np.concatenate([q, dq])
    # a new instant at every call, as in a real loop
    instants = itertools.cycle(0.01 + 1e-6 * np.arange(1000))

    kinematics_floor = kinematics_floor_of(setup, q, dq)

    def kinematics_and_aba():
        kinematics_floor()
        pin.aba(model, data, q, dq, u)

    floor = per_call_us(kinematics_floor, number)
    row(
        f"{label}: controller step (Eqs. 16-28)",
        per_call_us(lambda: controller.torque(next(instants), q, dq, f), number),
        "FK + J + J̇q̇",
        floor,
        GOALS["controller"],
    )
    row(
        f"{label}: closed-loop right-hand side",
        per_call_us(lambda: setup.simulator.rhs(next(instants), x), number),
        "FK + J + J̇q̇ + pin.aba",
        per_call_us(kinematics_and_aba, number),
        GOALS["rhs"],
    )


def shortened(scenario, horizon: float):
    return dataclasses.replace(
        scenario, simulation=dataclasses.replace(scenario.simulation, horizon=horizon)
    )


def bench_paper_run(quick: bool) -> None:
    scenario = load_scenario("paper")
    horizon = 0.2 if quick else scenario.simulation.horizon
    setup = build(shortened(scenario, horizon))
    result = setup.simulator.run(scenario.q0, scenario.dq0)
    m = result.metrics
    verdict = "met" if m["wall_time_s"] <= 1.0 or quick else "NOT met"
    print(
        f"paper run 0-{horizon:g} s: {m['wall_time_s']:.3f} s wall (goal <= 1.0 s: {verdict}), "
        f"{m['n_rhs']} right-hand sides, {m['n_steps']} steps, status {m['status']} "
        f"({m['wall_time_s'] / m['n_rhs'] * 1e6:.2f} us per right-hand side incl. the solver)"
    )
    with tempfile.TemporaryDirectory() as folder:
        saved = result.save(folder)
        size = sum(p.stat().st_size for p in saved.iterdir())
    print(
        f"result files of the paper run: {size / 1e3:.0f} kB, "
        f"{size / 1e3 / horizon:.0f} kB per simulated second "
        f"({result['t'].size} output samples, {result['step_t'].size} accepted steps)"
    )


def bench_sampled(quick: bool) -> None:
    """The real-time factor of both 1 kHz scenarios, and their period's cost.

    The cost is also given in units of the arm's kinematics floor measured right after the
    run, a number that the machine's load moves much less than the wall time.
    """
    for source, label, goal in (
        ("paper_sampled", "paper arm", 20.0),
        ("panda_1khz", "Panda", 50.0),
    ):
        scenario = load_scenario(source)
        horizon = 0.2 if quick else scenario.simulation.horizon
        setup = build(shortened(scenario, horizon))
        m = setup.simulator.run(scenario.q0, scenario.dq0).metrics
        ts = scenario.sampling.control_period
        factor = m["t_end"] / m["wall_time_s"]  # simulated over wall time, even if it stopped
        verdict = "met" if factor >= goal else "NOT met"
        period = m["wall_time_s"] / m["n_samples"] * 1e6
        dq = np.linspace(0.1, -0.2, setup.robot.nv)
        floor = per_call_us(kinematics_floor_of(setup, scenario.q0, dq), 2000)
        print(
            f"{label} sampled at {1 / ts:g} Hz ({source}) 0-{horizon:g} s: "
            f"{m['wall_time_s']:.3f} s wall, real-time factor {factor:.1f}x "
            f"(goal >= {goal:g}x: {verdict}), status {m['status']} at {m['t_end']:g} s "
            f"({period:.1f} us per control period = {period / floor:.1f} x the kinematics "
            f"floor of {floor:.2f} us: {round(ts / setup.simulator.physics_dt)} RK4 steps of "
            f"{setup.simulator.physics_dt * 1e3:.3g} ms)"
        )


def bench_engines(quick: bool) -> None:
    """panda_1khz on both plants, in this one run: pp_pin's RK4 and MuJoCo's."""
    horizon = 0.2 if quick else None
    factors = {}
    for engine in ("pinocchio", "mujoco"):
        overrides = {"plant.engine": engine}
        if horizon is not None:
            overrides["simulation.horizon"] = horizon
        scenario = load_scenario("panda_1khz", overrides)
        setup = build(scenario)
        m = setup.simulator.run(scenario.q0, scenario.dq0).metrics
        factors[engine] = m["t_end"] / m["wall_time_s"]
        steps = round(m["t_end"] / setup.simulator.physics_dt)
        goal = " (goal >= 20x: " + ("met)" if factors[engine] >= 20 else "NOT met)")
        print(
            f"panda_1khz on {engine:9s} 0-{m['t_end']:g} s: {m['wall_time_s']:.3f} s wall, "
            f"real-time factor {factors[engine]:.1f}x{goal if engine == 'mujoco' else ''}, "
            f"status {m['status']}, {m['wall_time_s'] / max(steps, 1) * 1e6:.1f} us per "
            f"physics step of {setup.simulator.physics_dt * 1e3:.3g} ms (loop included), "
            f"{m['n_rhs']} model evaluations"
        )
    print(f"MuJoCo / Pinocchio speed: {factors['mujoco'] / factors['pinocchio']:.2f}")


WORKER = """
import resource, sys
from pp_pin.sweep.runner import Variation, run_variation
row = run_variation(Variation(0, "paper", {"simulation.horizon": float(sys.argv[1])}))
print(row["status"], resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
"""


def bench_worker_memory(quick: bool) -> None:
    horizon = 0.2 if quick else 4.0
    done = subprocess.run(
        [sys.executable, "-c", WORKER, str(horizon)], capture_output=True, text=True, check=True
    )
    status, rss = done.stdout.split()
    print(
        f"sweep worker (one paper run of {horizon:g} s, {status}): peak resident size "
        f"{int(rss) / 1024:.0f} MB"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="few repetitions, short runs")
    args = parser.parse_args()
    number = 500 if args.quick else 20000
    bench_arm("paper", "paper arm", number)
    bench_arm("panda_tilted_circle", "Panda 6-D task", number)
    bench_paper_run(args.quick)
    bench_sampled(args.quick)
    bench_engines(args.quick)
    bench_worker_memory(args.quick)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"this process: peak resident size {peak:.0f} MB")


if __name__ == "__main__":
    main()
