"""Generic numerical solvers (no mechanism knowledge, nothing imported from linkopt): σ_min,
Levenberg–Marquardt, projected BFGS, a model trust region."""

from .bfgs import minimize_bfgs
from .least_squares import STATUS, SolveResult, levenberg_marquardt
from .linalg import min_singular_triplet, sigma_min
from .trust_region import (
    TRUST_REGION_STATUS,
    Model,
    ModelFunction,
    PointData,
    PointFunction,
    TrialSolver,
    TrustRegionResult,
    minimize_model,
    trust_region,
)

__all__ = [
    "SolveResult",
    "levenberg_marquardt",
    "STATUS",
    "sigma_min",
    "min_singular_triplet",
    "minimize_bfgs",
    "TrialSolver",
    "PointData",
    "PointFunction",
    "Model",
    "ModelFunction",
    "TrustRegionResult",
    "TRUST_REGION_STATUS",
    "trust_region",
    "minimize_model",
]
