r"""The projected BFGS loop of `linkopt.solvers.bfgs` as it was written before issue 25 (plain numpy:
np.clip, np.outer, np.linalg.norm, np.ix_ on every iteration): the reference its leaner loop must follow
bit for bit (`tests/test_adversarial_kernel.py`)."""

from __future__ import annotations

import math
import sys

import numpy as np

from linkopt.solvers.results import STATUS, SolveResult

__all__ = ["bfgs_loop"]


def _finite(x: float) -> float:
    """``numpy.nan_to_num(x, nan=0.0)`` of a scalar, without its overhead."""
    if x != x:
        return 0.0
    if math.isinf(x):
        return math.copysign(sys.float_info.max, x)
    return x


def bfgs_loop(fun, x, f, g, lo, hi, max_step, max_iter, gtol, ftol, on_accept, nfev, H) -> SolveResult:
    n = x.size
    it = 0
    status, message = 1, STATUS[1]
    small = 0
    while it < max_iter:
        # projected gradient: components pushing out of an active bound do not count
        active = ((x <= lo) & (g > 0)) | ((x >= hi) & (g < 0))
        pg = np.where(active, 0.0, g)
        if float(np.abs(pg).max()) <= gtol:
            status, message = 0, "gradient below tolerance"
            break
        free = ~active
        p = np.zeros(n)
        p[free] = -H[np.ix_(free, free)] @ pg[free]
        descent = float(p @ pg)
        if not (np.isfinite(descent) and descent < 0):  # not a descent direction: steepest descent
            H = np.eye(n)
            p = -pg
        big = float(np.abs(p).max())
        if big > max_step:
            p *= max_step / big
        it += 1
        alpha, accepted = 1.0, False
        for _ in range(30):
            x_new = np.clip(x + alpha * p, lo, hi)
            f_new, g_new = fun(x_new)
            nfev += 1
            if (np.isfinite(f_new) and f_new <= f + 1e-4 * _finite(float(pg @ (x_new - x)))
                    and g_new is not None and np.all(np.isfinite(g_new))):
                accepted = True
                break
            alpha *= 0.5
        if not accepted:
            status, message = 0, "no further decrease along the search direction"
            break
        s, y = x_new - x, g_new - g
        df = f - f_new
        x, f, g = x_new, f_new, g_new
        if on_accept is not None:
            on_accept(x)
        sy = float(s @ y)
        # curvature condition, relative: a tiny yᵀs would blow H up (ρ = 1/yᵀs)
        if sy > 1e-10 * float(np.linalg.norm(s) * np.linalg.norm(y)) and np.all(np.isfinite(y)):
            rho = 1.0 / sy
            V = np.eye(n) - rho * np.outer(s, y)
            H = V @ H @ V.T + rho * np.outer(s, s)
        if df <= ftol * max(1.0, abs(f)) or float(np.abs(s).max()) <= 1e-12:
            small += 1
            if small >= 2:
                status, message = 0, "objective no longer decreases"
                break
        else:
            small = 0
    return SolveResult(x, status == 0, status, message, float(np.abs(g).max()), float(f), it, nfev, None, g, H)
