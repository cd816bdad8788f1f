"""The parts of scipy's Radau that pp_pin.simulation relies on beyond its public API."""

import inspect

import numpy as np
import pytest
from scipy.integrate import Radau
from scipy.integrate._ivp.common import num_jac

from pp_pin.simulation.simulator import _snapshot, _use_lapack_directly


def _oscillator(t, y):
    return np.array([y[1], -y[0]])


def test_num_jac_signature():
    assert list(inspect.signature(num_jac).parameters)[:7] == [
        "fun",
        "t",
        "y",
        "f",
        "threshold",
        "factor",
        "sparsity",
    ]


def test_radau_state_the_simulator_uses():
    solver = Radau(_oscillator, 0.0, np.array([1.0, 0.0]), 1.0)
    solver.step()
    for name in (
        "lu",
        "solve_lu",
        "nlu",
        "LU_real",
        "LU_complex",
        "error_norm_old",
        "h_abs",
        "f",
        "t",
        "y",
    ):
        assert hasattr(solver, name), name


def test_direct_lapack_hooks_give_identical_steps():
    reference = Radau(_oscillator, 0.0, np.array([1.0, 0.0]), 5.0, rtol=1e-8, atol=1e-10)
    fast = Radau(_oscillator, 0.0, np.array([1.0, 0.0]), 5.0, rtol=1e-8, atol=1e-10)
    _use_lapack_directly(fast)
    while reference.status == "running":
        reference.step()
        fast.step()
        assert fast.t == reference.t
        np.testing.assert_array_equal(fast.y, reference.y)
    assert fast.nlu == reference.nlu > 0


def test_undoing_a_step_and_retrying_shorter_stays_accurate():
    """What Simulator.run does with an accepted step that lands outside the envelope."""
    solver = Radau(_oscillator, 0.0, np.array([1.0, 0.0]), 10.0, rtol=1e-8, atol=1e-10)
    _use_lapack_directly(solver)
    steps = 0
    while solver.status == "running":
        saved = _snapshot(solver)
        solver.step()
        steps += 1
        if steps % 5 == 0:  # undo every fifth step
            h = solver.t - saved["t"]
            vars(solver).update(saved)
            solver.h_abs = h / 4
            solver.LU_real = solver.LU_complex = None
        assert steps < 5000
    assert solver.t == 10.0
    np.testing.assert_allclose(solver.y, [np.cos(10.0), -np.sin(10.0)], atol=1e-6)


def test_nan_in_a_trial_makes_radau_retry_shorter():
    """Returning NaN rejects the trial: the solution never crosses y = 0.5 and Radau stops."""

    def wall(t, y):
        return np.array([np.nan]) if y[0] > 0.5 else np.array([1.0])

    # with scipy's own difference Jacobian the NaN would reach lu_factor (ValueError):
    # that is why Simulator supplies a Jacobian of its own
    solver = Radau(wall, 0.0, np.array([0.0]), 2.0, jac=lambda t, y: np.zeros((1, 1)))
    while solver.status == "running":
        solver.step()
        assert solver.y[0] <= 0.5
    assert solver.status == "failed"
    assert solver.t == pytest.approx(0.5, abs=1e-6)
