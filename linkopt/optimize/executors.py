"""Where particles are evaluated: serially, in local worker processes (``spawn``), or on Dask.

The problem is sent once per worker (the pool's initializer, or Dask's ``scatter``);
each task is one particle's ``DesignProblem.evaluate`` arguments. Every random draw
is made by the driver, in a fixed order, and a particle's evaluation depends only on
its position and its own previous samples (the warm start), so one seed gives the
same run whatever the executor and the number of workers.
"""

from __future__ import annotations

import concurrent.futures  # its .process (the pool, ≈5 ms to import) loads on first use, not at start-up
import signal
from multiprocessing import get_context

from ..errors import ParameterError
from .problem import DesignProblem, ParticleResult

__all__ = ["EXECUTORS", "Evaluator", "check_executor"]

#: the executors `Evaluator` knows
EXECUTORS = ("local", "dask")

_PROBLEM: DesignProblem | None = None


def check_executor(executor: str) -> None:
    """``executor`` must be one of `EXECUTORS` (``ParameterError("executor", ...)`` otherwise)."""
    if executor not in EXECUTORS:
        raise ParameterError("executor", f"unknown executor {executor!r}; expected local or dask")


def _init_worker(problem: DesignProblem) -> None:
    global _PROBLEM
    _PROBLEM = problem
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle


def _work(args) -> ParticleResult:
    return _PROBLEM.evaluate(*args)


def _dask_work(problem, args) -> ParticleResult:
    return problem.evaluate(*args)


class Evaluator:
    """Evaluates a batch of particles serially, in local processes or on Dask."""

    def __init__(self, problem: DesignProblem, workers: int, executor: str = "local", scheduler: str | None = None):
        self.problem = problem
        self.pool: concurrent.futures.Executor | None = None
        self.client = None
        if executor == "dask" or scheduler:
            # optional extra linkopt[dask], heavy: imported only when asked for
            from distributed import Client

            self.client = Client(scheduler) if scheduler else Client(processes=True, n_workers=max(1, workers))
            self._remote = self.client.scatter(problem, broadcast=True)
        elif workers > 1:
            self.pool = concurrent.futures.ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn"),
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
