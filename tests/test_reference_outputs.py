"""Every bundled scenario against its outputs recorded before the compiled loops.

tests/data/reference_<name>.npz holds every 10th output sample of the run as pp_pin computed
it in Python, with scipy's Radau and the numba kernel (scripts/record_reference_outputs.py;
panda_1khz and kinova_line on issue 9's Python path, with the drives, joint friction,
joint limits and continuous joints). The continuous runs now integrate with the compiled
Radau IIA port (the same algorithm; the rounding differs), so every recorded sample must
agree to 1e-6 m, 1e-5 rad and 1e-5 N; the sampled loop does the same arithmetic (fixed-step
RK4, the drives' compensation and limits) in another order of operations, so it must agree
to 1e-12 relative (plus 1e-12 absolute), its motor torque u too.
"""

from pathlib import Path

import numpy as np
import pytest

from pp_pin.scenario import list_scenarios, load_scenario, run_scenario

DATA = Path(__file__).resolve().parent / "data"
EVERY = 10  # scripts/record_reference_outputs.py --every


def _tolerances(scenario, names):
    """(relative, q [rad], p [m], f [N], e per error): absolute for a continuous run, 1e-12
    relative and absolute for a sampled one."""
    if scenario.sampling is not None:
        return 1e-12, 1e-12, 1e-12, 1e-12, np.full(len(names), 1e-12)
    per_error = np.array([1e-5 if n.startswith("r") else 1e-6 for n in names[:-1]] + [1e-5])
    return 0.0, 1e-5, 1e-6, 1e-5, per_error


@pytest.mark.slow
@pytest.mark.parametrize("name", list_scenarios())
def test_every_recorded_sample_agrees(name):
    reference = np.load(DATA / f"reference_{name}.npz")
    scenario = load_scenario(name)
    result = run_scenario(scenario)
    assert result.metrics["status"] == str(reference["status"])
    t = result["t"][::EVERY]
    np.testing.assert_array_equal(t, reference["t"])
    rtol, tol_q, tol_p, tol_f, tol_e = _tolerances(scenario, result.metrics["errors"])
    np.testing.assert_allclose(result["q"][::EVERY], reference["q"], rtol=rtol, atol=tol_q)
    np.testing.assert_allclose(result["p"][::EVERY], reference["p"], rtol=rtol, atol=tol_p)
    np.testing.assert_allclose(result["f"][::EVERY], reference["f"], rtol=rtol, atol=tol_f)
    deviation = np.abs(result["e"][::EVERY] - reference["e"])
    scale = np.abs(reference["e"])
    scale[:, -1] = np.abs(reference["f"])  # e_f = f - f_d carries the rounding of f
    allowed = tol_e + rtol * scale
    assert np.all(deviation <= allowed), (result.metrics["errors"], deviation.max(axis=0))
    if scenario.sampling is not None:  # the motor torque (command + compensation, limited)
        u = result["u"][::EVERY]
        np.testing.assert_allclose(u, reference["u"], rtol=1e-12, atol=1e-12 * np.abs(u).max())
