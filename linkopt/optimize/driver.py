r"""The design optimization driver (paper §V): PSO with partial-gradient steps on F(p) of (O1).

F(p) = f_design(p) + μ · ½ ‖(p − p0) / w‖² and its partial gradient (O2) are
`linkopt.optimize.problem`'s; this module runs the swarm on them.

`linkopt.optimize.pso` moves 20 particles as in the paper (inertia 0.9 → 0.4 over 100
iterations, c1 = c2 = 2, learning rate 1, a gradient step instead of the PSO step
with probability 1/2). Particles are evaluated in parallel (`linkopt.optimize.executors`);
every random draw is made here, in a fixed order, so one seed gives the same run
whatever the number of workers. Positions X are (particles, |p|), objectives F (particles,),
gradients G (particles, |p|) (NaN rows where none was asked for or it is not finite).

Passing first: a design that passes beats any that fails, whatever their F
(feasibility first, Deb 2000, in `linkopt.optimize.pso`); passing designs compare by F,
which is then the regularizer alone. Of two failing designs, the one that reaches more
targets ranks first (its violation U, the number of unreached targets, `problem` (O3)), then the
lower F: the optimizer never buys singularity margin with reach. Without this, F's minimizer sits where
the regularizer's pull balances a small leftover f_design, just short of passing, whenever the initial
design fails (the paper stops "with f_design ≃ 0 and a sufficiently low regularizer value": the same
order of priorities).

Stopping: when the best design passes (every target reached, no adversarial
sample within α−) and F has not improved (fallen by more than the fraction
``tolerance``) for ``patience`` iterations, or after
``iterations``. A checkpoint (`linkopt.optimize.run`) after each iteration
lets `optimize_design(..., resume=True)` continue with the same result as an
uninterrupted run.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable

import numpy as np

from ..analysis import Certificate, CopyJudge, Thresholds, certify, design_thresholds
from ..errors import ParameterError
from ..jit import is_interrupt
from ..model import Mechanism
from ..runconfig import RunConfig
from .checkpoint import FORMAT, check_resume, load_checkpoint, problem_record
from .executors import Evaluator, ExecutorLost
from .pool import WorkerPool
from .problem import DesignProblem, ParticleResult
from .robust import design_problem, nominal_passes
from .pso import PSO, PSOConfig, best_of, better
from .run import CHECKPOINT, write_run_files

__all__ = ["OptimizeResult", "optimize_design", "CONVERGED", "ITERATION_LIMIT", "INTERRUPTED", "EXECUTOR_LOST"]

#: `OptimizeResult.status`: the best design passes and stopped improving (patience)
CONVERGED = 0
#: the iteration limit was reached
ITERATION_LIMIT = 1
#: Ctrl-C or SIGTERM: the best design of the completed iterations; the checkpoint of the last one is kept
INTERRUPTED = 2
#: the Dask scheduler or a worker process went away: as INTERRUPTED, and the message names the lost iteration
EXECUTOR_LOST = 3

_NONE = 2 ** 31  # a violation of a best that does not exist yet


@dataclass
class OptimizeResult:
    """Result of `optimize_design` (like scipy's OptimizeResult)."""

    x: np.ndarray  # best parameters (file units)
    mech: Mechanism  # the best design
    objective: float
    f_design: float
    parts: dict  # each term's share of the best design's f_design, by name
    success: bool  # the best design passes
    # CONVERGED, ITERATION_LIMIT, INTERRUPTED or EXECUTOR_LOST (with the last two, the best design of the
    # completed iterations; the checkpoint of the last one is kept: resume=True continues it)
    status: int
    message: str
    iterations: int
    evaluations: int
    seconds: float
    history: list = field(default_factory=list)
    initial: dict = field(default_factory=dict)
    thresholds: Thresholds | None = None
    seed: int | None = None
    #: a design with a tolerance: the best design's certificate (None if it fails nominally or the run was
    #: interrupted); ``success`` then also needs it to hold
    certificate: Certificate | None = None
    #: the best design's flat record (`linkopt.optimize.design_record`: its parts, the ranking terms'
    #: violations such as ``unreached``, the terms' facts such as ``singular`` and ``edge``)
    best: dict = field(default_factory=dict)
    #: the objective's terms
    terms: tuple = ()
    #: the best design passes linkopt check (nominally: every term passes)
    nominal: bool = False
    #: a design with a tolerance whose certificate was started and interrupted (Ctrl-C, SIGTERM)
    certificate_interrupted: bool = False


@dataclass
class _Run:
    """The state of a run, as saved in its checkpoint."""

    pso: PSO
    warm: list  # per particle: IK motor values per target, or None
    history: list[dict]
    initial: dict | None  # the initial design's F and parts
    best: dict | None  # the best design so far: x and its F and parts
    stale: int  # iterations since the swarm's best last improved
    elapsed0: float  # seconds spent before this (resumed) call
    seed: int = 0
    converged: bool = False  # the saved run had stopped by patience
    record: dict = field(default_factory=dict)  # the problem (`problem_record`), saved with the state


def _pso_config(cfg: RunConfig, iterations: int | None) -> PSOConfig:
    o = cfg.optimizer
    return PSOConfig(
        particles=int(o.particles), iterations=int(iterations or o.iterations),
        inertia=tuple(float(x) for x in o.inertia), inertia_iterations=int(o.inertia_iterations),
        c1=float(o.c1), c2=float(o.c2), learning_rate=float(o.learning_rate),
        gradient_probability=float(o.gradient_probability), gradient_step=float(o.gradient_step),
        init_spread=float(o.init_spread),
    )


def _rank(pso: PSO) -> tuple[bool, tuple, float]:
    """The swarm's best as (passes, V, F), for telling whether an iteration improved it."""
    i = pso.best_index()
    return bool(pso.best_feasible[i]), tuple(float(x) for x in pso.best_violation[i]), float(pso.best_f[i])


def _violation(problem: DesignProblem, record: dict) -> tuple:
    """A record's violations (O3), in the ranking terms' order."""
    return tuple(record[t.violation] for t in problem.ranking)


def _start(mech: Mechanism, config: RunConfig, seed: int | None, iterations: int | None, ckpt: Path | None,
           terms: tuple[str, ...]) -> _Run:
    """A new run, or the one saved in ``ckpt`` (None: start anew), checked to be the same problem
    (`linkopt.optimize.checkpoint`: mechanism, configuration, seed; a new iteration limit is kept)."""
    if ckpt is not None and ckpt.exists():
        saved = load_checkpoint(ckpt)
        seed, limit = check_resume(saved, mech, config, seed, iterations, ckpt, terms)
        run = _Run(PSO.from_state_dict(saved["pso"]), saved["warm"], saved["history"], saved["initial"],
                   saved["best"], int(saved["stale"]), float(saved["seconds"]), seed, converged=saved["done"])
    else:
        seed = _valid_seed(config.optimizer.seed if seed is None else seed)
        bounds = mech.parameter_bounds
        pso = PSO(bounds[:, 0], bounds[:, 1], mech.parameter_values, _pso_config(config, iterations), int(seed))
        run = _Run(pso, [None] * pso.cfg.particles, [], None, None, 0, 0.0, int(seed))
        limit = pso.cfg.iterations
    # a converged run has nothing left to do (patience does not depend on the limit)
    run.pso.cfg.iterations = run.pso.iteration if run.converged else int(limit)
    run.record = problem_record(mech, config, run.seed, run.pso.cfg.particles, int(limit), terms)
    return run


def _valid_seed(seed) -> int:
    """``seed`` as numpy takes it (a non-negative integer), else `ParameterError`."""
    try:
        ok = not isinstance(seed, bool) and int(seed) == seed and int(seed) >= 0
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok:
        raise ParameterError("seed", "expected a non-negative integer")
    return int(seed)


def _stop_reason(run: _Run, patience: int) -> tuple[int, str]:
    """The status and message of a run that is not interrupted, before its loop."""
    if run.converged:
        return CONVERGED, _converged(patience)
    return ITERATION_LIMIT, "iteration limit reached"


def _converged(patience: int) -> str:
    return f"the best design passes and has not improved for {patience} iteration{'' if patience == 1 else 's'}"


def _initial(problem: DesignProblem, th: Thresholds) -> dict:
    r0 = problem.evaluate(problem.mech.parameter_values)
    return {**problem.record(r0), "targets": problem.n_targets, "alpha_minus": th.alpha_minus,
            "reference_length": problem.mech.reference_length}


def _step(run: _Run, problem: DesignProblem, ev_pool: Evaluator, tolerance: float) \
        -> tuple[np.ndarray, list[ParticleResult]]:
    """One PSO iteration: evaluate the swarm, tell the PSO, update warm starts, best and staleness."""
    pso = run.pso
    X, want = pso.ask()
    tasks = [(X[i], run.warm[i], bool(want[i]), float(pso.best_f[i]), bool(pso.best_feasible[i]),
              tuple(float(v) for v in pso.best_violation[i])) for i in range(len(X))]
    results = ev_pool.map(tasks)
    F = np.array([r.objective for r in results])
    G = np.array([r.gradient if r.gradient is not None else [np.nan] * X.shape[1] for r in results])
    passes = np.array([r.passes and not r.partial for r in results])
    U = np.array([r.violation if r.violation else (0.0,) for r in results], dtype=float)
    prev_best = _rank(pso)
    pso.tell(F, G, passes, U)
    for i, r in enumerate(results):
        # a partial result carries the warm start it was given (rejected at its first target) or its nominal's (RB3)
        if r.warm is not None:
            run.warm[i] = r.warm
    # the best design so far (full evaluations only can be best: partial ones lose by construction)
    i_best = best_of(F, passes, U)
    if run.best is None or better(F[i_best], passes[i_best], run.best["objective"], run.best["passes"],
                                  U[i_best], _violation(problem, run.best) or (0.0,)):
        run.best = {"x": X[i_best].tolist(), **problem.record(results[i_best])}
    now = _rank(pso)
    improved = now[0] > prev_best[0] or (now[0] == prev_best[0] and now[1] < prev_best[1]) or (
        now[:2] == prev_best[:2] and now[2] < prev_best[2] - tolerance * abs(prev_best[2]))
    run.stale = 0 if improved else run.stale + 1
    return want, results


def _history_row(run: _Run, problem: DesignProblem, want, results, secs: float, t_it: float) -> dict:
    b, mech = run.best, problem.mech
    row = {"iteration": run.pso.iteration, "best_objective": b["objective"], "best_f_design": b["f_design"],
           **{f"best_{t.name}": b[t.name] for t in problem.terms}, "best_passes": b["passes"],
           **{f"best_{t.violation}": b[t.violation] for t in problem.ranking},
           "evaluations": run.pso.evaluations, "rejected_early": int(sum(r.partial for r in results)),
           "gradient_steps": int(want.sum()), "iteration_seconds": round(time.perf_counter() - t_it, 3),
           "seconds": round(secs, 3)}
    row.update({f"p_{d.name}": float(x) for d, x in zip(mech.design, b["x"])})
    return row


def _info(run: _Run, row: dict, secs: float, patience: int, n_targets: int) -> dict:
    """The callback's dict of an iteration (`optimize_design`): its history row and the ETAs."""
    per_it = secs / max(1, len(run.history))
    left = run.pso.cfg.iterations - run.pso.iteration
    return {**row, "iterations": run.pso.cfg.iterations, "targets": n_targets, "eta": per_it * left,
            "evaluations_per_second": run.pso.evaluations / max(secs, 1e-9),
            "passes": bool(run.best["passes"]), "stale": run.stale, "patience": patience,
            "eta_patience": per_it * min(left, max(0, patience - run.stale)) if run.best["passes"] else None}


def _checkpoint(run: _Run, mech: Mechanism, seed: int, secs: float, done: bool) -> dict:
    return {"version": FORMAT, "name": mech.name, "source": mech.source, **run.record, "seed": seed,
            "pso": run.pso.state_dict(),
            "warm": run.warm, "history": run.history, "initial": run.initial, "best": run.best, "stale": run.stale,
            "seconds": secs, "done": done}


def _result(problem: DesignProblem, run: _Run, th: Thresholds, status: int, message: str, seed: int,
            seconds: float) -> OptimizeResult:
    mech, best_info, initial = problem.mech, run.best, run.initial
    if best_info is None:  # interrupted before the first iteration finished
        keep = ("targets", "alpha_minus", "reference_length")
        best_info = {"x": mech.parameter_values.tolist(), **{k: v for k, v in initial.items() if k not in keep}} \
            if initial else {"x": mech.parameter_values.tolist(), "objective": np.inf, "f_design": np.inf,
                             **{t.name: np.inf for t in problem.terms}, "passes": False,
                             **{t.violation: _NONE for t in problem.ranking}}
    x = np.array(best_info["x"], dtype=float)
    best = replace(mech.with_parameters(x), reference_length_given=True, alpha_minus=th.alpha_minus)
    return OptimizeResult(
        x=x, mech=best, objective=float(best_info["objective"]), f_design=float(best_info["f_design"]),
        parts={t.name: float(best_info[t.name]) for t in problem.terms},
        success=bool(best_info["passes"]), status=status, message=message, iterations=run.pso.iteration,
        evaluations=run.pso.evaluations, seconds=seconds, history=run.history,
        initial=initial or {}, thresholds=th, seed=seed, best={k: v for k, v in best_info.items() if k != "x"},
        terms=problem.terms,
    )


def optimize_design(
    mech: Mechanism,
    config: RunConfig,
    *,
    workers: int | None = None,
    iterations: int | None = None, seed: int | None = None,
    run_dir: str | os.PathLike | None = None,
    resume: bool = False, executor: str = "local",
    scheduler: str | None = None,
    callback: Callable[[dict], None] | None = None,
    on_certify: Callable[[int], None] | None = None,
    certify_progress: Callable[[int, int, str], None] | None = None,
    pool: WorkerPool | None = None,
) -> OptimizeResult:
    """Optimize ``mech``'s design parameters (see module docstring).

    ``callback(info)`` is called after every iteration with a dict (iteration,
    best objective and f_design with its parts, evaluations, seconds; ``best_unreached``: the
    best design's targets out of reach, U of (O3), of ``targets`` in all; ``eta``: the seconds left
    if the run goes to its iteration limit; ``passes``: the best design passes; ``stale``: the
    iterations since the best last improved, ``patience`` the limit of those; ``eta_patience``:
    once the best passes, the seconds left if it does not improve again, else None).
    A design with a tolerance: its best design is then certified (`linkopt.analysis.certify`,
    ``on_certify(trials)`` called first, ``certify_progress(done, total, stage)`` told the copies judged)
    into ``certificate``, and ``success`` needs it to hold.
    Ctrl-C (KeyboardInterrupt) stops after the last completed iteration and
    returns the best design so far with ``status = 2``; the worker processes are killed
    at once (a second Ctrl-C while they stop changes nothing). A lost executor (the Dask
    scheduler, a worker process killed from outside) returns the same with ``status = 3``
    and a message naming the iteration that was lost. ``pool``: a caller's `WorkerPool`, the run's, left open
    for the caller's next runs (`linkopt.bench.table_one`), killed only by an interrupt (it restarts when used).
    """
    t_start = time.perf_counter()
    if not mech.design:
        raise ValueError("the mechanism has no design parameters to optimize")
    o = config.optimizer
    n_workers = int(o.workers if workers is None else workers) or (os.cpu_count() or 1)
    th = design_thresholds(mech, config)
    problem = design_problem(mech, config, th)
    run_dir = Path(run_dir) if run_dir is not None else None
    ckpt = run_dir / CHECKPOINT if run_dir is not None else None
    run = _start(mech, config, seed, iterations, ckpt if resume else None, tuple(t.name for t in problem.terms))
    seed = run.seed
    patience, tolerance = int(o.patience), float(o.tolerance)
    given = pool if executor == "local" and scheduler is None else None
    pool = given or (WorkerPool(n_workers) if executor == "local" and scheduler is None and n_workers > 1 else None)
    ev_pool = None if pool else Evaluator(problem, n_workers, executor, scheduler)  # pool: the run's, if it pays
    status, message = _stop_reason(run, patience)
    stop = True  # kill the workers, unless the loop ends by itself
    try:
        if run.initial is None:
            run.initial = _initial(problem, th)
        if ev_pool is None:  # its first task, evaluated here and timed, says whether the pool pays
            ev_pool = Evaluator(problem, 1, pool=pool, expected=_tasks_left(run, config, mech.tolerance is not None))
        while run.pso.iteration < run.pso.cfg.iterations:
            t_it = time.perf_counter()
            want, results = _step(run, problem, ev_pool, tolerance)
            secs = run.elapsed0 + time.perf_counter() - t_start
            row = _history_row(run, problem, want, results, secs, t_it)
            run.history.append(row)
            done = run.best["passes"] and run.stale >= patience
            if run_dir is not None:
                write_run_files(run_dir, run.history, _checkpoint(run, mech, seed, secs, done))
            if callback is not None:
                callback(_info(run, row, secs, patience, problem.n_targets))
            if done:
                status, message = CONVERGED, _converged(patience)
                break
        stop = False
    except (KeyboardInterrupt, SystemError) as e:  # SystemError: a Ctrl-C inside a compiled call
        status, message = _interrupted(e)
    except ExecutorLost as e:
        status, message = EXECUTOR_LOST, e.at_iteration(run.pso.iteration + 1)
    finally:
        for open_ in (ev_pool, pool if stop else None):  # the pool stays open for the certificate
            if open_ is not None:
                _close(open_, stop)
    res = _result(problem, run, th, status, message, seed, run.elapsed0 + time.perf_counter() - t_start)
    return _certified(res, mech, config, n_workers, (on_certify, certify_progress), pool, None if ev_pool is None
                      else ev_pool.seconds, lambda: run.elapsed0 + time.perf_counter() - t_start, given is not None)


def _certified(res: OptimizeResult, mech: Mechanism, config: RunConfig, n_workers: int, hooks: tuple, pool: WorkerPool
               | None, seconds: float | None, clock: Callable[[], float], keep: bool = False) -> OptimizeResult:
    """``res`` with its best design certified (a design with a tolerance that passes nominally: `_certify_result`,
    in the run's pool, ``seconds`` an evaluation), then the pool closed (``keep``: left open unless interrupted)."""
    res.nominal = nominal_passes(res.objective, res.success, config) if mech.tolerance is not None else res.success
    try:
        if mech.tolerance is not None:
            if res.status in (CONVERGED, ITERATION_LIMIT) and res.nominal:  # fails nominally: nothing to certify
                _certify_result(res, config, n_workers, *hooks, pool, seconds)
                res.seconds = clock()
            res.success = bool(res.certificate is not None and res.certificate.ok)  # not certified: not a pass
    finally:
        if pool is not None and not (keep and res.status != INTERRUPTED):
            _close(pool, res.status == INTERRUPTED)
    return res


def _tasks_left(run: _Run, config: RunConfig, certified: bool) -> int:
    """The evaluations the run may still make: its iterations left, then its certificate's copies at the
    tolerance and at each margin level (at most: patience and the bisection may stop either earlier)."""
    rc = config.robustness
    cert = int(rc.trials) * (1 + int(rc.margin_steps)) if certified else 0
    return (run.pso.cfg.iterations - run.pso.iteration) * run.pso.cfg.particles + cert


def _interrupted(e: BaseException) -> tuple[int, str]:
    """(status, message) of a Ctrl-C (`linkopt.jit.is_interrupt`); any other error goes on."""
    if not is_interrupt(e):
        raise e
    return INTERRUPTED, "interrupted"


def _certify_result(res: OptimizeResult, config: RunConfig, n_workers: int, on_certify, progress=None,
                    shared: WorkerPool | None = None, seconds: float | None = None) -> None:
    """The best design's certificate (`linkopt.analysis.certify`) into ``res``; success needs it to hold
    and the nominal design to pass. Ctrl-C meanwhile: status 2, no certificate."""
    best = res.mech
    trials = int(config.robustness.trials)
    if on_certify is not None:
        on_certify(trials)
    rc = config.robustness
    pool, stop = None, True
    try:
        judge = CopyJudge.of(best, config, res.thresholds)  # warm-started from the best design's samples
        pool = (Evaluator(judge, 1, pool=shared, expected=trials * (1 + int(rc.margin_steps)), task_seconds=seconds)
                if shared is not None else Evaluator(judge, max(1, min(n_workers, trials))))
        res.certificate = certify(best, config, thresholds=res.thresholds, judge=judge, mapper=pool.map,
                                  batch=8 * max(1, n_workers), progress=progress)  # levels stop at their deciding
        # copy whatever the batch (`linkopt.analysis.levels`, capped at 11 of 200 at 95 %): larger = fewer waits
        stop = False
    except (KeyboardInterrupt, SystemError) as e:
        if not is_interrupt(e):
            raise
        res.status, res.message = INTERRUPTED, "interrupted while certifying the best design at its tolerance"
        res.certificate_interrupted = True
    finally:
        if pool is not None:
            _close(pool, stop)
    res.success = bool(res.certificate is not None and res.certificate.ok)


def _close(ev_pool: Evaluator, cancel: bool) -> None:
    """Stop the evaluator (``cancel``: kill its workers at once); a Ctrl-C meanwhile only makes it quicker."""
    try:
        ev_pool.close(cancel=cancel)
    except KeyboardInterrupt:
        ev_pool.close(cancel=True)
