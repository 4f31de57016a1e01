r"""Forward and backward kinematics, continuation paths and sensitivities.

Paper §II-A/B, eq. (1)-(2).

* Forward kinematics (FK): given motor values a (n_m,), find s with
  C_FK(a, s) = 0 by minimizing f_FK = ½ C_FKᵀ C_FK (eq. 1) with
  Levenberg–Marquardt on the homogenized tangent space (state.py).
* Backward kinematics (BK): given end-effector values b, the motors become
  passive joints and C_BK(b, s) = 0 is solved the same way.
* Continuation (`solve_forward_path`, `solve_backward_path`): the targets move
  on a straight line v(t) = v0 + t (v1 − v0), t ∈ [0, 1], from a start state.
  Each step predicts with the tangent of the solution curve,

      J δ_pred = −G Δv   (least squares; J = ∂C/∂δ, G = ∂C/∂v),          (K1)

  corrects with LM, and is accepted only if

  - the correction is small next to the prediction, ‖δ_corr‖∞ ≤ κ‖δ_pred‖∞
    (a jump to another assembly branch makes the correction as large as the step);
  - the state moved less than ``max_state_step``;
  - the step in the (homogenized) targets is at most ``branch_factor`` · σ_min(J)
    at the previous state. Where a path passes near a singular point, the state
    swings across to stay on its branch within a target interval of the order
    of σ_min, and the other branch comes that close; a longer step would jump
    over the swing onto the other branch unnoticed (correction small, step
    accepted). The steps therefore shrink with σ_min near singular points, and
    a path that runs *through* one stops there rather than switch branches.

  Otherwise the step is halved; converging quickly doubles it. A path that
  cannot be completed reports how far it got (``fraction``).
* Sensitivities (eq. 2, with f = 0 so that ∂²f/∂s² = JᵀJ and
  ∂²f/∂a∂s = JᵀG):

      ds/da = −(JᵀJ)⁻¹ Jᵀ G_FK   (6n × n_m),   ds/db = −(JᵀJ)⁻¹ Jᵀ G_BK.  (K2)

  ds is in homogenized tangent coordinates per SI unit of a or b.

All values a, b are SI (rad, m), in model order.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model import Mechanism
from ..numerics import sensitivity_matrix
from ..solvers import SolveResult, levenberg_marquardt, sigma_min
from .constraints import evaluate, homogenization, layout, measure, target_jacobian
from .state import State, difference, rest_state, retract

__all__ = [
    "solve_forward",
    "solve_backward",
    "solve_forward_path",
    "solve_backward_path",
    "PathResult",
    "sensitivity",
    "ds_da",
    "ds_db",
]


def _solve(mech: Mechanism, kind: str, values, start: State | None, **kw) -> SolveResult:
    lay = layout(mech, kind)
    values = np.asarray(values, dtype=float)
    s0 = rest_state(mech) if start is None else start

    def fun(s, jac):
        return evaluate(lay, s, values, jac)

    return levenberg_marquardt(fun, lambda s, d: retract(mech, s, d), s0, **kw)


def solve_forward(mech: Mechanism, a, start: State | None = None, **kw) -> SolveResult:
    """FK (eq. 1): the state for motor values ``a`` (SI), by LM warm-started at ``start``.

    Returns a `SolveResult` whose ``x`` is the `State`; failure is a status.
    """
    return _solve(mech, "fk", a, start, **kw)


def solve_backward(mech: Mechanism, b, start: State | None = None, **kw) -> SolveResult:
    """BK: the state for end-effector values ``b`` (SI), motors passive."""
    return _solve(mech, "bk", b, start, **kw)


@dataclass
class PathResult:
    """Result of a continuation along v0 → v1.

    ``x``: the last accepted State; ``values``: the targets it satisfies (SI);
    ``fraction``: how far along the path it got (1.0 = done); ``success``;
    ``status`` (0 done, 1 step size underflow, 2 step budget exhausted);
    ``message``; ``steps`` accepted steps; ``rejected`` rejected steps;
    ``nit`` total LM iterations; ``nfev``; ``jac`` the Jacobian at ``x``.
    """

    x: State
    values: np.ndarray
    fraction: float
    success: bool
    status: int
    message: str
    steps: int
    rejected: int
    nit: int
    nfev: int
    jac: np.ndarray | None = None


def _path(
    mech: Mechanism,
    kind: str,
    target,
    start: State | None,
    start_values,
    *,
    max_step: float = 0.05,
    max_state_step: float = 0.1,
    min_step: float = 1e-6,
    kappa: float = 0.5,
    branch_factor: float = 0.5,
    max_steps: int = 20000,
    tol: float = 1e-12,
    corrector_iterations: int = 8,
    min_sigma: float = 0.0,
) -> PathResult:
    lay = layout(mech, kind)
    G = target_jacobian(lay)
    vscale = homogenization(lay)  # homogenized units per SI unit
    s = rest_state(mech) if start is None else start
    v0 = measure(lay, s) if start_values is None else np.asarray(start_values, dtype=float)
    v1 = np.asarray(target, dtype=float)
    D = v1 - v0
    total = float(np.abs(vscale * D).max()) if D.size else 0.0
    _, J = evaluate(lay, s, v0)
    sig = sigma_min(J)
    nit = nfev = steps = rejected = 0
    if total == 0.0:
        res = levenberg_marquardt(lambda x, jac: evaluate(lay, x, v1, jac), lambda x, d: retract(mech, x, d), s, tol=tol)
        ok = res.success
        return PathResult(res.x if ok else s, v1 if ok else v0, 1.0 if ok else 0.0, ok, 0 if ok else 1,
                          "done" if ok else res.message, int(ok), int(not ok), res.nit, res.nfev, res.jac)
    h = min(1.0, max_step / total)
    h_max = h
    t = 0.0
    status, message = 0, "done"
    while t < 1.0:
        if sig < min_sigma:  # the caller's floor: this close to a singularity counts as a wall
            status = 1
            message = (f"stopped at {100 * t:.4g}% of the path: σ_min = {sig:.2e} fell below the floor "
                       f"{min_sigma:.2e}")
            break
        if steps + rejected >= max_steps:
            status, message = 2, f"step budget of {max_steps} exhausted"
            break
        t1 = min(1.0, t + h)
        v = v0 + t1 * D
        dv = (t1 - t) * D
        if h * total > branch_factor * sig * (1.0 + 1e-9):
            if branch_factor * sig < min_step:
                status = 1
                message = (f"stopped at {100 * t:.4g}% of the path, at a singular configuration "
                           f"(σ_min = {sig:.2e}); going on could switch assembly branch")
                break
            h = branch_factor * sig / total  # (≤ the bound up to rounding, which the test allows)
            continue
        try:
            pred = -np.linalg.solve(J.T @ J, J.T @ (G @ dv))
        except np.linalg.LinAlgError:
            pred = np.full(J.shape[1], np.inf)
        pred_norm = float(np.abs(pred).max())
        accepted = False
        if pred_norm <= max_state_step or h * total <= min_step:
            s_pred = retract(mech, s, pred)
            res = levenberg_marquardt(
                lambda x, jac: evaluate(lay, x, v, jac), lambda x, d: retract(mech, x, d), s_pred,
                tol=tol, max_iter=corrector_iterations, max_step=max_state_step,
            )
            nit += res.nit
            nfev += res.nfev
            if res.success:
                corr = float(np.abs(difference(mech, res.x, s_pred)).max())
                moved = float(np.abs(difference(mech, res.x, s)).max())
                if corr <= max(kappa * pred_norm, 1e-9) and moved <= 1.5 * max_state_step:
                    accepted = True
                    s, J, t = res.x, res.jac, t1
                    sig = sigma_min(J)
                    steps += 1
                    if res.nit <= 3:
                        h = min(2.0 * h, h_max)
        if not accepted:
            rejected += 1
            h *= 0.5
            if h * total < min_step:
                status = 1
                message = (f"could not continue past {100 * t:.4g}% of the path: "
                           "the targets leave the reachable region or cross a singularity")
                break
    frac = t if status else 1.0
    return PathResult(s, v0 + frac * D, frac, status == 0, status, message, steps, rejected, nit, nfev, J)


def solve_forward_path(mech: Mechanism, a, start: State | None = None, start_motors=None, **kw) -> PathResult:
    """FK by continuation from ``start`` (default: rest) to motor values ``a`` (SI).

    Keywords (see `_path`): ``max_step``, ``min_step``, ``branch_factor``, ``kappa``,
    ``corrector_iterations``, and ``min_sigma``: stop (a failure) once σ_min of the Jacobian
    falls below it, as the samplers do where no sample could gain by going on.
    """
    return _path(mech, "fk", a, start, start_motors, **kw)


def solve_backward_path(mech: Mechanism, b, start: State | None = None, start_values=None, **kw) -> PathResult:
    """BK by continuation from ``start`` (default: rest) to end-effector values ``b`` (SI)."""
    return _path(mech, "bk", b, start, start_values, **kw)


def sensitivity(mech: Mechanism, state: State, kind: str = "fk") -> np.ndarray:
    """(K2): ds/da (``kind="fk"``) or ds/db (``"bk"``), shape ``(6n, n_targets)``."""
    lay = layout(mech, kind)
    _, J = evaluate(lay, state, None)
    G = target_jacobian(lay)
    return sensitivity_matrix(J, G)


def ds_da(mech: Mechanism, state: State) -> np.ndarray:
    """ds/da at an assembled state (eq. 2), ``(6n, n_motors)``."""
    return sensitivity(mech, state, "fk")


def ds_db(mech: Mechanism, state: State) -> np.ndarray:
    """ds/db at an assembled state, ``(6n, n_ee)``."""
    return sensitivity(mech, state, "bk")
