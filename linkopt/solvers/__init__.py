"""Generic numerical solvers (no mechanism knowledge; from linkopt only the compiler, `linkopt.jit`): σ_min and
eq. 2 (`linalg`), a generic Levenberg–Marquardt on callbacks (`least_squares`), projected BFGS (`bfgs`), a
model trust region (`trust_region`, in `model_trust_region`), the least-squares result (`results`) and the
compiled kernels the layers above build on (`_kernels`).

The seam loads lazily (PEP 562): ``import linkopt.solvers`` loads nothing else; a name's module is
imported when the name is first used (the kernels bring numba, ≈1 s and LLVM).
"""

from ..lazy import lazy_seam

#: the seam: name -> its module
_SEAM = {
    "SolveResult": "results",
    "STATUS": "results",
    "sigma_min": "linalg",
    "min_singular_triplet": "linalg",
    "sensitivity_matrix": "linalg",
    "reciprocal": "linalg",
    "levenberg_marquardt": "least_squares",
    "minimize_bfgs": "bfgs",
    "trust_region": "model_trust_region",
    "TrustRegionResult": "model_trust_region",
    "prime": "_kernels",
    "all_finite_k": "_kernels",
    "sigma_min_k": "_kernels",
    "min_singular_triplet_k": "_kernels",
    "sensitivity_k": "_kernels",
    "solve_k": "_kernels",
    "solve_spd_k": "_kernels",
    "eigh_k": "_kernels",
    "gram_sparse_k": "_kernels",
    "sensitivity_sigma_k": "_kernels",
}

__all__ = list(_SEAM)


__getattr__, __dir__ = lazy_seam(__name__, _SEAM)
