"""The paper's analysis of a design: thresholds, f_sing, the target grid, IK and adversarial samples, f_design
as a sum of registered terms (objective, terms), the dense sweep; why a target was not reached (reach); the
fabrication-tolerance certificate (robustness); the solid parts' clearance and the motors' efforts under a
load at a pose (clearance, efforts) and over the box (physical, worst_pose: the clearance and effort terms);
trajectories (trajectory); the time and memory estimates that bound a request (budget); the compile warm-up
(warmup).

Singularity kinds are the systems' names, "fk" (forward) and "bk" (backward) (`linkopt.model.kinds`).
The seam below is what the layers above use; a term's author reads `objective` (and `terms`) directly.
"""

from . import terms as _terms  # noqa: F401  (registers the paper's two terms)
from .box import BoxProposal, propose_box
from .budget import RunEstimate, estimate, run_estimate
from .clearance import clearance
from .design import DesignEvaluation, design_thresholds, evaluate_design, partial_gradient
from .efforts import motor_efforts
from .grid import snake_order, target_grid
from .objective import TERMS, CheckContext, EvaluationContext, Term, active_terms, check_term_settings, register_term
from .reach import judge_backward
from .robustness import (
    Certificate,
    CopyJudge,
    certify,
    describe_certificate,
    locked_tolerance,
    perturbed_copy,
    trials_to_show,
)
from .singularity import f_sing, sigma_min_bk, sigma_min_fk, singularity_measure
from .sweep import DenseResult, dense_check, sweep_backward
from .terms import backward_document
from .thresholds import Thresholds
from .trajectory import TraceResult, trace_path
from .warmup import warm_up

__all__ = [
    "DesignEvaluation",
    "evaluate_design",
    "partial_gradient",
    "design_thresholds",
    "Thresholds",
    "target_grid",
    "snake_order",
    "TERMS",
    "Term",
    "EvaluationContext",
    "CheckContext",
    "register_term",
    "active_terms",
    "check_term_settings",
    "dense_check",
    "DenseResult",
    "sweep_backward",
    "Certificate",
    "CopyJudge",
    "certify",
    "perturbed_copy",
    "describe_certificate",
    "trials_to_show",
    "estimate",
    "RunEstimate",
    "run_estimate",
    "BoxProposal",
    "propose_box",
    "judge_backward",
    "backward_document",
    "locked_tolerance",
    "TraceResult",
    "trace_path",
    "warm_up",
    "f_sing",
    "singularity_measure",
    "sigma_min_fk",
    "sigma_min_bk",
    "clearance",
    "motor_efforts",
]
