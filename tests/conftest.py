"""Shared test setup: the independent references (closed-form five-bar, MuJoCo neck)
under tests/reference are importable as top-level modules from every test file, and BLAS
runs one thread per process."""

import os
import sys
from pathlib import Path

# as linkopt/__init__.py does, but before any test module imports numpy: one BLAS thread
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "reference"))
if str(HERE.parent) not in sys.path:
    sys.path.append(str(HERE.parent))
