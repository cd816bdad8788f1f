"""Closed-loop simulation: stiff integration or a sampled loop, the monitor and result files."""

from .monitor import EnvelopeMonitor, Violation
from .options import SamplingOptions, SimulationOptions
from .result import SimulationResult
from .sampled import SampledSimulator
from .simulator import Simulator
from .step_size import StepSizeAdvice, advise_step

__all__ = [
    "EnvelopeMonitor",
    "SampledSimulator",
    "SamplingOptions",
    "SimulationOptions",
    "SimulationResult",
    "Simulator",
    "StepSizeAdvice",
    "Violation",
    "advise_step",
]
