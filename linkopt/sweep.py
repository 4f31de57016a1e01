r"""Dense sweeps by continuation, and the dense verification beyond the paper.

The paper concedes (§VII) that sparse adversarial sampling cannot guarantee that
every singularity is found. `dense_check` sweeps an N^d grid of the target box
by backward kinematics, continued from the rest pose in snake order so that
neighbouring cells warm-start each other and every cell stays on the rest
pose's assembly branch, and records per cell:

* reached: the BK path from the previous cell (or the last reached one) got there;
* σ_min(∂C_FK/∂s), σ_min(∂C_BK/∂s) and f_sing (eq. 3) at the cell's state;
* the two-way mapping: FK, continued from the previous cell's FK state to this
  cell's motor values, returns the same end effector (error in SI).

A design fails the dense check if any cell is unreachable, has f_sing > α−,
or breaks the two-way mapping. `sweep_backward` / `sweep_forward` are the
building blocks (also used for the plots' rasters).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from .constraints import end_effector_values, motor_values
from .kinematics import solve_backward_path, solve_forward_path
from .model import Mechanism
from .sampling import snake_order
from .singularity import singularity_measure
from .state import State, rest_state

__all__ = ["Sweep", "sweep_backward", "sweep_forward", "DenseResult", "dense_check", "grid_axes"]


@dataclass
class Sweep:
    """Per point of a sweep (in the order given): reached, motors, end effector, σ's, f_sing."""

    points: np.ndarray  # (N, d) the swept values (b for BK, a for FK), SI
    reached: np.ndarray  # (N,) bool
    motors: np.ndarray  # (N, n_m) SI (NaN where not reached)
    end_effector: np.ndarray  # (N, n_b) SI
    sigma_fk: np.ndarray
    sigma_bk: np.ndarray
    f_sing: np.ndarray
    states: list


def _sweep(mech: Mechanism, points: np.ndarray, kind: str, start: State | None, start_values,
           min_step: float = 1e-4) -> Sweep:
    points = np.asarray(points, dtype=float).reshape(len(points), -1)
    N = len(points)
    s = rest_state(mech) if start is None else start
    read = end_effector_values if kind == "bk" else motor_values
    v = read(mech, s) if start_values is None else np.asarray(start_values, dtype=float)
    solve = solve_backward_path if kind == "bk" else solve_forward_path
    out = Sweep(points, np.zeros(N, bool), np.full((N, mech.n_motors), np.nan),
                np.full((N, len(mech.end_effector)), np.nan), np.full(N, np.nan), np.full(N, np.nan),
                np.full(N, np.nan), [None] * N)
    for i, p in enumerate(points):
        # a coarse min_step: an unreachable cell is given up quickly (how far it got is not needed)
        res = solve(mech, p, s, v, min_step=min_step)
        if not res.success:
            continue
        s, v = res.x, p
        sm = singularity_measure(mech, s)
        out.reached[i] = True
        out.motors[i] = motor_values(mech, s)
        out.end_effector[i] = end_effector_values(mech, s)
        out.sigma_fk[i], out.sigma_bk[i], out.f_sing[i] = sm.sigma_min_fk, sm.sigma_min_bk, sm.f_sing
        out.states[i] = s
    return out


def sweep_backward(mech: Mechanism, points, start: State | None = None, start_values=None) -> Sweep:
    """BK at each end-effector point in turn, each continued from the last reached one."""
    return _sweep(mech, points, "bk", start, start_values)


def sweep_forward(mech: Mechanism, points, start: State | None = None, start_values=None) -> Sweep:
    """FK at each motor point in turn, each continued from the last reached one."""
    return _sweep(mech, points, "fk", start, start_values)


def grid_axes(lower, upper, n: int) -> list[np.ndarray]:
    return [np.linspace(lo, hi, n) for lo, hi in zip(lower, upper)]


@dataclass
class DenseResult:
    """Outcome of `dense_check` (all values SI)."""

    n: int
    cells: int
    unreachable: int
    over_alpha: int
    two_way_failures: int
    min_sigma_fk: float
    min_sigma_bk: float
    max_f_sing: float
    max_two_way_error: float
    alpha_minus: float
    seconds: float
    sweep: Sweep
    worst_point: np.ndarray  # the cell with the largest f_sing (or an unreachable one)

    @property
    def passes(self) -> bool:
        return self.unreachable == 0 and self.over_alpha == 0 and self.two_way_failures == 0


def dense_check(mech: Mechanism, alpha_minus: float, n: int, two_way_tol: float | None = None) -> DenseResult:
    """Sweep an n^d grid of the target box (see module docstring)."""
    t0 = time.perf_counter()
    pts = snake_order(grid_axes(mech.target_lower, mech.target_upper, n))
    bk = sweep_backward(mech, pts)
    tol = 1e-6 * mech.reference_length if two_way_tol is None else two_way_tol
    # two-way: FK of each reached cell's motors, continued cell to cell
    s, a = rest_state(mech), np.zeros(mech.n_motors)
    err = np.full(len(pts), np.nan)
    scales = np.where([v.is_length for v in mech.end_effector], 1.0, mech.reference_length)
    for i in np.flatnonzero(bk.reached):
        res = solve_forward_path(mech, bk.motors[i], s, a)
        if not res.success:
            err[i] = np.inf
            continue
        s, a = res.x, bk.motors[i]
        d = end_effector_values(mech, s) - bk.end_effector[i]
        d = np.where([v.is_length for v in mech.end_effector], d, (d + np.pi) % (2 * np.pi) - np.pi)
        err[i] = float(np.max(np.abs(d * scales)))  # lengths; angles × L
    reached = bk.reached
    over = reached & (bk.f_sing > alpha_minus)
    fails = reached & ~(err <= tol)
    fs = np.where(reached, bk.f_sing, -np.inf)
    worst = pts[int(np.argmax(fs))] if reached.all() else pts[int(np.flatnonzero(~reached)[0])]
    fin = lambda x, f: float(f(x)) if np.size(x) else float("nan")  # noqa: E731
    return DenseResult(
        n=n, cells=len(pts), unreachable=int((~reached).sum()), over_alpha=int(over.sum()),
        two_way_failures=int(fails.sum()),
        min_sigma_fk=fin(bk.sigma_fk[reached], np.min), min_sigma_bk=fin(bk.sigma_bk[reached], np.min),
        max_f_sing=fin(bk.f_sing[reached], np.max),
        max_two_way_error=float(np.max(err[reached])) if reached.any() else float("nan"),
        alpha_minus=float(alpha_minus), seconds=time.perf_counter() - t0, sweep=bk, worst_point=worst,
    )
