"""Where particles are evaluated: serially, in local worker processes (``spawn``), or on Dask.

The problem is sent once per worker (its pickled bytes, unpickled by a worker the first time it meets
them: `linkopt.optimize.pool`, or Dask's ``scatter``); each task is one particle's
``DesignProblem.evaluate`` arguments. Local workers are a `WorkerPool`: the run's one pool, shared by
the swarm and the certificate, or the evaluator's own. Every random draw
is made by the driver, in a fixed order, and a particle's evaluation depends only on
its position and its own previous samples (the warm start), so one seed gives the
same run whatever the executor and the number of workers.

Local workers belong to the process that started them (`linkopt.optimize.pool`: started with
SIGINT and SIGTERM blocked, gone within a second of their parent, killed at once when a run is
interrupted). A lost executor (the Dask scheduler gone, a worker
process killed from outside) raises `ExecutorLost`, so the driver can keep the best design.
"""

from __future__ import annotations

import concurrent.futures  # its .process (the pool, ≈5 ms to import) loads on first use, not at start-up
import logging
import socket
import struct
import time
from contextlib import suppress
from typing import Callable

from ..errors import ParameterError
from .pool import WorkerPool, stops_deferred
from .problem import DesignProblem, ParticleResult

__all__ = ["EXECUTORS", "SCHEDULER_SCHEMES", "CONNECT_TIMEOUT", "PROBE_TIMEOUT", "ExecutorLost", "Evaluator",
           "check_executor"]

#: the executors `Evaluator` knows
EXECUTORS = ("local", "dask")

#: the address schemes of Dask's communication backends
SCHEDULER_SCHEMES = ("tcp", "tls", "inproc", "ucx", "ws", "wss")

#: seconds to wait for a Dask scheduler to answer
CONNECT_TIMEOUT = 5.0
#: seconds the check before any work waits for a scheduler's greeting (connect included)
PROBE_TIMEOUT = 3.0
_MAX_GREETING = 1 << 16  # bytes: a handshake is about 60

_DASK_LOG = logging.getLogger("distributed")


def _quiet_dask(record: logging.LogRecord) -> bool:
    return record.levelno >= logging.CRITICAL


class ExecutorLost(Exception):
    """The executor went away mid-run (``what``: "the Dask scheduler" or "a worker process")."""

    def __init__(self, what: str, cause: BaseException, hint: str = ""):
        self.what = what
        self.cause = type(cause).__name__
        self.hint = hint  # what most often causes it, where that is known ("" or "; …")
        super().__init__(f"lost {what} ({self.cause}: {cause}){hint}")

    def at_iteration(self, iteration: int) -> str:
        """The run's message: what was lost, when, why (the exception's type) and the likely cause."""
        return f"lost {self.what} at iteration {iteration} ({self.cause}){self.hint}"


#: workers that die before any of them has answered: most often a script re-run by each spawned worker
UNGUARDED_SCRIPT = ("; the workers ended before any answered: a script that starts worker processes must guard "
                    "its top level with `if __name__ == \"__main__\":` (each spawned worker imports it again), "
                    "or evaluate with workers=1")


def check_executor(executor: str, scheduler: str | None = None) -> None:
    """Before any work: ``executor`` is one of `EXECUTORS`; Dask (asked for, or implied by a
    ``scheduler`` address) is installed; the address is well formed (``SCHEME://HOST:PORT``,
    a scheme of `SCHEDULER_SCHEMES`) and, for a TCP-based scheme, something listens there and, for
    ``tcp://``, greets like a Dask scheduler (all within `PROBE_TIMEOUT`).
    ``ParameterError("executor" | "scheduler", ...)`` otherwise."""
    if executor not in EXECUTORS:
        raise ParameterError("executor", f"unknown executor {executor!r}; expected local or dask")
    if executor == "dask" or scheduler is not None:
        try:
            import distributed  # noqa: F401  (the optional extra linkopt[dask])
        except ImportError:
            raise ParameterError("executor" if executor == "dask" else "scheduler",
                                 "dask needs the dask extra: pip install 'linkopt[dask]'") from None
    if scheduler is not None:
        _probe(*_parse_address(scheduler))


def _parse_address(address: str) -> tuple[str, str, str, int | None]:
    """``(address, scheme, host, port)`` of a scheduler address (``HOST:PORT`` is ``tcp://HOST:PORT``)."""
    text = address.strip()
    if not text:
        raise ParameterError("scheduler", "empty address; give the scheduler's, e.g. tcp://127.0.0.1:8786")
    scheme, sep, rest = text.partition("://")
    if not sep:
        scheme, rest = "tcp", text
    if scheme not in SCHEDULER_SCHEMES:
        raise ParameterError("scheduler", f"{address!r}: unknown scheme {scheme!r}; expected one of "
                                          f"{', '.join(SCHEDULER_SCHEMES)} (e.g. tcp://127.0.0.1:8786)")
    if scheme == "inproc":
        return text, scheme, rest, None
    host, colon, port = rest.rpartition(":")
    if not colon or not port.isdigit() or not 0 < int(port) < 65536 or not host.strip("[]"):
        raise ParameterError("scheduler", f"{address!r}: expected {scheme}://HOST:PORT with PORT a number "
                                          f"from 1 to 65535 (e.g. {scheme}://127.0.0.1:8786)")
    return text, scheme, host.strip("[]"), int(port)


def _probe(address: str, scheme: str, host: str, port: int | None) -> None:
    """A TCP connection to a tcp/tls/ws scheduler, so a dead one is found in seconds; on ``tcp://``, the
    scheduler's greeting too (`_greeting`), so that a port where something else listens (a silent
    service, an HTTP server, the scheduler's dashboard) is refused within `PROBE_TIMEOUT` rather than
    hanging in Dask's handshake, which has no timeout of its own."""
    if scheme not in ("tcp", "tls", "ws", "wss"):
        return
    deadline = time.monotonic() + PROBE_TIMEOUT
    try:
        sock = socket.create_connection((host, port), timeout=PROBE_TIMEOUT)
    except OSError as e:
        raise _unreachable(address, e) from None
    with sock:
        if scheme == "tcp":
            _greeting(sock, address, deadline)


def _recv(sock: socket.socket, n: int, deadline: float) -> bytes:
    """``n`` bytes, or fewer if the peer closes or ``deadline`` (monotonic) passes first."""
    data = b""
    while len(data) < n:
        left = deadline - time.monotonic()
        if left <= 0:
            break
        sock.settimeout(left)
        try:
            chunk = sock.recv(n - len(data))
        except (socket.timeout, TimeoutError):
            break
        except OSError:
            break
        if not chunk:
            break
        data += chunk
    return data


def _greeting(sock: socket.socket, address: str, deadline: float) -> None:
    """Read the handshake a Dask scheduler sends every new connection at once (distributed's TCP comm: an
    8-byte length, then the frame count, each frame's length and the frames: a small msgpack mapping of
    ``compression``, ``python``, ``pickle-protocol``) and check its shape, before `deadline`;
    `ParameterError` naming what answered instead."""
    head = _recv(sock, 8, deadline)
    if len(head) < 8:
        if not head and time.monotonic() < deadline:
            raise _not_dask(address, "it closed the connection without a word")
        if not head:
            raise _not_dask(address, f"something accepts connections there but said nothing within "
                                     f"{PROBE_TIMEOUT:g} s (a Dask scheduler greets every connection at once)")
        raise _not_dask(address, f"it answered {_shown(head)}")
    (size,) = struct.unpack("Q", head)
    if not 16 <= size <= _MAX_GREETING:
        raise _not_dask(address, f"it answered {_shown(head + _recv(sock, 64, min(deadline, time.monotonic() + 0.2)))}")
    body = _recv(sock, size, deadline)
    if len(body) < size or not _is_handshake(body):
        raise _not_dask(address, f"it answered {_shown(head + body)}")


def _is_handshake(body: bytes) -> bool:
    """Whether ``body`` holds frames that decode to distributed's handshake mapping."""
    try:
        (n,) = struct.unpack_from("Q", body)
        if not 1 <= n <= 64:
            return False
        lengths = struct.unpack_from(f"{n}Q", body, 8)
        start = 8 * (1 + n)
        if start + sum(lengths) != len(body):
            return False
        frames = []
        for length in lengths:
            frames.append(body[start:start + length])
            start += length
        from distributed.protocol import loads

        msg = loads(frames, deserialize=False)
    except Exception:  # noqa: BLE001 - anything that is not a handshake
        return False
    return isinstance(msg, dict) and "python" in msg and "compression" in msg


def _shown(data: bytes) -> str:
    text = data[:60].decode("latin-1")
    return repr(text.split("\r\n")[0] if text.startswith("HTTP/") else text) + (
        " (an HTTP server, not a Dask scheduler)" if text.startswith("HTTP/") else " (not a Dask scheduler's greeting)")


def _not_dask(address: str, why: str) -> ParameterError:
    return ParameterError("scheduler", f"{address} is not a Dask scheduler: {why}; give the scheduler's own port "
                                       "(8786 by default; 8787 is its dashboard's)")


def _unreachable(address: str, e: BaseException) -> ParameterError:
    why = getattr(e, "strerror", None) or str(e) or type(e).__name__
    return ParameterError("scheduler", f"cannot reach {address}: {why}; is the scheduler running there?")


def _dask_work(problem, args) -> ParticleResult:
    return problem.evaluate(*args)


def _dask_errors() -> tuple[type[BaseException], ...]:
    from distributed.comm.core import CommClosedError

    return (concurrent.futures.CancelledError, CommClosedError, OSError, TimeoutError)


class Evaluator:
    """Evaluates a batch of particles serially, in local processes or on Dask.

    ``problem`` is anything picklable with an ``evaluate(*task)`` method: a `DesignProblem`, or the
    certificate's `linkopt.analysis.CopyJudge` (one task per perturbed copy)."""

    def __init__(self, problem: DesignProblem, workers: int, executor: str = "local", scheduler: str | None = None,
                 pool: WorkerPool | None = None, *, expected: int | None = None, task_seconds: float | None = None):
        """``pool``: the run's `WorkerPool`, left open by `close`, used only if it pays (`WorkerPool.pays`)
        for the ``expected`` tasks this evaluator (and the run after it) will be given, each of
        ``task_seconds`` (None: the first task's, evaluated here and timed); else, ``workers`` > 1, a pool
        of this evaluator's own."""
        self.problem = problem
        self.local: WorkerPool | None = None
        self._own = False
        self._shared, self._expected, self._seconds = pool, expected, task_seconds
        self._answered = False  # has the pool returned a batch yet
        self.client = None
        if executor == "dask" or scheduler is not None:
            self._connect(problem, workers, scheduler)
        elif pool is None and workers > 1:  # the processes start with the first tasks (`map`)
            self.local, self._own = WorkerPool(workers), True
            self._sent = self.local.problem_key(problem)

    @property
    def seconds(self) -> float | None:
        """The seconds of one task, as given or measured (None: not known)."""
        return self._seconds

    @property
    def pool(self):
        """The local process pool evaluating now (None: serial, Dask, or not started yet)."""
        return None if self.local is None else self.local.executor

    def _connect(self, problem: DesignProblem, workers: int, scheduler: str | None) -> None:
        # optional extra linkopt[dask], heavy: imported only when asked for
        from distributed import Client

        if scheduler is None:
            self.client = Client(processes=True, n_workers=max(1, workers))
        else:
            parsed = _parse_address(scheduler)
            _probe(*parsed)  # a dead scheduler: refused at once, not after Client's timeout
            address = parsed[0]
            try:
                self.client = Client(address, timeout=CONNECT_TIMEOUT)
            except (OSError, TimeoutError) as e:
                raise _unreachable(address, e) from None
        # a lost scheduler is `ExecutorLost`, one message: not also Dask's own error log lines
        self._quiet = list(_DASK_LOG.handlers)
        for h in self._quiet:
            h.addFilter(_quiet_dask)
        self._remote = self.client.scatter(problem, broadcast=True)

    def map(self, tasks: list[tuple], done: Callable[[int], None] | None = None) -> list[ParticleResult]:
        """The tasks' results, in order; `ExecutorLost` if the executor went away. ``done(k)``: told each
        time a task is finished (k of them so far), for a progress display."""
        return self._map(tasks, done)

    def _map(self, tasks: list[tuple], done: Callable[[int], None] | None) -> list[ParticleResult]:
        if self.client is not None:
            try:
                futs = [self.client.submit(_dask_work, self._remote, t, pure=False) for t in tasks]
                if done is not None:
                    from distributed import as_completed

                    for k, _ in enumerate(as_completed(futs), 1):
                        done(k)
                return self.client.gather(futs)
            except _dask_errors() as e:
                raise ExecutorLost("the Dask scheduler", e) from e
        if self._shared is not None:  # decided once, at the first batch
            return self._decide(tasks, done)
        if self.local is not None:
            try:  # a worker killed from outside breaks the pool: at submit if the pool noticed already
                out = self.local.map(self._sent, tasks, done)
            except concurrent.futures.BrokenExecutor as e:
                raise ExecutorLost("a worker process", e, "" if self._answered else UNGUARDED_SCRIPT) from e
            self._answered = True
            return out
        out = []
        for t in tasks:
            out.append(self.problem.evaluate(*t))
            if done is not None:
                done(len(out))
        return out

    def _decide(self, tasks: list[tuple], done: Callable[[int], None] | None) -> list[ParticleResult]:
        """The shared pool's first batch: evaluate here (timing the first task if no time was given), unless
        the pool pays for the tasks expected (`WorkerPool.pays`); every later batch goes the same way."""
        shared, self._shared = self._shared, None
        tasks, head = list(tasks), []
        if self._seconds is None and tasks and not shared.started:
            t0 = time.perf_counter()
            head = [self.problem.evaluate(*tasks.pop(0))]
            self._seconds = time.perf_counter() - t0
            if done is not None:
                done(1)
        expected = max(len(tasks), int(self._expected or 0) - len(head))
        # a pool already started (a caller's, serving its next run) pays whatever a task takes: not timed here
        if tasks and shared.pays((self._seconds or 0.0) * expected, len(tasks)):
            self.local, self._sent = shared, shared.problem_key(self.problem)
        tell = None if done is None or not head else (lambda k: done(k + 1))
        return head + self._map(tasks, tell if head else done)

    def close(self, cancel: bool = False) -> None:
        """Stop the workers (of its own pool; a shared one stays open): after their current tasks, or
        (``cancel``) at once, killing them. A Ctrl-C meanwhile waits until they are stopped (an interrupted
        close would leave a Dask client that hangs the interpreter's exit)."""
        with stops_deferred():
            self._close(cancel)

    def _close(self, cancel: bool) -> None:
        if self.local is not None:
            local, self.local = self.local, None
            if self._own:  # a shared pool is its run's to close
                local.close(cancel)
        if self.client is not None:
            client, self.client = self.client, None
            with suppress(Exception):  # a lost scheduler cannot be told goodbye
                client.close(timeout=CONNECT_TIMEOUT)
            for h in self._quiet:
                h.removeFilter(_quiet_dask)
