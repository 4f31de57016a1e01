"""Where particles are evaluated: serially, in local worker processes (``spawn``), or on Dask.

The problem is sent once per worker (the pool's initializer, or Dask's ``scatter``);
each task is one particle's ``DesignProblem.evaluate`` arguments. Every random draw
is made by the driver, in a fixed order, and a particle's evaluation depends only on
its position and its own previous samples (the warm start), so one seed gives the
same run whatever the executor and the number of workers.

Local workers belong to the process that started them: they are started with SIGINT and
SIGTERM blocked (a Ctrl-C or a batch system's stop is the parent's to handle, even while a
worker is still unpickling the problem), they exit by themselves within a second when that
process is gone (``kill -9``: no orphans), and an interrupted run kills them at once rather
than waiting for their evaluations. A lost executor (the Dask scheduler gone, a worker
process killed from outside) raises `ExecutorLost`, so the driver can keep the best design.
"""

from __future__ import annotations

import concurrent.futures  # its .process (the pool, ≈5 ms to import) loads on first use, not at start-up
import logging
import os
import signal
import socket
import struct
import threading
import time
from contextlib import contextmanager, suppress
from multiprocessing import get_context
from typing import Callable, Iterator

from ..errors import ParameterError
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

_POLL = 0.5  # seconds between a worker's checks that its parent is alive
_STOPS = {signal.SIGINT, signal.SIGTERM}
_PROBLEM: DesignProblem | None = None
_DASK_LOG = logging.getLogger("distributed")


def _quiet_dask(record: logging.LogRecord) -> bool:
    return record.levelno >= logging.CRITICAL


class ExecutorLost(Exception):
    """The executor went away mid-run (``what``: "the Dask scheduler" or "a worker process")."""

    def __init__(self, what: str, cause: BaseException):
        self.what = what
        self.cause = type(cause).__name__
        super().__init__(f"lost {what} ({self.cause}: {cause})")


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


def _watch_parent(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(_POLL)
    os._exit(1)  # the parent is gone (kill -9): no orphan


def _init_worker(problem: DesignProblem, parent: int) -> None:
    global _PROBLEM
    # started with SIGINT/SIGTERM blocked (`_stops_blocked`); ignored too, should anything unblock them
    for s in _STOPS:
        signal.signal(s, signal.SIG_IGN)
    threading.Thread(target=_watch_parent, args=(parent,), name="linkopt-parent-watch", daemon=True).start()
    _PROBLEM = problem


def _work(args) -> ParticleResult:
    return _PROBLEM.evaluate(*args)


def _dask_work(problem, args) -> ParticleResult:
    return problem.evaluate(*args)


@contextmanager
def _stops_blocked() -> Iterator[None]:
    """SIGINT and SIGTERM held back (not lost) in this thread; the processes it starts inherit the mask."""
    old = signal.pthread_sigmask(signal.SIG_BLOCK, _STOPS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


@contextmanager
def _stops_deferred() -> Iterator[None]:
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


def _dask_errors() -> tuple[type[BaseException], ...]:
    from distributed.comm.core import CommClosedError

    return (concurrent.futures.CancelledError, CommClosedError, OSError, TimeoutError)


class Evaluator:
    """Evaluates a batch of particles serially, in local processes or on Dask.

    ``problem`` is anything picklable with an ``evaluate(*task)`` method: a `DesignProblem`, or the
    certificate's `linkopt.analysis.CopyJudge` (one task per perturbed copy)."""

    def __init__(self, problem: DesignProblem, workers: int, executor: str = "local", scheduler: str | None = None):
        self.problem = problem
        self.pool: concurrent.futures.ProcessPoolExecutor | None = None
        self.client = None
        if executor == "dask" or scheduler is not None:
            self._connect(problem, workers, scheduler)
        elif workers > 1:  # the processes start with the first tasks (`map`)
            self.pool = concurrent.futures.ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn"),
                                                               initializer=_init_worker,
                                                               initargs=(problem, os.getpid()))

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
        if self.pool is not None:
            # submit, not pool.map: an interrupted map cancels its futures, and a cancelled future
            # breaks the pool's shutdown (InvalidStateError: CANCELLED) once the workers are killed
            try:  # a worker killed from outside breaks the pool: at submit if the pool noticed already
                with _stops_blocked(), _stops_deferred():  # submit starts the worker processes: they inherit the mask
                    futs = [self.pool.submit(_work, t) for t in tasks]
                if done is not None:
                    for k, _ in enumerate(concurrent.futures.as_completed(futs), 1):
                        done(k)
                return [f.result() for f in futs]
            except concurrent.futures.BrokenExecutor as e:
                raise ExecutorLost("a worker process", e) from e
        out = []
        for t in tasks:
            out.append(self.problem.evaluate(*t))
            if done is not None:
                done(len(out))
        return out

    def close(self, cancel: bool = False) -> None:
        """Stop the workers: after their current tasks, or (``cancel``) at once, killing them. A Ctrl-C
        meanwhile waits until they are stopped (an interrupted close would leave a Dask client that
        hangs the interpreter's exit)."""
        with _stops_deferred():
            self._close(cancel)

    def _close(self, cancel: bool) -> None:
        if self.pool is not None:
            if cancel:
                _kill_workers(self.pool)
            self.pool.shutdown(wait=True)
            self.pool = None
        if self.client is not None:
            client, self.client = self.client, None
            with suppress(Exception):  # a lost scheduler cannot be told goodbye
                client.close(timeout=CONNECT_TIMEOUT)
            for h in self._quiet:
                h.removeFilter(_quiet_dask)


def _kill_workers(pool: concurrent.futures.ProcessPoolExecutor) -> None:
    kill = getattr(pool, "kill_workers", None)  # Python 3.14
    if kill is not None:
        kill()
        return
    for p in list((getattr(pool, "_processes", None) or {}).values()):
        with suppress(Exception):
            p.kill()
