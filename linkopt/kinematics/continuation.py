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
  where a step is refused the path takes over from the last state reached. With ``limits``, a
  solve whose state violates a joint limit (`limits`, a negative margin (M1)) is a wall, like a
  path that cannot be followed.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np

from ..model import Mechanism
from ..solvers import STATUS, SolveResult, sensitivity_matrix, sigma_min
from .constraints import (
    Layout,
    evaluate,
    homogenization,
    layout,
    measure,
)
from ._kernels import continue_k, lm_k, step_k, walk_k
from .limits import within_joint_limits
from .state import State, pose_of, rest_state

__all__ = [
    "solve_layout",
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


def _kernel_rules(rules: StepRules) -> tuple:
    """The rules as the kernels take them: ``(β, κ, Δ_s, ℓ_max, ℓ_min, tol, corrector iterations)``."""
    return (float(rules.branch_factor), float(rules.kappa), float(rules.max_state_step), float(rules.max_step),
            float(rules.min_step), float(rules.tol), int(rules.corrector_iterations))


def solve_layout(lay: Layout, values, start: State, *, tol: float = 1e-12, gtol: float = 1e-10,
                 max_iter: int = 100, lam0: float = 1e-8, max_step: float | None = None) -> SolveResult:
    """C(values, s) = 0 by Levenberg–Marquardt from ``start`` (Nielsen's damping and
    the stopping rules of `linkopt.solvers.SolveResult`'s statuses, compiled: `_kernels.lm_k`); ``x`` is the `State`."""
    tg = np.ascontiguousarray(values, dtype=float)
    settings = (float(tol), float(gtol), int(max_iter), float(lam0), -1.0 if max_step is None else float(max_step))
    pose, status, res, cost, nit, nfev, r, J = lm_k(lay.packed, pose_of(start), tg, settings)
    return SolveResult(State(*pose), status == 0, int(status), STATUS[int(status)], float(res), float(cost), int(nit),
                       int(nfev), r, J)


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
    use = dsdv is not None
    tangent = (np.ascontiguousarray(dsdv, dtype=float) if use else _NO_MATRIX, use,
               _NO_MATRIX if use else np.ascontiguousarray(J, dtype=float),
               _NO_MATRIX if use else np.ascontiguousarray(G, dtype=float))
    ok, ran, pose, status, res, cost, nit, nfev, Jn = step_k(
        lay.packed, pose_of(s), np.ascontiguousarray(dv, dtype=float), np.ascontiguousarray(values, dtype=float),
        _kernel_rules(rules), tangent, float(rules.tol if tol is None else tol), bool(exempt))
    if not ran:
        return StepResult(False, None)
    return StepResult(bool(ok), SolveResult(State(*pose), status == 0, int(status), STATUS[int(status)], float(res),
                                            float(cost), int(nit), int(nfev), None, Jn))


_NO_MATRIX = np.zeros((1, 1))


@dataclass
class PathResult:
    """Result of a continuation along v0 → v1.

    ``x``: the last accepted State; ``values``: the targets it satisfies (SI);
    ``fraction``: how far along the path it got (1.0 = done); ``success``;
    ``status`` (0 done, 1 step size underflow, 2 step budget exhausted, 3 stopped at a joint
    limit: `limited`); ``message``; ``steps`` accepted steps; ``rejected`` rejected steps;
    ``nit`` total LM iterations; ``nfev``; ``jac`` the Jacobian at ``x``; ``limits`` the joint
    limits crossed just beyond ``x`` (status 3: `LimitHit` s).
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
    limits: tuple = ()


def follow_path(mech: Mechanism, kind: str, target, start: State | None, start_values,
                rules: StepRules = PATH_RULES, *, max_steps: int = 20000, min_sigma: float = 0.0) -> PathResult:
    """The path (module docstring) of system ``kind`` from ``start`` (default: rest) at
    ``start_values`` (default: measured) to ``target`` (SI). ``max_steps`` bounds accepted plus
    refused steps; ``min_sigma``: stop (a failure) once σ_min(J) falls below it. The loop is
    compiled (`_kernels.walk_k`)."""
    lay, s, v0, D, total = _path_start(mech, kind, target, start, start_values)
    if total == 0.0:
        return _in_place(lay, s, v0, np.asarray(target, dtype=float), rules.tol)
    pose, J, sig, t, status, reason, steps, rejected, nit, nfev = _walk(lay, s, v0, D, total, rules, max_steps,
                                                                        min_sigma)
    frac = t if status else 1.0
    return PathResult(State(*pose), v0 + frac * D, frac, status == 0, int(status),
                      _path_message(int(reason), t, sig, max_steps, min_sigma), int(steps), int(rejected), int(nit),
                      int(nfev), J)


def _path_start(mech: Mechanism, kind: str, target, start: State | None, start_values) -> tuple:
    """``(layout, s, v0, D, total)`` of a path (`follow_path`'s arguments): the start state (default
    rest) and values (default measured), the step to the target, and its homogenized length."""
    lay = layout(mech, kind)
    s = rest_state(mech) if start is None else start
    v0 = measure(lay, s) if start_values is None else np.asarray(start_values, dtype=float)
    D = np.asarray(target, dtype=float) - v0
    total = float(np.abs(homogenization(lay) * D).max()) if D.size else 0.0  # homogenized units
    return lay, s, v0, D, total


def _walk(lay: Layout, s: State, v0: np.ndarray, D: np.ndarray, total: float, rules: StepRules, max_steps: int,
          min_sigma: float) -> tuple:
    """`_kernels.walk_k` from ``s`` at ``v0`` along ``D`` (``total`` its homogenized length):
    ``(pose, J, σ_min, t, status, reason, steps, rejected, nit, nfev)``."""
    _, J = evaluate(lay, s, v0)
    v0, D = np.ascontiguousarray(v0, dtype=float), np.ascontiguousarray(D, dtype=float)
    return walk_k(lay.packed, pose_of(s), J, sigma_min(J), (v0, v0 + D, D, float(total)), lay.G,
                  _kernel_rules(rules), int(max_steps), float(min_sigma))


def _path_message(reason: int, t: float, sig: float, max_steps: int, min_sigma: float) -> str:
    """What stopped a path (`_kernels.walk_k`'s reason)."""
    if reason == 1:  # the caller's floor: this close to a singularity counts as a wall
        return f"stopped at {100 * t:.4g}% of the path: σ_min = {sig:.2e} fell below the floor {min_sigma:.2e}"
    if reason == 2:
        return f"step budget of {max_steps} exhausted"
    if reason == 3:
        return (f"stopped at {100 * t:.4g}% of the path, at a singular configuration (σ_min = {sig:.2e}); "
                "going on could switch assembly branch")
    if reason == 4:
        return (f"could not continue past {100 * t:.4g}% of the path: "
                "the targets leave the reachable region or cross a singularity")
    return "done"


def _in_place(lay: Layout, s: State, v0, v1, tol: float) -> PathResult:
    """A path of length zero: one LM solve at ``v1`` from ``s``."""
    res = solve_layout(lay, v1, s, tol=tol)
    ok = res.success
    return PathResult(res.x if ok else s, v1 if ok else v0, 1.0 if ok else 0.0, ok, 0 if ok else 1,
                      "done" if ok else res.message, int(ok), int(not ok), res.nit, res.nfev, res.jac)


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
    ``limits``: a solved state beyond a joint limit is a wall too (nothing is checked where
    the mechanism has no limits).
    """

    def __init__(self, mech: Mechanism, kind: str, values: np.ndarray, s: State, J: np.ndarray | None = None, *,
                 min_step: float = CONTINUATION_RULES.min_step, corrector_iterations: int = 6,
                 sigma_floor: float = 0.0, limits: bool = False):
        self.mech, self.kind = mech, kind
        self.limited = bool(limits and mech.joint_limits)
        self.lay = layout(mech, kind)
        self.G = self.lay.G
        self.v = homogenization(self.lay)  # homogenized units per SI unit
        self.min_step, self.corrector_iterations = min_step, corrector_iterations
        self.rules = replace(CONTINUATION_RULES, min_step=min_step)
        self._rules = _kernel_rules(self.rules)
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
        if self.limited and not within_joint_limits(self.mech, out[0]):
            self._walls.append((u, total))
            return None
        return out

    def _continue(self, x: np.ndarray, total: float):
        """The continuation steps from the accepted state, reusing its J, σ_min and ds/dv
        (compiled: `_kernels.continue_k`). Returns ``(t, state at t, None)`` where a step is
        refused (the path takes over from there), or ``(1, state, (state, J))``."""
        x = np.ascontiguousarray(x, dtype=float)
        t, pose, done, J = continue_k(self.lay.packed, pose_of(self.s), self.sigma, np.ascontiguousarray(self.dsdv),
                                      (self.x, x, x - self.x, float(total)), self.lay.G, self._rules,
                                      _CARRY_TOL, _FAST_STEPS)
        s = State(*pose)
        return t, s, ((s, J) if done else None)
