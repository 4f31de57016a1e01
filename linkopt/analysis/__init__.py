"""The paper's analysis: thresholds, f_sing, the target grid, IK and adversarial samples, f_design, the dense sweep.

Singularity kinds are the systems' names, "fk" (forward) and "bk" (backward) (`linkopt.model.kinds`).
"""

from .design import (
    REACH_TOL,
    DesignEvaluation,
    design_thresholds,
    evaluate_design,
    locate_singularities,
    partial_gradient,
    worst_flagged,
)
from .grid import (
    motor_space_scale,
    snake_order,
    target_grid,
)
from .local import (
    LocalQuantities,
    ee_residual,
    measure_with_gradient,
    sigma_derivatives,
)
from .locate import (
    SingularPoint,
    locate_singularity,
)
from .samples import (
    ADV_FTOL,
    WALL_FACTOR,
    AdversarialSample,
    AdversarialWeights,
    FKContinuation,
    IKSample,
    adversarial_gradient,
    adversarial_objective,
    adversarial_sample,
    adversarial_value,
    ik_residual,
    ik_sample,
)
from .singularity import (
    SingularityMeasure,
    f_sing,
    sigma_min,
    sigma_min_bk,
    sigma_min_fk,
    singularity_measure,
)
from .sweep import (
    DenseResult,
    Sweep,
    dense_check,
    grid_axes,
    sweep_backward,
    sweep_forward,
)
from .thresholds import (
    Thresholds,
    barrier,
    barrier_grad,
)

__all__ = [
    "Thresholds",
    "barrier",
    "barrier_grad",
    "SingularityMeasure",
    "sigma_min",
    "sigma_min_fk",
    "sigma_min_bk",
    "singularity_measure",
    "f_sing",
    "target_grid",
    "snake_order",
    "motor_space_scale",
    "LocalQuantities",
    "sigma_derivatives",
    "measure_with_gradient",
    "ee_residual",
    "FKContinuation",
    "IKSample",
    "AdversarialSample",
    "AdversarialWeights",
    "ik_sample",
    "ik_residual",
    "adversarial_sample",
    "adversarial_value",
    "adversarial_objective",
    "adversarial_gradient",
    "WALL_FACTOR",
    "ADV_FTOL",
    "SingularPoint",
    "locate_singularity",
    "DesignEvaluation",
    "design_thresholds",
    "evaluate_design",
    "partial_gradient",
    "REACH_TOL",
    "worst_flagged",
    "locate_singularities",
    "Sweep",
    "sweep_backward",
    "sweep_forward",
    "DenseResult",
    "dense_check",
    "grid_axes",
]
