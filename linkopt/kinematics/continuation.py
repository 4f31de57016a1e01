r"""The continuation engine: one predictor–corrector step, the paths made of it, and the
samplers' reusing `Continuation` (paper §II-A/B, eq. 1-2).

Symbols and shapes. A state s (`State`) has tangent coordinates δ ∈ ℝ^{6n}, homogenized
(state.py, T1-T2; ⊕ = `retract`, ⊖ = `difference`). The targets v ∈ ℝ^k are the motor
values a (FK, k = n_m) or the end-effector values b (BK), SI, model order; w ∈ ℝ^k turns
them into homogenized units (`homogenization`: 1 for angles, 1/L for lengths).
C(v, s) ∈ ℝ^m are the constraints, J = ∂C/∂δ ``(m, 6n)``, G = ∂C/∂v ``(m, k)`` (constant).

One step (`continuation_step`) from an accepted (v, s) to targets v' = v + Δv:

1. predict along the tangent of the solution curve (implicit function theorem, eq. 2),

       δ_pred = (ds/dv) Δv = −(JᵀJ)⁻¹ Jᵀ (G Δv)        ``(6n,)``,                 (K1)

   from ds/dv ``(6n, k)`` when the caller has it, else by the normal equations
   (`tangent_prediction`);
2. retract, s_pred = s ⊕ δ_pred, and correct with Levenberg–Marquardt on C(v', ·) = 0 from
   s_pred (at most ``corrector_iterations`` iterations, tolerance ``tol``, trust region
   ‖δ‖∞ ≤ Δ_s), to s';
3. accept s' only if (Δ_s = ``max_state_step``, κ = ``kappa``)

       ‖δ_pred‖∞ ≤ Δ_s               (the prediction; a path's smallest steps are exempt)  (K3)
       ‖s' ⊖ s_pred‖∞ ≤ max(κ ‖δ_pred‖∞, 10⁻⁹)                      (the κ test)        (K4)
       ‖s' ⊖ s‖∞ ≤ 1.5 Δ_s                                          (the state moved)   (K5)

   A jump to another assembly branch makes the correction as large as the step (K4).

Before the step the caller bounds its length ℓ = ‖w ⊙ Δv‖∞ (homogenized) by the branch
guard, with β = ``branch_factor``, ℓ_max = ``max_step``:

       ℓ ≤ β σ_min(J(s)),    ℓ ≤ ℓ_max.                                               (K6)

Where a path passes near a singular point, the state swings across to stay on its branch
within a target interval of the order of σ_min, and the other branch comes that close; a
longer step would jump over the swing onto the other branch unnoticed (correction small,
step accepted). The steps therefore shrink with σ_min near singular points, and a path that
runs *through* one stops there rather than switch branches. `StepRules` holds β, κ, Δ_s,
ℓ_max, the smallest step ℓ_min (``min_step``) and the corrector's settings.

* Paths (`follow_path`; `solve_forward_path` / `solve_backward_path` in solve.py): the
  targets move on a straight line v(t) = v0 + t (v1 − v0), t ∈ [0, 1], from a start state,
  first step ℓ_max; a refused step is halved, a step the corrector takes in ≤ 3 iterations
  doubles the next (up to ℓ_max). A path stops (``fraction`` < 1) where the step would fall
  below ℓ_min, where β σ_min < ℓ_min (a singular point), where σ_min falls below the caller's
  floor, or when the step budget is spent.
* `Continuation` (the samplers'): steps from the last accepted (v, s) reusing its J, σ_min
  and ds/dv (`CONTINUATION_RULES`: ℓ_max = 0.1, tolerance 10⁻⁹ at intermediate states);
  where a step is refused the path takes over from the last state reached.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np

from ..model import Mechanism
from ..numerics import sensitivity_matrix
from ..solvers import SolveResult, levenberg_marquardt, sigma_min
from .constraints import (
    Layout,
    evaluate,
    homogenization,
    layout,
    measure,
    target_jacobian,
)
from .state import State, difference, rest_state, retract

__all__ = [
    "StepRules",
    "PATH_RULES",
    "CONTINUATION_RULES",
    "StepResult",
    "tangent_prediction",
    "continuation_step",
    "PathResult",
    "follow_path",
    "Continuation",
]


@dataclass(frozen=True)
class StepRules:
    """The rules of a continuation step (module docstring, K3-K6); homogenized units.

    ``branch_factor`` β: steps ℓ ≤ β·σ_min(J) (K6); ``kappa`` κ: correction ≤ κ·prediction
    (K4); ``max_state_step`` Δ_s: ‖δ_pred‖∞ ≤ Δ_s (K3), the corrector's trust region, and
    ‖s' ⊖ s‖∞ ≤ 1.5 Δ_s (K5); ``max_step`` ℓ_max: the largest single step (a path's first);
    ``min_step`` ℓ_min: the smallest step before giving up; ``tol``: the corrector's residual
    tolerance ‖C‖∞; ``corrector_iterations``: its iteration budget per step. The defaults are
    the paths' (`solve_forward_path`).
    """

    branch_factor: float = 0.5
    kappa: float = 0.5
    max_state_step: float = 0.1
    max_step: float = 0.05
    min_step: float = 1e-6
    tol: float = 1e-12
    corrector_iterations: int = 8


#: the paths' rules (`solve_forward_path`, `solve_backward_path`)
PATH_RULES = StepRules()
#: the reusing `Continuation`'s own steps: up to 0.1 at once (the rules above keep the branch);
#: ``min_step`` is the default of its fallback path (coarse: an infeasible trial is a wall, found fast)
CONTINUATION_RULES = StepRules(max_step=0.1, min_step=1e-4)
_FAST_STEPS = 32  # a Continuation needing more sub-steps than this leaves it to the path
_CARRY_TOL = 1e-9  # the corrector's tolerance at a Continuation's intermediate states


class StepResult(NamedTuple):
    """``accepted`` by K3-K5; ``result`` the corrector's `SolveResult` (None: K3 refused it)."""

    accepted: bool
    result: SolveResult | None


def tangent_prediction(J: np.ndarray, G: np.ndarray, dv: np.ndarray) -> np.ndarray:
    """(K1) by the normal equations: −(JᵀJ)⁻¹ Jᵀ (G Δv), ``(6n,)``; raises `LinAlgError`
    where JᵀJ is singular."""
    return -np.linalg.solve(J.T @ J, J.T @ (G @ dv))


def continuation_step(mech: Mechanism, lay: Layout, s: State, dv: np.ndarray, values: np.ndarray,
                      rules: StepRules, *, dsdv: np.ndarray | None = None, J: np.ndarray | None = None,
                      G: np.ndarray | None = None, tol: float | None = None, exempt: bool = False) -> StepResult:
    """One predictor–corrector step from ``s`` by ``dv`` to the targets ``values`` (SI).

    Predicts (K1) with ``dsdv @ dv`` if ``dsdv`` is given, else `tangent_prediction` from
    ``J`` at ``s`` and ``G`` (a singular JᵀJ gives an infinite prediction); retracts, corrects
    with LM (``tol``, default ``rules.tol``) and tests K3-K5. ``exempt`` waives K3 (a path's
    steps of at most ``min_step``). The branch guard K6 is the caller's.
    """
    if dsdv is not None:
        pred = dsdv @ dv
    else:
        try:
            pred = tangent_prediction(J, G, dv)
        except np.linalg.LinAlgError:
            pred = np.full(J.shape[1], np.inf)
    pred_norm = float(np.abs(pred).max())
    if not (pred_norm <= rules.max_state_step or exempt):
        return StepResult(False, None)
    s_pred = retract(mech, s, pred)
    res = levenberg_marquardt(
        lambda x, jac: evaluate(lay, x, values, jac), lambda x, d: retract(mech, x, d), s_pred,
        tol=rules.tol if tol is None else tol, max_iter=rules.corrector_iterations, max_step=rules.max_state_step,
    )
    if not res.success:
        return StepResult(False, res)
    corr = float(np.abs(difference(mech, res.x, s_pred)).max())
    moved = float(np.abs(difference(mech, res.x, s)).max())
    return StepResult(corr <= max(rules.kappa * pred_norm, 1e-9) and moved <= 1.5 * rules.max_state_step, res)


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


@dataclass
class _Walk:
    """A path under way: state, its J and σ_min, t ∈ [0, 1], step h (fraction of the path)."""

    s: State
    J: np.ndarray
    sig: float
    h: float = 0.0
    h_max: float = 0.0
    t: float = 0.0
    steps: int = 0
    rejected: int = 0
    nit: int = 0
    nfev: int = 0


def follow_path(mech: Mechanism, kind: str, target, start: State | None, start_values,
                rules: StepRules = PATH_RULES, *, max_steps: int = 20000, min_sigma: float = 0.0) -> PathResult:
    """The path (module docstring) of system ``kind`` from ``start`` (default: rest) at
    ``start_values`` (default: measured) to ``target`` (SI). ``max_steps`` bounds accepted plus
    refused steps; ``min_sigma``: stop (a failure) once σ_min(J) falls below it."""
    lay = layout(mech, kind)
    G = target_jacobian(lay)
    vscale = homogenization(lay)  # homogenized units per SI unit
    s = rest_state(mech) if start is None else start
    v0 = measure(lay, s) if start_values is None else np.asarray(start_values, dtype=float)
    v1 = np.asarray(target, dtype=float)
    D = v1 - v0
    total = float(np.abs(vscale * D).max()) if D.size else 0.0
    _, J = evaluate(lay, s, v0)
    w = _Walk(s, J, sigma_min(J))
    if total == 0.0:
        return _in_place(mech, lay, s, v0, v1, rules.tol)
    w.h = w.h_max = min(1.0, rules.max_step / total)
    status, message = 0, "done"
    while w.t < 1.0:
        stop = _stop(w, max_steps, min_sigma) or _advance(mech, lay, G, w, v0, D, total, rules)
        if stop:
            status, message = stop
            break
    frac = w.t if status else 1.0
    return PathResult(w.s, v0 + frac * D, frac, status == 0, status, message, w.steps, w.rejected, w.nit,
                      w.nfev, w.J)


def _in_place(mech: Mechanism, lay: Layout, s: State, v0, v1, tol: float) -> PathResult:
    """A path of length zero: one LM solve at ``v1`` from ``s``."""
    res = levenberg_marquardt(lambda x, jac: evaluate(lay, x, v1, jac), lambda x, d: retract(mech, x, d), s, tol=tol)
    ok = res.success
    return PathResult(res.x if ok else s, v1 if ok else v0, 1.0 if ok else 0.0, ok, 0 if ok else 1,
                      "done" if ok else res.message, int(ok), int(not ok), res.nit, res.nfev, res.jac)


def _stop(w: _Walk, max_steps: int, min_sigma: float) -> tuple[int, str] | None:
    """(status, message) if the path must stop before its next step: the caller's σ floor, the budget."""
    if w.sig < min_sigma:  # the caller's floor: this close to a singularity counts as a wall
        return 1, (f"stopped at {100 * w.t:.4g}% of the path: σ_min = {w.sig:.2e} fell below the floor "
                   f"{min_sigma:.2e}")
    if w.steps + w.rejected >= max_steps:
        return 2, f"step budget of {max_steps} exhausted"
    return None


def _advance(mech: Mechanism, lay: Layout, G: np.ndarray, w: _Walk, v0: np.ndarray, D: np.ndarray, total: float,
             rules: StepRules) -> tuple[int, str] | None:
    """Shorten the step to the branch guard (K6), or try it and adapt h; (status, message) if
    the path stops here."""
    t1 = min(1.0, w.t + w.h)
    v = v0 + t1 * D
    dv = (t1 - w.t) * D
    if w.h * total > rules.branch_factor * w.sig * (1.0 + 1e-9):
        if rules.branch_factor * w.sig < rules.min_step:
            return 1, (f"stopped at {100 * w.t:.4g}% of the path, at a singular configuration "
                       f"(σ_min = {w.sig:.2e}); going on could switch assembly branch")
        w.h = rules.branch_factor * w.sig / total  # (≤ the bound up to rounding, which the test allows)
        return None
    step = continuation_step(mech, lay, w.s, dv, v, rules, J=w.J, G=G, exempt=w.h * total <= rules.min_step)
    if step.result is not None:
        w.nit += step.result.nit
        w.nfev += step.result.nfev
    if step.accepted:
        w.s, w.J, w.t = step.result.x, step.result.jac, t1
        w.sig = sigma_min(w.J)
        w.steps += 1
        if step.result.nit <= 3:
            w.h = min(2.0 * w.h, w.h_max)
        return None
    w.rejected += 1
    w.h *= 0.5
    if w.h * total < rules.min_step:
        return 1, (f"could not continue past {100 * w.t:.4g}% of the path: "
                   "the targets leave the reachable region or cross a singularity")
    return None


class Continuation:
    """FK (``kind="fk"``, values = motors) or BK (``"bk"``, values = end effector) at trial
    values, continued from the last accepted (values, state).

    `solve` returns ``(state, J at it)`` or None (the path cannot be followed: a wall). Its
    steps are `continuation_step`s by ``rules`` (`CONTINUATION_RULES` with ``min_step``: steps
    at most ½σ_min(J) and 0.1 in homogenized units, corrections small next to the
    prediction), reusing the accepted state's Jacobian, σ_min and ds/dv; where a step is
    refused `follow_path` takes over from the last state reached, by ``path_rules`` (the
    paths' with ``min_step`` and ``corrector_iterations``). A trial further along a ray on
    which a path from the same accepted state already stopped is a wall at once (line
    searches shrink the step along one ray: the path would stop at the same place).
    """

    def __init__(self, mech: Mechanism, kind: str, values: np.ndarray, s: State, J: np.ndarray | None = None, *,
                 min_step: float = CONTINUATION_RULES.min_step, corrector_iterations: int = 6,
                 sigma_floor: float = 0.0):
        self.mech, self.kind = mech, kind
        self.lay = layout(mech, kind)
        self.G = target_jacobian(self.lay)
        self.v = homogenization(self.lay)  # homogenized units per SI unit
        self.min_step, self.corrector_iterations = min_step, corrector_iterations
        self.rules = replace(CONTINUATION_RULES, min_step=min_step)
        self.path_rules = StepRules(min_step=min_step, corrector_iterations=corrector_iterations)
        self.sigma_floor = sigma_floor
        self.solves = 0
        self.paths = 0
        self.accept(values, s, J)

    def accept(self, values: np.ndarray, s: State, J: np.ndarray | None = None, dsdv: np.ndarray | None = None,
               sigma: float | None = None) -> None:
        self.x, self.s = np.array(values, dtype=float), s
        self.J = evaluate(self.lay, s, self.x)[1] if J is None else J
        self._dsdv, self._sigma = dsdv, sigma
        self._walls: list[tuple[np.ndarray, float]] = []  # (direction, distance) where paths from here stopped

    @property
    def dsdv(self) -> np.ndarray:
        if self._dsdv is None:
            self._dsdv = sensitivity_matrix(self.J, self.G)
        return self._dsdv

    @property
    def floor(self) -> float:
        """σ_min below which a path is a wall: ``sigma_floor``, or half the accepted state's σ_min
        if that is lower already (a path may always leave a near-singular start)."""
        return min(self.sigma_floor, 0.5 * self.sigma) if self.sigma_floor > 0.0 else 0.0

    @property
    def sigma(self) -> float:
        if self._sigma is None:
            self._sigma = sigma_min(self.J)
        return self._sigma

    def solve(self, x: np.ndarray):
        self.solves += 1
        x = np.asarray(x, dtype=float)
        D = (x - self.x) * self.v
        total = float(np.abs(D).max()) if D.size else 0.0
        if total == 0.0:
            return self.s, self.J
        u = D / total
        for wu, wd in self._walls:  # beyond where a path along this ray already stopped: a wall
            if total >= wd and float(np.abs(u - wu).max()) <= 1e-9:
                return None
        t, s_mid, out = self._continue(x, total)
        if out is None:
            self.paths += 1
            x_mid = self.x + t * (x - self.x)
            res = follow_path(self.mech, self.kind, x, s_mid, x_mid, self.path_rules, min_sigma=self.floor)
            if not res.success:
                self._walls.append((u, (t + (1.0 - t) * res.fraction) * total))
                return None
            J = res.jac if res.jac is not None else evaluate(self.lay, res.x, x)[1]
            out = (res.x, J)
        return out

    def _continue(self, x: np.ndarray, total: float):
        """The continuation steps from the accepted state, reusing its J, σ_min and ds/dv.
        Returns ``(t, state at t, None)`` where a step is refused (the path takes over from
        there), or ``(1, state, (state, J))``."""
        D = x - self.x
        r = self.rules
        s, sig, dsdv = self.s, self.sigma, self.dsdv
        t = 0.0
        for _ in range(_FAST_STEPS):
            if r.branch_factor * sig < r.min_step:  # at a singular point: the path's own rules decide
                break
            h = min(1.0 - t, r.branch_factor * sig / total, r.max_step / total)
            t1 = 1.0 if t + h >= 1.0 - 1e-12 else t + h
            target = x if t1 == 1.0 else self.x + t1 * D
            # intermediate states only carry the next prediction: a looser tolerance there
            step = continuation_step(self.mech, self.lay, s, (t1 - t) * D, target, r, dsdv=dsdv,
                                     tol=r.tol if t1 == 1.0 else _CARRY_TOL)
            if not step.accepted:
                break
            s, t = step.result.x, t1
            if t1 == 1.0:
                return t, s, (s, step.result.jac)
            sig = sigma_min(step.result.jac)
            dsdv = sensitivity_matrix(step.result.jac, self.G)
        return t, s, None
