"""The exception hierarchy of pp_pin: every error the toolkit raises on purpose."""

from __future__ import annotations

import re
from collections.abc import Sequence

_NUMPY_SCALAR = re.compile(r"\bnp\.(?:float|int|uint|bool|complex|str)_?\d*\(([^()]*)\)")


class PPPinError(Exception):
    """Base class of every pp_pin error.

    Its message is for people: a numpy scalar's repr in it (``np.float64(0.5)``, from a
    ``{value!r}`` of a number that came from an array) is shown as the number (``0.5``).
    """

    def __init__(self, *args):
        if args and isinstance(args[0], str):
            text = _NUMPY_SCALAR.sub(r"\1", args[0])
            args = (re.sub(r"\bnp\.(True|False)_", r"\1", text), *args[1:])
        super().__init__(*args)


class RobotModelError(PPPinError, ValueError):
    """A robot description is missing, malformed, or has a physically invalid value."""


class FrameNotFoundError(RobotModelError):
    """A frame name that the robot model does not have.

    Attributes:
        name: The requested frame.
        frames: The frames the model has.
    """

    def __init__(self, name: str, frames: Sequence[str]):
        self.name = name
        self.frames = tuple(frames)
        super().__init__(f"frame {name!r} not found; the model has: {', '.join(self.frames)}")


class InfeasibleSpecificationError(PPPinError, ValueError):
    """A task, envelope or gain that cannot hold, detected before any simulation starts."""


class EnvelopeError(InfeasibleSpecificationError):
    """The initial error is not strictly inside its prescribed-performance bounds.

    Attributes:
        signal: Name of the error (e.g. ``"x"``, ``"f"``).
        error: The initial error e(0).
        lower: The lower bound at t = 0.
        upper: The upper bound at t = 0.
    """

    def __init__(self, signal: str, error: float, lower: float, upper: float, why: str):
        self.signal, self.error, self.lower, self.upper = signal, error, lower, upper
        super().__init__(
            f"envelope of {signal!r} infeasible at t = 0: {why} "
            f"(e(0) = {error:.6g}, bounds ({lower + 0.0:.6g}, {upper + 0.0:.6g}))"
        )


class ContactGuaranteeError(InfeasibleSpecificationError):
    """The force envelope does not keep the normal force positive (paper Sec. IV, cases A/B).

    Attributes:
        t: First time [s] where the inequality fails.
        inequality: The inequality that fails, as text.
        lhs: Its left-hand side at ``t`` [N].
        rhs: Its right-hand side at ``t`` [N].
    """

    def __init__(self, t: float, inequality: str, lhs: float, rhs: float):
        self.t, self.inequality, self.lhs, self.rhs = t, inequality, lhs, rhs
        super().__init__(
            f"force envelope cannot guarantee contact: {inequality} fails at t = {t:.6g} s "
            f"({lhs:.6g} N >= {rhs:.6g} N)"
        )


class ScenarioError(PPPinError, ValueError):
    """A scenario file with an unknown key, a wrong type or an out-of-range value."""


class ScenarioRobotError(ScenarioError, RobotModelError):
    """A scenario's robot that cannot be loaded as given; the message names the key.

    The `RobotModelError` that found it (e.g. a `FrameNotFoundError`) is the ``__cause__``.
    """


class ScenarioInfeasibleError(ScenarioError, InfeasibleSpecificationError):
    """A scenario whose task cannot hold, found before its run; the message names the key.

    The `InfeasibleSpecificationError` that found it is the ``__cause__``.
    """


class InadmissibleStateError(PPPinError, ArithmeticError):
    """A state at which the controller is not defined.

    Raised inside the simulator's right-hand side so that the integrator rejects the trial
    step; it never reaches a committed sample silently.
    """


class SingularJacobianError(InadmissibleStateError):
    """The task Jacobian has no inverse at this configuration.

    Attributes:
        t: Time [s].
        q: Joint positions [rad].
    """

    def __init__(self, t: float, q):
        self.t, self.q = t, [float(v) for v in q]
        super().__init__(f"task Jacobian is singular at t = {t:.6g} s, q = {self.q} rad")


class OutsideDomainError(InadmissibleStateError):
    """A normalised error ξ outside the domain of its transformation T.

    Attributes:
        t: Time [s].
        signal: Name of the error.
        xi: The normalised error.
    """

    def __init__(self, t: float, signal: str, xi: float):
        self.t, self.signal, self.xi = t, signal, xi
        super().__init__(f"xi_{signal} = {xi:.6g} outside the domain of T at t = {t:.6g} s")


class VisualizationError(PPPinError, ValueError):
    """A result directory that cannot be drawn, or a meshcat server that does not start."""


class ResultDirectoryError(PPPinError, ValueError):
    """An output directory that cannot be written as asked, or a result that cannot be read.

    Raised before any work for an ``--out`` that is a file or holds files pp_pin did not
    write; on reading, for a directory that is incomplete, mixed (files of another run) or
    holds a corrupt file. The message names the file and what is wrong.
    """


class UsageError(PPPinError, ValueError):
    """A command-line argument outside its valid range (found after argparse read it)."""


class SweepError(PPPinError, ValueError):
    """A sweep or campaign specification (``--set KEY=SPEC``, a campaign file) that is invalid."""


class RobotConnectionError(PPPinError, ConnectionError):
    """A robot that cannot be reached, or that is not the scenario's robot (``pp-pin deploy``)."""
