"""Tests of pp_pin.plotting on small synthetic results (no simulation, no files in /tmp)."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.image import imread

from pp_pin.plotting import (
    figure_errors,
    figure_torques,
    figure_trace,
    figure_tracking,
    plot_result,
)
from pp_pin.simulation import SimulationResult

NAMES = ["fig4_tracking.png", "fig5_errors.png", "fig6_trace.png", "fig7_torques.png"]


def synthetic(task: bool = True, t_end: float = 2.0, n: int = 401) -> SimulationResult:
    """A paper-like run: a circle on the plane, a force ramp, envelopes down to 1e-6 m."""
    rng = np.random.default_rng(0)
    t = np.linspace(0.0, t_end, n)
    p_d = np.column_stack(
        [0.8 + 0.2 * np.cos(2 * np.pi * t), 0.8 + 0.2 * np.sin(2 * np.pi * t), np.zeros(n)]
    )
    f_d = 1.0 + 2.0 * t / t_end
    rho = np.column_stack(
        [(0.28 - 1e-6) * np.exp(-5 * t) + 1e-6] * 2 + [(4.0 - 1e-3) * np.exp(-5 * t) + 1e-3]
    )
    e = rho * np.array([-0.5, -0.5, 0.5]) * (1 + 0.05 * rng.standard_normal((n, 3)))
    p = p_d + np.column_stack([e[:, :2], np.zeros(n)])
    u = 3 * np.sin(np.outer(t, [1.0, 2.0, 3.0])) + 0.1 * rng.standard_normal((n, 3))
    u[:3] = 450.0
    raw = u * np.where(t > 1, 1e4, 1.0)[:, None]  # the raw output's noise grows late in the run
    arrays = {
        "t": t,
        "q": np.zeros((n, 3)),
        "dq": np.zeros((n, 3)),
        "p": p,
        "f": f_d + e[:, 2],
        "penetration": np.full(n, 1e-3),
        "u_raw": raw,
        "u": u,
        "u_drive": np.zeros((n, 3)),
        "robust_gain": np.where(t > 1, 1e9, 10.0),
        "step_t": t[::4],
        "step_f": (f_d + e[:, 2])[::4],
    }
    metrics = {
        "status": "finished",
        "t_end": t_end,
        "first_violation": None,
        "inside_envelope": None,
        "errors": [],
    }
    if task:
        arrays.update(
            p_d=p_d,
            f_d=f_d,
            e=e,
            rho=rho,
            xi=e / rho,
            step_xi=(e / rho)[::4],
            lower=rho * np.array([-1.0, -1.0, 0.0]),
            upper=rho * np.array([0, 0, 1.0]),
        )
        metrics.update(errors=["x", "y", "f"], inside_envelope=True)
    else:
        arrays["step_xi"] = np.empty(0)
    return SimulationResult(arrays, metrics)


def with_violation(result: SimulationResult, t: float = 0.7) -> SimulationResult:
    metrics = dict(
        result.metrics,
        status="violated",
        inside_envelope=False,
        first_violation={"t": t, "signal": "f", "xi": 1.02, "lower": 0.0, "upper": 1.0},
    )
    return SimulationResult(result.arrays, metrics)


def vertical_lines_at(fig, t: float) -> int:
    """How many axes of ``fig`` hold a vertical line at time ``t``."""
    return sum(any(np.allclose(line.get_xdata(), t) for line in ax.get_lines()) for ax in fig.axes)


def assert_pngs(paths, directory) -> None:
    assert [p.name for p in paths] == NAMES
    for path in paths:
        assert path.parent == directory and path.stat().st_size > 10_000
        image = imread(path)
        assert image.ndim == 3 and np.ptp(image[..., :3]) > 0.5, path.name


def test_plot_result_writes_four_non_trivial_pngs(tmp_path):
    directory = tmp_path / "nested" / "figures"
    assert_pngs(plot_result(synthetic(), directory), directory)


def test_figures_drawn_in_two_processes_are_the_same_files(tmp_path, monkeypatch):
    from pp_pin import _forked

    monkeypatch.setattr(_forked, "a_cpu_is_idle", lambda: True)
    result = with_violation(synthetic())
    alone = plot_result(result, tmp_path / "alone")
    forked = plot_result(result, tmp_path / "forked", parallel=True)
    assert [p.name for p in forked] == NAMES
    assert [p.read_bytes() for p in forked] == [p.read_bytes() for p in alone]


@pytest.mark.parametrize("t_end", [0.6, 2.0])
def test_zoom_shows_the_final_envelope_band(t_end):
    result = synthetic(t_end=t_end)
    fig = figure_errors(result)
    zoom_x = fig.axes[1]  # row x, steady-state column
    lo, hi = zoom_x.get_ylim()
    final = result["lower"][-1, 0]
    assert lo < final < 0.0 < hi and hi - lo < 2 * abs(final)
    assert zoom_x.get_xlim()[0] == pytest.approx(min(1.0, 0.25 * t_end), abs=t_end / 400)


def test_nan_raw_torque_rows_are_skipped(tmp_path):
    result = synthetic()
    result.arrays["u_raw"][50:60] = np.nan
    assert_pngs(plot_result(result, tmp_path), tmp_path)
    log = figure_torques(result).axes[1]
    assert "10 NaN samples skipped" in " ".join(log.get_title().split())
    assert all(np.isfinite(line.get_xdata()).all() for line in log.get_lines())


def test_all_nan_raw_torque_plots(tmp_path):
    result = synthetic()
    result.arrays["u_raw"][:] = np.nan
    assert_pngs(plot_result(result, tmp_path), tmp_path)


def test_result_without_task_plots(tmp_path):
    result = synthetic(task=False)
    assert_pngs(plot_result(result, tmp_path), tmp_path)
    assert "no task" in figure_errors(result).axes[0].texts[0].get_text()
    assert len(figure_tracking(result).axes[0].get_lines()) == 1
    assert len(figure_trace(result).axes[0].get_lines()) == 2  # actual and its start


def test_violation_is_marked_on_figures_4_5_7():
    result = with_violation(synthetic(), t=0.7)
    errors = figure_errors(result)
    assert vertical_lines_at(errors, 0.7) == len(errors.axes) == 6
    assert vertical_lines_at(figure_tracking(result), 0.7) == 3
    assert vertical_lines_at(figure_torques(result), 0.7) == 2
    for fig in (errors, figure_tracking(result), figure_torques(result)):
        assert "violated" in fig.get_suptitle() and "0.7 s" in fig.get_suptitle()
    assert vertical_lines_at(figure_errors(synthetic()), 0.7) == 0


def test_torque_panel_is_limited_to_the_settled_values():
    fig = figure_torques(synthetic())
    lo, hi = fig.axes[0].get_ylim()
    assert -5 < lo < -2 and 2 < hi < 5  # the 450 N m start-up samples are off-axis
    assert "peak |τ| = 450 N m" in fig.axes[0].texts[0].get_text()
    assert fig.axes[1].get_yscale() == "log"


def test_the_raw_output_panel_says_why_it_is_noisy():
    """The gain of (28) at the raw peak, its size, and that the motion is unaffected."""
    result = synthetic()
    note = figure_torques(result).axes[1].texts[0].get_text()
    late = result["t"] >= 0.05
    raw = np.abs(result["u_raw"][late]).max(axis=1)
    i = int(np.argmax(raw))
    assert f"u_raw peaks at {raw[i]:.3g} N m (t = {result['t'][late][i]:.3g} s)" in note
    assert "robustifying gain of (28) is 1e+09 N m s/rad" in note
    assert "The plant's motion is unaffected" in note
    # a raw output that agrees with the motor torque gets no such note
    quiet = SimulationResult(dict(result.arrays, u_raw=result["u"]), result.metrics)
    assert len(figure_torques(quiet).axes[1].texts) == 0


def test_a_sampled_result_plots_the_command_and_the_compensation(tmp_path):
    result = synthetic()
    arrays = dict(result.arrays)
    arrays["u_command"] = arrays.pop("u_raw")
    arrays["u_drive"] = np.full_like(arrays["u"], 2.0)
    sampled = SimulationResult(arrays, result.metrics)
    fig = figure_torques(sampled)
    assert "drives' compensation" in [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert fig.axes[1].get_title().startswith("|u_command|: the controller's command")
    assert len(fig.axes[1].texts) == 0
    assert_pngs(plot_result(sampled, tmp_path), tmp_path)


def test_error_units_follow_the_error_names():
    from pp_pin.plotting import _unit

    assert [_unit(n) for n in ("x", "t1", "rx", "rz", "f")] == ["m", "m", "rad", "rad", "N"]


@pytest.mark.parametrize(
    ("scenario", "title"),
    [("paper", "Fig. 4 – position and force tracking"), ("ur5_line", "ur5_line: position and "
     "force tracking"), (None, "run: position and force tracking")],
)  # fmt: skip
def test_only_the_papers_run_carries_the_papers_figure_numbers(scenario, title):
    result = synthetic()
    if scenario is not None:
        result.metrics["scenario"] = scenario
    assert figure_tracking(result).get_suptitle() == title


def test_the_torque_panels_titles_wrap_instead_of_being_cut():
    from pp_pin.plotting import SUBTITLE_WIDTH

    result = synthetic()
    del result.arrays["u_raw"]  # a sampled loop: the longest title
    result.arrays["u_command"] = result.arrays["u"]
    for ax in figure_torques(result).axes:
        lines = ax.get_title().splitlines()
        assert lines and max(len(line) for line in lines) <= SUBTITLE_WIDTH
