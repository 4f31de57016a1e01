"""The design optimizer: a generic PSO and the driver that runs it on a mechanism (paper §V)."""

from .driver import (
    CHECKPOINT,
    HISTORY,
    DesignEvaluation,
    DesignProblem,
    OptimizeResult,
    ParticleResult,
    optimize_design,
)
from .pso import (
    PSO,
    PSOConfig,
    best_of,
    better,
    minimize,
)

__all__ = [
    "PSOConfig",
    "PSO",
    "minimize",
    "better",
    "best_of",
    "DesignProblem",
    "ParticleResult",
    "OptimizeResult",
    "optimize_design",
    "CHECKPOINT",
    "HISTORY",
    "DesignEvaluation",
]
