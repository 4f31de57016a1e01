"""Spatial algebra (rotations, quaternions) and the immutable mechanism model (parsed once, never changed; a new design is `Mechanism.with_parameters`)."""

from .kinds import SINGULARITY_WORD, SYSTEMS, System
from .mechanism import (
    GROUND,
    JOINT_ROWS,
    JOINT_TYPES,
    DesignParameter,
    EndEffectorVar,
    Joint,
    Mechanism,
    Motor,
    Move,
    Units,
)
from .spatial import (
    axis_angle_matrix,
    matrix_to_quat,
    perpendicular_basis,
    quat_exp,
    quat_multiply,
    quat_to_matrix,
    rotate_quat,
    skew,
)

__all__ = [
    "System",
    "SYSTEMS",
    "SINGULARITY_WORD",
    "quat_to_matrix",
    "matrix_to_quat",
    "quat_multiply",
    "quat_exp",
    "rotate_quat",
    "axis_angle_matrix",
    "skew",
    "perpendicular_basis",
    "GROUND",
    "JOINT_TYPES",
    "JOINT_ROWS",
    "Units",
    "Joint",
    "Motor",
    "EndEffectorVar",
    "Move",
    "DesignParameter",
    "Mechanism",
]
