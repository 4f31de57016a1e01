"""The result of a nonlinear least-squares solve (eq. 1), like ``scipy.optimize.OptimizeResult``: what the
compiled Levenberg–Marquardt of `linkopt.kinematics` (``lm_k``, (LM1)) returns, and its status codes."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["SolveResult", "STATUS"]

#: `SolveResult.status` → message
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
    evaluations; ``jac`` the Jacobian at x (None if not evaluated); ``fun`` r at x; ``hess_inv``
    a quasi-Newton solver's inverse-Hessian approximation at x (None: not kept).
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
    hess_inv: np.ndarray | None = None
