r"""Levenberg–Marquardt on a manifold (paper eq. 1; Nocedal & Wright §10.3).

Minimizes f(s) = ½‖r(s)‖² for a residual r (m,) with Jacobian J = ∂r/∂δ
(m, n) taken in a tangent space, where a step δ is applied by a retraction
``s ⊕ δ`` (for mechanisms: state.retract). Each iteration solves

    (JᵀJ + λ I) δ = −Jᵀ r                                            (L1)

and accepts δ if the gain ratio ρ = (f(s) − f(s ⊕ δ)) / (−gᵀδ − ½ δᵀJᵀJδ) > 0,
updating λ as in Nielsen (1999): λ ← λ·max(1/3, 1 − (2ρ − 1)³) on success,
λ ← λ·ν, ν ← 2ν on failure. Levenberg's λI (not Marquardt's λ·diag) keeps
the step well defined at rank-deficient (singular) points.

Stopping: ``success`` when ‖r‖∞ ≤ ``tol``. A *non-zero local minimum*
(‖Jᵀr‖∞ ≤ ``gtol``·‖r‖∞ with ‖r‖∞ > tol: r is orthogonal to the range of J,
or λ growing without a decrease) is a failure result, never an exception —
like scipy's OptimizeResult. The test is relative so that near a singularity,
where ‖Jᵀr‖ ≈ σ_min‖r‖ is small but r still shrinks, LM keeps going.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
from scipy.linalg import eigh

__all__ = ["SolveResult", "levenberg_marquardt", "STATUS", "sigma_min", "min_singular_triplet"]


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


STATUS = {
    0: "converged",
    1: "maximum number of iterations reached",
    2: "non-zero local minimum (the constraints cannot be satisfied here)",
    3: "step rejected repeatedly (damping too large)",
    4: "non-finite residual",
}


@dataclass
class SolveResult:
    """Result of a nonlinear least-squares solve (like ``scipy.optimize.OptimizeResult``).

    ``x``: the final point; ``success``; ``status`` (key of `STATUS`); ``message``;
    ``residual`` ‖r‖∞ at x; ``cost`` ½‖r‖²; ``nit`` iterations; ``nfev`` residual
    evaluations; ``jac`` the Jacobian at x (None if not evaluated); ``fun`` r at x.
    """

    x: Any
    success: bool
    status: int
    message: str
    residual: float
    cost: float
    nit: int
    nfev: int
    fun: np.ndarray | None = None
    jac: np.ndarray | None = None


def levenberg_marquardt(
    fun: Callable[[Any, bool], tuple[np.ndarray, np.ndarray | None]],
    retract: Callable[[Any, np.ndarray], Any],
    x0: Any,
    *,
    tol: float = 1e-12,
    gtol: float = 1e-10,
    max_iter: int = 100,
    lam0: float = 1e-8,
    max_step: float | None = None,
) -> SolveResult:
    """Solve r(x) = 0 in the least-squares sense from ``x0``.

    ``fun(x, jac)`` returns ``(r, J)`` (J may be None when ``jac`` is False);
    ``retract(x, δ)`` applies a tangent step. ``max_step`` caps ‖δ‖∞ (a trust
    region in the tangent space), so one step cannot leap across the space.
    """
    x = x0
    r, J = fun(x, True)
    nfev = 1
    if not np.all(np.isfinite(r)):
        return SolveResult(x, False, 4, STATUS[4], np.inf, np.inf, 0, nfev, r, J)
    cost = 0.5 * float(r @ r)
    lam = None
    nu = 2.0
    n = J.shape[1]
    eye = np.eye(n)
    it = 0
    status = 1
    while True:
        res = float(np.abs(r).max()) if r.size else 0.0
        if res <= tol:
            status = 0
            break
        if it >= max_iter:
            status = 1
            break
        g = J.T @ r
        if float(np.abs(g).max()) <= gtol * res:
            status = 2
            break
        A = J.T @ J
        if lam is None:
            lam = lam0 * max(1.0, float(np.max(np.diag(A))))
        it += 1
        while True:
            try:
                delta = np.linalg.solve(A + lam * eye, -g)
            except np.linalg.LinAlgError:
                delta = None
            if delta is not None and max_step is not None:
                big = float(np.abs(delta).max())
                if big > max_step:
                    delta *= max_step / big
            if delta is not None:
                x_new = retract(x, delta)
                r_new, J_new = fun(x_new, True)  # most trial steps are accepted
                nfev += 1
                cost_new = 0.5 * float(r_new @ r_new) if np.all(np.isfinite(r_new)) else np.inf
                pred = -float(g @ delta) - 0.5 * float(delta @ (A @ delta))
                rho = (cost - cost_new) / pred if pred > 0 else -1.0
            else:
                rho = -1.0
            if rho > 0:
                x, cost, r, J = x_new, cost_new, r_new, J_new
                lam *= max(1.0 / 3.0, 1.0 - (2.0 * rho - 1.0) ** 3)
                nu = 2.0
                break
            lam *= nu
            nu *= 2.0
            if lam > 1e16 * max(1.0, float(np.max(np.diag(A)))):
                status = 2 if float(np.abs(g).max()) <= 1e-8 else 3
                return SolveResult(x, False, status, STATUS[status], res, cost, it, nfev, r, J)
    res = float(np.abs(r).max()) if r.size else 0.0
    return SolveResult(x, status == 0, status, STATUS[status], res, cost, it, nfev, r, J)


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
) -> SolveResult:
    r"""Projected BFGS with a step cap and a backtracking (Armijo) line search.

    ``fun(x)`` returns ``(f, g)``; ``f = inf`` marks a point where the model
    cannot be evaluated (e.g. FK failed), which the line search treats as a
    wall and backs away from. Steps are capped to ‖p‖∞ ≤ ``max_step`` so that
    one step cannot leap across the space, and projected onto the box
    [lower, upper]. ``on_accept(x)`` is called at every accepted point (to
    move warm starts along). Inverse-Hessian update (Nocedal & Wright eq. 6.17):
    H ← (I − ρ s yᵀ) H (I − ρ y sᵀ) + ρ s sᵀ, ρ = 1/(yᵀs), skipped if yᵀs ≤ 0.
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
        return _bfgs_loop(fun, x, f, g, lo, hi, max_step, max_iter, gtol, ftol, on_accept, nfev)


def _bfgs_loop(fun, x, f, g, lo, hi, max_step, max_iter, gtol, ftol, on_accept, nfev) -> SolveResult:
    n = x.size
    H = np.eye(n)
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
            if (np.isfinite(f_new) and f_new <= f + 1e-4 * float(np.nan_to_num(pg @ (x_new - x), nan=0.0))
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
    return SolveResult(x, status == 0, status, message, float(np.abs(g).max()), float(f), it, nfev, None, g)


__all__ += ["minimize_bfgs"]
