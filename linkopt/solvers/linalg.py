r"""The smallest singular value of a Jacobian, alone or with its singular vectors; the normal-equation
solve of the implicit function theorem (eq. 2); 1/σ.

For an m × n matrix J (m ≥ n), σ_min = σ_n(J) and its singular vectors u (m,), v (n,) satisfy

    J v = σ_min u,   Jᵀ u = σ_min v,   σ_min² = λ_min(JᵀJ)                     (SV1)

σ_min = 0 (no vectors) when m < n: J is then rank-deficient. f_sing (eq. 3) is made of two of
these; their derivatives (G1) need u and v.

    ds/dv = −(JᵀJ)⁻¹ Jᵀ G   (J (m, n), G (m, k) → (n, k); −lstsq(J, G) where JᵀJ is singular)     (eq. 2)

computed by the one compiled kernel the hot path also runs (`_kernels.sensitivity_k`).
"""

from __future__ import annotations

import math

import numpy as np

from ._kernels import min_singular_triplet_k, sensitivity_k

__all__ = ["sigma_min", "min_singular_triplet", "sensitivity_matrix", "reciprocal"]


def sigma_min(J: np.ndarray) -> float:
    """Smallest of the n singular values of an m × n matrix (0 if m < n): `_kernels.sigma_min_k`'s value, read
    from `min_singular_triplet` (the kernel Python calls anyway; ``sigma_min_k`` is compiled into its callers)."""
    return min_singular_triplet(J)[0]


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


def sensitivity_matrix(J: np.ndarray, G: np.ndarray) -> np.ndarray:
    """−(JᵀJ)⁻¹ Jᵀ G (eq. 2), ``(n, k)``; ``−lstsq(J, G)`` where JᵀJ is singular."""
    return sensitivity_k(np.ascontiguousarray(J, dtype=float), np.ascontiguousarray(G, dtype=float))


def reciprocal(x: float) -> float:
    """1/x for a singular value x; ∞ where x ≤ 0 (the two terms of f_sing, eq. 3)."""
    return 1.0 / x if x > 0 else math.inf
