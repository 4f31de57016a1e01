"""Maximal-coordinate kinematics: states, constraints, FK/BK solves, continuation (one
predictor–corrector step, `StepRules`) and sensitivities."""

from .constraints import (
    Layout,
    angle_specs,
    end_effector_values,
    evaluate,
    homogenization,
    layout,
    measure,
    motor_values,
    target_jacobian,
)
from .continuation import (
    CONTINUATION_RULES,
    PATH_RULES,
    Continuation,
    PathResult,
    StepResult,
    StepRules,
    continuation_step,
    follow_path,
    tangent_prediction,
)
from .sensitivity import (
    ds_da,
    ds_db,
    sensitivity,
)
from .solve import (
    solve_backward,
    solve_backward_path,
    solve_forward,
    solve_forward_path,
)
from .state import (
    State,
    difference,
    rest_state,
    retract,
)

__all__ = [
    "State",
    "rest_state",
    "retract",
    "difference",
    "Layout",
    "layout",
    "evaluate",
    "measure",
    "motor_values",
    "end_effector_values",
    "target_jacobian",
    "homogenization",
    "angle_specs",
    "solve_forward",
    "solve_backward",
    "solve_forward_path",
    "solve_backward_path",
    "PathResult",
    "follow_path",
    "sensitivity",
    "ds_da",
    "ds_db",
    "Continuation",
    "StepRules",
    "StepResult",
    "continuation_step",
    "tangent_prediction",
    "PATH_RULES",
    "CONTINUATION_RULES",
]
