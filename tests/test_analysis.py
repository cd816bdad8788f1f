import math

import numpy as np
import pytest

from pp_pin import analysis


def test_rms_of_a_constant_and_of_a_ramp():
    t = np.linspace(0.0, 2.0, 7)
    assert analysis.rms(t, np.full(7, -3.0)) == pytest.approx(3.0, rel=1e-15)
    # trapezoid by hand: (0.25 (0 + 0.25) + 0.25 (0.25 + 1)) / 1 = 0.375
    assert analysis.rms([0.0, 0.5, 1.0], [0.0, 0.5, 1.0]) == pytest.approx(math.sqrt(0.375))


def test_rms_of_a_sine_over_whole_periods():
    t = np.linspace(0.0, 2.0, 401)
    assert analysis.rms(t, 2.0 * np.sin(2 * np.pi * t)) == pytest.approx(math.sqrt(2.0), 1e-12)


def test_rms_is_time_weighted():
    # 1 for 0.1 s and 0 for 0.9 s, linear in between on the trapezoid: (0.1 + 0.05) / 1
    t = np.array([0.0, 0.1, 0.2, 1.0])
    assert analysis.rms(t, [1.0, 1.0, 0.0, 0.0]) == pytest.approx(math.sqrt(0.15))


def test_peak():
    assert analysis.peak([0, 1, 2], [1.0, -3.0, 2.0]) == 3.0


@pytest.mark.parametrize(
    ("e", "expected"),
    [
        ([2.0, 1.0, -0.5, 0.1, -0.2], 0.5),
        ([-1.0, 0.3, -0.1, 0.0, 0.2], 0.3),
        ([2.0, 1.0, 0.5, 0.1, 0.0], 0.0),
        ([0.0, 0.0, -1.0, 0.4, 0.0], 0.4),
        ([0.0, 0.0, 0.0, 0.0, 0.0], 0.0),
    ],
)
def test_overshoot_is_the_excursion_past_zero_opposite_to_the_start(e, expected):
    assert analysis.overshoot(np.arange(5.0), e) == expected


def test_settling_time_is_after_the_last_sample_outside_the_band():
    t = np.arange(5.0)
    assert analysis.settling_time(t, [1.0, -0.5, 0.03, 0.01, 0.0], 0.02) == 3.0
    assert analysis.settling_time(t, [0.01, -0.01, 0.0, 0.02, 0.0], 0.02) == 0.0
    assert analysis.settling_time(t, [1.0, 0.0, 0.0, 0.0, -0.03], 0.02) is None


@pytest.mark.parametrize(
    ("t", "e", "message"),
    [
        ([0.0, 1.0], [0.0, math.nan], "must be finite"),
        ([0.0, 1.0, 2.0], [0.0, 1.0], r"same length, got \(3,\) and \(2,\)"),
        ([0.0], [1.0], "at least 2 samples, got 1"),
        ([0.0, 1.0, 1.0], [0.0, 1.0, 2.0], "strictly increasing"),
    ],
)
def test_bad_signals_are_refused(t, e, message):
    for metric in (analysis.rms, analysis.peak, analysis.overshoot):
        with pytest.raises(ValueError, match=message):
            metric(t, e)


def test_bad_settling_band_is_refused():
    with pytest.raises(ValueError, match="band must be finite and > 0, got 0.0"):
        analysis.settling_time([0.0, 1.0], [1.0, 0.0], 0.0)
