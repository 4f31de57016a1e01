"""The design optimizer: a generic PSO and the driver that runs it on a mechanism (paper §V).

`problem` (F(p) of one particle), `robust` (the objective of a design with a tolerance), `summary` (a
design's record and words), `executors` (where particles are evaluated), `run` (the run folder:
checkpoint, history, the optimized file and its output policy), `folder` (the run folder's manifest and
locks), `checkpoint` (what a checkpoint records of its problem; the checks before resuming), `driver`
(`optimize_design` and its statuses), `pso`.
"""

from .checkpoint import FORMAT, CheckpointError
from .driver import (
    CONVERGED,
    EXECUTOR_LOST,
    INTERRUPTED,
    ITERATION_LIMIT,
    OptimizeResult,
    estimate_run,
    optimize_design,
    over_limit_key,
)
from .executors import EXECUTORS, Evaluator, check_executor
from .folder import LOCK, MANIFEST, RunFolderError, output_lock_path
from .problem import DesignProblem, ParticleResult
from .pso import PSO, PSOConfig, best_of, better, minimize
from .run import (
    CHECKPOINT,
    HISTORY,
    RunFolder,
    RunWriteError,
    optimized_header,
    prepare_run,
    read_checkpoint,
    DesignWritten,
    write_design,
    write_optimized,
)
from .summary import design_record, design_warnings, design_words, parts_words, standing_words

__all__ = [
    "optimize_design",
    "OptimizeResult",
    "estimate_run",
    "over_limit_key",
    "DesignWritten",
    "CONVERGED",
    "ITERATION_LIMIT",
    "INTERRUPTED",
    "EXECUTOR_LOST",
    "DesignProblem",
    "ParticleResult",
    "design_record",
    "design_words",
    "standing_words",
    "parts_words",
    "design_warnings",
    "Evaluator",
    "EXECUTORS",
    "check_executor",
    "RunFolder",
    "prepare_run",
    "write_design",
    "write_optimized",
    "optimized_header",
    "read_checkpoint",
    "CHECKPOINT",
    "HISTORY",
    "MANIFEST",
    "LOCK",
    "output_lock_path",
    "FORMAT",
    "RunFolderError",
    "RunWriteError",
    "CheckpointError",
    "PSO",
    "PSOConfig",
    "best_of",
    "better",
    "minimize",
]
