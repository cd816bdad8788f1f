"""`deploy`: check the scenario, connect, run the session, write its log."""

from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass
from pathlib import Path

from .._output_dir import OutputDirectory
from ..exceptions import RobotConnectionError, ScenarioError
from ..scenario import build, load_scenario
from ..scenario.spec import Scenario
from ..simulation import SimulationResult
from ..simulation.result import METRICS_FILE, RESULT_FILE, SCENARIO_FILE
from . import franka
from .log_result import result_of
from .options import DeployOptions
from .rate_limit import DELTA_T
from .session import Session


@dataclass
class RobotRun:
    """What `deploy` returns.

    Attributes:
        result: The log as a pp_pin result (its ``metrics["status"]`` is the verdict).
        directory: Where it was written, or None.
        stop: The signal's exception that stopped the run (re-raised by `deploy` after the
            log is written unless ``reraise`` is False), or None.
    """

    result: SimulationResult
    directory: Path | None
    stop: BaseException | None = None


def check_scenario(scenario: Scenario) -> None:
    """Raise `ScenarioError` (naming the key) unless deploy can run ``scenario`` on a Franka."""
    if scenario.controller != "ppc":
        raise ScenarioError(
            f"controller.type: deploy runs the PPC (ppc), got {scenario.controller!r}"
        )
    if scenario.contact is None or scenario.task is None:
        raise ScenarioError("contact, task: deploy needs a contact plane and a task")
    if scenario.contact.plane.initial_force is None:
        raise ScenarioError(
            "contact.plane.initial_force: deploy finds the plane by a guarded move until this "
            "force; give it instead of contact.plane.point"
        )
    sampling = scenario.sampling
    if sampling is None or not math.isclose(sampling.control_period, DELTA_T):
        period = None if sampling is None else sampling.control_period
        raise ScenarioError(
            f"simulation.control_period: libfranka's torque loop runs at 1 kHz: set "
            f'simulation.mode = "sampled" and control_period = 0.001, got {period!r}'
        )
    actuators = scenario.actuators
    if actuators is None or actuators.gravity_compensation != "drive":
        got = None if actuators is None else actuators.gravity_compensation
        raise ScenarioError(
            "actuators.gravity_compensation: a Franka adds its own gravity compensation to "
            f'the commanded torque: set it to "drive", got {got!r}'
        )


def deploy(
    scenario: Scenario | str | Path,
    host: str,
    out: str | Path | None = None,
    options: DeployOptions | None = None,
    *,
    overrides: dict | None = None,
    force: bool = False,
    robot=None,
    reraise: bool = True,
) -> RobotRun:
    """Run ``scenario``'s PPC on the Franka at ``host``; log every cycle.

    Args:
        scenario: A `Scenario`, a bundled name or a TOML path.
        host: The robot's (or the simulator's) address.
        out: The result directory to write (None: nothing is written).
        options: The deployment's settings (default: `DeployOptions`).
        overrides: Scenario keys to set, as for `load_scenario`.
        force: Overwrite files in ``out`` that pp-pin did not write.
        robot: A connected ``pylibfranka.Robot`` (default: connect to ``host``).
        reraise: Re-raise a signal that stopped the run once the log is written.

    Raises:
        ScenarioError: The scenario cannot run on a Franka (the key named).
        UsageError: pylibfranka is not installed (what to install).
        RobotConnectionError: No robot at ``host`` within the timeout, or its joints do
            not match the scenario's URDF.
    """
    options = options or DeployOptions()
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario, overrides)
    check_scenario(scenario)
    module = franka.pylibfranka()
    output = None if out is None else OutputDirectory(out, force)
    names = (RESULT_FILE, METRICS_FILE, SCENARIO_FILE)
    with contextlib.nullcontext() if output is None else output.claimed(names):
        setup = build(scenario)
        if robot is None:
            enforce = options.realtime_enforced(host)
            robot = franka.connect(host, enforce, options.connect_timeout)
        session = Session(scenario, setup, robot, module, options, host)
        session.run()
        if session.log.n == 0:  # the motion never started: nothing to log
            if session.stop is not None:
                raise session.stop
            raise RobotConnectionError(f"--robot {host}: {session.ended[1]}")
        result = result_of(session, host)
        directory = None
        if output is not None:
            with output.transaction() as staging:  # the log, complete or nothing
                result.write(staging)
            directory = output.path
    run = RobotRun(result, directory, session.stop)
    if reraise and session.stop is not None:
        raise session.stop
    return run
