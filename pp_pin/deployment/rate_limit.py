"""libfranka's torque-rate limiter, applied by pp_pin to what it sends through ``writeOnce``.

libfranka limits the rate of a commanded torque only inside its callback loop
(``franka::Robot::control`` with ``limit_rate = true``, the default ``false`` since 0.8):
``ControlLoop::createControlCommand`` low-pass filters the callback's torque when
``cutoff_frequency`` < 1000 Hz and then calls
``limitRate(kMaxTorqueRate, tau, robot_state.tau_J_d)``. The external loop that pylibfranka
binds (``start_torque_control()``, ``readOnce()``, ``writeOnce(Torques)``) goes through
``ActiveTorqueControl::writeOnce`` → ``Robot::Impl::createControllerCommand``, which only
checks that the torques are finite: it neither filters nor limits them (libfranka 0.21,
``src/active_torque_control.cpp`` and ``src/robot_impl.cpp``). The robot itself stops a
command whose rate exceeds 1000 N m/s (a torque-discontinuity reflex), so pp_pin limits the
rate itself, with libfranka's formula; it does not low-pass filter (the external path does
not either).
"""

from __future__ import annotations

import numpy as np

DELTA_T = 1e-3
"""libfranka's sample time ``kDeltaT`` [s]."""
LIMIT_EPS = 1e-3
"""libfranka's ``kLimitEps``: its limits sit this far inside the robot's [N m/s]."""
MAX_TORQUE_RATE = np.full(7, 1000.0 - LIMIT_EPS)
"""libfranka's ``kMaxTorqueRate`` per joint [N m/s]."""


def limit_rate(
    max_rate: np.ndarray, commanded: np.ndarray, last_commanded: np.ndarray
) -> np.ndarray:
    """Libfranka's ``limitRate(max_derivatives, commanded_values, last_commanded_values)``.

    Per joint: last + clip((commanded − last)/kDeltaT, −max_rate, max_rate) kDeltaT.

    Args:
        max_rate: The largest rate per joint [N m/s].
        commanded: The torque to send [N m].
        last_commanded: The torque sent the cycle before [N m].

    Raises:
        ValueError: A commanded torque is NaN or infinite (libfranka's
            ``std::invalid_argument``).
    """
    commanded = np.asarray(commanded, dtype=float)
    if not np.all(np.isfinite(commanded)):
        raise ValueError(f"commanded torque is infinite or NaN: {commanded.tolist()}")
    rate = np.clip((commanded - last_commanded) / DELTA_T, -max_rate, max_rate)
    return last_commanded + rate * DELTA_T
