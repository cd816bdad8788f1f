"""Linear algebra that numpy lacks and scipy has, in numpy: a run's start-up skips scipy."""

from __future__ import annotations

import numpy as np


def generalized_eigh(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The eigenpairs of a x = λ b x, λ ascending, as ``scipy.linalg.eigh(a, b)`` gives them.

    a is symmetric and b symmetric positive definite; like scipy (LAPACK's ``sygvd``) only
    their lower triangles are read, and the eigenvectors are b-orthonormal (xᵀ b x = 1):
    with b = L Lᵀ they are L⁻ᵀ y for the eigenvectors y of L⁻¹ a L⁻ᵀ. Importing
    scipy.linalg for it would cost a command's start-up more than the rest of its imports.

    Returns:
        The eigenvalues (ascending) and the eigenvectors (columns).
    """
    lower = np.linalg.cholesky(b)
    a = np.tril(a) + np.tril(a, -1).T
    reduced = np.linalg.solve(lower, np.linalg.solve(lower, a).T)  # L⁻¹ a L⁻ᵀ
    values, vectors = np.linalg.eigh(0.5 * (reduced + reduced.T))
    return values, np.linalg.solve(lower.T, vectors)
