import numpy as np
import pytest

from pp_pin.trajectories import Circle, Constant, Line, Sinusoid, SmoothStep

H = 1e-6
TRAJECTORIES = [
    Constant([0.3, -1.0, 2.0]),
    Constant(4.0),
    Sinusoid(3.0, -2.0, 1.0),
    Sinusoid([1.0, 2.0], [0.5, -0.25], 3.0, phase=0.4),
    Circle([0.8, 0.8, 0.0], 0.2, 2 * np.pi, np.pi / 4),
    Circle([0.1, 0.2, 0.3], 0.15, -1.7, 0.9, u=[0, 1, 0], v=[0, 0, 1]),
    Circle([0.5, 0.0, 0.4], 0.05, 1.6, np.pi, ramp_time=1.5),
    # ramps inside [0, 5] s: the random times fall before, on and after them
    Line([0.8, 0.8, 0.0], [0.6, 1.0, -0.01], 2.0, start_time=1.0),
    Line([0.3, -0.2], [-0.1, 0.4], 0.7, start_time=2.5),
    SmoothStep(3.0, 5.0, 1.5, 0.5),
    SmoothStep([1.0, -2.0, 0.5], [0.0, 2.0, 0.5], 0.2, 3.0),
]
RAMPS = [t for t in TRAJECTORIES if isinstance(t, (Line, SmoothStep))]


def ramp_window(ramp) -> tuple[float, float]:
    """The ramp's start and end time [s]."""
    if isinstance(ramp, Line):
        return ramp.start_time, ramp.start_time + ramp.duration
    return ramp.time, ramp.time + ramp.duration


def ramp_jump(ramp) -> np.ndarray:
    """r(end) − r(start)."""
    return ramp.end - ramp.start if isinstance(ramp, Line) else ramp.after - ramp.before


@pytest.mark.parametrize("trajectory", TRAJECTORIES, ids=repr)
def test_derivatives_match_finite_differences(trajectory, rng):
    for t in rng.uniform(0.0, 5.0, 10):
        value, rate, acceleration = trajectory.evaluate(t)
        assert value.shape == rate.shape == acceleration.shape == (trajectory.dim,)
        plus, minus = trajectory.evaluate(t + H), trajectory.evaluate(t - H)
        np.testing.assert_allclose(rate, (plus[0] - minus[0]) / (2 * H), atol=1e-8)
        np.testing.assert_allclose(acceleration, (plus[1] - minus[1]) / (2 * H), atol=1e-7)


@pytest.mark.parametrize("ramp", RAMPS, ids=repr)
def test_ramp_derivatives_match_finite_differences_around_its_ends(ramp):
    t0, t1 = ramp_window(ramp)
    mid = (t0 + t1) / 2
    # the stencil t ± H stays on one side of an end at these times
    for t in (t0 - 0.1, t0 - 2 * H, t0 + 2 * H, t0 + 0.1 * ramp.duration, mid, t1 - 2 * H):
        check_finite_differences(ramp, t, accel_atol=1e-7)
    for t in (t1 + 2 * H, t1 + 0.4):
        check_finite_differences(ramp, t, accel_atol=1e-7)
    # at an end the stencil straddles it, and the jerk jumps there (the law is C², not C³):
    # the central difference of r' is off by 15 H / T³ |Δr| to first order
    bound = 15 * H / ramp.duration**3 * np.abs(ramp_jump(ramp)).max() * 1.01 + 1e-9
    for t in (t0, t1):
        check_finite_differences(ramp, t, accel_atol=bound)


def check_finite_differences(trajectory, t: float, accel_atol: float) -> None:
    _, rate, acceleration = trajectory.evaluate(t)
    plus, minus = trajectory.evaluate(t + H), trajectory.evaluate(t - H)
    np.testing.assert_allclose(rate, (plus[0] - minus[0]) / (2 * H), atol=1e-8, err_msg=f"t={t}")
    np.testing.assert_allclose(
        acceleration, (plus[1] - minus[1]) / (2 * H), atol=accel_atol, err_msg=f"t={t}"
    )


@pytest.mark.parametrize("ramp", RAMPS, ids=repr)
def test_ramp_end_values_and_continuity(ramp):
    t0, t1 = ramp_window(ramp)
    jump = ramp_jump(ramp)
    first = ramp.evaluate(t0 - 1.0)[0]
    zeros = np.zeros((2, ramp.dim))
    for t in (t0 - 10.0, t0 - 1e-9, t0):
        np.testing.assert_array_equal(ramp.evaluate(t), np.vstack([first, zeros]))
    for t in (t1, t1 + 1e-9, t1 + 10.0):
        np.testing.assert_array_equal(ramp.evaluate(t), np.vstack([first + jump, zeros]))
    # the midpoint: halfway, at the peak speed 15/8 Δr/T, with no acceleration
    value, rate, acceleration = ramp.evaluate((t0 + t1) / 2)
    np.testing.assert_allclose(value, first + jump / 2, atol=1e-15)
    np.testing.assert_allclose(rate, 15 / 8 * jump / ramp.duration, atol=1e-14)
    np.testing.assert_allclose(acceleration, 0.0, atol=1e-12)
    # C²: value, rate and acceleration close in on both ends at the rates of τ³, τ², τ
    T, size = ramp.duration, np.abs(jump).max()
    for eps in (1e-3, 1e-5, 1e-7):
        for end in (t0, t1):
            gap = np.abs(ramp.evaluate(end + eps) - ramp.evaluate(end - eps)).max(axis=1)
            leading = np.array((10 * eps**3 / T**3, 30 * eps**2 / T**3, 60 * eps / T**3))
            assert np.all(gap <= leading * size * 1.01 + 1e-14), (end, eps, gap)  # + rounding


def test_line_stays_on_its_segment_and_moves_forward():
    line = Line([0.8, 0.8, 0.0], [0.6, 1.0, -0.01], 2.0, start_time=1.0)
    times = np.linspace(0.0, 4.0, 81)
    points = line.sample(times)
    direction = line.end - line.start
    progress = (points - line.start) @ direction / (direction @ direction)
    np.testing.assert_allclose(points, line.start + np.outer(progress, direction), atol=1e-15)
    assert np.all(np.diff(progress) >= 0)
    assert progress[0] == 0 and progress[-1] == pytest.approx(1, abs=1e-15)
    at_start = np.all(points == line.start, axis=1)
    at_end = np.all(points == line.end, axis=1)
    np.testing.assert_array_equal(at_start, times <= 1.0)
    np.testing.assert_array_equal(at_end, times >= 3.0)


def test_smooth_step_is_a_scalar_or_a_vector_reference():
    step = SmoothStep(3, 5, 1.0, 0.5)
    assert step.dim == 1 and step.evaluate(0.0).shape == (3, 1)
    assert step.evaluate(1.25)[0][0] == pytest.approx(4.0)
    assert repr(step) == "SmoothStep(before=[3.0], after=[5.0], time=1.0, duration=0.5)"
    assert SmoothStep([1, 2], [3, 4], 0.0, 1.0).dim == 2
    line = Line([0, 0], [1, 1], 2.0)
    assert repr(line) == "Line(start=[0.0, 0.0], end=[1.0, 1.0], duration=2.0, start_time=0.0)"


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (
            lambda: Line([0, 0, 0], [1, 1, 1], 0.0),
            "Line duration must be finite and > 0, got 0.0 s",
        ),
        (
            lambda: Line([0, 0, 0], [1, 1, 1], -1),
            "Line duration must be finite and > 0, got -1.0 s",
        ),
        (
            lambda: Line([0, 0, 0], [1, 1, 1], float("inf")),
            "Line duration must be finite and > 0, got inf s",
        ),
        (
            lambda: Line([0, 0, 0], [1, 1, 1], 1.0, float("nan")),
            "Line start_time must be finite, got nan s",
        ),
        (
            lambda: Line([0, 0, 0], [1, 1, 1], "1 s"),
            "Line duration must be a number [s], got '1 s'",
        ),
        (
            lambda: Line([0, 0, 0], [1, 1], 1.0),
            "Line start and end must have the same shape, got shapes (3,) and (2,)",
        ),
        (
            lambda: Line([[0, 0], [0, 0]], [[1, 1], [1, 1]], 1.0),
            "Line start and end must be scalars or 1-D vectors, got shapes (2, 2) and (2, 2)",
        ),
        (
            lambda: Line([0, float("nan")], [1, 1], 1.0),
            "Line start and end must be finite, got [0.0, nan] and [1.0, 1.0]",
        ),
        (
            lambda: Line(["a", 0], [1, 1], 1.0),
            "Line start and end must be numbers or vectors of numbers, got ['a', 0] and [1, 1]",
        ),
        (
            lambda: SmoothStep(3.0, 5.0, 1.0, 0.0),
            "SmoothStep duration must be finite and > 0, got 0.0 s",
        ),
        (
            lambda: SmoothStep(3.0, [5.0, 1.0], 1.0, 0.5),
            "SmoothStep before and after must have the same shape, got shapes () and (2,)",
        ),
        (
            lambda: SmoothStep(3.0, 5.0, None, 0.5),
            "SmoothStep time must be a number [s], got None",
        ),
    ],
    ids=lambda m: m if isinstance(m, str) else "",
)
def test_ramp_arguments_are_validated(make, message):
    with pytest.raises(ValueError) as info:
        make()
    assert str(info.value) == message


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


def test_a_ramped_circle_starts_at_rest_and_joins_the_plain_one():
    ramped = Circle([0.5, 0.0, 0.4], 0.05, 1.6, np.pi, ramp_time=1.5)
    plain = Circle([0.5, 0.0, 0.4], 0.05, 1.6, np.pi - 1.6 * 0.75)  # θ = φ + ω (t − T/2)
    start = ramped.evaluate(0.0)
    np.testing.assert_allclose(start[0], [0.45, 0.0, 0.4], atol=1e-15)
    np.testing.assert_array_equal(start[1:], np.zeros((2, 3)))
    for t in (1.5, 2.0, 3.7):
        np.testing.assert_allclose(ramped.evaluate(t), plain.evaluate(t), atol=1e-12)
    with pytest.raises(ValueError, match="circle ramp_time must be finite and >= 0 s, got -1"):
        Circle([0, 0, 0], 1.0, 1.0, ramp_time=-1)
