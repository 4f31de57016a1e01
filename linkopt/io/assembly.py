r"""Assembling a robot description's loops: the joint values at which its loop closures hold.

A description's reference configuration need not close its loops (an Onshape export of a five-bar
has both arms hanging straight down, its closure frames 0.3 m apart; an MJCF model whose sites meet
only in another pose). linkopt's rest pose must be assembled, so `assemble` finds joint values q
near the reference at which every closure residual r(q) (m,) vanishes. It is the one engine both
readers use: `linkopt.io.urdf_tree` gives r from the URDF tree (frame positions per size, and the
rotation difference (R_A − R_B)/√2 of a 6d pair, smooth everywhere and zero only when the frames
coincide) with its analytic Jacobian, `linkopt.io.mjcf_assembly` MuJoCo's own equality residuals.

Each attempt is Levenberg–Marquardt (`linkopt.solvers.levenberg_marquardt`) on ½‖r‖² in scaled
coordinates z, q = q_start + W z, W = diag(w) (n,), J = ∂r/∂q W (the reader's analytic ∂r/∂q where
it has one, else forward differences, h = 1e-7), each step capped at 0.25 in ‖W δz‖∞. The weights
say which joints may move; the attempts, in order, until one reaches ‖r‖∞ ≤ ``tol``:

1. from q = 0 with w = 0 on the motors (they keep their zero when the passive joints close the
   loops: the least change a user would expect), then with w = 1/10 on the motors;
2. the same with the ``orientation`` rows left out (a 6d pair, a weld, held as a point contact),
   then from that pose each group of orientation rows put back, one at a time in order, kept where
   the attempt with it still closes every loop: a weld whose frames' orientations cannot coincide
   while the others hold (a CAD export's weld between two rods that a ball joint would join) is
   reported in ``relaxed`` rather than failing the whole robot;
3. random starts of the passive joints (uniform within ± ``spread``, seeded: the same result every
   run), motors frozen then light, full rows then 2., until ``seconds`` or ``max_starts``; of those
   that succeed, the one that relaxes the fewest groups, then the least ‖q‖ (a moved motor counting
   ten times a passive joint), is kept.

A reference configuration whose residual is within 1e-9 (of the size; rad) is taken as assembled
(the rounding of a file's printed digits moves nothing). A loop that cannot close is an `Assembly`
with ``success`` False and the residual left (the reader reports it); nothing is raised.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..solvers import levenberg_marquardt

__all__ = ["Assembly", "assemble"]

_STEP = 0.25
_MOTOR_WEIGHTS = (0.0, 0.1)
_CLOSED = 1e-9  # ‖r(0)‖∞ at or below this (1e-9 of the size, or rad): closed as given, nothing moved


@dataclass
class Assembly:
    """The joint values found (``q``), whether every residual is within tolerance, ‖r‖∞ left, LM
    iterations in all, the attempt that succeeded (``how``: "passive joints" when the motors kept
    their zero, else "motors too", "a restart" for 3.), residual evaluations, and the orientation
    groups left out (``relaxed``: their indices)."""

    q: np.ndarray
    success: bool
    residual: float
    iterations: int
    how: str = ""
    evaluations: int = 0
    relaxed: list[int] = field(default_factory=list)


class _Problem:
    def __init__(self, residual, jacobian, n, m, tol, h, max_iter, groups):
        self.residual, self.jacobian, self.n, self.m = residual, jacobian, n, m
        self.tol, self.h, self.max_iter = tol, h, max_iter
        self.groups = [np.asarray(g, dtype=int) for g in groups]
        self.its = self.evals = 0
        self.left = np.inf

    def rows(self, relaxed) -> np.ndarray | None:
        """The row mask without the relaxed groups (None: all rows)."""
        if not relaxed:
            return None
        m = np.ones(self.m, dtype=bool)
        for g in relaxed:
            m[self.groups[g]] = False
        return m

    def attempt(self, q0, w, relaxed=()):
        keep = self.rows(list(relaxed))
        n = self.n

        def fun(q, jac):
            if jac and self.jacobian is not None:
                r, J = self.jacobian(q)
                J = J * w
            else:
                r = self.residual(q)
                J = None
                if jac:
                    J = np.empty((r.size, n))
                    for k in range(n):
                        J[:, k] = 0.0 if w[k] == 0.0 else (self.residual(q + self.h * np.eye(n)[k]) - r) / self.h * w[k]
            return (r, J) if keep is None else (r[keep], None if J is None else J[keep])

        res = levenberg_marquardt(fun, lambda q, dz: q + w * dz, q0, tol=self.tol, max_iter=self.max_iter,
                                  max_step=_STEP)
        self.its += res.nit
        self.evals += res.nfev * (1 + (int(np.count_nonzero(w)) if self.jacobian is None else 0))
        self.left = min(self.left, res.residual)
        return res

    def relaxing(self, q0, w):
        """Attempt 2. from ``q0``: positions, then each orientation group back where it closes;
        (q, relaxed groups) or None."""
        everything = list(range(len(self.groups)))
        res = self.attempt(q0, w, everything)
        if not res.success:
            return None
        q, relaxed = res.x, []
        for g in everything:
            trial = self.attempt(q, w, [k for k in everything if k > g] + relaxed)
            if trial.success:
                q = trial.x
            else:
                relaxed.append(g)
        return q, relaxed


def assemble(residual: Callable[[np.ndarray], np.ndarray], n: int, motors: np.ndarray, *, tol: float = 1e-12,
             spread: np.ndarray | None = None, seed: int = 0, seconds: float = 20.0, max_starts: int = 40,
             max_iter: int = 200, h: float = 1e-7, jacobian=None, orientation=()) -> Assembly:
    """Joint values q ``(n,)`` with ‖r(q)‖∞ ≤ ``tol`` (module docstring); ``motors`` a boolean mask
    ``(n,)``, ``spread`` the restarts' half-range per value (default π for passive values, 0 for the
    motors'); ``jacobian(q)`` → (r, ∂r/∂q), if given, instead of forward differences;
    ``orientation``: row-index groups of r that attempt 2. may leave out (one per 6d pair)."""
    motors = np.asarray(motors, dtype=bool)
    zero = np.zeros(n)
    r0 = residual(zero)
    best = float(np.max(np.abs(r0))) if r0.size else 0.0
    if best <= max(tol, _CLOSED) or n == 0:  # rounding (a file's 9 digits): the reference pose is assembled
        return Assembly(zero, best <= max(tol, _CLOSED), best, 0, "", 1)
    p = _Problem(residual, jacobian, n, r0.size, tol, h, max_iter, orientation)
    weights = [np.where(motors, mw, 1.0) for mw in _MOTOR_WEIGHTS]
    for w, how in zip(weights, ("passive joints", "motors too")):
        res = p.attempt(zero, w)
        if res.success:
            return Assembly(res.x, True, res.residual, p.its, how, p.evals)
    if p.groups:
        for w, how in zip(weights, ("passive joints", "motors too")):
            got = p.relaxing(zero, w)
            if got is not None:
                return Assembly(got[0], True, _norm(residual, got[0], p.rows(got[1])), p.its, how, p.evals, got[1])
    return _restarts(p, motors, weights, spread, seed, time.perf_counter() + seconds, max_starts)


def _norm(residual, q, keep) -> float:
    r = residual(q)
    return float(np.max(np.abs(r if keep is None else r[keep])))


def _restarts(p: _Problem, motors, weights, spread, seed: int, t_end: float, max_starts: int) -> Assembly:
    spread = np.where(motors, 0.0, np.pi) if spread is None else np.asarray(spread, dtype=float)
    rng = np.random.default_rng(seed)
    found = []
    for k in range(max_starts):
        if time.perf_counter() > t_end or (found and k >= 8):
            break
        start = rng.uniform(-1.0, 1.0, p.n) * spread
        w = weights[k % 2]
        res = p.attempt(start, w)
        if res.success:
            found.append((res.x, []))
        elif p.groups:
            got = p.relaxing(start, w)
            if got is not None:
                found.append(got)
    if not found:
        return Assembly(np.zeros(p.n), False, p.left, p.its, "", p.evals)
    scale = np.where(motors, 10.0, 1.0)
    q, relaxed = min(found, key=lambda f: (len(f[1]), float(np.linalg.norm(scale * f[0]))))
    return Assembly(q, True, _norm(p.residual, q, p.rows(relaxed)), p.its, "a restart", p.evals, relaxed)
