r"""The smallest singular value of a Jacobian, alone or with its singular vectors.

For an m × n matrix J (m ≥ n), σ_min = σ_n(J) and its singular vectors u (m,), v (n,) satisfy

    J v = σ_min u,   Jᵀ u = σ_min v,   σ_min² = λ_min(JᵀJ)                     (S1)

σ_min = 0 (no vectors) when m < n: J is then rank-deficient. f_sing (eq. 3) is made of two of
these; their derivatives (G1) need u and v.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import eigh

__all__ = ["sigma_min", "min_singular_triplet"]


def sigma_min(J: np.ndarray) -> float:
    """Smallest of the n singular values of an m × n matrix (0 if m < n)."""
    m, n = J.shape
    if m < n:
        return 0.0
    return float(np.linalg.svd(J, compute_uv=False)[-1])


def min_singular_triplet(J: np.ndarray) -> tuple[float, np.ndarray | None, np.ndarray | None]:
    """``(σ_min, u, v)`` of an m × n matrix (m ≥ n; ``(0, None, None)`` if m < n): J v = σ u.

    The smallest eigenpair of JᵀJ alone (LAPACK's subset eigensolver: 4× faster than a full
    SVD at 63 × 54), with u = J v / σ. Squaring costs precision only where σ_min is tiny next
    to ‖J‖ (σ_min² below 1e-10 ‖J‖², i.e. σ_min/‖J‖ < 1e-5): there the full SVD is used.
    """
    m, n = J.shape
    if m < n:
        return 0.0, None, None
    A = J.T @ J
    w, V = eigh(A, subset_by_index=[0, 0], driver="evx")
    lam, v = float(w[0]), V[:, 0]
    if lam > 1e-10 * float(np.trace(A)):
        sig = float(np.sqrt(lam))
        return sig, (J @ v) / sig, v
    U, S, Vt = np.linalg.svd(J, full_matrices=False)
    return float(S[-1]), U[:, -1], Vt[-1]
