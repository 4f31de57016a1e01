r"""Forward and backward kinematics and their continuation paths (paper §II-A/B, eq. 1).

* Forward kinematics (FK): given motor values a (n_m,), find s with
  C_FK(a, s) = 0 by minimizing f_FK = ½ C_FKᵀ C_FK (eq. 1) with
  Levenberg–Marquardt on the homogenized tangent space (state.py).
* Backward kinematics (BK): given end-effector values b (n_b,), the motors become
  passive joints and C_BK(b, s) = 0 is solved the same way.
* Continuation (`solve_forward_path`, `solve_backward_path`): the targets move on a
  straight line v(t) = v0 + t (v1 − v0), t ∈ [0, 1], from a start state, in
  predictor–corrector steps

      J δ_pred = −G Δv  (least squares),  LM correction,  accepted iff
      ‖δ_pred‖∞ ≤ Δ_s,  ‖δ_corr‖∞ ≤ max(κ ‖δ_pred‖∞, 10⁻⁹),  ‖Δs‖∞ ≤ 1.5 Δ_s,
      step ℓ ≤ β σ_min(J)  (homogenized targets),

  J = ∂C/∂δ ``(m, 6n)``, G = ∂C/∂v ``(m, n_targets)``; the rules, their reasons and
  defaults (β = κ = ½, Δ_s = 0.1, first step 0.05) are in `continuation` (K1-K6,
  `StepRules`, `follow_path`). A path that cannot be completed reports how far it got
  (``fraction``). With ``limits=True`` a path also stops at the first joint limit it crosses
  (`limited.follow_within_limits`: status 3, ``limits`` the joints).

All values a, b are SI (rad, m), in model order.
"""

from __future__ import annotations

import numpy as np

from ..model import Mechanism
from ..solvers import SolveResult
from .constraints import layout
from .continuation import PathResult, StepRules, follow_path, solve_layout
from .limited import follow_within_limits
from .state import State, rest_state

__all__ = [
    "solve_forward",
    "solve_backward",
    "solve_forward_path",
    "solve_backward_path",
]


def _solve(mech: Mechanism, kind: str, values, start: State | None, **kw) -> SolveResult:
    s0 = rest_state(mech) if start is None else start
    return solve_layout(layout(mech, kind), np.asarray(values, dtype=float), s0, **kw)


def solve_forward(mech: Mechanism, a, start: State | None = None, **kw) -> SolveResult:
    """FK (eq. 1): the state for motor values ``a`` (SI), by LM warm-started at ``start``.

    Returns a `SolveResult` whose ``x`` is the `State`; failure is a status.
    """
    return _solve(mech, "fk", a, start, **kw)


def solve_backward(mech: Mechanism, b, start: State | None = None, **kw) -> SolveResult:
    """BK: the state for end-effector values ``b`` (SI), motors passive."""
    return _solve(mech, "bk", b, start, **kw)


def _path(mech: Mechanism, kind: str, target, start: State | None, start_values, *, max_steps: int = 20000,
          min_sigma: float = 0.0, limits: bool = False, **rules) -> PathResult:
    """`follow_path` with the `StepRules` fields as keywords (``max_step``, ``max_state_step``,
    ``min_step``, ``kappa``, ``branch_factor``, ``tol``, ``corrector_iterations``); ``limits``:
    `follow_within_limits`."""
    follow = follow_within_limits if limits else follow_path
    return follow(mech, kind, target, start, start_values, StepRules(**rules), max_steps=max_steps,
                  min_sigma=min_sigma)


def solve_forward_path(mech: Mechanism, a, start: State | None = None, start_motors=None, **kw) -> PathResult:
    """FK by continuation from ``start`` (default: rest) to motor values ``a`` (SI).

    Keywords: the `StepRules` fields (``max_step``, ``max_state_step``, ``min_step``,
    ``kappa``, ``branch_factor``, ``tol``, ``corrector_iterations``), ``max_steps`` (the step
    budget, 20000), ``min_sigma``: stop (a failure) once σ_min of the Jacobian falls below
    it, as the samplers do where no sample could gain by going on, and ``limits``: stop at the
    first joint limit the path crosses (status 3, ``limits`` the `LimitHit` s; default: the
    limits are not looked at).
    """
    return _path(mech, "fk", a, start, start_motors, **kw)


def solve_backward_path(mech: Mechanism, b, start: State | None = None, start_values=None, **kw) -> PathResult:
    """BK by continuation from ``start`` (default: rest) to end-effector values ``b`` (SI);
    keywords as `solve_forward_path`."""
    return _path(mech, "bk", b, start, start_values, **kw)
