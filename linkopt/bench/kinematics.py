"""Benchmarks behind ``linkopt bench``: medians over repetitions, no printing.

Kinematics (per mechanism): a warm-started FK solve (each motor +1° from an
assembled state), timed in interleaved rounds with its anchors on the same step
(`linkopt.bench.anchors`: the compiled closed form of the five-bar, MuJoCo's
kinematic Gauss–Newton on the same loop) and checked against them; the dense
linear algebra it needs (one m×n least-squares step, ``numpy.linalg.lstsq``,
times the solve's iterations) and their ratio, a cold FK path from rest to a far
motor value, one f_sing evaluation, one ds/da.
Sampling: one `evaluate_design` per shipped example and one `dense_check`.
Maps: the f_sing rasters of `linkopt.viz` per number of workers.
Linear algebra (per mechanism, the FK Jacobian at an assembled pose): JᵀJ dense against (SP1), eq. 2
and σ_min by the kernels in use against (SP2) (`linkopt.solvers` ``_kernels``), with their errors.
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path
from typing import Callable

import numpy as np

from ..analysis import dense_check, design_thresholds, evaluate_design, f_sing
from ..io import examples_dir, load_mechanism, resolve_config
from ..kinematics import ds_da, end_effector_values, evaluate, layout, solve_forward, solve_forward_path
from ..model import Mechanism
from ..solvers import gram_sparse_k, min_singular_triplet_k, sensitivity_k, sensitivity_sigma_k
from ..maps import compute_rasters, ee_spec, motor_spec
from .anchors import closed_form_anchor, mujoco_anchor

__all__ = ["time_median", "interleaved_medians", "anchors_benchmark", "kinematics_benchmark", "BENCH_CASES", "shipped",
           "plot_benchmark", "sampling_benchmark", "linalg_benchmark", "LINALG_CASES"]

#: the shipped examples of the linear-algebra benchmark (small to large)
LINALG_CASES = ("five_bar.yaml", "neck_3dof.yaml", "optimized/stewart.yaml")

#: shipped example → far motor values (file units) for the cold path
BENCH_CASES = {
    "five_bar.yaml": (90.0, 60.0),
    "neck_2dof.yaml": (35.0, -35.0),
}


def time_median(fn: Callable[[], object], repeat: int) -> float:
    """Median wall time of ``fn()`` in seconds over ``repeat`` runs (after one warm-up)."""
    fn()
    times = []
    for _ in range(max(1, repeat)):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def interleaved_medians(timers: dict[str, Callable[[], float]], repeat: int) -> dict[str, float]:
    """Median of each timer's samples (a timer returns the seconds it measured), over ``repeat``
    rounds that run every timer once in turn (after one warm-up round), so that the figures share
    the machine's load."""
    samples: dict[str, list[float]] = {k: [] for k in timers}
    for r in range(max(1, repeat) + 1):
        for k, timer in timers.items():
            t = timer()
            if r:
                samples[k].append(t)
    return {k: statistics.median(v) for k, v in samples.items()}


def _call_timer(fn: Callable[[], object]) -> Callable[[], float]:
    def timer() -> float:
        t0 = time.perf_counter()
        fn()
        return time.perf_counter() - t0

    return timer


def anchors_benchmark(mech: Mechanism, a0, a1, s0, warm, repeat: int) -> tuple[float, dict]:
    """linkopt's warm FK solve from ``s0`` (at motors ``a0``) to ``a1`` and its anchors on the same
    step (`linkopt.bench.anchors`), timed in interleaved rounds: (linkopt's median seconds, the
    anchors' figures with their medians and ``linkopt_over``: linkopt's time ÷ theirs)."""
    ee = end_effector_values(mech, warm.x)
    anchors = {"closed_form": closed_form_anchor(mech, a1, ee),
               "mujoco_gauss_newton": mujoco_anchor(mech, a0, a1, warm.x)}
    timers = {"linkopt": _call_timer(lambda: solve_forward(mech, a1, start=s0))}
    timers.update({k: t for k, (_, t) in anchors.items() if t is not None})
    med = interleaved_medians(timers, repeat)
    out = {}
    for k, (info, _) in anchors.items():
        out[k] = dict(info)
        if k in med:
            out[k].update(seconds=med[k], linkopt_over=med["linkopt"] / med[k])
    return med["linkopt"], out


def kinematics_benchmark(mech: Mechanism, far_motors, repeat: int = 200) -> dict:
    """Timings (seconds, medians) of the kinematics core on one mechanism."""
    scale = 1.0 / mech.motor_scales()
    a0 = np.full(mech.n_motors, 5.0) * scale
    p0 = solve_forward_path(mech, a0)
    if not p0.success:
        raise RuntimeError(f"{mech.name}: cannot assemble the benchmark pose")  # pragma: no cover
    s0 = p0.x
    a1 = a0 + 1.0 * scale
    warm = solve_forward(mech, a1, start=s0)
    lay = layout(mech, "fk")
    C, J = evaluate(lay, s0, a1)
    t_warm, anchors = anchors_benchmark(mech, a0, a1, s0, warm, repeat)
    t_lstsq = time_median(lambda: np.linalg.lstsq(J, C, rcond=None), repeat)
    t_eval = time_median(lambda: evaluate(lay, s0, a1), repeat)
    a_far = np.asarray(far_motors, dtype=float) * scale
    cold = solve_forward_path(mech, a_far)
    t_cold = time_median(lambda: solve_forward_path(mech, a_far), max(3, repeat // 20))
    t_fsing = time_median(lambda: f_sing(mech, s0), repeat)
    t_dsda = time_median(lambda: ds_da(mech, s0), repeat)
    return {
        "mechanism": mech.name,
        "bodies": mech.n_bodies,
        "rows": lay.m,
        "cols": lay.n,
        "warm_fk": t_warm,
        "warm_fk_iterations": warm.nit,
        "warm_fk_success": bool(warm.success),
        "lstsq": t_lstsq,
        "eval_c_j": t_eval,
        "warm_fk_over_linear_algebra": t_warm / (max(1, warm.nit) * t_lstsq),
        "cold_path": t_cold,
        "cold_path_steps": cold.steps,
        "cold_path_success": bool(cold.success),
        "f_sing": t_fsing,
        "ds_da": t_dsda,
        "anchors": anchors,
    }


def shipped(name: str) -> Path:
    """Path of a shipped example mechanism (`linkopt.io.examples_dir`: any install, or a checkout);
    ``""``: their folder."""
    return examples_dir("mechanisms") / name


def plot_benchmark(resolution: int = 100, workers=(1, 2), mechanism: str = "five_bar.yaml") -> dict:
    """Wall time (seconds, one run each) of the f_sing maps of a shipped example in both
    spaces (``resolution`` × ``resolution`` each, `linkopt.raster`), per number of workers;
    also the cells, the feasible cells and whether the arrays agree across worker counts."""
    mech = load_mechanism(shipped(mechanism))
    specs = [motor_spec(mech, resolution), ee_spec(mech, resolution)]
    out: dict = {"mechanism": mech.name, "resolution": resolution, "cells": 2 * resolution * resolution,
                 "seconds": {}}
    first = None
    for w in workers:
        t0 = time.perf_counter()
        rs = compute_rasters(mech, specs, workers=w)
        out["seconds"][int(w)] = time.perf_counter() - t0
        if first is None:
            first = rs
            out["feasible"] = {r.space: int(r.feasible.sum()) for r in rs}
            out["attempts"] = int(sum(r.attempts for r in rs))
        else:
            out.setdefault("identical", True)
            out["identical"] &= all(np.array_equal(a.f_sing, b.f_sing, equal_nan=True) for a, b in zip(first, rs))
    return out


def sampling_benchmark(repeat: int = 3, dense_n: int = 50, per_dimension: int = 3) -> dict:
    """Medians (seconds) of the sampling engine on the shipped examples: one `evaluate_design`
    (``per_dimension``^d targets: 9 for both) of the five-bar and of the neck, and one
    `dense_check` with ``dense_n``^d cells of the five-bar; with what each computed."""
    out: dict = {"repeat": int(repeat), "evaluate_design": {}}
    for fname in ("five_bar.yaml", "neck_2dof.yaml"):
        mech = load_mechanism(shipped(fname))
        cfg = resolve_config(mech, None, {"sampling": {"per_dimension": per_dimension}})
        th = design_thresholds(mech, cfg)
        evs = []
        t = time_median(lambda: evs.append(evaluate_design(mech, cfg, thresholds=th)), repeat)
        ev = evs[-1]
        out["evaluate_design"][mech.name] = {
            "seconds": t, "targets": len(ev.targets), "f_design": float(ev.f_design), "passes": bool(ev.passes),
            "fk_solves": int(sum(s.nfev for s in ev.ik) + sum(s.nfev for s in ev.adversarial)),
        }
    mech = load_mechanism(shipped("five_bar.yaml"))
    am = design_thresholds(mech, resolve_config(mech, None)).alpha_minus
    runs = [dense_check(mech, am, dense_n) for _ in range(max(1, repeat))]
    d = runs[-1]
    out["dense_check"] = {
        "mechanism": mech.name, "n": int(dense_n), "cells": int(d.cells),
        "seconds": statistics.median(r.seconds for r in runs), "unreachable": int(d.unreachable),
        "over_alpha_minus": int(d.over_alpha), "two_way_failures": int(d.two_way_failures),
    }
    return out


def linalg_benchmark(mech: Mechanism, repeat: int = 200) -> dict:
    """Medians (s) of the FK Jacobian's linear algebra at an assembled pose, the kernels in use beside the
    alternatives of issue 25: JᵀJ dense (BLAS) against sparse (SP1); eq. 2 and σ_min by (SV3) and LU
    (what `linkopt.analysis` computes at every sample point) against one Cholesky factorization and inverse
    iteration from the singular vector of a pose one step (1° a motor) before (SP2); with their errors
    against the SVD and eq. 2 in use."""
    scale = 1.0 / mech.motor_scales()
    a0 = np.full(mech.n_motors, 5.0) * scale
    s0 = solve_forward_path(mech, a0).x
    a1 = a0 + 1.0 * scale
    s1 = solve_forward(mech, a1, start=s0).x
    lay = layout(mech, "fk")
    J0, J = evaluate(lay, s0, a0)[1], evaluate(lay, s1, a1)[1]
    G = np.ascontiguousarray(lay.G)
    v_prev = min_singular_triplet_k(J0)[2]
    dense = _call_timer(lambda: np.ascontiguousarray(J.T) @ J)
    sparse = _call_timer(lambda: gram_sparse_k(J))
    now = _call_timer(lambda: (sensitivity_k(J, G), min_singular_triplet_k(J)))
    new = _call_timer(lambda: sensitivity_sigma_k(J, G, v_prev, 12, 1e-13))
    t = interleaved_medians({"gram_dense": dense, "gram_sparse": sparse, "sens_sigma_now": now,
                             "sens_sigma_new": new}, repeat)
    sv = np.linalg.svd(J, compute_uv=False)[-1]
    dsdv, sig, _, _, iters, ok = sensitivity_sigma_k(J, G, v_prev, 12, 1e-13)
    ref = sensitivity_k(J, G)
    return {"mechanism": mech.name, "rows": int(J.shape[0]), "cols": int(J.shape[1]),
            "fill": float(np.count_nonzero(J) / J.size), **t,
            "gram_error": float(np.abs(gram_sparse_k(J) - J.T @ J).max() / np.abs(J.T @ J).max()),
            "sigma_error_now": float(abs(min_singular_triplet_k(J)[0] - sv) / sv),
            "sigma_error_new": float(abs(sig - sv) / sv) if ok else None, "iterations": int(iters),
            "dsdv_error": float(np.abs(dsdv - ref).max() / np.abs(ref).max())}
