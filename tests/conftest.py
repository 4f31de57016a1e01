"""Shared test setup: the independent references (closed-form five-bar, MuJoCo neck)
under tests/reference are importable as top-level modules from every test file, and BLAS
runs one thread per process."""

import sys
from pathlib import Path

import linkopt  # noqa: F401  (first, before any test module imports numpy: one BLAS thread)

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
