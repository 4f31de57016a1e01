"""What a design is: spatial algebra (rotations, quaternions), joint types (`JointSpec`), the immutable mechanism
model (parsed once, never changed; a new design is `Mechanism.with_parameters`), its topology (spanning tree,
loops), its solid parts and load (`Geometry`, `Load`; parts as ``Geometry.Body``, ``Geometry.Capsule``,
``Geometry.End``; resolved by `Mechanism.capsule_set`), the vocabulary of kinds, and values in a file's units."""

from .file_units import ee_values, finite_or_none, joint_hits, motor_values_named, number_text, point_text
from .geometry import Geometry, Load
from .joints import (
    AT_FIELDS,
    JOINT_SPECS,
    JOINT_TYPES,
    LIMIT_KEYS,
    JointSpec,
    is_planar_joint,
    joint_spec,
    joint_vector,
)
from .kinds import SINGULARITY_WORD, SYSTEMS, System
from .mechanism import (
    GROUND,
    DesignParameter,
    EndEffectorVar,
    Joint,
    JointLimit,
    Mechanism,
    Motor,
    Move,
    Tolerance,
    Units,
    frozen_array,
)
from .spatial import BODY_ROTATIONS, axis_angle_matrix, body_rotation_reading, perpendicular_basis, quat_to_matrix, skew
from .topology import axes_meeting_point, faulty_loop_axis, loop_joints, spanning_tree

__all__ = [
    "Mechanism", "Joint", "JointLimit", "Motor", "EndEffectorVar", "DesignParameter", "Move", "Tolerance", "Units",
    "GROUND", "frozen_array", "Geometry", "Load",
    "JointSpec", "JOINT_SPECS", "JOINT_TYPES", "LIMIT_KEYS", "AT_FIELDS", "joint_spec", "joint_vector",
    "is_planar_joint",
    "System", "SYSTEMS", "SINGULARITY_WORD",
    "BODY_ROTATIONS", "body_rotation_reading", "quat_to_matrix", "axis_angle_matrix", "perpendicular_basis", "skew",
    "spanning_tree", "loop_joints", "faulty_loop_axis", "axes_meeting_point",
    "ee_values", "motor_values_named", "point_text", "finite_or_none", "number_text", "joint_hits",
]
