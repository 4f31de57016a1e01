r"""A generic Levenberg–Marquardt on a manifold, in Python, for a residual given as a callback (paper eq. 1;
Nocedal & Wright §10.3): what `linkopt.io`'s import assembles a robot description's loops with (joint
values, MuJoCo's residuals). The kinematics of a mechanism run the compiled kernel ``lm_k`` of
`linkopt.kinematics` (the same algorithm, on the constraint rows); the tests cross-check the two.

Minimizes f(s) = ½‖r(s)‖² for a residual r (m,) with Jacobian J = ∂r/∂δ
(m, n) taken in a tangent space, where a step δ is applied by a retraction
``s ⊕ δ`` (for mechanisms: state.retract). Each iteration solves

    (JᵀJ + λ I) δ = −Jᵀ r                                            (LM1)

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

from typing import Any, Callable

import numpy as np

from .results import STATUS, SolveResult

__all__ = ["levenberg_marquardt"]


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
