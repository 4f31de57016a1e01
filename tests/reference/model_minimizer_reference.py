r"""Minimizing a small smooth model over a box in plain numpy (TR1 of `linkopt.solvers.trust_region`): the
independent reference of the compiled minimizer of the IK sample's model (`linkopt.analysis`
``minimize_ik_model_k``); it was linkopt.solvers.minimize_model."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["minimize_model"]


def minimize_model(model, lo: np.ndarray, hi: np.ndarray, max_iter: int = 30) -> tuple[np.ndarray, float]:
    """Minimize a small smooth model over the box [lo, hi] ∋ 0: projected Newton with backtracking
    (TR1). Indefinite Hessians are made positive (eigenvalues by absolute value, floored).

    Returns ``(δ, m(0) − m(δ))``.
    """
    n = lo.size
    x = np.zeros(n)
    f0, g, H = model(x)
    f = f0
    for _ in range(max_iter):
        act = ((x <= lo) & (g > 0)) | ((x >= hi) & (g < 0))
        free = ~act
        if not free.any():
            break
        gf = g[free]
        if float(np.abs(gf).max()) == 0.0:
            break
        Hf = H[np.ix_(free, free)]
        ev, V = np.linalg.eigh(Hf)
        ev = np.maximum(np.abs(ev), 1e-12 * max(1.0, float(np.abs(ev).max())))
        p = np.zeros(n)
        p[free] = -(V @ ((V.T @ gf) / ev))
        slope = float(g @ p)
        if slope >= 0.0:
            p = np.where(free, -g, 0.0)
            slope = float(g @ p)
        t = 1.0
        accepted = False
        for _ in range(40):
            xn = np.clip(x + t * p, lo, hi)
            fn, gn, Hn = model(xn)
            if fn <= f + 1e-4 * float(g @ (xn - x)) and fn < math.inf:
                accepted = True
                break
            t *= 0.5
        if not accepted:
            break
        step = float(np.abs(xn - x).max())
        x, f, g, H = xn, fn, gn, Hn
        if step <= 1e-12 * max(1e-3, float(np.max(hi - lo))):
            break
    return x, f0 - f
