"""Shared test setup: the independent references (closed-form five-bar, MuJoCo neck)
under tests/reference are importable as top-level modules from every test file, and BLAS
runs one thread per process."""

import sys
from pathlib import Path

import os

import linkopt  # noqa: F401  (first, before any test module imports numpy: one BLAS thread)

# A run starts its worker pool only when the work pays for the pool's start-up (linkopt.optimize.pool); the
# tests' runs are small, and a test that asks for workers means to exercise them: a start-up of 0 s makes
# every run with 2 workers and 2 tasks or more use its pool (this process and every command it starts).
# tests/test_pool.py checks the decision itself.
os.environ.setdefault("LINKOPT_WORKER_START", "0")

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "reference"))
if str(HERE.parent) not in sys.path:
    sys.path.append(str(HERE.parent))


import pytest  # noqa: E402


@pytest.fixture(scope="session", autouse=True)
def _compiled_kernels():
    """Compile (or load) numba's kernels once, before any test spawns workers that would each
    compile them (a fresh CI machine has an empty cache: about a minute, said in the log)."""
    from linkopt.cli.compiled import ensure_compiled

    ensure_compiled()


import signal  # noqa: E402
import warnings  # noqa: E402

_STOPS = {signal.SIGINT, signal.SIGTERM}
# A suite started in the background by a non-interactive shell (`cmd &`) inherits SIGINT ignored,
# and Python keeps it so; the Ctrl-C tests (and the processes they start) need it delivered.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture(autouse=True)
def _signals_put_back(request):
    """Every test leaves Ctrl-C as it found it: unblocked, Python's own handler. A test (or the code it
    runs) that leaves SIGINT blocked or ignored makes every later Ctrl-C test fail, and the processes
    they start inherit the mask; it is put back here and named in a warning."""
    yield
    blocked = _STOPS & set(signal.pthread_sigmask(signal.SIG_BLOCK, []))
    handler = signal.getsignal(signal.SIGINT)
    if blocked:
        signal.pthread_sigmask(signal.SIG_UNBLOCK, blocked)
    if handler is not signal.default_int_handler:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    if blocked or handler is not signal.default_int_handler:
        warnings.warn(f"{request.node.nodeid} left SIGINT {'blocked' if blocked else 'handled by ' + repr(handler)}")
