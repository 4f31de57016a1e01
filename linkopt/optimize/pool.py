r"""One pool of local worker processes per run, started only when the work pays for its start-up.

    in-process:  T₁ ≈ W                     a pool of n workers:  Tₙ ≈ S + W / n          (W1)
    start the pool when Tₙ < T₁, i.e. W > S · n / (n − 1); once started it serves every later phase

W: the serial seconds of the work left (the tasks expected × the seconds of one, timed on the first
task: `linkopt.optimize.Evaluator`), S: a worker's start-up (spawn, imports, unpickling the problem,
loading the cached kernels: `START_SECONDS`), n: the workers (at most the cores, and the tasks of a
batch). The machine's other load is not guessed at: on busy cores a pool that pays on free ones is slower.

The workers are problem-agnostic: a task carries its problem's key and pickled bytes, and a worker
unpickles a problem the first time it meets its key (the swarm's `DesignProblem`, then the certificate's
`linkopt.analysis.CopyJudge`, in the same processes). A spawned worker imports only what evaluation
needs: the console script's module (the CLI: typer, rich) is not re-imported there (`_without_cli_main`).

The workers belong to the process that started them: they start with SIGINT and SIGTERM blocked (a
Ctrl-C is the parent's to handle, even while a worker is still starting), exit by themselves within a
second when that process is gone (``kill -9``: no orphans), and an interrupted run kills them at once.
"""

from __future__ import annotations

import concurrent.futures  # its .process (the pool, ≈5 ms to import) loads on first use, not at start-up
import itertools
import os
import pickle
import signal
import sys
import threading
import time
from contextlib import contextmanager, suppress
from multiprocessing import get_context
from typing import Callable, Iterator

__all__ = ["WorkerPool", "START_SECONDS", "stops_blocked", "stops_deferred"]

#: S of (W1): seconds from a worker's spawn to its first result, beyond the evaluation itself (measured:
#: 2.4 s for two workers starting at once on a 2-core machine with other work running); the environment's
#: ``LINKOPT_WORKER_START`` (seconds) replaces it, for a machine that starts processes faster or slower
START_SECONDS = 2.5

_POLL = 0.5  # seconds between a worker's checks that its parent is alive
_STOPS = {signal.SIGINT, signal.SIGTERM}
_KEYS = itertools.count(1)
_PROBLEMS: dict[int, object] = {}  # in a worker: the problems met so far, by key (the latest two)


def _watch_parent(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(_POLL)
    os._exit(1)  # the parent is gone (kill -9): no orphan


def _init_worker(parent: int) -> None:
    # started with SIGINT/SIGTERM blocked (`stops_blocked`); ignored too, should anything unblock them
    for s in _STOPS:
        signal.signal(s, signal.SIG_IGN)
    threading.Thread(target=_watch_parent, args=(parent,), name="linkopt-parent-watch", daemon=True).start()


def _work(key: int, blob: bytes, args: tuple):
    problem = _PROBLEMS.get(key)
    if problem is None:
        while len(_PROBLEMS) > 1:  # a run has two problems at most (the swarm's, the certificate's)
            _PROBLEMS.pop(next(iter(_PROBLEMS)))
        problem = _PROBLEMS[key] = pickle.loads(blob)
    return problem.evaluate(*args)


@contextmanager
def stops_blocked() -> Iterator[None]:
    """SIGINT and SIGTERM held back (not lost) in this thread; the processes it starts inherit the mask."""
    old = signal.pthread_sigmask(signal.SIG_BLOCK, _STOPS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


@contextmanager
def stops_deferred() -> Iterator[None]:
    """SIGINT and SIGTERM recorded, then handled as usual once the block is done (main thread only;
    the signal mask alone does not hold back a signal the kernel gives to another thread)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    got: list[int] = []
    old = {s: signal.signal(s, lambda signum, frame: got.append(signum)) for s in _STOPS}
    try:
        yield
    finally:
        for s, handler in old.items():
            signal.signal(s, signal.SIG_DFL if handler is None else handler)
        for s in dict.fromkeys(got):
            signal.raise_signal(s)


@contextmanager
def _without_cli_main() -> Iterator[None]:
    """While workers are spawned: a spawned process re-imports the parent's main script (as ``__mp_main__``)
    so that what it defines can be unpickled; linkopt's console script defines nothing a worker needs and
    would bring the whole command line (typer, rich), so its path is hidden from multiprocessing then. Any
    other main script (a user's program, which may define a term the problem pickles) is left alone."""
    main = sys.modules.get("__main__")
    runs_cli = (main is not None and getattr(main, "__spec__", None) is None and "__file__" in vars(main)
                and getattr(getattr(main, "main", None), "__module__", "") == "linkopt.cli.app")
    if not runs_cli:
        yield
        return
    path = main.__file__
    del main.__file__
    try:
        yield
    finally:
        main.__file__ = path


def _start_seconds() -> float:
    """S of (W1): ``LINKOPT_WORKER_START`` if it is a number ≥ 0, else `START_SECONDS`."""
    try:
        given = float(os.environ.get("LINKOPT_WORKER_START", ""))
    except ValueError:
        return START_SECONDS
    return given if given >= 0 else START_SECONDS  # NaN and negatives: the default


def _kill_workers(pool: concurrent.futures.ProcessPoolExecutor) -> None:
    kill = getattr(pool, "kill_workers", None)  # Python 3.14
    if kill is not None:
        kill()
        return
    for p in list((getattr(pool, "_processes", None) or {}).values()):
        with suppress(Exception):
            p.kill()


class WorkerPool:
    """Up to ``workers`` local processes (``spawn``), started by the first `map` that is given them; one per
    run, shared by its phases (module docstring). `pays` says whether work of so many serial seconds is
    worth starting it (W1)."""

    def __init__(self, workers: int, start_seconds: float | None = None):
        self.workers = max(1, int(workers))
        self.start_seconds = _start_seconds() if start_seconds is None else float(start_seconds)
        self._pool: concurrent.futures.ProcessPoolExecutor | None = None

    @property
    def started(self) -> bool:
        return self._pool is not None

    @property
    def executor(self) -> concurrent.futures.ProcessPoolExecutor | None:
        """The process pool, once started."""
        return self._pool

    def pays(self, work_seconds: float, tasks: int) -> bool:
        """Whether ``tasks`` tasks of ``work_seconds`` serial seconds in all go faster here than in-process:
        (W1) before the pool is started; once started, whenever two or more tasks can run side by side."""
        n = min(self.workers, int(tasks), os.cpu_count() or 1)
        if n < 2:
            return False
        if self.started:
            return True
        return self.start_seconds + work_seconds / n < work_seconds

    @staticmethod
    def problem_key(problem) -> tuple[int, bytes]:
        """(a key, the pickled bytes) by which `map` sends ``problem`` to the workers (once per worker)."""
        return next(_KEYS), pickle.dumps(problem, protocol=pickle.HIGHEST_PROTOCOL)

    def map(self, sent: tuple[int, bytes], tasks: list[tuple], done: Callable[[int], None] | None = None) -> list:
        """The results of ``problem.evaluate(*task)`` for each task, in order (``sent``: `problem_key`'s);
        ``done(k)`` told as tasks finish. `concurrent.futures.BrokenExecutor` if a worker was killed."""
        key, blob = sent
        if self._pool is None:
            self._pool = concurrent.futures.ProcessPoolExecutor(
                max_workers=self.workers, mp_context=get_context("spawn"), initializer=_init_worker,
                initargs=(os.getpid(),))
        # submit, not pool.map: an interrupted map cancels its futures, and a cancelled future
        # breaks the pool's shutdown (InvalidStateError: CANCELLED) once the workers are killed;
        # submit starts the worker processes: they inherit the blocked signals
        with stops_blocked(), stops_deferred(), _without_cli_main():
            futs = [self._pool.submit(_work, key, blob, t) for t in tasks]
        if done is not None:
            for k, _ in enumerate(concurrent.futures.as_completed(futs), 1):
                done(k)
        return [f.result() for f in futs]

    def close(self, cancel: bool = False) -> None:
        """Stop the workers: after their current tasks, or (``cancel``) at once, killing them."""
        with stops_deferred():
            if self._pool is not None:
                pool, self._pool = self._pool, None
                if cancel:
                    _kill_workers(pool)
                pool.shutdown(wait=True)
