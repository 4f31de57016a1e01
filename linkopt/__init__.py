"""linkopt: singularity-aware design optimization of multi-motor linkages.

Implements Maloisel, Knoop, Thomaszewski, Bächer and Coros, *Singularity-Aware
Design Optimization for Multi-Degree-of-Freedom Spatial Linkages*, IEEE RA-L 2021.

Subpackages by layer, low to high (docs/architecture.md): solvers (generic) → model →
kinematics → analysis → optimize → io / viz → bench → cli.
"""

import os as _os

# One BLAS thread per process: linkopt's matrices are small (≤ a few hundred rows), where BLAS
# threads only contend, and particles are evaluated in parallel processes already. Measured on
# a loaded 2-core machine: a 63 × 54 SVD took 9.1 ms with OpenBLAS's default threads, 1.4 ms
# with one. Set before numpy is first imported (the CLI, and every spawned worker, which inherits
# the environment); a value the user set is kept.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    _os.environ.setdefault(_var, "1")

from .analysis import f_sing, sigma_min_bk, sigma_min_fk, singularity_measure  # noqa: E402
from .errors import MechanismError  # noqa: E402
from .io import dump_mechanism, load_mechanism, parse_mechanism  # noqa: E402
from .kinematics import (  # noqa: E402
    PathResult,
    State,
    ds_da,
    ds_db,
    rest_state,
    solve_backward,
    solve_backward_path,
    solve_forward,
    solve_forward_path,
)
from .model import Mechanism  # noqa: E402

__version__ = "0.1.0"

__all__ = [
    "Mechanism",
    "MechanismError",
    "State",
    "PathResult",
    "load_mechanism",
    "parse_mechanism",
    "dump_mechanism",
    "rest_state",
    "solve_forward",
    "solve_backward",
    "solve_forward_path",
    "solve_backward_path",
    "ds_da",
    "ds_db",
    "f_sing",
    "sigma_min_fk",
    "sigma_min_bk",
    "singularity_measure",
]
