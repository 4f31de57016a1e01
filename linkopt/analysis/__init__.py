"""The paper's analysis of a design: thresholds, f_sing, the target grid, IK and adversarial samples, f_design
as a sum of registered terms (objective, terms), the dense sweep; why a target was not reached (reach); the
fabrication-tolerance certificate (robustness); the solid parts' clearance and the motors' efforts under a
load at a pose (clearance, efforts) and over the box (physical, worst_pose: the clearance and effort terms);
trajectories (trajectory); the time and memory estimates that bound a request (budget); the compile warm-up
(warmup).

Singularity kinds are the systems' names, "fk" (forward) and "bk" (backward) (`linkopt.model.kinds`).
The seam below is what the layers above use; a term's author reads `objective` (and `terms`) directly.
It loads lazily (PEP 562): the terms (and what they need) at once, the rest when first used (the
certificate, the dense sweep, the budget, trajectories, the warm-up).
"""

from ..lazy import lazy_seam

from . import terms as _terms  # noqa: F401  (registers the terms, whatever is used first)
from .clearance import clearance  # here, not lazily: the terms load the module of that name first

#: the seam, loaded on first use (PEP 562): name -> its module
_SEAM = {
    "DesignEvaluation": "design",
    "evaluate_design": "design",
    "partial_gradient": "design",
    "design_thresholds": "design",
    "Thresholds": "thresholds",
    "target_grid": "grid",
    "snake_order": "grid",
    "TERMS": "objective",
    "Term": "objective",
    "EvaluationContext": "objective",
    "CheckContext": "objective",
    "register_term": "objective",
    "active_terms": "objective",
    "check_term_settings": "objective",
    "dense_check": "sweep",
    "DenseResult": "sweep",
    "sweep_backward": "sweep",
    "Certificate": "robustness",
    "CopyJudge": "robustness",
    "certify": "robustness",
    "perturbed_copy": "robustness",
    "describe_certificate": "robustness",
    "trials_to_show": "robustness",
    "estimate": "budget",
    "RunEstimate": "budget",
    "run_estimate": "budget",
    "BoxProposal": "box",
    "propose_box": "box",
    "judge_backward": "reach",
    "backward_document": "terms",
    "locked_tolerance": "robustness",
    "TraceResult": "trajectory",
    "trace_path": "trajectory",
    "warm_up": "warmup",
    "f_sing": "singularity",
    "singularity_measure": "singularity",
    "sigma_min_fk": "singularity",
    "sigma_min_bk": "singularity",
    "motor_efforts": "efforts",
}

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


__getattr__, __dir__ = lazy_seam(__name__, _SEAM)
