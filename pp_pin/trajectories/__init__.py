"""Desired trajectories p_d(t), f_d(t) with their first two time derivatives."""

from .circle import Circle
from .constant import Constant
from .sinusoid import Sinusoid
from .trajectory import Trajectory

__all__ = ["Circle", "Constant", "Sinusoid", "Trajectory"]
