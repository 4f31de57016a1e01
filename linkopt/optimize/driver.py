r"""Design optimization (paper §V): PSO with partial-gradient steps, in parallel, resumable.

Objective over the design parameters p (file units, bounds from the file):

    F(p) = f_design(p) + μ · ½ ‖(p − p0) / w‖²,   w = bounds width,  μ = ``regularizer``   (O1)

with f_design of eq. 6 evaluated with the *initial* design's reference length
and α− (so every candidate is judged by one yardstick). Its partial gradient
(sample motor values frozen, §V) is

    ∇F = ∇_p f_design|frozen + μ (p − p0) / w².                                        (O2)

`linkopt.pso` moves 20 particles as in the paper (inertia 0.9 → 0.4 over 100
iterations, c1 = c2 = 2, learning rate 1, a gradient step instead of the PSO step
with probability 1/2). Particles are evaluated in worker processes (``spawn``,
the problem sent once per worker) or on a Dask cluster; every random draw is made
here, in a fixed order, and a particle's evaluation depends only on its position
and its own previous samples (the warm start), so one seed gives the same run
whatever the number of workers.

Warm starts and early rejection: a particle's IK motor values from its previous
evaluation seed the next one. Before the full sampling, the first target's IK
sample is solved; if its reachability term alone already puts F above the
particle's best, the design cannot improve anything and the evaluation stops
there (its F is then a lower bound, flagged ``partial``).

Passing first: a design that passes beats any that fails, whatever their F
(feasibility first, Deb 2000, in `linkopt.pso`); passing designs compare by F,
which is then the regularizer alone. Without this, F's minimizer sits where
the regularizer's pull balances a small leftover f_design, just short of
passing, whenever the initial design fails (the paper stops "with f_design ≃ 0
and a sufficiently low regularizer value": the same order of priorities).

Stopping: when the best design passes (every target reached, no adversarial
sample within α−) and F has not improved (fallen by more than the fraction
``tolerance``) for ``patience`` iterations, or after
``iterations``. A checkpoint (JSON, written atomically) after each iteration
lets `optimize_design(..., resume=True)` continue with the same result as an
uninterrupted run.
"""

from __future__ import annotations

import csv
import io as _io
import json
import os
import signal
import time
from concurrent.futures import Executor, ProcessPoolExecutor
from dataclasses import dataclass, field
from multiprocessing import get_context
from pathlib import Path
from types import SimpleNamespace
from typing import Callable

import numpy as np

from ..analysis import (
    REACH_TOL,
    DesignEvaluation,
    Thresholds,
    design_thresholds,
    evaluate_design,
    ik_sample,
    partial_gradient,
    target_grid,
)
from ..atomic import write_atomic
from ..model import Mechanism
from .pso import PSO, PSOConfig, best_of, better

__all__ = ["DesignProblem", "ParticleResult", "OptimizeResult", "optimize_design", "CHECKPOINT", "HISTORY"]

CHECKPOINT = "checkpoint.json"
HISTORY = "history.csv"


@dataclass
class ParticleResult:
    """What a worker sends back for one particle (plain, small data)."""

    objective: float
    f_design: float
    reachability: float
    singularity: float
    passes: bool
    partial: bool
    gradient: list | None
    warm: list | None  # IK motor values per target (SI), for the next evaluation
    seconds: float
    message: str = ""


@dataclass
class DesignProblem:
    """F(p) of (O1) for one initial design; picklable, sent once to each worker."""

    mech: Mechanism
    config: dict
    thresholds: Thresholds

    @property
    def p0(self) -> np.ndarray:
        return self.mech.parameter_values

    @property
    def width(self) -> np.ndarray:
        return np.diff(self.mech.parameter_bounds, axis=1)[:, 0]

    @property
    def regularizer(self) -> float:
        return float(self.config["optimizer"]["regularizer"])

    def penalty(self, p: np.ndarray) -> float:
        d = (np.asarray(p) - self.p0) / self.width
        return 0.5 * self.regularizer * float(d @ d)

    def evaluate(self, p, warm=None, want_gradient=False, cutoff=np.inf, cutoff_passes=False) -> ParticleResult:
        """F(p) (O1) and what the driver needs; ``cutoff``: the particle's best F (and whether
        that design passes), below which a design must come to matter (early rejection)."""
        t0 = time.perf_counter()
        p = np.asarray(p, dtype=float)
        try:
            mech = self.mech.with_parameters(p)
            pen = self.penalty(p)
            k = int(self.config["sampling"]["per_dimension"])
            if np.isfinite(cutoff):
                targets = target_grid(mech, k)
                first = ik_sample(mech, targets[0], self.thresholds,
                                  start_a=None if not warm else np.asarray(warm[0]))
                bound = first.f_bk / len(targets) + pen
                # worse for sure: F ≥ bound > cutoff, and it cannot pass where the best did not
                if bound > cutoff and (cutoff_passes or first.f_bk > REACH_TOL):
                    return ParticleResult(bound, bound - pen, bound - pen, 0.0, False, True, None, warm,
                                          time.perf_counter() - t0, "rejected early: the first target alone is worse")
            w = None if not warm else SimpleNamespace(ik=[SimpleNamespace(a=np.asarray(a)) for a in warm])
            ev = evaluate_design(mech, self.config, thresholds=self.thresholds, warm=w)
            F = ev.f_design + pen
            grad = None
            if want_gradient:
                g = partial_gradient(mech, ev) + self.regularizer * (p - self.p0) / self.width**2
                grad = [float(x) for x in g] if np.all(np.isfinite(g)) else None
            return ParticleResult(float(F), float(ev.f_design), float(ev.reachability), float(ev.singularity),
                                  bool(ev.passes), False, grad, [s.a.tolist() for s in ev.ik],
                                  time.perf_counter() - t0)
        except (ValueError, FloatingPointError, np.linalg.LinAlgError) as e:  # a degenerate design
            return ParticleResult(np.inf, np.inf, np.inf, np.inf, False, False, None, None,
                                  time.perf_counter() - t0, f"evaluation failed: {e}")


# --------------------------------------------------------------------------- workers
_PROBLEM: DesignProblem | None = None


def _init_worker(problem: DesignProblem) -> None:
    global _PROBLEM
    _PROBLEM = problem
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle


def _work(args) -> ParticleResult:
    return _PROBLEM.evaluate(*args)


def _dask_work(problem, args) -> ParticleResult:
    return problem.evaluate(*args)


class _Evaluator:
    """Evaluates a batch of particles serially, in local processes or on Dask."""

    def __init__(self, problem: DesignProblem, workers: int, executor: str = "local", scheduler: str | None = None):
        self.problem = problem
        self.pool: Executor | None = None
        self.client = None
        if executor == "dask" or scheduler:
            from distributed import Client  # optional extra: linkopt[dask]

            self.client = Client(scheduler) if scheduler else Client(processes=True, n_workers=max(1, workers))
            self._remote = self.client.scatter(problem, broadcast=True)
        elif workers > 1:
            self.pool = ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn"),
                                            initializer=_init_worker, initargs=(problem,))

    def map(self, tasks: list[tuple]) -> list[ParticleResult]:
        if self.client is not None:
            futs = [self.client.submit(_dask_work, self._remote, t, pure=False) for t in tasks]
            return self.client.gather(futs)
        if self.pool is not None:
            return list(self.pool.map(_work, tasks))
        return [self.problem.evaluate(*t) for t in tasks]

    def close(self, cancel: bool = False) -> None:
        if self.pool is not None:
            self.pool.shutdown(wait=not cancel, cancel_futures=cancel)
            self.pool = None
        if self.client is not None:
            self.client.close()
            self.client = None


# --------------------------------------------------------------------------- driver
@dataclass
class OptimizeResult:
    """Result of `optimize_design` (like scipy's OptimizeResult)."""

    x: np.ndarray  # best parameters (file units)
    mech: Mechanism  # the best design
    objective: float
    f_design: float
    reachability: float
    singularity: float
    success: bool  # the best design passes
    status: int  # 0 converged, 1 iteration limit, 2 interrupted
    message: str
    iterations: int
    evaluations: int
    seconds: float
    history: list = field(default_factory=list)
    initial: dict = field(default_factory=dict)
    thresholds: Thresholds | None = None
    seed: int | None = None


def _pso_config(cfg: dict, iterations: int | None) -> PSOConfig:
    o = cfg["optimizer"]
    return PSOConfig(
        particles=int(o["particles"]), iterations=int(iterations or o["iterations"]),
        inertia=tuple(float(x) for x in o["inertia"]), inertia_iterations=int(o["inertia_iterations"]),
        c1=float(o["c1"]), c2=float(o["c2"]), learning_rate=float(o["learning_rate"]),
        gradient_probability=float(o["gradient_probability"]), gradient_step=float(o.get("gradient_step", 0.05)),
    )


def _rank(pso: PSO) -> tuple[bool, float]:
    """The swarm's best as (passes, F), for telling whether an iteration improved it."""
    i = pso.best_index()
    return bool(pso.best_feasible[i]), float(pso.best_f[i])


def _history_csv(rows: list[dict]) -> str:
    buf = _io.StringIO()
    if rows:
        w = csv.DictWriter(buf, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return buf.getvalue()


def optimize_design(
    mech: Mechanism,
    config: dict,
    *,
    workers: int | None = None,
    iterations: int | None = None,
    seed: int | None = None,
    run_dir: str | os.PathLike | None = None,
    resume: bool = False,
    executor: str = "local",
    scheduler: str | None = None,
    callback: Callable[[dict], None] | None = None,
) -> OptimizeResult:
    """Optimize ``mech``'s design parameters (see module docstring).

    ``callback(info)`` is called after every iteration with a dict (iteration,
    best objective and f_design with its parts, evaluations, seconds, eta).
    Ctrl-C (KeyboardInterrupt) stops after the last completed iteration and
    returns the best design so far with ``status = 2``.
    """
    t_start = time.perf_counter()
    if not mech.design:
        raise ValueError("the mechanism has no design parameters to optimize")
    o = config["optimizer"]
    seed = int(o["seed"] if seed is None else seed)
    n_workers = int(o["workers"] if workers is None else workers) or (os.cpu_count() or 1)
    th = design_thresholds(mech, config)
    problem = DesignProblem(mech, config, th)
    bounds = mech.parameter_bounds
    run_dir = Path(run_dir) if run_dir is not None else None
    ckpt = run_dir / CHECKPOINT if run_dir is not None else None

    history: list[dict] = []
    elapsed0 = 0.0
    if resume and ckpt is not None and ckpt.exists():
        saved = json.loads(ckpt.read_text())
        pso = PSO.from_state_dict(saved["pso"])
        warm = saved["warm"]
        history = saved["history"]
        initial = saved["initial"]
        best_info = saved["best"]
        stale = int(saved["stale"])
        elapsed0 = float(saved["seconds"])
        if saved.get("done"):
            pso.cfg.iterations = pso.iteration  # the saved run had converged: nothing left to do
    else:
        pso = PSO(bounds[:, 0], bounds[:, 1], mech.parameter_values, _pso_config(config, iterations), seed)
        warm = [None] * pso.cfg.particles
        initial = None
        best_info = None
        stale = 0
    if iterations is not None and not (resume and ckpt is not None and ckpt.exists() and saved.get("done")):
        pso.cfg.iterations = int(iterations)
    patience = int(o.get("patience", 5))
    tolerance = float(o.get("tolerance", 1e-3))
    ev_pool = _Evaluator(problem, n_workers if n_workers > 1 else 1, executor, scheduler)
    status, message = 1, "iteration limit reached"
    try:
        if initial is None:
            r0 = problem.evaluate(mech.parameter_values)
            initial = {"objective": r0.objective, "f_design": r0.f_design, "reachability": r0.reachability,
                       "singularity": r0.singularity, "passes": r0.passes,
                       "alpha_minus": th.alpha_minus, "reference_length": mech.reference_length}
        while pso.iteration < pso.cfg.iterations:
            t_it = time.perf_counter()
            X, want = pso.ask()
            tasks = [(X[i], warm[i], bool(want[i]), float(pso.best_f[i]), bool(pso.best_feasible[i]))
                     for i in range(len(X))]
            results = ev_pool.map(tasks)
            F = np.array([r.objective for r in results])
            G = np.array([r.gradient if r.gradient is not None else [np.nan] * X.shape[1] for r in results])
            passes = np.array([r.passes and not r.partial for r in results])
            prev_best = _rank(pso)
            pso.tell(F, G, passes)
            for i, r in enumerate(results):
                if r.warm is not None and not r.partial:
                    warm[i] = r.warm
            # the best design so far (full evaluations only can be best: partial ones lose by construction)
            i_best = best_of(F, passes)
            if best_info is None or better(F[i_best], passes[i_best], best_info["objective"], best_info["passes"]):
                r = results[i_best]
                best_info = {"x": X[i_best].tolist(), "objective": r.objective, "f_design": r.f_design,
                             "reachability": r.reachability, "singularity": r.singularity, "passes": r.passes}
            now = _rank(pso)
            improved = now[0] > prev_best[0] or (now[0] == prev_best[0]
                                                 and now[1] < prev_best[1] - tolerance * abs(prev_best[1]))
            stale = 0 if improved else stale + 1
            secs = elapsed0 + time.perf_counter() - t_start
            row = {"iteration": pso.iteration, "best_objective": best_info["objective"],
                   "best_f_design": best_info["f_design"], "best_reachability": best_info["reachability"],
                   "best_singularity": best_info["singularity"], "best_passes": best_info["passes"],
                   "evaluations": pso.evaluations, "rejected_early": int(sum(r.partial for r in results)),
                   "gradient_steps": int(want.sum()), "iteration_seconds": round(time.perf_counter() - t_it, 3),
                   "seconds": round(secs, 3)}
            row.update({f"p_{d.name}": float(x) for d, x in zip(mech.design, best_info["x"])})
            history.append(row)
            done = best_info["passes"] and stale >= patience
            if ckpt is not None:
                write_atomic(run_dir / HISTORY, _history_csv(history))
                write_atomic(ckpt, json.dumps({
                    "version": 1, "name": mech.name, "source": mech.source, "seed": seed, "pso": pso.state_dict(),
                    "warm": warm, "history": history, "initial": initial, "best": best_info, "stale": stale,
                    "seconds": secs, "done": done,
                }))
            if callback is not None:
                per_it = secs / max(1, len(history))
                callback({**row, "iterations": pso.cfg.iterations,
                          "eta": per_it * (pso.cfg.iterations - pso.iteration),
                          "evaluations_per_second": pso.evaluations / max(secs, 1e-9)})
            if done:
                status, message = 0, (f"the best design passes and has not improved for {patience} iterations")
                break
    except KeyboardInterrupt:
        ev_pool.close(cancel=True)
        status, message = 2, "interrupted"
    finally:
        ev_pool.close()
    if best_info is None:  # interrupted before the first iteration finished
        best_info = {"x": mech.parameter_values.tolist(), **{k: initial[k] for k in
                     ("objective", "f_design", "reachability", "singularity", "passes")}} if initial else {
            "x": mech.parameter_values.tolist(), "objective": np.inf, "f_design": np.inf, "reachability": np.inf,
            "singularity": np.inf, "passes": False}
    x = np.array(best_info["x"], dtype=float)
    from dataclasses import replace

    best = replace(mech.with_parameters(x), reference_length_given=True, alpha_minus=th.alpha_minus)
    return OptimizeResult(
        x=x, mech=best, objective=float(best_info["objective"]), f_design=float(best_info["f_design"]),
        reachability=float(best_info["reachability"]), singularity=float(best_info["singularity"]),
        success=bool(best_info["passes"]), status=status, message=message, iterations=pso.iteration,
        evaluations=pso.evaluations, seconds=elapsed0 + time.perf_counter() - t_start, history=history,
        initial=initial or {}, thresholds=th, seed=seed,
    )


__all__ += ["DesignEvaluation"]
