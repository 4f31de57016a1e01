r"""Dense sweeps by continuation, and the dense verification beyond the paper.

The paper concedes (§VII) that sparse adversarial sampling cannot guarantee that
every singularity is found. `dense_check` sweeps an N^d grid of the target box
by backward kinematics, continued from the rest pose in snake order so that
neighbouring cells warm-start each other and every cell stays on the rest
pose's assembly branch, and records per cell:

* reached: a BK path from a reached neighbouring cell got there, to a pose within the joint
  limits (a pose beyond one is not reached: `kinematics.joint_limit_margins`). Cells are taken
  in snake order, each continued from its predecessor (a grid neighbour) or, if
  that one was not reached, from another reached neighbour; the first cells from
  the rest pose; cells with no reached neighbour yet are retried, from reached
  neighbours only, once the sweep is done, until nothing changes. Every reached
  cell is so joined to the rest pose by a chain of short BK paths, and a cell
  beyond the workspace costs a few short failing paths, not a long path from a
  far cell;
* σ_min(∂C_FK/∂s), σ_min(∂C_BK/∂s) and f_sing (eq. 3) at the cell's state;
* the two-way mapping: FK, continued in the same way from a neighbouring cell's
  FK state (the first from rest) to this cell's motor values, returns the same
  end effector (error in SI).

A design fails the dense check if any cell is unreachable, has f_sing > α−,
or breaks the two-way mapping. `sweep_backward` / `sweep_forward` are the
building blocks (also used for the plots' rasters): each point continued from the
last reached one, in the order given.

The continuation steps reuse the last state's Jacobian (`kinematics.Continuation`);
a point further along a straight line on which a path from the same state
already stopped is not reached (the path would stop at the same place). Each reached
cell's σ_min(J) and ds/dv are computed once, however many neighbours start from it, and
the two-way flood's test "does the FK step from the predecessor's BK state land on this
one's" (`_fk_step_lands_on`, (LO1) of `_sweep_kernels`) runs for every cell in one compiled call:
the same results, bit for bit, as a new `Continuation` per attempt.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..kinematics import (
    CONTINUATION_RULES,
    Continuation,
    State,
    difference,
    end_effector_values,
    evaluate,
    homogenization,
    layout,
    motor_values,
    rest_state,
    retract,
    tangent_prediction,
    target_jacobian,
)
from ..model import Mechanism
from ..solvers import reciprocal, sensitivity_matrix, sigma_min
from ._sweep_kernels import lands_on_k
from .grid import snake_order

__all__ = ["Sweep", "sweep_backward", "sweep_forward", "DenseResult", "dense_check", "grid_axes"]

#: min_step of the dense check's paths (homogenized units; grid cells are typically 1e-2 apart):
#: a path is given up when its step would drop below it. Near a singular point, where steps are
#: bounded by ½σ_min, that happens at σ_min < 2e-3, f_sing > 500 ≫ α−: such a cell fails the
#: check whether it counts as unreachable or as beyond α−.
_MIN_STEP = 1e-3
_DENSE_RULES = dict(min_step=_MIN_STEP, corrector_iterations=8)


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


def _sigmas(mech: Mechanism, s: State, J: np.ndarray, kind: str) -> tuple[float, float]:
    """(σ_min FK, σ_min BK) at s, given the Jacobian ``J`` of ``kind``."""
    other = "bk" if kind == "fk" else "fk"
    Jo = evaluate(layout(mech, other), s, None)[1]
    sj, so = sigma_min(J), sigma_min(Jo)
    return (sj, so) if kind == "fk" else (so, sj)


def _sweep(mech: Mechanism, points: np.ndarray, kind: str, start: State | None, start_values,
           min_step: float = 1e-4) -> Sweep:
    points = np.asarray(points, dtype=float).reshape(len(points), -1)
    N = len(points)
    s = rest_state(mech) if start is None else start
    read = end_effector_values if kind == "bk" else motor_values
    v = read(mech, s) if start_values is None else np.asarray(start_values, dtype=float)
    out = Sweep(points, np.zeros(N, bool), np.full((N, mech.n_motors), np.nan),
                np.full((N, len(mech.end_effector)), np.nan), np.full(N, np.nan), np.full(N, np.nan),
                np.full(N, np.nan), [None] * N)
    # a coarse min_step: an unreachable point is given up quickly (how far it got is not needed)
    cont = Continuation(mech, kind, v, s, min_step=min_step, corrector_iterations=8)
    for i, p in enumerate(points):
        res = cont.solve(p)
        if res is None:
            continue
        s, J = res
        sf, sb = _sigmas(mech, s, J, kind)
        cont.accept(p, s, J, sigma=sf if kind == "fk" else sb)
        out.reached[i] = True
        out.motors[i] = motor_values(mech, s)
        out.end_effector[i] = end_effector_values(mech, s)
        out.sigma_fk[i], out.sigma_bk[i], out.f_sing[i] = sf, sb, reciprocal(sf) + reciprocal(sb)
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
    two_way_error: np.ndarray | None = None  # per cell (SI; NaN where not reached, ∞ where FK failed)
    two_way_tol: float = float("nan")  # a reached cell passes the two-way check if two_way_error ≤ this (SI)

    @property
    def two_way_ok(self) -> np.ndarray:
        """Per cell: reached and FK of its motors returns its end effector (within ``two_way_tol``)."""
        err = np.full(self.cells, np.nan) if self.two_way_error is None else self.two_way_error
        return self.sweep.reached & (err <= self.two_way_tol)

    @property
    def passes(self) -> bool:
        return self.unreachable == 0 and self.over_alpha == 0 and self.two_way_failures == 0


def _grid(mech: Mechanism, n: int):
    """Cell centres in snake order ``(n^d, d)`` and, per cell, its grid neighbours (indices)."""
    d = len(mech.end_effector)
    axes = grid_axes(mech.target_lower, mech.target_upper, n)
    idx = snake_order([np.arange(n, dtype=float)] * d).astype(int)
    pts = np.stack([axes[j][idx[:, j]] for j in range(d)], axis=1)
    where = {tuple(r): k for k, r in enumerate(idx)}
    nbrs = []
    for r in idx:
        nb = []
        for j in range(d):
            for step in (-1, 1):
                q = r.copy()
                q[j] += step
                if 0 <= q[j] < n:
                    nb.append(where[tuple(q)])
        nbrs.append(nb)
    return pts, nbrs


def _flood(nbrs: list, eligible: np.ndarray, solve, progress=None):
    """Continuation over a grid (see module docstring): per cell ``(state, J)`` or None.

    ``solve(k, j, got)``: the result at cell k continued from cell j (j = −1: from rest), or
    None. Cells are taken in order, each from its predecessor if that was reached, else from
    any reached neighbour (from rest while nothing is reached); the rest are retried from
    reached neighbours not tried yet until nothing changes. ``progress(k)``: cell k of the first pass done.
    """
    N = len(nbrs)
    got: list = [None] * N
    tried = [set() for _ in range(N)]
    any_reached = False

    def attempt(k: int, j: int) -> bool:
        tried[k].add(j)
        got[k] = solve(k, j, got)
        return got[k] is not None

    for k in range(N):
        if not eligible[k]:
            continue
        cands = [j for j in nbrs[k] if got[j] is not None]
        if k > 0 and got[k - 1] is not None and k - 1 in cands:
            cands.remove(k - 1)
            cands.insert(0, k - 1)
        if not cands and not any_reached:
            cands = [-1]
        for j in cands:
            if attempt(k, j):
                any_reached = True
                break
        if progress is not None:
            progress(k)
    changed = True
    while changed:
        changed = False
        for k in range(N):
            if not eligible[k] or got[k] is not None:
                continue
            for j in [j for j in nbrs[k] if got[j] is not None and j not in tried[k]]:
                if attempt(k, j):
                    changed = True
                    break
    return got


def _fk_step_lands_on(mech: Mechanism, s_j: State, J_j: np.ndarray, sigma_j: float, a_j, a_k, s_k: State,
                      G: np.ndarray, v: np.ndarray) -> bool:
    """Would the FK continuation step from (a_j, s_j) to a_k converge onto the known FK solution
    s_k? Yes if the step is one `Continuation` takes in one go (`CONTINUATION_RULES`: ℓ ≤
    min(ℓ_max, β σ_min(J_FK)), ‖δ_pred‖∞ ≤ Δ_s) and s_k lies well inside its acceptance region
    (correction ≤ κ/4 · prediction): the corrector converges to the solution next to the
    prediction, which is then s_k. ``sigma_j`` = σ_min(J_j); ``G``, ``v``: the FK layout's target
    Jacobian and homogenization."""
    rules = CONTINUATION_RULES
    D = np.asarray(a_k) - np.asarray(a_j)
    total = float(np.abs(D * v).max())
    if total == 0.0 or total > min(rules.max_step, rules.branch_factor * sigma_j):
        return False
    pred = tangent_prediction(J_j, G, D)
    pn = float(np.abs(pred).max())
    corr = float(np.abs(difference(mech, s_k, retract(mech, s_j, pred))).max())
    return pn <= rules.max_state_step and corr <= 0.25 * rules.kappa * pn


class _Starts:
    """The cells of a flood as starts of a `Continuation`: σ_min(J) and ds/dv of each reached cell's
    Jacobian, computed once however many neighbours start from it (the values a new `Continuation`
    computes), and one `Continuation` re-accepted at each start (the same as a new one: `accept` resets
    all it carries)."""

    def __init__(self, cont: Continuation, N: int):
        self.cont = cont
        self._cells: list = [None] * N  # [J, σ_min(J), ds/dv or None]

    def seed(self, j: int, J: np.ndarray, sigma: float) -> None:
        """σ_min(J) of cell j, known already."""
        self._cells[j] = [J, sigma, None]

    def _cell(self, j: int, J: np.ndarray) -> list:
        c = self._cells[j]
        if c is None or c[0] is not J:
            c = self._cells[j] = [J, sigma_min(J), None]
        return c

    def sigma_of(self, j: int, J: np.ndarray) -> float:
        return self._cell(j, J)[1]

    def solve(self, j: int, x_j, s_j: State, J_j: np.ndarray, x_k):
        """The `Continuation` from reached cell j (values x_j, state s_j, Jacobian J_j) to x_k."""
        c = self._cell(j, J_j)
        if c[2] is None:
            c[2] = sensitivity_matrix(J_j, self.cont.G)
        self.cont.accept(x_j, s_j, J_j, dsdv=c[2], sigma=c[1])
        return self.cont.solve(x_k)


def _lands_on_predecessor(mech: Mechanism, bk: Sweep, J: np.ndarray, motors: np.ndarray, G: np.ndarray,
                          v: np.ndarray) -> np.ndarray:
    """Per cell k (N,): `_fk_step_lands_on` from cell k − 1's BK state to its own, both reached (False
    otherwise), in one compiled call (`_sweep_kernels.lands_on_k`); ``J (N, m, 6n)`` the cells' J_FK."""
    N = len(J)
    ks = np.flatnonzero(bk.reached[1:] & bk.reached[:-1]).astype(np.int64) + 1
    out = np.zeros(N, dtype=bool)  # the kernel runs with no pair too: warm_up's dense check compiles it
    n = mech.n_bodies
    pos, quat = np.zeros((N, n, 3)), np.zeros((N, n, 4))
    for k in np.flatnonzero(bk.reached):
        pos[k], quat[k] = bk.states[k].positions, bk.states[k].quaternions
    r = CONTINUATION_RULES
    out[ks] = lands_on_k(pos, quat, J, np.where(bk.reached, bk.sigma_fk, 0.0), np.ascontiguousarray(motors),
                         np.stack([ks - 1, ks], axis=1), G, np.ascontiguousarray(v, dtype=float),
                         float(mech.reference_length), (float(r.max_step), float(r.branch_factor),
                                                        float(r.max_state_step), float(r.kappa)))
    return out


def _same_pose(mech: Mechanism, s1: State, s2: State, tol: float = 1e-9) -> bool:
    return float(np.abs(difference(mech, s1, s2)).max()) <= tol


def _backward(mech: Mechanism, pts: np.ndarray, nbrs: list, tell) -> tuple:
    """The dense check's BK flood over the cells ``pts``: ``(Sweep, Jf, Jf_all)``, Jf per reached cell its
    J_FK (a view of row k of ``Jf_all (N, m, 6n)``; J does not depend on the targets), None elsewhere."""
    N = len(pts)
    s0 = rest_state(mech)
    lay_f = layout(mech, "fk")
    b0 = end_effector_values(mech, s0)
    rest_bk = Continuation(mech, "bk", b0, s0, **_DENSE_RULES, limits=True)
    bks = _Starts(Continuation(mech, "bk", b0, s0, **_DENSE_RULES, limits=True), N)

    def solve_bk(k, j, got):
        if j < 0:
            rest_bk.accept(b0, s0)
            return rest_bk.solve(pts[k])
        return bks.solve(j, pts[j], *got[j], pts[k])

    got = _flood(nbrs, np.ones(N, bool), solve_bk, tell("backward sweep"))
    bk = Sweep(pts, np.zeros(N, bool), np.full((N, mech.n_motors), np.nan),
               np.full((N, len(mech.end_effector)), np.nan), np.full(N, np.nan), np.full(N, np.nan),
               np.full(N, np.nan), [None] * N)
    Jf: list = [None] * N
    Jf_all = np.zeros((N, lay_f.m, lay_f.n))
    for k, res in enumerate(got):
        if res is None:
            continue
        s, J = res
        C_f, Jf_all[k] = evaluate(lay_f, s, None)
        Jf[k] = Jf_all[k]
        sf, sb = sigma_min(Jf[k]), bks.sigma_of(k, J)
        bk.reached[k] = True
        bk.motors[k] = C_f[lay_f.target_rows] / (-lay_f.target_scale)  # motor_values(mech, s), from the same C
        bk.end_effector[k] = end_effector_values(mech, s)
        bk.sigma_fk[k], bk.sigma_bk[k], bk.f_sing[k] = sf, sb, reciprocal(sf) + reciprocal(sb)
        bk.states[k] = s
    return bk, Jf, Jf_all


def _two_way(mech: Mechanism, bk: Sweep, Jf: list, Jf_all: np.ndarray, nbrs: list, tell) -> list:
    """The dense check's FK flood: per cell None or ``(state, J_FK)``, FK of each reached cell's motors
    continued from a neighbour's FK state (the BK state itself, identical, where the two agree)."""
    N = len(Jf)
    lay_f = layout(mech, "fk")
    s0, a0 = rest_state(mech), np.zeros(mech.n_motors)
    motors = np.where(bk.reached[:, None], bk.motors, 0.0)
    G_f, v_f = target_jacobian(lay_f), homogenization(lay_f)
    lands = _lands_on_predecessor(mech, bk, Jf_all, motors, G_f, v_f)
    rest_fk = Continuation(mech, "fk", a0, s0, **_DENSE_RULES)
    fks = _Starts(Continuation(mech, "fk", a0, s0, **_DENSE_RULES), N)
    for k in np.flatnonzero(bk.reached):
        fks.seed(k, Jf[k], float(bk.sigma_fk[k]))

    def solve_fk(k, j, got):
        if j < 0:
            rest_fk.accept(a0, s0)
            res = rest_fk.solve(motors[k])
        else:
            s_j, J_j = got[j]
            if s_j is bk.states[j] and J_j is Jf[j] and j == k - 1:
                on = lands[k]  # (LO1), computed for every cell from its predecessor at once
            else:
                on = s_j is bk.states[j] and _fk_step_lands_on(mech, s_j, J_j, fks.sigma_of(j, J_j), motors[j],
                                                               motors[k], bk.states[k], G_f, v_f)
            if on:
                return bk.states[k], Jf[k]
            res = fks.solve(j, motors[j], s_j, J_j, motors[k])
        if res is not None and _same_pose(mech, res[0], bk.states[k]):
            res = (bk.states[k], res[1])  # the same state: keep the identity (it marks a two-way match)
        return res

    return _flood(nbrs, bk.reached, solve_fk, tell("two-way check"))


def dense_check(mech: Mechanism, alpha_minus: float, n: int, two_way_tol: float | None = None,
                progress: Callable[[int, int, str], None] | None = None) -> DenseResult:
    """Sweep an n^d grid of the target box (see module docstring); ``progress(done, total, stage)`` is told
    the cells swept, backward then two-way."""
    t0 = time.perf_counter()
    pts, nbrs = _grid(mech, n)
    N = len(pts)
    tell = (lambda stage: None) if progress is None else (lambda stage: lambda k: progress(k + 1, N, stage))
    bk, Jf, Jf_all = _backward(mech, pts, nbrs, tell)
    tol = 1e-6 * mech.reference_length if two_way_tol is None else two_way_tol
    fk = _two_way(mech, bk, Jf, Jf_all, nbrs, tell)
    del Jf, Jf_all
    err = np.full(N, np.nan)
    is_len = np.array([v.is_length for v in mech.end_effector])
    scales = np.where(is_len, 1.0, mech.reference_length)
    for k in np.flatnonzero(bk.reached):
        if fk[k] is None:
            err[k] = np.inf
            continue
        if fk[k][0] is bk.states[k]:  # the BK state itself: b − b = 0 exactly
            err[k] = 0.0
            continue
        d = end_effector_values(mech, fk[k][0]) - bk.end_effector[k]
        d = np.where(is_len, d, (d + np.pi) % (2 * np.pi) - np.pi)
        err[k] = float(np.abs(d * scales).max())  # lengths; angles × L
    reached = bk.reached
    over = reached & (bk.f_sing > alpha_minus)
    fails = reached & ~(err <= tol)
    fs = np.where(reached, bk.f_sing, -np.inf)
    worst = pts[int(np.argmax(fs))] if reached.all() else pts[int(np.flatnonzero(~reached)[0])]
    fin = lambda x, f: float(f(x)) if np.size(x) else float("nan")  # noqa: E731
    return DenseResult(
        n=n, cells=N, unreachable=int((~reached).sum()), over_alpha=int(over.sum()),
        two_way_failures=int(fails.sum()),
        min_sigma_fk=fin(bk.sigma_fk[reached], np.min), min_sigma_bk=fin(bk.sigma_bk[reached], np.min),
        max_f_sing=fin(bk.f_sing[reached], np.max),
        max_two_way_error=float(np.max(err[reached])) if reached.any() else float("nan"),
        alpha_minus=float(alpha_minus), seconds=time.perf_counter() - t0, sweep=bk, worst_point=worst,
        two_way_error=err, two_way_tol=float(tol),
    )
