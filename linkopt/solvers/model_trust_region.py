r"""A model trust region for objectives whose trial points are solved by continuation (eq. 4').

Minimizes an objective φ(x) over a box [lo, hi] (x, lo, hi ``(n,)``) where every trial x needs
a solve that may fail (for mechanisms: the FK state s(a), continued from the last accepted
state by a `TrialSolver`; a failed solve is a wall). Steps are taken in scaled coordinates
x̃ = x · v (``v (n,)``, e.g. homogenized motors). At the current x̃ the caller builds a smooth
model m(δ) ≈ φ(x̃ + δ) (`ModelFunction`; for the IK sample of `linkopt.analysis.samples`: eq.
4'), and its ``minimize`` minimizes it in the box of radius r, ‖δ‖∞ ≤ r ≤ ``max_step`` (one
step cannot leap across a singularity),

    δ* = argmin m(δ)   s.t.   max(−r, l̃ − x̃) ≤ δ ≤ min(r, h̃ − x̃)                    (TR1)

by projected Newton steps with backtracking (indefinite Hessians made positive: eigenvalues by
absolute value, floored; no solves). The trial x̃ + δ* is solved and accepted on the gain ratio

    ρ = (φ(x̃) − φ(x̃ + δ*)) / (m(0) − m(δ*))                                          (TR2)

when φ decreased and ρ > 10⁻⁴. Radius rules (s = ‖δ*‖∞): accepted, r ← min(max_step, 2r) on
ρ > 0.75 with the step at the boundary (s ≥ 0.99 r), r ← s/2 on ρ < 0.25; rejected, r ← s/4 if
ρ < 0, else s/2; a failed solve is a rejection with r ← s/4 — a wall, never a constant
objective. A *reduced* model (the caller's choice, e.g. Gauss–Newton without a barrier term)
is rebuilt in full when a solve fails or when a rejected trial ran into a term it leaves out.

Stops when ``done(φ)`` says so (e.g. target reached), at a stationary point (projected gradient
≤ 10⁻¹⁴ max(1, |φ|)), when no step of at least ``xtol`` decreases φ (or the model predicts less
than 10⁻³·``rtol``·|φ|), or when a step inside the radius decreased φ by at most ``rtol``
(relative) as predicted (m(0) − m(δ*) ≤ 2·``rtol``·|φ|).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Protocol

import numpy as np

__all__ = [
    "trust_region",
    "TrustRegionResult",
    "TRUST_REGION_STATUS",
    "TrialSolver",
    "PointData",
    "PointFunction",
    "Model",
    "ModelFunction",
]


class TrialSolver(Protocol):
    """The continuation the trust region moves along (e.g. `linkopt.kinematics.Continuation`).

    ``v`` ``(n,)``: scaled units per unit of x; ``s``, ``J``: the state at the last accepted x
    and its Jacobian; ``solve(x)`` → ``(state, J)`` at a trial x, or None (a wall);
    ``accept(x, s, J, dsdv, sigma)`` moves the start of later solves there (``dsdv``, ``sigma``:
    ds/dv and σ_min of J if already known, for reuse).
    """

    v: np.ndarray
    s: Any
    J: np.ndarray

    def solve(self, x: np.ndarray) -> tuple[Any, np.ndarray] | None: ...

    def accept(self, x: np.ndarray, s: Any, J: np.ndarray | None = None, dsdv: np.ndarray | None = None,
               sigma: float | None = None) -> None: ...


class PointData(Protocol):
    """What the objective knows at a solved point (handed back to `ModelFunction` and ``barrier``);
    ``dsdv`` and ``sigma`` (or None) are passed on to `TrialSolver.accept`."""

    @property
    def dsdv(self) -> np.ndarray | None: ...

    @property
    def sigma(self) -> float | None: ...


class PointFunction(Protocol):
    """``point(x, s, J)`` → ``(φ, data)``: the objective at a solved state."""

    def __call__(self, x: np.ndarray, s: Any, J: np.ndarray) -> tuple[float, PointData]: ...


class Model(Protocol):
    """``m(δ)`` → ``(value, gradient, Hessian)`` (value ∞, None, None where it is undefined), and
    ``minimize(lo, hi)`` → ``(δ, m(0) − m(δ))``: (TR1) over the box [lo, hi] ∋ 0 (for the IK sample's
    model, compiled: `linkopt.analysis` ``minimize_ik_model_k``; a numpy version is the tests' reference)."""

    def __call__(self, d: np.ndarray) -> tuple[float, np.ndarray | None, np.ndarray | None]: ...

    def minimize(self, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, float]: ...


class ModelFunction(Protocol):
    """``model_at(data, x̃, full)`` → ``(m, ∇φ at δ = 0, whether m is the full model)``."""

    def __call__(self, data: PointData, xt: np.ndarray, full: bool) -> tuple[Model, np.ndarray, bool]: ...


#: `TrustRegionResult.status` → message (status 0: the message of ``done``)
TRUST_REGION_STATUS = {
    0: "stopped by done()",
    1: "maximum number of iterations reached",
    2: "stationary point",
    3: "converged (no step decreases the objective)",
    4: "converged (decrease below tolerance)",
}


@dataclass
class TrustRegionResult:
    """Result of `trust_region` (like ``scipy.optimize.OptimizeResult``).

    ``x``: the last accepted point; ``state``: its solved state; ``data``: the objective's
    `PointData` there; ``cost`` φ(x); ``nit`` iterations; ``message``; ``success`` (any stop but
    the iteration limit); ``status`` (key of `TRUST_REGION_STATUS`).
    """

    x: np.ndarray
    state: Any
    data: PointData
    cost: float
    nit: int
    message: str
    success: bool
    status: int


def trust_region(solver: TrialSolver, x0: np.ndarray, point: PointFunction, model_at: ModelFunction, *,
                 lo: np.ndarray, hi: np.ndarray, max_step: float, max_iter: int,
                 done: Callable[[float], str | None] | None = None,
                 barrier: Callable[[PointData], bool] | None = None,
                 rtol: float = 1e-9, xtol: float = 1e-10) -> TrustRegionResult:
    """Minimize φ(x) over [lo, hi] from ``x0`` (the solver's accepted point): the model trust
    region of the module docstring, (TR1)–(TR2).

    ``barrier(data)``: whether a rejected trial ran into a term the reduced model leaves out
    (the model is then rebuilt in full); ``done(φ)`` → a message to stop with, or None.
    """
    v = solver.v
    a = np.array(x0, dtype=float)
    cost, data = point(a, solver.s, solver.J)
    radius = max_step
    nit = 0
    status, message = 1, TRUST_REGION_STATUS[1]
    lo_t, hi_t = lo * v, hi * v
    while nit < max_iter:
        if done is not None:
            msg = done(cost)
            if msg:
                status, message = 0, msg
                break
        at = a * v
        model, g, full = model_at(data, at, False)
        blocked = ((at <= lo_t) & (g > 0)) | ((at >= hi_t) & (g < 0))
        if float(np.abs(np.where(blocked, 0.0, g)).max()) <= 1e-14 * max(1.0, abs(cost)):
            status, message = 2, TRUST_REGION_STATUS[2]
            break
        nit += 1
        scale = max(abs(cost), 1e-300)
        improved = False
        while radius > xtol:
            bl = np.maximum(-radius, lo_t - at)
            bu = np.minimum(radius, hi_t - at)
            d, pred = model.minimize(bl, bu)
            step = float(np.abs(d).max()) if d.size else 0.0
            if not pred > 1e-3 * rtol * scale or step <= xtol:
                break  # the model cannot decrease the objective any further
            a_try = np.clip((at + d) / v, lo, hi)
            out = solver.solve(a_try)
            if out is None:  # the solve cannot follow: a wall (beyond a fold, which the full model sees)
                radius = 0.25 * step
                if not full:
                    model, g, full = model_at(data, at, True)
                continue
            s_t, J_t = out
            cost_t, data_t = point(a_try, s_t, J_t)
            rho = (cost - cost_t) / pred
            if not full and barrier is not None and cost_t >= cost and barrier(data_t):
                model, g, full = model_at(data, at, True)  # try again with the full model
                continue
            if cost_t < cost and rho > 1e-4:
                interior = step < 0.99 * radius
                if rho > 0.75 and not interior:
                    radius = min(max_step, 2.0 * radius)
                elif rho < 0.25:
                    radius = 0.5 * step
                rel = (cost - cost_t) / scale
                a, cost, data = a_try, cost_t, data_t
                solver.accept(a, s_t, J_t, dsdv=data_t.dsdv, sigma=data_t.sigma)
                improved = True
                break
            radius = 0.25 * step if rho < 0.0 else 0.5 * step
        if not improved:
            status, message = 3, TRUST_REGION_STATUS[3]
            break
        if interior and rel <= rtol and pred <= 2.0 * rtol * scale:
            status, message = 4, TRUST_REGION_STATUS[4]
            break
    return TrustRegionResult(a, solver.s, data, cost, nit, message, status != 1, status)
