"""Maximal-coordinate kinematics: states, constraints, FK/BK solves and continuation."""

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
    Continuation,
)
from .solve import (
    PathResult,
    ds_da,
    ds_db,
    sensitivity,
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
    "sensitivity",
    "ds_da",
    "ds_db",
    "Continuation",
]
