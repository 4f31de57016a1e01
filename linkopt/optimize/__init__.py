"""The design optimizer: a generic PSO and the driver that runs it on a mechanism (paper §V).

`problem` (F(p) of one particle), `executors` (where particles are evaluated), `run` (the run
folder: checkpoint, history, the optimized file), `driver` (`optimize_design`), `pso`.
"""

from ..analysis import DesignEvaluation
from .driver import OptimizeResult, optimize_design
from .executors import EXECUTORS, check_executor
from .problem import DesignProblem, MotorStart, ParticleResult, WarmStart
from .pso import (
    PSO,
    PSOConfig,
    best_of,
    better,
    minimize,
)
from .run import (
    CHECKPOINT,
    HISTORY,
    RunFolder,
    RunFolderError,
    default_output,
    default_run_dir,
    history_csv,
    optimized_description,
    optimized_header,
    prepare_run,
    read_checkpoint,
    sigterm_as_interrupt,
    write_optimized,
    write_run_files,
)

__all__ = [
    "PSOConfig",
    "PSO",
    "minimize",
    "better",
    "best_of",
    "DesignProblem",
    "ParticleResult",
    "WarmStart",
    "MotorStart",
    "OptimizeResult",
    "optimize_design",
    "EXECUTORS",
    "check_executor",
    "CHECKPOINT",
    "HISTORY",
    "RunFolder",
    "RunFolderError",
    "default_output",
    "default_run_dir",
    "prepare_run",
    "read_checkpoint",
    "write_run_files",
    "history_csv",
    "sigterm_as_interrupt",
    "optimized_header",
    "optimized_description",
    "write_optimized",
    "DesignEvaluation",
]
