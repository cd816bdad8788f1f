import numpy as np
import pytest

from pp_pin.trajectories import Circle, Constant, Sinusoid

H = 1e-6
TRAJECTORIES = [
    Constant([0.3, -1.0, 2.0]),
    Constant(4.0),
    Sinusoid(3.0, -2.0, 1.0),
    Sinusoid([1.0, 2.0], [0.5, -0.25], 3.0, phase=0.4),
    Circle([0.8, 0.8, 0.0], 0.2, 2 * np.pi, np.pi / 4),
    Circle([0.1, 0.2, 0.3], 0.15, -1.7, 0.9, u=[0, 1, 0], v=[0, 0, 1]),
]


@pytest.mark.parametrize("trajectory", TRAJECTORIES, ids=repr)
def test_derivatives_match_finite_differences(trajectory, rng):
    for t in rng.uniform(0.0, 5.0, 10):
        value, rate, acceleration = trajectory.evaluate(t)
        assert value.shape == rate.shape == acceleration.shape == (trajectory.dim,)
        plus, minus = trajectory.evaluate(t + H), trajectory.evaluate(t - H)
        np.testing.assert_allclose(rate, (plus[0] - minus[0]) / (2 * H), atol=1e-8)
        np.testing.assert_allclose(acceleration, (plus[1] - minus[1]) / (2 * H), atol=1e-7)


def test_paper_references():
    circle = Circle([0.8, 0.8, 0.0], 0.2, 2 * np.pi, np.pi / 4)
    force = Sinusoid(3.0, -2.0, 1.0)
    for t in (0.0, 0.37, 2.5):
        x, y, _ = circle.evaluate(t)[0]
        assert x == pytest.approx(0.8 + 0.2 * np.cos(2 * np.pi * t + np.pi / 4))
        assert y == pytest.approx(0.8 + 0.2 * np.sin(2 * np.pi * t + np.pi / 4))
        assert force.evaluate(t)[0][0] == pytest.approx(3 - 2 * np.cos(t))


def test_circle_stays_on_its_circle_and_sample_stacks_values():
    circle = Circle([0.1, 0.2, 0.3], 0.15, -1.7, 0.9, u=[0, 1, 0], v=[0, 0, 1])
    points = circle.sample(np.linspace(0, 3, 7))
    assert points.shape == (7, 3)
    np.testing.assert_allclose(np.linalg.norm(points - circle.centre, axis=1), 0.15)
    np.testing.assert_allclose(points[:, 0], 0.1)
    with pytest.raises(ValueError, match="must be orthonormal"):
        Circle([0, 0, 0], 1.0, 1.0, u=[1, 0, 0], v=[1, 1, 0])
