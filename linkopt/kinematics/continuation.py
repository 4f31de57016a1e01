"""Predictor–corrector continuation from an accepted state (FK or BK at trial values).

See `Continuation`. Step rules: steps (homogenized targets) at most ``_BRANCH``·σ_min(J)
and ``_FAST_MAX``; predictions ds = (ds/dv)·Δv of at most ``_MAX_STATE``; the corrector's
change at most ``_KAPPA`` × the prediction; otherwise the path function
(`solve_forward_path` / `solve_backward_path`) takes over from the last state reached.
"""

from __future__ import annotations

import numpy as np

from ..model import Mechanism
from ..numerics import sensitivity_matrix
from ..solvers import levenberg_marquardt, sigma_min
from .constraints import evaluate, homogenization, layout, target_jacobian
from .solve import solve_backward_path, solve_forward_path
from .state import State, difference, retract

__all__ = ["Continuation"]

#: the step rules of kinematics._path (its defaults), for the reusing predictor-corrector
_BRANCH = 0.5  # steps (homogenized targets) at most _BRANCH · σ_min(J)
_KAPPA = 0.5  # correction ≤ κ · prediction
_MAX_STATE = 0.1  # ‖Δs‖∞ of a prediction
_FAST_MAX = 0.1  # largest single step (the path's first step is 0.05; the rules above keep the branch)
_FAST_STEPS = 32  # more sub-steps than this: leave it to the path function
_CORRECTOR = 8
_WALL_STEP = 1e-4  # min_step of the fallback path (coarse: an infeasible trial is a wall, found fast)


class Continuation:
    """FK (``kind="fk"``, values = motors) or BK (``"bk"``, values = end effector) at trial
    values, continued from the last accepted (values, state).

    `solve` returns ``(state, J at it)`` or None (the path cannot be followed: a wall). Its
    steps are those of `kinematics.solve_forward_path` / `solve_backward_path` (steps at
    most ½σ_min(J) and ``_FAST_MAX`` in homogenized units, corrections small next to the
    prediction), reusing the accepted state's Jacobian, σ_min and ds/dv; where a step is
    refused the path function takes over from the last state reached. A trial further along
    a ray on which a path from the same accepted state already stopped is a wall at once
    (line searches shrink the step along one ray: the path would stop at the same place).
    """

    def __init__(self, mech: Mechanism, kind: str, values: np.ndarray, s: State, J: np.ndarray | None = None, *,
                 min_step: float = _WALL_STEP, corrector_iterations: int = 6, sigma_floor: float = 0.0):
        self.mech, self.kind = mech, kind
        self.lay = layout(mech, kind)
        self.G = target_jacobian(self.lay)
        self.v = homogenization(self.lay)  # homogenized units per SI unit
        self._path = solve_forward_path if kind == "fk" else solve_backward_path
        self.min_step, self.corrector_iterations = min_step, corrector_iterations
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
            res = self._path(self.mech, x, s_mid, x_mid, min_step=self.min_step,
                             corrector_iterations=self.corrector_iterations, min_sigma=self.floor)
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
        mech, lay = self.mech, self.lay
        s, sig, dsdv = self.s, self.sigma, self.dsdv
        t = 0.0
        for _ in range(_FAST_STEPS):
            if _BRANCH * sig < self.min_step:  # at a singular point: the path's own rules decide
                break
            h = min(1.0 - t, _BRANCH * sig / total, _FAST_MAX / total)
            t1 = 1.0 if t + h >= 1.0 - 1e-12 else t + h
            pred = dsdv @ ((t1 - t) * D)
            pn = float(np.abs(pred).max())
            if pn > _MAX_STATE:
                break
            s_pred = retract(mech, s, pred)
            target = x if t1 == 1.0 else self.x + t1 * D
            # intermediate states only carry the next prediction: a looser tolerance there
            res = levenberg_marquardt(lambda y, jac: evaluate(lay, y, target, jac), lambda y, d: retract(mech, y, d),
                                      s_pred, tol=1e-12 if t1 == 1.0 else 1e-9, max_iter=_CORRECTOR,
                                      max_step=_MAX_STATE)
            if not res.success:
                break
            corr = float(np.abs(difference(mech, res.x, s_pred)).max())
            moved = float(np.abs(difference(mech, res.x, s)).max())
            if corr > max(_KAPPA * pn, 1e-9) or moved > 1.5 * _MAX_STATE:
                break
            s, t = res.x, t1
            if t1 == 1.0:
                return t, s, (s, res.jac)
            sig = sigma_min(res.jac)
            dsdv = sensitivity_matrix(res.jac, self.G)
        return t, s, None

