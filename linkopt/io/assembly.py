r"""Assembling a robot description's loops: the joint values at which its loop closures hold.

A description's reference configuration need not close its loops (an Onshape export of a five-bar
has both arms hanging straight down, its closure frames 0.3 m apart; an MJCF model whose sites meet
only in another pose). linkopt's rest pose must be assembled, so `assemble` finds joint values q
near the reference at which every closure residual r(q) (m,) vanishes. It is the one engine both
readers use: `linkopt.io.urdf_import` gives r from the URDF tree (frame positions per size, and
the rotation difference (R_A − R_B)/√2 of a 6d pair, smooth everywhere and zero only when the
frames coincide), `linkopt.io.mjcf_import` from MuJoCo's own equality residuals.

Each attempt is Levenberg–Marquardt (`linkopt.solvers.levenberg_marquardt`) on ½‖r‖² in scaled
coordinates z, q = q_start + W z, W = diag(w) (n,), J = ∂r/∂q W by forward differences (h = 1e-7),
each step capped at 0.25 in ‖W δz‖∞. The weights say which joints may move:

1. from q = 0 with w = 0 on the motors (they keep their zero when the passive joints close the
   loops: the least change a user would expect), then with w = 1/10 on the motors;
2. if neither reaches ‖r‖∞ ≤ ``tol``, from random starts of the passive joints (uniform within
   ± ``spread``, seeded: the same result every run), motors frozen then light, until ``seconds``
   or ``max_starts``; of the starts that succeed the one with the least ‖q‖ (weighted as in 1.)
   is kept.

A loop that cannot close is an `Assembly` with ``success`` False and the residual left (the reader
reports it); nothing is raised.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..solvers import levenberg_marquardt

__all__ = ["Assembly", "assemble"]

_STEP = 0.25
_MOTOR_WEIGHTS = (0.0, 0.1)


@dataclass
class Assembly:
    """The joint values found (``q``), whether every residual is within tolerance, ‖r‖∞ left, LM
    iterations in all, the attempt that succeeded (``how``: "passive joints" when the motors kept
    their zero, else "motors too", "a restart" for 2.) and residual evaluations."""

    q: np.ndarray
    success: bool
    residual: float
    iterations: int
    how: str = ""
    evaluations: int = 0


def _attempt(residual, q0: np.ndarray, w: np.ndarray, tol: float, h: float, max_iter: int):
    n = len(q0)

    def fun(q, jac):
        r = residual(q)
        if not jac:
            return r, None
        J = np.empty((r.size, n))
        for k in range(n):
            if w[k] == 0.0:
                J[:, k] = 0.0
                continue
            dq = np.zeros(n)
            dq[k] = h
            J[:, k] = (residual(q + dq) - r) / h * w[k]
        return r, J

    res = levenberg_marquardt(fun, lambda q, dz: q + w * dz, q0, tol=tol, max_iter=max_iter, max_step=_STEP)
    return res, res.nfev * (1 + int(np.count_nonzero(w)))


def assemble(residual: Callable[[np.ndarray], np.ndarray], n: int, motors: np.ndarray, *, tol: float = 1e-12,
             spread: np.ndarray | None = None, seed: int = 0, seconds: float = 20.0, max_starts: int = 60,
             max_iter: int = 200, h: float = 1e-7) -> Assembly:
    """Joint values q ``(n,)`` with ‖r(q)‖∞ ≤ ``tol`` (module docstring); ``motors`` a boolean mask
    ``(n,)``, ``spread`` the restarts' half-range per value (default π for passive values, 0 for the
    motors')."""
    motors = np.asarray(motors, dtype=bool)
    zero = np.zeros(n)
    r0 = residual(zero)
    best = float(np.max(np.abs(r0))) if r0.size else 0.0
    if best <= tol or n == 0:
        return Assembly(zero, best <= tol, best, 0, "", 1)
    t_end = time.perf_counter() + seconds
    its, evals, left = 0, 1, best
    for mw in _MOTOR_WEIGHTS:
        w = np.where(motors, mw, 1.0)
        res, ne = _attempt(residual, zero, w, tol, h, max_iter)
        its, evals, left = its + res.nit, evals + ne, min(left, res.residual)
        if res.success:
            return Assembly(res.x, True, res.residual, its, "passive joints" if mw == 0.0 else "motors too", evals)
    spread = np.where(motors, 0.0, np.pi) if spread is None else np.asarray(spread, dtype=float)
    rng = np.random.default_rng(seed)
    found = []
    for k in range(max_starts):
        if time.perf_counter() > t_end or (found and k >= 8):
            break
        start = rng.uniform(-1.0, 1.0, n) * spread
        w = np.where(motors, _MOTOR_WEIGHTS[k % 2], 1.0)
        res, ne = _attempt(residual, start, w, tol, h, max_iter)
        its, evals, left = its + res.nit, evals + ne, min(left, res.residual)
        if res.success:
            found.append(res.x)
    if not found:
        return Assembly(zero, False, left, its, "", evals)
    scale = np.where(motors, 10.0, 1.0)  # a moved motor counts ten times a passive joint
    q = min(found, key=lambda x: float(np.linalg.norm(scale * x)))
    return Assembly(q, True, float(np.max(np.abs(residual(q)))), its, "a restart", evals)
