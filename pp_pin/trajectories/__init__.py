"""Desired trajectories p_d(t), f_d(t) with their first two time derivatives."""

from .circle import Circle
from .constant import Constant
from .line import Line
from .piecewise import Piecewise
from .shifted import Shifted
from .sinusoid import Sinusoid
from .smooth_step import SmoothStep
from .trajectory import Trajectory

__all__ = [
    "Circle",
    "Constant",
    "Line",
    "Piecewise",
    "Shifted",
    "Sinusoid",
    "SmoothStep",
    "Trajectory",
]
