r"""Projected BFGS in a box with a step cap (the adversarial samples' solver, eq. 5).

Minimizes f(x) over the box [lower, upper] from x0 (x (n,)): search direction p = −H ∇f on the
free variables (those not pushing out of an active bound), ‖p‖∞ ≤ ``max_step``, an Armijo
backtracking line search on the projected path x(α) = clip(x + α p),

    f(x(α)) ≤ f(x) + 10⁻⁴ ∇fᵀ(x(α) − x),   α = 1, ½, ¼, …                   (BF1)

and the inverse-Hessian update (Nocedal & Wright eq. 6.17)

    H ← (I − ρ s yᵀ) H (I − ρ y sᵀ) + ρ s sᵀ,   ρ = 1/(yᵀs),   s = Δx, y = Δ∇f   (BF2)

skipped unless yᵀs > 10⁻¹⁰‖s‖‖y‖. f = ∞ marks a point that cannot be evaluated (a wall the
line search backs away from).
"""

from __future__ import annotations

import math
import sys
from typing import Callable

import numpy as np

from .results import STATUS, SolveResult

__all__ = ["minimize_bfgs"]


def minimize_bfgs(
    fun: Callable[[np.ndarray], tuple[float, np.ndarray | None]],
    x0: np.ndarray,
    *,
    lower: np.ndarray | None = None,
    upper: np.ndarray | None = None,
    max_step: float = 0.1,
    max_iter: int = 50,
    gtol: float = 1e-9,
    ftol: float = 1e-12,
    on_accept: Callable[[np.ndarray], None] | None = None,
    hess_inv: np.ndarray | None = None,
) -> SolveResult:
    r"""Projected BFGS with a step cap and a backtracking (Armijo) line search.

    ``fun(x)`` returns ``(f, g)``; ``f = inf`` marks a point where the model
    cannot be evaluated (e.g. FK failed), which the line search treats as a
    wall and backs away from. Steps are capped to ‖p‖∞ ≤ ``max_step`` so that
    one step cannot leap across the space, and projected onto the box
    [lower, upper]. ``on_accept(x)`` is called at every accepted point (to
    move warm starts along). Inverse-Hessian update (Nocedal & Wright eq. 6.17):
    H ← (I − ρ s yᵀ) H (I − ρ y sᵀ) + ρ s sᵀ, ρ = 1/(yᵀs), skipped if yᵀs ≤ 0. ``hess_inv``: the
    first H (default I; a warm start's, e.g. a nearby problem's ``SolveResult.hess_inv``).
    """
    x = np.array(x0, dtype=float)
    n = x.size
    lo = np.full(n, -np.inf) if lower is None else np.asarray(lower, dtype=float)
    hi = np.full(n, np.inf) if upper is None else np.asarray(upper, dtype=float)
    x = np.clip(x, lo, hi)
    f, g = fun(x)
    nfev = 1
    if not np.isfinite(f) or g is None or not np.all(np.isfinite(g)):
        return SolveResult(x, False, 4, "the start point cannot be evaluated", np.inf, np.inf, 0, nfev)
    with np.errstate(over="ignore", invalid="ignore"):  # huge gradients near a singularity: checked below
        return _bfgs_loop(fun, x, f, g, lo, hi, max_step, max_iter, gtol, ftol, on_accept, nfev,
                          np.eye(n) if hess_inv is None else np.array(hess_inv, dtype=float))


def _finite(x: float) -> float:
    """``numpy.nan_to_num(x, nan=0.0)`` of a scalar, without its overhead."""
    if x != x:
        return 0.0
    if math.isinf(x):
        return math.copysign(sys.float_info.max, x)
    return x


def _bfgs_loop(fun, x, f, g, lo, hi, max_step, max_iter, gtol, ftol, on_accept, nfev, H) -> SolveResult:
    # numpy as cheaply as it goes, the arithmetic unchanged (the same bits as np.clip, np.outer, np.linalg.norm,
    # np.ix_ on a full set: minimum/maximum, broadcasting, √(x·x), the whole H)
    n = x.size
    eye = np.eye(n)
    it = 0
    status, message = 1, STATUS[1]
    small = 0
    while it < max_iter:
        # projected gradient: components pushing out of an active bound do not count
        active = ((x <= lo) & (g > 0)) | ((x >= hi) & (g < 0))
        if active.any():
            pg = np.where(active, 0.0, g)
            free = ~active
            p = np.zeros(n)
            p[free] = -H[np.ix_(free, free)] @ pg[free]
        else:
            pg = g
            p = -H @ pg  # (−H) pg, as the free-variable product above is written
        if float(np.abs(pg).max()) <= gtol:
            status, message = 0, "gradient below tolerance"
            break
        descent = float(p @ pg)
        if not (math.isfinite(descent) and descent < 0):  # not a descent direction: steepest descent
            H = eye.copy()
            p = -pg
        big = float(np.abs(p).max())
        if big > max_step:
            p *= max_step / big
        it += 1
        alpha, accepted = 1.0, False
        for _ in range(30):
            x_new = np.minimum(np.maximum(x + alpha * p, lo), hi)
            f_new, g_new = fun(x_new)
            nfev += 1
            if (math.isfinite(f_new) and f_new <= f + 1e-4 * _finite(float(pg @ (x_new - x)))
                    and g_new is not None and np.isfinite(g_new).all()):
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
        if sy > 1e-10 * (math.sqrt(s.dot(s)) * math.sqrt(y.dot(y))) and np.isfinite(y).all():
            rho = 1.0 / sy
            V = eye - rho * (s[:, None] * y[None, :])
            H = V @ H @ V.T + rho * (s[:, None] * s[None, :])
        if df <= ftol * max(1.0, abs(f)) or float(np.abs(s).max()) <= 1e-12:
            small += 1
            if small >= 2:
                status, message = 0, "objective no longer decreases"
                break
        else:
            small = 0
    return SolveResult(x, status == 0, status, message, float(np.abs(g).max()), float(f), it, nfev, None, g, H)
