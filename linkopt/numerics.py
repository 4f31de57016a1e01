r"""Small numerics shared by every layer (no dependency on the rest of linkopt).

- the normal-equation solve of the implicit function theorem (eq. 2):
  ds/dv = −(JᵀJ)⁻¹ Jᵀ G, with a least-squares fallback where JᵀJ is singular;
  J ``(m, 6n)``, G ``(m, k)`` → ``(6n, k)``;
- the reciprocal of a singular value, 1/σ (∞ at σ ≤ 0), the two terms of f_sing (eq. 3).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["sensitivity_matrix", "reciprocal"]


def sensitivity_matrix(J: np.ndarray, G: np.ndarray) -> np.ndarray:
    """−(JᵀJ)⁻¹ Jᵀ G (eq. 2); ``−lstsq(J, G)`` where JᵀJ is singular."""
    try:
        return -np.linalg.solve(J.T @ J, J.T @ G)
    except np.linalg.LinAlgError:
        return -np.linalg.lstsq(J, G, rcond=None)[0]


def reciprocal(x: float) -> float:
    """1/x for a singular value x; ∞ where x ≤ 0."""
    return 1.0 / x if x > 0 else math.inf
