r"""Assembling a robot description's loops: the joint values at which its loop closures hold.

A description's zero configuration need not close its loops (an Onshape export of a five-bar has
both arms hanging straight down, its closure frames 0.3 m apart). linkopt's rest pose must be
assembled, so `assemble` finds joint values q near 0 at which every closure residual r(q) vanishes:
Gauss–Newton steps of least norm in scaled coordinates z = q / w,

    δz = −(J W)⁺ r(q),   q ← q + W δz   (each step capped at 0.2 in ‖W δz‖∞),            (A1)

J = ∂r/∂q by forward differences (h = 1e-7), W = diag(w): the URDF reader tries w = 0 for the motors
first (they keep their zero if the passive joints can close the loops), then 1/100 of the passive
joints' (the least-norm step never moves a joint the residual does not need). It stops when
‖r‖∞ ≤ ``tol`` (a success) or after ``max_iter`` steps or when a step no longer reduces ‖r‖ (a
failure, reported with the residual left: a loop that cannot close).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

__all__ = ["Assembly", "assemble"]


@dataclass
class Assembly:
    """The joint values found (``q``), whether every residual is within tolerance, ‖r‖∞ left, steps."""

    q: np.ndarray
    success: bool
    residual: float
    iterations: int


def assemble(residual: Callable[[np.ndarray], np.ndarray], n: int, weights: np.ndarray, *, tol: float,
             max_iter: int = 200, h: float = 1e-7) -> Assembly:
    """(A1) from q = 0 for ``n`` joint values; ``weights`` w ``(n,)``."""
    q = np.zeros(n)
    r = residual(q)
    w = np.asarray(weights, dtype=float)
    best = float(np.max(np.abs(r))) if r.size else 0.0
    for it in range(max_iter):
        if best <= tol:
            return Assembly(q, True, best, it)
        J = np.empty((r.size, n))
        for k in range(n):
            dq = np.zeros(n)
            dq[k] = h
            J[:, k] = (residual(q + dq) - r) / h
        dz = -np.linalg.lstsq(J * w, r, rcond=None)[0]
        step = w * dz
        cap = np.max(np.abs(step)) if n else 0.0
        if cap > 0.2:
            step *= 0.2 / cap
        for _ in range(20):  # back off until the residual falls
            r_new = residual(q + step)
            norm = float(np.max(np.abs(r_new)))
            if norm < best:
                break
            step *= 0.5
        else:
            return Assembly(q, False, best, it)
        q, r, best = q + step, r_new, norm
    return Assembly(q, best <= tol, best, max_iter)
