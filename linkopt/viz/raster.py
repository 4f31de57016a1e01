r"""Rasters of f_sing over motor space and end-effector space (paper Fig. 2(f)(g), 4, 6, 8).

Data only (arrays, no drawing: `linkopt.plots` draws them). Values are SI
(m, rad) in model order; ``Raster.x_scale`` / ``y_scale`` convert to the file's
units.

A raster is a regular grid over two variables — two end-effector variables b
over the target box enlarged by a margin (`ee_map`, solved by backward
kinematics), or two motors over their ranges (`motor_map`, forward
kinematics) — with every other variable fixed (a *section*, for three or more
variables). A cell is **feasible** when the BK (FK) continuation from the rest
pose reaches it; each feasible cell records f_sing (eq. 3), both σ_min, the
motors and the end effector; an infeasible cell is NaN.

Continuation, so that every cell stays on the rest pose's assembly branch:

1. the *seed cell*, nearest the rest values, is solved by a path from rest;
2. a *spine* runs from the seed cell along its column to the *split row* (the
   row nearest the middle of the grid that the spine reaches), which is swept
   outward from the spine cell, each cell from its row neighbour;
3. the rows above the split row, then, independently, the rows below it, are
   solved outward row by row. Each row is swept outward from the spine column,
   each cell continued from its already-solved row neighbour, or — when that
   neighbour is infeasible or the path from it fails — from the solved cell next
   to it in the previous row. A stripe of infeasible cells across a row thus
   does not end the row: the cells beyond it start again from the row below.
   A cell with no solved neighbour is not attempted (infeasible cells cost
   nothing away from the feasible region's boundary).

The two halves of step 3 (of every raster requested together) are independent
tasks: with ``workers > 1`` they run in ``multiprocessing`` processes (the
``spawn`` context; each worker receives the mechanism pickled once and starts
its half from the split row's states, solved by continuation from rest in the
parent). The tasks are the same whatever the number of workers, so the
results are identical to ``workers=1`` bit for bit.

The target box's boundary (of the plotted pair, at the section's fixed values)
is traced by BK along rays from a reachable centre (the rest values, clipped to
the box, or the box's centre): each ray ends at its boundary point or, where
that is out of reach, where the continuation stops — the edge of the
workspace. The closed polyline so found bounds the *feasible part* of the box
(for a star-shaped part); its image in motor space is the magenta contour of
Fig. 2(f).
"""

from __future__ import annotations

import dataclasses
import multiprocessing
import os
import pickle
import time
from dataclasses import dataclass, field

import numpy as np

from ..analysis import (
    sigma_min,
    sigma_min_bk,
    sigma_min_fk,
    snake_order,
    sweep_backward,
)
from ..errors import MechanismError
from ..kinematics import (
    State,
    end_effector_values,
    homogenization,
    layout,
    motor_values,
    rest_state,
    solve_backward_path,
    solve_forward_path,
)
from ..model import Mechanism

__all__ = [
    "Raster",
    "RasterSpec",
    "BoxTrace",
    "ee_map",
    "motor_map",
    "ee_sections",
    "motor_sections",
    "ee_spec",
    "motor_spec",
    "compute_rasters",
    "trace_box",
    "motor_span",
]

#: continuation settings of a cell step (as `linkopt.sweep`: an unreachable cell is given up quickly)
_MIN_STEP = 1e-4


# --------------------------------------------------------------------------- data
@dataclass
class BoxTrace:
    """The boundary of the (feasible part of the) target box, by BK along rays.

    ``end_effector`` (K, n_b) and ``motors`` (K, n_m) SI, one row per boundary
    point, closed (the last row repeats the first); ``reached`` (K,) whether the
    box's own boundary point was reached (False: the point is where the ray left
    the workspace). ``box`` (K, n_b): the box boundary points aimed at.
    """

    end_effector: np.ndarray
    motors: np.ndarray
    reached: np.ndarray
    box: np.ndarray


@dataclass
class RasterSpec:
    """What to raster: ``space`` ``"ee"`` or ``"motor"``, plotted variable indices
    ``(ix, iy)``, the full-vector values of the others (``base``, SI, model order),
    and the axes (SI)."""

    space: str
    ix: int
    iy: int
    base: np.ndarray
    x: np.ndarray
    y: np.ndarray
    ee_fixed: np.ndarray | None = None  # the end-effector section the box trace is taken at (SI)

    def point(self, r: int, c: int) -> np.ndarray:
        p = np.array(self.base, dtype=float)
        p[self.ix] = self.x[c]
        p[self.iy] = self.y[r]
        return p


@dataclass
class Raster:
    """A 2-D map of f_sing (see module docstring). Arrays are ``(ny, nx)``: row = y."""

    space: str  # "ee" | "motor"
    names: tuple[str, str]  # plotted variables
    units: tuple[str, str]  # their file units
    x: np.ndarray  # (nx,) SI
    y: np.ndarray  # (ny,) SI
    x_scale: float  # file units per SI unit
    y_scale: float
    index: tuple[int, int]  # the plotted variables' indices (motors or end-effector variables)
    fixed: dict  # name -> SI value of every other variable of this space (the section)
    f_sing: np.ndarray
    sigma_fk: np.ndarray
    sigma_bk: np.ndarray
    motors: np.ndarray  # (ny, nx, n_m)
    end_effector: np.ndarray  # (ny, nx, n_b)
    motors_in_range: np.ndarray  # (ny, nx) bool (True where no motor exceeds its range; False if infeasible)
    target_lower: np.ndarray  # (2,) the plotted pair's target range (EE maps), SI; NaN for motor maps
    target_upper: np.ndarray
    contour: np.ndarray | None  # (K, 2) the box trace in this raster's coordinates (SI), closed
    contour_reached: np.ndarray | None  # (K,) the box point itself was reached
    seed: tuple[int, int]  # (row, column) of the seed cell
    split_row: int
    seconds: float = 0.0
    attempts: int = 0  # cell solves attempted
    mechanism: str = ""
    all_names: tuple = ()  # every variable of this space (motors or end-effector variables), model order
    fixed_scales: dict = field(default_factory=dict)  # name -> file units per SI unit, for ``fixed``
    fixed_units: dict = field(default_factory=dict)  # name -> file unit

    @property
    def feasible(self) -> np.ndarray:
        return ~np.isnan(self.f_sing)

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """Cell-edge extent in file units ``(x0, x1, y0, y1)`` (for ``imshow``)."""
        def edges(a, s):
            h = (a[-1] - a[0]) / (2 * (len(a) - 1)) if len(a) > 1 else 0.5
            return (a[0] - h) * s, (a[-1] + h) * s
        return (*edges(self.x, self.x_scale), *edges(self.y, self.y_scale))


# --------------------------------------------------------------------------- helpers
def _res(resolution) -> tuple[int, int]:
    if np.ndim(resolution) == 0:
        nx = ny = int(resolution)
    else:
        nx, ny = (int(v) for v in resolution)
    if nx < 2 or ny < 2:
        raise MechanismError(f"a raster needs a resolution of at least 2 per axis, got {resolution!r}",
                             file="command line", path="--resolution")
    return nx, ny


def _names(mech: Mechanism, space: str) -> list[str]:
    return [v.name for v in mech.end_effector] if space == "ee" else [m.name for m in mech.motors]


def _units(mech: Mechanism, space: str) -> list[str]:
    u = mech.units
    if space == "ee":
        return [u.length if v.is_length else u.angle for v in mech.end_effector]
    return [u.angle if m.kind == "angle" else u.length for m in mech.motors]


def _scales(mech: Mechanism, space: str) -> np.ndarray:
    return mech.ee_scales() if space == "ee" else mech.motor_scales()


def _homog(mech: Mechanism, space: str) -> np.ndarray:
    """Homogenized units per SI unit: 1 for angles, 1/L for lengths."""
    return homogenization(layout(mech, _kind(space)))


def _plotted(mech: Mechanism, space: str, slice: dict | None):
    """(ix, iy, fixed values dict name->SI) for a section; unknown names -> MechanismError."""
    names = _names(mech, space)
    what = "end-effector variable" if space == "ee" else "motor"
    if len(names) < 2:
        raise MechanismError(f"a map needs at least 2 {what}s; {mech.name} has {len(names)}", file=mech.source)
    slice = dict(slice or {})
    for k in slice:
        if k not in names:
            raise MechanismError(f"unknown {what} {k!r} in the slice; expected one of: {', '.join(names)}",
                                 file="command line", path="--slice")
    free = [n for n in names if n not in slice]
    if len(free) < 2:
        raise MechanismError(f"the slice fixes {', '.join(slice)}, leaving fewer than 2 {what}s to plot "
                             f"({mech.name} has {', '.join(names)})", file="command line", path="--slice")
    ix, iy = names.index(free[0]), names.index(free[1])
    return ix, iy, slice


def _mid(rng) -> float:
    return 0.5 * (rng[0] + rng[1])


# --------------------------------------------------------------------------- specs
def ee_spec(mech: Mechanism, resolution, margin: float = 0.25, slice: dict | None = None,
            bounds=None) -> RasterSpec:
    """The spec of an end-effector map: the target box of the plotted pair enlarged by
    ``margin`` × its size on each side (or ``bounds`` ((x0, x1), (y0, y1)) SI);
    other variables at ``slice`` values (SI) or the middle of their range."""
    nx, ny = _res(resolution)
    ix, iy, sl = _plotted(mech, "ee", slice)
    base = np.array([sl.get(v.name, _mid(v.range)) for v in mech.end_effector], dtype=float)
    if bounds is None:
        bounds = []
        for i in (ix, iy):
            lo, hi = mech.end_effector[i].range
            w = hi - lo
            bounds.append((lo - margin * w, hi + margin * w))
    x = np.linspace(*bounds[0], nx)
    y = np.linspace(*bounds[1], ny)
    return RasterSpec("ee", ix, iy, base, x, y, ee_fixed=base.copy())


def motor_span(mech: Mechanism, margin: float = 0.25, n: int = 5) -> np.ndarray:
    """``(n_m, 2)`` SI: each motor's range, or where it has none, the span of motor
    values that the target box needs (BK over an n^d grid of the box, continued from
    rest), enlarged by ``margin`` × the span on each side."""
    out = np.zeros((mech.n_motors, 2))
    need = [m.range is None for m in mech.motors]
    lo = hi = None
    if any(need):
        axes = [np.linspace(v.range[0], v.range[1], n) for v in mech.end_effector]
        sw = sweep_backward(mech, snake_order(axes))
        parts = [sw.motors[sw.reached], np.zeros((1, mech.n_motors))]  # (and the rest pose)
        if len(mech.end_effector) >= 2:
            tr = trace_box(mech, None, n_points=64)
            if tr is not None:
                parts.append(tr.motors[np.all(np.isfinite(tr.motors), axis=1)])
        A = np.vstack(parts)
        lo, hi = A.min(axis=0), A.max(axis=0)
    for i, m in enumerate(mech.motors):
        if m.range is not None:
            out[i] = m.range
        else:
            w = hi[i] - lo[i]
            if w <= 0:
                w = np.radians(30.0) if m.kind == "angle" else 0.2 * mech.reference_length
            out[i] = (lo[i] - margin * w, hi[i] + margin * w)
    return out


def motor_spec(mech: Mechanism, resolution, margin: float = 0.25, slice: dict | None = None,
               bounds=None) -> RasterSpec:
    """The spec of a motor map over the motor ranges (see `motor_span`, or ``bounds``
    ((x0, x1), (y0, y1)) SI); other motors at ``slice`` values (SI) or the middle of
    their span. The BK image of the target box is traced for two motors only (with
    three or more, a section of motor space does not contain it)."""
    nx, ny = _res(resolution)
    ix, iy, sl = _plotted(mech, "motor", slice)
    span = motor_span(mech, margin) if (bounds is None or mech.n_motors > 2) else None
    if bounds is None:
        bounds = [tuple(span[ix]), tuple(span[iy])]
    base = np.array([sl.get(m.name, _mid(span[i]) if span is not None else 0.0) for i, m in enumerate(mech.motors)])
    x = np.linspace(*bounds[0], nx)
    y = np.linspace(*bounds[1], ny)
    ee_fixed = None
    if mech.n_motors == 2:
        ee_fixed = np.array([_mid(v.range) for v in mech.end_effector])
    return RasterSpec("motor", ix, iy, base, x, y, ee_fixed=ee_fixed)


# --------------------------------------------------------------------------- solving
def _solver(kind: str):
    return solve_backward_path if kind == "bk" else solve_forward_path


def _kind(space: str) -> str:
    return "bk" if space == "ee" else "fk"


def _path(mech: Mechanism, kind: str, target: np.ndarray, start: State, start_values, max_step: float = 0.05):
    """The continuation from ``start`` to ``target``: its PathResult if it got there, else None."""
    res = _solver(kind)(mech, target, start, start_values, min_step=_MIN_STEP, max_step=max_step)
    return res if res.success else None


def _cell(mech: Mechanism, kind: str, target: np.ndarray, start: State, start_values) -> State | None:
    res = _path(mech, kind, target, start, start_values)
    return None if res is None else res.x


class _Rows:
    """Per-row results of one raster (the arrays are filled row by row)."""

    def __init__(self, mech: Mechanism, spec: RasterSpec):
        self.mech, self.spec = mech, spec
        self.kind = _kind(spec.space)
        ny, nx = len(spec.y), len(spec.x)
        self.f = np.full((ny, nx), np.nan)
        self.sf = np.full((ny, nx), np.nan)
        self.sb = np.full((ny, nx), np.nan)
        self.a = np.full((ny, nx, mech.n_motors), np.nan)
        self.b = np.full((ny, nx, len(mech.end_effector)), np.nan)
        self.attempts = 0
        # one continuation step per cell where the cells are up to 0.1 apart (homogenized)
        h = _homog(mech, spec.space)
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


def _seed_and_split(rows: _Rows) -> tuple[int, int, int, list | None]:
    """Steps 1-2: the seed cell from rest, the spine, the split row. Returns
    (seed row, seed column, split row, split row states or None if nothing is reachable)."""
    mech, spec = rows.mech, rows.spec
    s0 = rest_state(mech)
    rest = (end_effector_values if rows.kind == "bk" else motor_values)(mech, s0)
    h = _homog(mech, spec.space)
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
        return int(order[0] // nx), int(order[0] % nx), int(order[0] // nx), None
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
    return r0, c0, split, states


def _half(mech: Mechanism, spec: RasterSpec, c_ref: int, split: int, split_states: list, direction: int):
    """Step 3 for one half: rows split+direction, … outward. Returns (rows, arrays…)."""
    rows = _Rows(mech, spec)
    ny = len(spec.y)
    prev = split_states
    done = []
    r = split + direction
    while 0 <= r < ny:
        if all(p is None for p in prev):
            break
        prev = rows.row(r, c_ref, prev)
        done.append(r)
        r += direction
    idx = np.array(done, dtype=int)
    return idx, rows.f[idx], rows.sf[idx], rows.sb[idx], rows.a[idx], rows.b[idx], rows.attempts


# --------------------------------------------------------------------------- workers
_WORKER_MECH: Mechanism | None = None


def _init_worker(blob: bytes) -> None:
    global _WORKER_MECH
    _WORKER_MECH = pickle.loads(blob)


def _run_half(args):
    spec, c_ref, split, split_states, direction = args
    return _half(_WORKER_MECH, spec, c_ref, split, split_states, direction)


def _portable(mech: Mechanism) -> Mechanism:
    return dataclasses.replace(mech, _cache={})


# --------------------------------------------------------------------------- box trace
def _rect(lo: np.ndarray, hi: np.ndarray, n: int) -> np.ndarray:
    """Closed rectangle boundary (counter-clockwise from (lo, lo)), ~n points, corners included."""
    k = max(2, n // 4)
    t = np.linspace(0.0, 1.0, k, endpoint=False)
    (x0, y0), (x1, y1) = lo, hi
    pts = np.vstack([
        np.c_[x0 + t * (x1 - x0), np.full(k, y0)],
        np.c_[np.full(k, x1), y0 + t * (y1 - y0)],
        np.c_[x1 - t * (x1 - x0), np.full(k, y1)],
        np.c_[np.full(k, x0), y1 - t * (y1 - y0)],
    ])
    return np.vstack([pts, pts[:1]])


def trace_box(mech: Mechanism, ee_fixed: np.ndarray | None, pair: tuple[int, int] = (0, 1),
              n_points: int = 160) -> BoxTrace | None:
    """The boundary of the feasible part of the target box of end-effector variables
    ``pair`` at the section ``ee_fixed`` (SI; default the middle of the ranges), by BK
    rays from a reachable centre (module docstring). None if no centre is reachable."""
    ix, iy = pair
    lo, hi = mech.target_lower, mech.target_upper
    base = np.array([_mid(v.range) for v in mech.end_effector]) if ee_fixed is None else np.asarray(ee_fixed, float)
    s0 = rest_state(mech)
    rest_b = end_effector_values(mech, s0)
    centres = []
    c = base.copy()
    c[[ix, iy]] = np.clip(rest_b[[ix, iy]], lo[[ix, iy]], hi[[ix, iy]])
    centres.append(c)
    c = base.copy()
    c[[ix, iy]] = 0.5 * (lo[[ix, iy]] + hi[[ix, iy]])
    centres.append(c)
    centre = None
    for c in centres:
        x = _cell(mech, "bk", c, s0, None)
        if x is not None:
            centre = (x, c)
            break
    if centre is None:
        return None
    rect = _rect(lo[[ix, iy]], hi[[ix, iy]], n_points)
    K = len(rect)
    box = np.repeat(base[None, :], K, axis=0)
    box[:, ix], box[:, iy] = rect[:, 0], rect[:, 1]
    B = np.full((K, len(mech.end_effector)), np.nan)
    A = np.full((K, mech.n_motors), np.nan)
    ok = np.zeros(K, bool)
    prev = None  # (state, values) of the last box point reached along the boundary
    for k in range(K - 1):
        x = None
        if prev is not None:
            x = _cell(mech, "bk", box[k], prev[0], prev[1])
        if x is not None:
            ok[k] = True
        else:  # from the centre: the box point, or where the ray leaves the workspace
            res = solve_backward_path(mech, box[k], centre[0], centre[1], min_step=1e-5)
            x, ok[k] = res.x, res.success
        prev = (x, box[k]) if ok[k] else None
        B[k] = end_effector_values(mech, x)
        A[k] = motor_values(mech, x)
    B[-1], A[-1], ok[-1] = B[0], A[0], ok[0]
    return BoxTrace(B, A, ok, box)


# --------------------------------------------------------------------------- public
def compute_rasters(mech: Mechanism, specs: list[RasterSpec], workers: int = 1,
                    trace_points: int | None = None) -> list[Raster]:
    """Rasters for ``specs`` (see module docstring), the halves of all of them in parallel
    when ``workers > 1`` (0: one per core). Results do not depend on ``workers``.
    ``trace_points``: points on the box trace (default 4 per cell of the finest axis,
    between 40 and 160)."""
    t0 = time.perf_counter()
    if trace_points is None:
        n = max([max(len(sp.x), len(sp.y)) for sp in specs] or [10])
        trace_points = int(np.clip(4 * n, 40, 160))
    if workers is None or workers <= 0:
        workers = os.cpu_count() or 1
    rows = [_Rows(mech, sp) for sp in specs]
    seeds = [_seed_and_split(rw) for rw in rows]
    tasks, owners = [], []
    for k, (rw, (r0, c0, split, states)) in enumerate(zip(rows, seeds)):
        if states is None:
            continue
        for d in (1, -1):
            tasks.append((rw.spec, c0, split, states, d))
            owners.append(k)
    n_work = min(workers, len(tasks))
    if n_work > 1:
        ctx = multiprocessing.get_context("spawn")
        blob = pickle.dumps(_portable(mech))
        # the longest halves first, so that the pool stays busy
        order = sorted(range(len(tasks)), key=lambda i: -(len(tasks[i][0].y) - 1 - tasks[i][2]
                                                          if tasks[i][4] > 0 else tasks[i][2]))
        with ctx.Pool(n_work, initializer=_init_worker, initargs=(blob,)) as pool:
            async_results = {i: pool.apply_async(_run_half, (tasks[i],)) for i in order}
            traces = _traces(mech, specs, trace_points)
            results = [async_results[i].get() for i in range(len(tasks))]
    else:
        results = [_half(mech, *t) for t in tasks]
        traces = _traces(mech, specs, trace_points)
    for k, res in zip(owners, results):
        idx, f, sf, sb, a, b, att = res
        rw = rows[k]
        rw.f[idx], rw.sf[idx], rw.sb[idx], rw.a[idx], rw.b[idx] = f, sf, sb, a, b
        rw.attempts += att
    out = []
    dt = time.perf_counter() - t0
    for rw, (r0, c0, split, _), tr in zip(rows, seeds, traces):
        out.append(_assemble(mech, rw, r0, c0, split, tr, dt))
    return out


def _traces(mech: Mechanism, specs: list[RasterSpec], n: int) -> list:
    cache: dict = {}
    out = []
    for sp in specs:
        if sp.ee_fixed is None:
            out.append(None)
            continue
        pair = (sp.ix, sp.iy) if sp.space == "ee" else (0, 1)
        key = (pair, tuple(np.round(sp.ee_fixed, 15)))
        if key not in cache:
            cache[key] = trace_box(mech, sp.ee_fixed, pair, n)
        out.append(cache[key])
    return out


def _assemble(mech: Mechanism, rw: _Rows, r0: int, c0: int, split: int, tr: BoxTrace | None, dt: float) -> Raster:
    sp = rw.spec
    names, units, scales = _names(mech, sp.space), _units(mech, sp.space), _scales(mech, sp.space)
    fixed = {names[i]: float(sp.base[i]) for i in range(len(names)) if i not in (sp.ix, sp.iy)}
    lo, hi = mech.motor_bounds()
    tol = 1e-9
    with np.errstate(invalid="ignore"):
        in_range = np.all((rw.a >= lo - tol) & (rw.a <= hi + tol), axis=-1)
    contour = reached = None
    if tr is not None:
        src = tr.end_effector if sp.space == "ee" else tr.motors
        contour = src[:, [sp.ix, sp.iy]]
        reached = tr.reached
    if sp.space == "ee":
        tl = mech.target_lower[[sp.ix, sp.iy]]
        tu = mech.target_upper[[sp.ix, sp.iy]]
    else:
        tl = tu = np.full(2, np.nan)
    return Raster(
        space=sp.space, names=(names[sp.ix], names[sp.iy]), units=(units[sp.ix], units[sp.iy]),
        x=sp.x.copy(), y=sp.y.copy(), x_scale=float(scales[sp.ix]), y_scale=float(scales[sp.iy]),
        index=(sp.ix, sp.iy), fixed=fixed, f_sing=rw.f, sigma_fk=rw.sf, sigma_bk=rw.sb, motors=rw.a,
        end_effector=rw.b, motors_in_range=in_range, target_lower=tl, target_upper=tu, contour=contour,
        contour_reached=reached, seed=(r0, c0), split_row=split, seconds=dt, attempts=rw.attempts,
        mechanism=mech.name, all_names=tuple(names),
        fixed_scales={k: float(scales[names.index(k)]) for k in fixed},
        fixed_units={k: units[names.index(k)] for k in fixed},
    )


def ee_map(mech: Mechanism, resolution, margin: float = 0.25, slice: dict | None = None,
           workers: int = 1) -> Raster:
    """f_sing over the target box enlarged by ``margin`` (BK); ``slice``: {name: SI value}
    of the end-effector variables not plotted (default: the middle of their range)."""
    return compute_rasters(mech, [ee_spec(mech, resolution, margin, slice)], workers)[0]


def motor_map(mech: Mechanism, resolution, margin: float = 0.25, slice: dict | None = None,
              workers: int = 1) -> Raster:
    """f_sing over the motor ranges (FK); where a motor has no range, over the span of
    motor values the target box needs, enlarged by ``margin``. ``slice``: {motor: SI value}."""
    return compute_rasters(mech, [motor_spec(mech, resolution, margin, slice)], workers)[0]


def _motor_for(mech: Mechanism, free: list[str], ee_variable: str | None) -> str:
    """The free motor that, moved alone from rest, moves mostly end-effector variable
    ``ee_variable`` (homogenized), so that motor sections match end-effector ones; else
    the last free motor."""
    names, m_names = _names(mech, "ee"), _names(mech, "motor")
    if ee_variable not in names:
        return free[-1]
    k = names.index(ee_variable)
    s0 = rest_state(mech)
    b0 = end_effector_values(mech, s0)
    h = _homog(mech, "ee")
    best, score = free[-1], -1.0
    for name in reversed(free):
        i = m_names.index(name)
        a = np.zeros(mech.n_motors)
        a[i] = 0.01 if mech.motors[i].kind == "angle" else 0.01 * mech.reference_length
        res = solve_forward_path(mech, a, min_step=_MIN_STEP)
        if not res.success:
            continue
        db = (end_effector_values(mech, res.x) - b0) * h
        n = float(np.linalg.norm(db))
        sc = abs(db[k]) / n if n > 0 else 0.0
        if sc > score + 1e-12:
            best, score = name, sc
    return best


def _section_values(mech: Mechanism, space: str, n: int, variable: str | None, slice: dict | None,
                    ee_variable: str | None = None):
    names = _names(mech, space)
    sl = dict(slice or {})
    if variable is None:
        free = [x for x in names if x not in sl]
        if len(free) < 3:
            raise MechanismError(f"sections need at least 3 {'end-effector variables' if space == 'ee' else 'motors'} "
                                 f"not fixed by the slice; {mech.name} has {', '.join(names)}",
                                 file="command line", path="--sections")
        variable = free[-1] if space == "ee" else _motor_for(mech, free, ee_variable)
    if variable not in names:
        raise MechanismError(f"unknown variable {variable!r}; expected one of: {', '.join(names)}", file="command line")
    i = names.index(variable)
    if space == "ee":
        rng = mech.end_effector[i].range
    else:
        rng = tuple(motor_span(mech)[i])
    vals = np.linspace(rng[0], rng[1], n) if n > 1 else np.array([_mid(rng)])
    return variable, vals, sl


def ee_sections(mech: Mechanism, resolution, n: int, variable: str | None = None, margin: float = 0.25,
                slice: dict | None = None, workers: int = 1) -> list[Raster]:
    """``n`` end-effector maps at values of ``variable`` (default: the last one not in
    ``slice``) evenly over its target range."""
    var, vals, sl = _section_values(mech, "ee", n, variable, slice)
    specs = [ee_spec(mech, resolution, margin, {**sl, var: float(v)}) for v in vals]
    return compute_rasters(mech, specs, workers)


def motor_sections(mech: Mechanism, resolution, n: int, variable: str | None = None, margin: float = 0.25,
                   slice: dict | None = None, workers: int = 1) -> list[Raster]:
    """``n`` motor maps at values of motor ``variable`` evenly over its span."""
    var, vals, sl = _section_values(mech, "motor", n, variable, slice)
    specs = [motor_spec(mech, resolution, margin, {**sl, var: float(v)}) for v in vals]
    return compute_rasters(mech, specs, workers)


def map_specs(mech: Mechanism, spaces=("motor", "ee"), resolution=60, margin: float = 0.25,
              slice: dict | None = None, sections: int | None = None, others=()) -> list[RasterSpec]:
    """Specs for the maps of ``spaces`` ("motor", "ee"), in that order.

    ``slice``: {name: SI value} of end-effector variables and/or motors held fixed (each
    applies to its own space; an unknown name is a `MechanismError`). ``sections``: that
    many sections of the last variable not fixed (3 or more variables). ``others``:
    further designs (e.g. the original of an optimized one) whose ranges the axes must
    cover too, so that their maps can be compared on the same axes.
    """
    sl = dict(slice or {})
    ee_names, m_names = _names(mech, "ee"), _names(mech, "motor")
    for k in sl:
        if k not in ee_names and k not in m_names:
            raise MechanismError(f"unknown variable {k!r} in the slice; expected end-effector variables "
                                 f"({', '.join(ee_names)}) or motors ({', '.join(m_names)})",
                                 file="command line", path="--slice")
    specs: list[RasterSpec] = []
    spans = None
    for space in spaces:
        names = ee_names if space == "ee" else m_names
        own = {k: v for k, v in sl.items() if k in names}
        if sections:
            ee_free = [k for k in ee_names if k not in sl]
            var, vals, own = _section_values(mech, space, sections, None, own, ee_free[-1] if ee_free else None)
            slices = [{**own, var: float(v)} for v in vals]
        else:
            slices = [own]
        for one in slices:
            ix, iy, _ = _plotted(mech, space, one)
            if space == "ee":
                bounds = _union([_ee_bounds(m, ix, iy, margin) for m in (mech, *others)])
                specs.append(ee_spec(mech, resolution, margin, one, bounds=bounds))
            else:
                if spans is None:
                    spans = [motor_span(m, margin) for m in (mech, *others)]
                bounds = _union([[tuple(sp[ix]), tuple(sp[iy])] for sp in spans])
                specs.append(motor_spec(mech, resolution, margin, one, bounds=bounds))
    return specs


def _ee_bounds(mech: Mechanism, ix: int, iy: int, margin: float):
    out = []
    for i in (ix, iy):
        lo, hi = mech.end_effector[i].range
        w = hi - lo
        out.append((lo - margin * w, hi + margin * w))
    return out


def _union(bounds_list):
    return [(min(b[k][0] for b in bounds_list), max(b[k][1] for b in bounds_list)) for k in range(2)]


__all__ += ["map_specs"]


def boundary_states(mech: Mechanism, n: int = 60, ee_fixed=None) -> list[State]:
    """States along the boundary of the target box of the first two end-effector variables
    (the others at ``ee_fixed`` or the middle of their range), by BK continuation from
    rest (`linkopt.sweep.sweep_backward`), the unreachable points left out; for animations."""
    if len(mech.end_effector) < 2:
        raise MechanismError("a motion along the target box needs at least 2 end-effector variables", file=mech.source)
    lo, hi = mech.target_lower, mech.target_upper
    base = np.array([_mid(v.range) for v in mech.end_effector]) if ee_fixed is None else np.asarray(ee_fixed, float)
    rect = _rect(lo[:2], hi[:2], n)
    pts = np.repeat(base[None, :], len(rect), axis=0)
    pts[:, :2] = rect
    sw = sweep_backward(mech, pts)
    return [s for s in sw.states if s is not None]


__all__ += ["boundary_states"]
