"""numpy's generalized symmetric eigenproblem gives scipy.linalg.eigh's eigenpairs."""

import numpy as np
import pytest
import scipy.linalg

from pp_pin._linalg import generalized_eigh


@pytest.mark.parametrize("n", [1, 3, 7])
@pytest.mark.parametrize("kind", ["diagonal", "symmetric", "lower triangle read"])
def test_eigenpairs_match_scipy(n, kind):
    rng = np.random.default_rng(n)
    root = rng.normal(size=(n, n))
    b = root @ root.T + 0.1 * np.eye(n)  # a mass matrix: symmetric positive definite
    a = {
        "diagonal": np.diag(rng.uniform(0.0, 100.0, n) * (rng.uniform(size=n) > 0.3)),
        "symmetric": (lambda m: m + m.T)(rng.normal(size=(n, n))),
        "lower triangle read": rng.normal(size=(n, n)),  # scipy reads its lower triangle
    }[kind]
    values, vectors = generalized_eigh(a, b)
    expected_values, expected_vectors = scipy.linalg.eigh(a, b)
    scale = max(1.0, np.abs(expected_values).max())
    np.testing.assert_allclose(values, expected_values, rtol=0, atol=1e-12 * scale)
    assert np.all(np.diff(values) >= 0)
    np.testing.assert_allclose(vectors.T @ b @ vectors, np.eye(n), atol=1e-10)  # b-orthonormal
    symmetric = np.tril(a) + np.tril(a, -1).T
    np.testing.assert_allclose(symmetric @ vectors, b @ vectors * values, atol=1e-9 * scale)
    if len(set(np.round(expected_values, 6))) == n:  # distinct: the same vectors up to sign
        np.testing.assert_allclose(np.abs(vectors), np.abs(expected_vectors), atol=1e-8)
