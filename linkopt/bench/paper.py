"""The paper's examples (§VI, Table I) and the optimization benchmark behind ``linkopt bench``.

`optimization_benchmark` runs one full `optimize_design` and reports time,
iterations and evaluations; `table_one` does it for each shipped example that
the paper also has, followed by the dense check of the result, beside the
paper's figures (4-core i7-7700 at 4.2 GHz, C++). The examples share one worker
pool (`linkopt.optimize.WorkerPool`, started once, by the first run whose work pays for it), and
the initial design's figures are the run's own evaluation of it (`OptimizeResult.initial`), not a
second one.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

from ..analysis import dense_check
from ..io import examples_dir
from ..optimize import WorkerPool, optimize_design

__all__ = ["PAPER_TABLE_I", "optimization_benchmark", "table_one", "example_config"]


def example_config(configs_dir: Path | None, name: str) -> Path | None:
    """An example's run configuration, ``configs_dir/NAME.yaml`` (None: the shipped configurations,
    `linkopt.io.examples_dir`), or None (the defaults)."""
    folder = examples_dir("configs") if configs_dir is None else Path(configs_dir)
    path = folder / f"{name.removesuffix('.yaml')}.yaml"
    return path if path.exists() else None


#: Table I of the paper: |s|, |p|, #targets, #iterations, optimization time (s)
PAPER_TABLE_I = {
    "five_bar.yaml": {"name": "Five-bar", "s": 35, "p": 3, "targets": 9, "iterations": 8, "seconds": 15 * 60},
    "finger.yaml": {"name": "Finger", "s": 49, "p": 12, "targets": 9, "iterations": 21, "seconds": 65 * 60},
    "neck_2dof.yaml": {"name": "Neck 2 DOF", "s": 42, "p": 6, "targets": 9, "iterations": 25, "seconds": 55 * 60},
    "jansen_2motor.yaml": {"name": "Jansen leg", "s": 63, "p": 12, "targets": 16, "iterations": 38,
                           "seconds": 13 * 3600},
    "neck_3dof.yaml": {"name": "Neck 3 DOF", "s": 56, "p": 6, "targets": 27, "iterations": 52,
                       "seconds": 18.5 * 3600},
}


def optimization_benchmark(mech, config, *, workers: int | None = None, dense: int | None = 60,
                           callback=None, on_result=None, run_dir=None, pool: WorkerPool | None = None) -> dict:
    """One full optimization of ``mech`` (and the dense check of its result).

    ``on_result(res)``: called with the `OptimizeResult` (e.g. to write the design); ``pool``: a
    `WorkerPool` to run in (left open, `optimize_design`)."""
    t0 = time.perf_counter()
    res = optimize_design(mech, config, workers=workers, callback=callback, run_dir=run_dir, pool=pool)
    if on_result is not None:
        on_result(res)
    before = res.initial  # the initial design as the run evaluated it (its nominal design, for a robust run)
    row = {
        "mechanism": mech.name,
        "s": 7 * (mech.n_bodies + 1),
        "p": len(mech.design),
        "targets": int(before.get("targets", int(config.sampling.per_dimension) ** len(mech.end_effector))),
        "iterations": res.iterations,
        "evaluations": res.evaluations,
        "seconds": res.seconds,
        "f_design_before": float(before.get("f_design", float("nan"))),
        # nominally: passes, or (a robust run) F < 0, stage 1 of `linkopt.optimize.robust` (F ≥ 0 without copies)
        "passes_before": bool(before.get("passes")) or float(before.get("objective", float("inf"))) < 0,
        "f_design_after": res.f_design,
        "passes_after": res.success,
        "status": res.message,
        "particles": int(config.optimizer.particles),
        "workers": workers,
    }
    cert = getattr(res, "certificate", None)
    if cert is not None:  # a file with a tolerance: the optimized design's certificate (issue 12)
        row.update({"tolerance_position": cert.position, "tolerance_trials": cert.trials,
                    "tolerance_rate": cert.rate, "tolerance_margin": cert.margin,
                    "tolerance_margin_is_lower_bound": cert.margin_is_lower_bound})
    if dense:
        dn = dense_check(res.mech, res.thresholds.alpha_minus, dense)
        row.update({"dense_n": dense, "dense_cells": dn.cells, "dense_passes": dn.passes,
                    "dense_max_f_sing": dn.max_f_sing, "alpha_minus": res.thresholds.alpha_minus,
                    "dense_unreachable": dn.unreachable, "dense_seconds": dn.seconds})
    row["total_seconds"] = time.perf_counter() - t0
    return row


def table_one(mechanisms_dir: Path | None, load, resolve_config, *, configs_dir: Path | None = None, workers=None,
              dense: int = 30, dense_3d: int = 15, only=None, callback=None, on_result=None,
              run_root: Path | None = None) -> list[dict]:
    """Table I: optimize each shipped example the paper has (``load``/``resolve_config`` from io).

    ``mechanisms_dir`` None: the shipped examples (`linkopt.io.examples_dir`). Each example runs
    with ``configs_dir/<name>.yaml`` when there is one (the shipped run configurations: pass
    ``examples_dir("configs")``), else the defaults; the result's dense check has ``dense`` cells per variable
    (``dense_3d`` for three or more end-effector variables); ``on_result(fname, res)`` gets each
    `OptimizeResult`;
    ``run_root/<name>`` holds each run's checkpoint and history.
    """
    rows, pools = [], {}  # one WorkerPool per number of workers, started by the first run that needs it
    try:
        for fname, paper in PAPER_TABLE_I.items():
            path = (examples_dir("mechanisms") if mechanisms_dir is None else Path(mechanisms_dir)) / fname
            stem = fname.removesuffix(".yaml")
            if not path.exists() or (only and stem not in only and fname not in only):
                continue
            mech = load(path)
            cfg_path = None if configs_dir is None else example_config(configs_dir, fname)
            cfg = resolve_config(mech, cfg_path)
            n = int(cfg.optimizer.workers if workers is None else workers) or (os.cpu_count() or 1)
            if n > 1 and n not in pools:
                pools[n] = WorkerPool(n)
            row = optimization_benchmark(
                mech, cfg, workers=workers, dense=dense if len(mech.end_effector) < 3 else dense_3d, callback=callback,
                on_result=None if on_result is None else (lambda res, f=fname: on_result(f, res)),
                run_dir=None if run_root is None else Path(run_root) / stem, pool=pools.get(n))
            row["file"] = fname
            row["config"] = str(cfg_path) if cfg_path is not None else "defaults"
            row["paper"] = paper
            rows.append(row)
    finally:
        for pool in pools.values():
            pool.close()
    return rows
