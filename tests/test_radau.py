"""The compiled Radau IIA (src/native/radau.cpp) against scipy.integrate.Radau, its model.

The port follows scipy's algorithm step by step (the same Newton iteration, error estimate,
step-size prediction, Jacobian reuse and dense output); only the rounding of the linear
algebra differs (Eigen's LU instead of LAPACK's). Both take the same steps, evaluate the
right-hand side, the Jacobian and the factorisations as often; the step sizes agree to
1e-7 (the error estimate, a small difference of the stages, carries the rounding into the
step-size prediction) and the solutions to the integration's tolerance.
"""

import numpy as np
import pytest
from scipy.integrate import Radau

from pp_pin._compiled import native


def van_der_pol(mu):
    def fun(t, y):
        return np.array([y[1], mu * (1 - y[0] ** 2) * y[1] - y[0]])

    def jac(t, y):
        return np.array([[0.0, 1.0], [-2 * mu * y[0] * y[1] - 1.0, mu * (1 - y[0] ** 2)]])

    return fun, jac


@pytest.mark.parametrize("mu", [1.0, 1e3])
def test_the_same_steps_as_scipy(mu):
    fun, jac = van_der_pol(mu)
    y0, horizon = np.array([2.0, 0.0]), 2.0 if mu > 1 else 10.0
    ours = native.testing.Radau(fun, jac, 0.0, y0, horizon, 1e-6, 1e-9, np.inf)
    scipys = Radau(fun, 0.0, y0, horizon, rtol=1e-6, atol=1e-9, jac=jac)
    steps = 0
    while scipys.status == "running":
        scipys.step()
        assert ours.step() == ""
        steps += 1
        # the same steps: the last bits of the LU (numpy's LAPACK, Eigen) move a stiff run's
        # step sizes by ~1e-7 of themselves, the counts below stay equal
        assert ours.t == pytest.approx(scipys.t, rel=1e-6)
        scale = np.abs(scipys.y).max()
        np.testing.assert_allclose(ours.y, scipys.y, rtol=0, atol=1e-6 * scale)
        middle = 0.5 * (scipys.t_old + scipys.t)
        dense = scipys.dense_output()(middle)
        np.testing.assert_allclose(ours.dense(middle), dense, rtol=0, atol=1e-6 * scale)
    assert ours.status == "finished" and steps > 20
    assert (ours.nfev, ours.njev, ours.nlu) == (scipys.nfev, scipys.njev, scipys.nlu)


def test_accurate_on_a_time_dependent_right_hand_side():
    """The closed loop's right-hand side depends on t (the references), so the stages must be
    evaluated at t + c_i h: a forced decay y' = −y + sin(20 t) matches its exact solution at
    every step (van der Pol and the oscillator do not depend on t)."""

    def exact(t):
        return (1 + 20 / 401) * np.exp(-t) + (np.sin(20 * t) - 20 * np.cos(20 * t)) / 401

    ours = native.testing.Radau(
        lambda t, y: np.array([-y[0] + np.sin(20.0 * t)]),
        lambda t, y: np.array([[-1.0]]),
        0.0,
        np.array([1.0]),
        2.0,
        1e-8,
        1e-10,
        np.inf,
    )
    steps = 0
    while ours.status == "running":
        assert ours.step() == ""
        steps += 1
        assert ours.y[0] == pytest.approx(exact(ours.t), abs=1e-6)
    assert ours.t == 2.0 and steps > 20


def test_accurate_on_an_oscillator():
    ours = native.testing.Radau(
        lambda t, y: np.array([y[1], -y[0]]),
        lambda t, y: np.array([[0.0, 1.0], [-1.0, 0.0]]),
        0.0,
        np.array([1.0, 0.0]),
        10.0,
        1e-8,
        1e-10,
        np.inf,
    )
    while ours.status == "running":
        ours.step()
    assert ours.t == 10.0
    np.testing.assert_allclose(ours.y, [np.cos(10.0), -np.sin(10.0)], atol=1e-6)


def test_nan_in_a_trial_makes_it_retry_shorter():
    """A NaN right-hand side rejects the trial: the solution never crosses y = 0.5."""

    def wall(t, y):
        return np.array([np.nan]) if y[0] > 0.5 else np.array([1.0])

    ours = native.testing.Radau(
        wall, lambda t, y: np.zeros((1, 1)), 0.0, np.array([0.0]), 2.0, 1e-3, 1e-6, np.inf
    )
    message = ""
    while ours.status == "running":
        message = ours.step()
        assert ours.y[0] <= 0.5
    assert ours.status == "failed" and "step size" in message
    assert ours.t == pytest.approx(0.5, abs=1e-6)


def test_max_step_is_respected():
    ours = native.testing.Radau(
        lambda t, y: -y, lambda t, y: -np.eye(1), 0.0, np.array([1.0]), 1.0, 1e-6, 1e-9, 0.01
    )
    last = 0.0
    while ours.status == "running":
        ours.step()
        assert ours.t - last <= 0.01 + 1e-15
        last = ours.t


def _transient_fault(evaluations: int, after: float = 0.5):
    """y' = −y whose first ``evaluations`` evaluations past t = ``after`` are NaN.

    The solver halves its step on every NaN trial until the step underflows at the last
    step accepted before ``after``; the loop itself is integrable there.
    """
    failed = [0]

    def fun(t, y):
        if t > after and failed[0] < evaluations:
            failed[0] += 1
            return np.array([np.nan])
        return -y

    return fun, lambda t, y: -np.eye(1)


def _run(solver) -> str:
    message = ""
    while solver.status == "running":
        message = solver.step()
    return message


def test_an_underflow_restarts_from_the_last_accepted_state():
    """Without retries the transient fault ends the run in an underflow; with them the
    solver restarts once from where it stood (recorded in ``retries``) and reaches the
    bound, the solution as accurate as without the fault."""
    fun, jac = _transient_fault(300)
    plain = native.testing.Radau(fun, jac, 0.0, np.array([1.0]), 2.0, 1e-8, 1e-10, np.inf)
    assert "step size" in _run(plain) and plain.status == "failed"
    assert plain.t <= 0.5 and plain.retries == []
    fun, jac = _transient_fault(300)
    ours = native.testing.Radau(
        fun, jac, 0.0, np.array([1.0]), 2.0, 1e-8, 1e-10, np.inf, max_retries=3
    )
    assert _run(ours) == "" and ours.status == "finished" and ours.t == 2.0
    assert ours.retries == [plain.t]  # the same last accepted state, restarted once
    assert ours.y[0] == pytest.approx(np.exp(-2.0), rel=1e-6)


def test_retries_are_bounded_and_each_repeats_no_earlier_one():
    """A right-hand side that is never finite past y = 0.5 cannot be integrated there: the
    solver restarts max_retries times from the same state (each with a 10x shorter initial
    step) and then fails, every retry recorded."""

    def wall(t, y):
        return np.array([np.nan]) if y[0] > 0.5 else np.array([1.0])

    jac = lambda t, y: np.zeros((1, 1))  # noqa: E731
    plain = native.testing.Radau(wall, jac, 0.0, np.array([0.0]), 2.0, 1e-3, 1e-6, np.inf)
    _run(plain)
    ours = native.testing.Radau(
        wall, jac, 0.0, np.array([0.0]), 2.0, 1e-3, 1e-6, np.inf, max_retries=3
    )
    message = _run(ours)
    assert ours.status == "failed" and "step size" in message
    assert ours.retries == [ours.t] * 3 and ours.t == plain.t
    # each restart computed a fresh Jacobian
    assert ours.njev >= plain.njev + 3
