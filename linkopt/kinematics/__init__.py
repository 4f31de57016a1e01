"""Maximal-coordinate kinematics: states, constraints (and their compiled kernels), FK/BK solves, continuation
(one predictor–corrector step, `StepRules`), the joint limits along a path, sensitivities, mobility."""

from ._kernels import constraints_k, difference_k, retract_k, yes_k
from .constraints import (
    end_effector_values,
    evaluate,
    homogenization,
    layout,
    Layout,
    measure,
    motor_values,
    target_jacobian,
)
from .continuation import Continuation, CONTINUATION_RULES, PathResult, tangent_prediction
from .limits import (
    joint_limit_jacobian,
    joint_limit_margins,
    joint_limit_values,
    LIMIT_NEAR,
    limit_phrase,
    within_joint_limits,
)
from .mobility import Mobility, free_motions, is_locked, mobility, null_space, RANK_TOL
from .sensitivity import ds_da, ds_db, fold_sign
from .solve import solve_backward, solve_backward_path, solve_forward, solve_forward_path
from .state import difference, pose_of, rest_state, retract, State

__all__ = [
    "CONTINUATION_RULES",
    "Continuation",
    "LIMIT_NEAR",
    "RANK_TOL",
    "State",
    "constraints_k",
    "difference",
    "difference_k",
    "ds_da",
    "end_effector_values",
    "evaluate",
    "free_motions",
    "homogenization",
    "joint_limit_jacobian",
    "joint_limit_margins",
    "joint_limit_values",
    "layout",
    "limit_phrase",
    "measure",
    "motor_values",
    "null_space",
    "rest_state",
    "pose_of",
    "retract",
    "retract_k",
    "yes_k",
    "solve_backward",
    "solve_backward_path",
    "solve_forward",
    "solve_forward_path",
    "tangent_prediction",
    "target_jacobian",
    "within_joint_limits",
    "PathResult",
    "ds_db",
    "fold_sign",
    "Layout",
    "mobility",
    "Mobility",
    "is_locked",
]
