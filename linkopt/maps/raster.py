"""Rasters of f_sing over motor space and end-effector space (paper Fig. 2(f)(g), 4, 6, 8).

Data only (arrays, no drawing: `linkopt.viz.maps` draws them). Values are SI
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

Here: the specs (`ee_spec`, `motor_spec`, `motor_span`) and `compute_rasters`;
the data types are in `linkopt.maps.data`, steps 1-3 in `linkopt.maps.rows`, the
box trace in `linkopt.maps.contour`, sections and figure specs in
`linkopt.maps.sections`.
"""

from __future__ import annotations

import multiprocessing
import os
import pickle
import time

import numpy as np

from ..analysis import snake_order, sweep_backward
from ..model import Mechanism
from .data import (
    BoxTrace,
    Raster,
    RasterSpec,
    ee_middle,
    grid_size,
    mid,
    plotted,
    space_names,
    space_scales,
    space_units,
)
from .rows import HalfTask, Rows, init_worker, run_half, seed_and_split, solve_half
from .contour import trace_box

__all__ = ["ee_spec", "motor_span", "motor_spec", "ee_bounds", "compute_rasters", "ee_map", "motor_map"]


# --------------------------------------------------------------------------- specs
def ee_bounds(mech: Mechanism, ix: int, iy: int, margin: float) -> list[tuple[float, float]]:
    """The target ranges of end-effector variables ``ix``, ``iy`` enlarged by ``margin`` × their size on each side."""
    out = []
    for i in (ix, iy):
        lo, hi = mech.end_effector[i].range
        w = hi - lo
        out.append((lo - margin * w, hi + margin * w))
    return out


def ee_spec(mech: Mechanism, resolution, margin: float = 0.25, slice: dict | None = None,
            bounds=None) -> RasterSpec:
    """The spec of an end-effector map: the target box of the plotted pair enlarged by
    ``margin`` × its size on each side (or ``bounds`` ((x0, x1), (y0, y1)) SI);
    other variables at ``slice`` values (SI) or the middle of their range."""
    nx, ny = grid_size(resolution)
    ix, iy, sl = plotted(mech, "ee", slice)
    base = np.array([sl.get(v.name, mid(v.range)) for v in mech.end_effector], dtype=float)
    if bounds is None:
        bounds = ee_bounds(mech, ix, iy, margin)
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
    nx, ny = grid_size(resolution)
    ix, iy, sl = plotted(mech, "motor", slice)
    unset = any(i not in (ix, iy) and m.name not in sl for i, m in enumerate(mech.motors))
    span = motor_span(mech, margin) if (bounds is None or unset) else None
    if bounds is None:
        bounds = [tuple(span[ix]), tuple(span[iy])]
    base = np.array([sl.get(m.name, mid(span[i]) if span is not None else 0.0) for i, m in enumerate(mech.motors)])
    x = np.linspace(*bounds[0], nx)
    y = np.linspace(*bounds[1], ny)
    ee_fixed = None
    if mech.n_motors == 2:
        ee_fixed = ee_middle(mech)
    return RasterSpec("motor", ix, iy, base, x, y, ee_fixed=ee_fixed)


# --------------------------------------------------------------------------- computing
def _solve_halves(mech: Mechanism, tasks: list[HalfTask], workers: int, specs: list[RasterSpec],
                  trace_points: int, progress=None) -> tuple[list, list]:
    """Step 3 of every raster (the halves in ``workers`` processes if more than one) and
    the box traces (in this process, while the workers run): ``(halves, traces)``.
    ``progress(done, total, stage)``: told the halves done."""
    n_work = min(workers, len(tasks))
    tell = progress or (lambda done, total, stage: None)
    if n_work > 1:
        ctx = multiprocessing.get_context("spawn")
        blob = pickle.dumps(mech)
        # the longest halves first, so that the pool stays busy
        order = sorted(range(len(tasks)), key=lambda i: -tasks[i].rows_left())
        with ctx.Pool(n_work, initializer=init_worker, initargs=(blob,)) as pool:
            async_results = {i: pool.apply_async(run_half, (tasks[i],)) for i in order}
            traces = _traces(mech, specs, trace_points)
            while progress is not None:
                ready = sum(r.ready() for r in async_results.values())
                tell(ready, len(tasks), "maps")
                if ready == len(tasks):
                    break
                time.sleep(0.2)
            results = [async_results[i].get() for i in range(len(tasks))]
    else:
        results = []
        for t in tasks:
            results.append(solve_half(mech, t))
            tell(len(results), len(tasks), "maps")
        traces = _traces(mech, specs, trace_points)
    return results, traces


def compute_rasters(mech: Mechanism, specs: list[RasterSpec], workers: int = 1,
                    trace_points: int | None = None, progress=None) -> list[Raster]:
    """Rasters for ``specs`` (see module docstring), the halves of all of them in parallel
    when ``workers > 1`` (0: one per core). Results do not depend on ``workers``.
    ``trace_points``: points on the box trace (default 4 per cell of the finest axis,
    between 40 and 160). ``progress(done, total, stage)``: told the half-maps done."""
    t0 = time.perf_counter()
    if trace_points is None:
        n = max([max(len(sp.x), len(sp.y)) for sp in specs] or [10])
        trace_points = int(np.clip(4 * n, 40, 160))
    if workers is None or workers <= 0:
        workers = os.cpu_count() or 1
    rows = [Rows(mech, sp) for sp in specs]
    seeds = [seed_and_split(rw) for rw in rows]
    tasks, owners = [], []
    for k, (rw, seed) in enumerate(zip(rows, seeds)):
        if seed.states is None:
            continue
        for d in (1, -1):
            tasks.append(HalfTask(rw.spec, seed.column, seed.split, seed.states, d))
            owners.append(k)
    results, traces = _solve_halves(mech, tasks, workers, specs, trace_points, progress)
    for k, half in zip(owners, results):
        half.store(rows[k])
    dt = time.perf_counter() - t0
    return [_assemble(mech, rw, seed, tr, dt) for rw, seed, tr in zip(rows, seeds, traces)]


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


def _assemble(mech: Mechanism, rw: Rows, seed, tr: BoxTrace | None, dt: float) -> Raster:
    sp = rw.spec
    names, units, scales = space_names(mech, sp.space), space_units(mech, sp.space), space_scales(mech, sp.space)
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
        contour_reached=reached, seed=(seed.row, seed.column), split_row=seed.split, seconds=dt,
        attempts=rw.attempts, mechanism=mech.name, all_names=tuple(names),
        fixed_scales={k: float(scales[names.index(k)]) for k in fixed},
        fixed_units={k: units[names.index(k)] for k in fixed},
        joints_in_limits=rw.lim.copy() if mech.joint_limits else None,
        clearance=None if rw.clear is None else rw.clear.copy(),
        clearance_min=0.0 if mech.geometry is None else float(mech.geometry.clearance_min),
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
