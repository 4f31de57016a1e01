r"""The smallest singular value of a Jacobian, alone or with its singular vectors.

For an m × n matrix J (m ≥ n), σ_min = σ_n(J) and its singular vectors u (m,), v (n,) satisfy

    J v = σ_min u,   Jᵀ u = σ_min v,   σ_min² = λ_min(JᵀJ)                     (S1)

σ_min = 0 (no vectors) when m < n: J is then rank-deficient. f_sing (eq. 3) is made of two of
these; their derivatives (G1) need u and v.
"""

from __future__ import annotations

import numpy as np
from ._kernels import min_singular_triplet_k, sigma_min_k

__all__ = ["sigma_min", "min_singular_triplet"]


def sigma_min(J: np.ndarray) -> float:
    """Smallest of the n singular values of an m × n matrix (0 if m < n)."""
    return float(sigma_min_k(np.ascontiguousarray(J, dtype=float)))


def min_singular_triplet(J: np.ndarray) -> tuple[float, np.ndarray | None, np.ndarray | None]:
    """``(σ_min, u, v)`` of an m × n matrix (m ≥ n; ``(0, None, None)`` if m < n): J v = σ u.

    The smallest eigenpair of JᵀJ alone (LAPACK's subset eigensolver dsyevx: 4× faster than a
    full SVD at 63 × 54), with u = J v / σ. Squaring costs precision only where σ_min is tiny next
    to ‖J‖ (σ_min² below 1e-10 ‖J‖², i.e. σ_min/‖J‖ < 1e-5): there the full SVD is used.
    Compiled: `_kernels.min_singular_triplet_k`.
    """
    m, n = J.shape
    if m < n:
        return 0.0, None, None
    sig, u, v = min_singular_triplet_k(np.ascontiguousarray(J, dtype=float))
    return float(sig), u, v
