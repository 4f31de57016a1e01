r"""Solving a raster's cells by continuation, row by row (steps 1-3 of `linkopt.maps.raster`).

A cell (r, c) of a `RasterSpec` is the point ``spec.point(r, c)`` (SI, model
order) of its space; it is solved by a BK (end-effector space) or FK (motor
space) path from a neighbour's solved state, with one continuation step per
cell where cells are up to 0.1 apart (homogenized). A solved cell records

    f_sing = 1/σ_min(FK) + 1/σ_min(BK)          (paper eq. 3; 1/0 = inf)

both σ_min, the motors a (n_m,) and the end effector b (n_b,); the arrays of a
raster are ``(ny, nx)`` and ``(ny, nx, n)``, NaN where no cell was solved.

`seed_and_split` is steps 1-2 (the seed cell from rest, the spine, the split
row); `solve_half` is step 3 for one half (the rows above or below the split
row), the task a worker process runs (`run_half`, after `init_worker`).
"""

from __future__ import annotations

import pickle
from dataclasses import dataclass

import numpy as np

from ..analysis import clearance, sigma_min_bk, sigma_min_fk
from ..kinematics import (
    State,
    end_effector_values,
    motor_values,
    rest_state,
    solve_backward_path,
    solve_forward_path,
    within_joint_limits,
)
from ..model import Mechanism
from ..solvers import sigma_min
from .data import RasterSpec, homogenized, space_kind

__all__ = [
    "MIN_STEP",
    "Rows",
    "Seed",
    "HalfTask",
    "Half",
    "solve_cell",
    "seed_and_split",
    "solve_half",
    "init_worker",
    "run_half",
]

#: continuation settings of a cell step (as `linkopt.analysis.sweep_backward`: an unreachable cell is given up quickly)
MIN_STEP = 1e-4


def _solver(kind: str):
    return solve_backward_path if kind == "bk" else solve_forward_path


def _path(mech: Mechanism, kind: str, target: np.ndarray, start: State, start_values, max_step: float = 0.05,
          limits: bool = False):
    """The continuation from ``start`` to ``target`` (``limits``: stopping at the first joint limit it
    crosses): its PathResult if it got there, else None."""
    res = _solver(kind)(mech, target, start, start_values, min_step=MIN_STEP, max_step=max_step, limits=limits)
    return res if res.success else None


def solve_cell(mech: Mechanism, kind: str, target: np.ndarray, start: State, start_values,
               limits: bool = False) -> State | None:
    """The state at ``target`` by a ``kind`` ("fk"/"bk") path from ``start`` (``limits``: one that
    crosses no joint limit), or None."""
    res = _path(mech, kind, target, start, start_values, limits=limits)
    return None if res is None else res.x


class Rows:
    """Per-row results of one raster (the arrays are filled row by row)."""

    def __init__(self, mech: Mechanism, spec: RasterSpec):
        self.mech, self.spec = mech, spec
        self.kind = space_kind(spec.space)
        ny, nx = len(spec.y), len(spec.x)
        self.f = np.full((ny, nx), np.nan)
        self.sf = np.full((ny, nx), np.nan)
        self.sb = np.full((ny, nx), np.nan)
        self.a = np.full((ny, nx, mech.n_motors), np.nan)
        self.b = np.full((ny, nx, len(mech.end_effector)), np.nan)
        self.lim = np.ones((ny, nx), dtype=bool)  # within the joint limits (`kinematics.joint_limit_margins`)
        # the solid parts' clearance (m; `analysis.clearance`), where the file has parts to check
        cs = mech.capsule_set()
        self.clear = np.full((ny, nx), np.nan) if cs is not None and len(cs.pairs) else None
        self.attempts = 0
        # one continuation step per cell where the cells are up to 0.1 apart (homogenized)
        h = homogenized(mech, spec.space)
        gap = max(abs(spec.x[1] - spec.x[0]) * h[spec.ix], abs(spec.y[1] - spec.y[0]) * h[spec.iy])
        self.max_step = float(np.clip(1.01 * gap, 0.05, 0.1))

    def record(self, r: int, c: int, res) -> None:
        """f_sing and both σ_min (the path's own Jacobian is that at its end), motors, end effector."""
        s = res.x
        own = sigma_min(res.jac)
        if self.kind == "fk":
            sf, sb = own, sigma_min_bk(self.mech, s)
        else:
            sf, sb = sigma_min_fk(self.mech, s), own
        inv = lambda v: 1.0 / v if v > 0 else np.inf  # noqa: E731
        self.f[r, c], self.sf[r, c], self.sb[r, c] = inv(sf) + inv(sb), sf, sb
        self.a[r, c] = motor_values(self.mech, s)
        self.b[r, c] = end_effector_values(self.mech, s)
        self.lim[r, c] = within_joint_limits(self.mech, s)
        if self.clear is not None:
            self.clear[r, c] = clearance(self.mech, s).value

    def try_from(self, r: int, c: int, starts) -> State | None:
        """Solve cell (r, c) from the first of ``starts`` ((state, values) or None) that works."""
        target = self.spec.point(r, c)
        for st in starts:
            if st is None:
                continue
            self.attempts += 1
            res = _path(self.mech, self.kind, target, st[0], st[1], self.max_step)
            if res is not None:
                self.record(r, c, res)
                return res.x
        return None

    def row(self, r: int, c_ref: int, prev: list | None, start: tuple | None = None) -> list:
        """Sweep row r outward from column c_ref; ``prev``: the previous row's (state, values)
        per column (None: unsolved); ``start``: (state, values) to solve c_ref from."""
        nx = len(self.spec.x)
        out: list = [None] * nx
        P = prev if prev is not None else [None] * nx
        first = self.try_from(r, c_ref, [start, P[c_ref]])
        if first is not None:
            out[c_ref] = (first, self.spec.point(r, c_ref))
        for rng, step in ((range(c_ref + 1, nx), -1), (range(c_ref - 1, -1, -1), 1)):
            for c in rng:
                x = self.try_from(r, c, [out[c + step], P[c]])
                if x is not None:
                    out[c] = (x, self.spec.point(r, c))
        return out


@dataclass
class Seed:
    """Steps 1-2 of a raster: the seed cell (``row``, ``column``), the ``split`` row and its
    per-column (state, values) (``states``; None if nothing is reachable)."""

    row: int
    column: int
    split: int
    states: list | None


@dataclass
class HalfTask:
    """Step 3 for one half of a raster: the rows ``split + direction``, … outward
    (``direction`` +1 or -1), swept from column ``c_ref``, starting from ``split_states``."""

    spec: RasterSpec
    c_ref: int
    split: int
    split_states: list
    direction: int

    def rows_left(self) -> int:
        """The number of rows of this half."""
        return len(self.spec.y) - 1 - self.split if self.direction > 0 else self.split


@dataclass
class Half:
    """The solved rows ``rows`` (k,) of one half and their arrays ``(k, nx)`` / ``(k, nx, n)``."""

    rows: np.ndarray
    f_sing: np.ndarray
    sigma_fk: np.ndarray
    sigma_bk: np.ndarray
    motors: np.ndarray
    end_effector: np.ndarray
    attempts: int
    within_limits: np.ndarray | None = None  # (k, nx) bool
    clearance: np.ndarray | None = None  # (k, nx) m

    def store(self, into: Rows) -> None:
        """Copy these rows into the raster's arrays."""
        idx = self.rows
        into.f[idx], into.sf[idx], into.sb[idx], into.a[idx], into.b[idx] = (
            self.f_sing, self.sigma_fk, self.sigma_bk, self.motors, self.end_effector)
        if self.within_limits is not None:
            into.lim[idx] = self.within_limits
        if self.clearance is not None and into.clear is not None:
            into.clear[idx] = self.clearance
        into.attempts += self.attempts


def seed_and_split(rows: Rows) -> Seed:
    """Steps 1-2: the seed cell from rest, the spine, the split row (and its row of states)."""
    mech, spec = rows.mech, rows.spec
    s0 = rest_state(mech)
    rest = (end_effector_values if rows.kind == "bk" else motor_values)(mech, s0)
    h = homogenized(mech, spec.space)
    ny, nx = len(spec.y), len(spec.x)
    # cells by distance from the rest values (homogenized), the nearest first
    dx = (spec.x - rest[spec.ix]) * h[spec.ix]
    dy = (spec.y - rest[spec.iy]) * h[spec.iy]
    order = np.argsort((dy[:, None] ** 2 + dx[None, :] ** 2).ravel(), kind="stable")
    seed = None
    for k in order[:25]:
        r, c = divmod(int(k), nx)
        x = rows.try_from(r, c, [(s0, None)])
        if x is not None:
            seed = (r, c, x)
            break
    if seed is None:
        return Seed(int(order[0] // nx), int(order[0] % nx), int(order[0] // nx), None)
    r0, c0, x0 = seed
    # the spine: along column c0 towards the middle row
    mid = (ny - 1) // 2
    step = 1 if mid > r0 else -1
    r, st = r0, (x0, spec.point(r0, c0))
    while r != mid:
        x = rows.try_from(r + step, c0, [st])
        if x is None:
            break
        r += step
        st = (x, spec.point(r, c0))
    split = r
    # (the spine cells between the seed row and the split row are solved again with their rows)
    states = rows.row(split, c0, None, start=st)
    return Seed(r0, c0, split, states)


def solve_half(mech: Mechanism, task: HalfTask) -> Half:
    """Step 3 for one half: rows split+direction, … outward."""
    rows = Rows(mech, task.spec)
    ny = len(task.spec.y)
    prev = task.split_states
    done = []
    r = task.split + task.direction
    while 0 <= r < ny:
        if all(p is None for p in prev):
            break
        prev = rows.row(r, task.c_ref, prev)
        done.append(r)
        r += task.direction
    idx = np.array(done, dtype=int)
    return Half(idx, rows.f[idx], rows.sf[idx], rows.sb[idx], rows.a[idx], rows.b[idx], rows.attempts, rows.lim[idx],
                None if rows.clear is None else rows.clear[idx])


# --------------------------------------------------------------------------- worker processes
_WORKER_MECH: Mechanism | None = None


def init_worker(blob: bytes) -> None:
    """A worker's initializer: the mechanism, pickled once."""
    global _WORKER_MECH
    _WORKER_MECH = pickle.loads(blob)


def run_half(task: HalfTask) -> Half:
    return solve_half(_WORKER_MECH, task)
