"""Generic numerical solvers (no mechanism knowledge): Levenberg–Marquardt, projected BFGS, a model trust region, σ_min."""

from .core import (
    STATUS,
    SolveResult,
    levenberg_marquardt,
    min_singular_triplet,
    minimize_bfgs,
    sigma_min,
)

__all__ = [
    "SolveResult",
    "levenberg_marquardt",
    "STATUS",
    "sigma_min",
    "min_singular_triplet",
    "minimize_bfgs",
]
