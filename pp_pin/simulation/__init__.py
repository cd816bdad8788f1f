"""Closed-loop simulation: stiff integration, the envelope monitor and result files."""

from .monitor import EnvelopeMonitor, Violation
from .options import SimulationOptions
from .result import SimulationResult
from .simulator import Simulator

__all__ = ["EnvelopeMonitor", "SimulationOptions", "SimulationResult", "Simulator", "Violation"]
