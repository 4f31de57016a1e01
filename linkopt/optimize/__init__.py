"""The design optimizer: a generic PSO and the driver that runs it on a mechanism (paper §V).

`problem` (F(p) of one particle), `robust` (the objective of a design with a tolerance), `summary` (a
design's record and words), `executors` (where particles are evaluated), `run` (the run folder:
checkpoint, history, the optimized file and its output policy), `folder` (the run folder's manifest and
locks), `checkpoint` (what a checkpoint records of its problem; the checks before resuming), `driver`
(`optimize_design` and its statuses), `pso`.
"""

from ..lazy import lazy_seam

#: the seam, loaded on first use (PEP 562): name -> its module
_SEAM = {
    "optimize_design": "driver",
    "OptimizeResult": "driver",
    "estimate_run": "estimate",
    "over_limit_key": "estimate",
    "DesignWritten": "run",
    "CONVERGED": "driver",
    "ITERATION_LIMIT": "driver",
    "INTERRUPTED": "driver",
    "EXECUTOR_LOST": "driver",
    "DesignProblem": "problem",
    "ParticleResult": "problem",
    "design_record": "summary",
    "design_words": "summary",
    "standing_words": "summary",
    "parts_words": "summary",
    "design_warnings": "summary",
    "Evaluator": "executors",
    "WorkerPool": "pool",
    "EXECUTORS": "executors",
    "check_executor": "executors",
    "RunFolder": "run",
    "prepare_run": "run",
    "write_design": "run",
    "write_optimized": "run",
    "optimized_header": "run",
    "read_checkpoint": "run",
    "CHECKPOINT": "run",
    "HISTORY": "run",
    "MANIFEST": "folder",
    "LOCK": "folder",
    "output_lock_path": "folder",
    "FORMAT": "checkpoint",
    "RunFolderError": "folder",
    "RunWriteError": "run",
    "CheckpointError": "checkpoint",
    "PSO": "pso",
    "PSOConfig": "pso",
    "best_of": "pso",
    "better": "pso",
    "minimize": "pso",
}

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
    "WorkerPool",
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


__getattr__, __dir__ = lazy_seam(__name__, _SEAM)
