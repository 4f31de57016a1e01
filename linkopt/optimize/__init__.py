"""The design optimizer: a generic PSO and the driver that runs it on a mechanism (paper §V).

`problem` (F(p) of one particle), `executors` (where particles are evaluated), `run` (the run
folder: checkpoint, history, the optimized file), `folder` (the run folder's manifest and locks),
`checkpoint` (what a checkpoint records of its problem; the checks before resuming), `driver`
(`optimize_design`), `pso`.
"""

from ..analysis import DesignEvaluation
from .checkpoint import (
    FORMAT,
    CheckpointError,
    check_resume,
    load_checkpoint,
    mechanism_record,
    problem_record,
)
from .driver import OptimizeResult, estimate_run, optimize_design, over_limit_key
from .executors import EXECUTORS, Evaluator, check_executor
from .folder import LOCK, MANIFEST, RUN_FILES, RunFolderError, output_lock_path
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
    RunWriteError,
    default_output,
    default_run_dir,
    history_csv,
    optimized_description,
    optimized_header,
    prepare_run,
    read_checkpoint,
    sigterm_as_interrupt,
    DesignWritten,
    write_design,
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
    "estimate_run",
    "over_limit_key",
    "EXECUTORS",
    "Evaluator",
    "check_executor",
    "CHECKPOINT",
    "HISTORY",
    "RunFolder",
    "RunWriteError",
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
    "write_design",
    "DesignWritten",
    "DesignEvaluation",
    "MANIFEST",
    "LOCK",
    "RUN_FILES",
    "output_lock_path",
    "FORMAT",
    "CheckpointError",
    "load_checkpoint",
    "check_resume",
    "mechanism_record",
    "problem_record",
]
