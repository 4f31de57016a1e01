"""linkopt: singularity-aware design optimization of multi-motor linkages.

Implements Maloisel, Knoop, Thomaszewski, Bächer and Coros, *Singularity-Aware
Design Optimization for Multi-Degree-of-Freedom Spatial Linkages*, IEEE RA-L 2021.

Subpackages by layer, low to high (docs/architecture.md): solvers (generic) → model →
kinematics → analysis → optimize, maps → usecases → io / viz → bench → cli.

The names below are loaded on first use (PEP 562): ``import linkopt.solvers`` loads the solvers
and nothing above them (no yaml, io or kinematics).
"""

import os as _os

# One BLAS thread per process: linkopt's matrices are small (≤ a few hundred rows), where BLAS
# threads only contend, and particles are evaluated in parallel processes already. Measured on
# a loaded 2-core machine: a 63 × 54 SVD took 9.1 ms with OpenBLAS's default threads, 1.4 ms
# with one. Set before numpy is first imported (the CLI, and every spawned worker, which inherits
# the environment); a value the user set is kept.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    _os.environ.setdefault(_var, "1")

from .lazy import lazy_seam  # noqa: E402
from .version import __version__  # noqa: E402

#: public name -> the subpackage that defines it
_LAZY = {
    "Mechanism": "model",
    "MechanismError": "errors",
    "State": "kinematics",
    "PathResult": "kinematics",
    "load_mechanism": "io",
    "parse_mechanism": "io",
    "dump_mechanism": "io",
    "rest_state": "kinematics",
    "solve_forward": "kinematics",
    "solve_backward": "kinematics",
    "solve_forward_path": "kinematics",
    "solve_backward_path": "kinematics",
    "ds_da": "kinematics",
    "ds_db": "kinematics",
    "f_sing": "analysis",
    "sigma_min_fk": "analysis",
    "sigma_min_bk": "analysis",
    "singularity_measure": "analysis",
}

__all__ = [*_LAZY, "__version__"]


__getattr__, __dir__ = lazy_seam(__name__, _LAZY)
