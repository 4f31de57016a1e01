"""The state of a mechanism in maximal coordinates (paper §II-A).

Each moving body i has a position ``x_i`` (m) and a unit quaternion ``q_i``:
``s_i = (x_i, q_i)``, 7 numbers, ``s`` has 7·n entries. Perturbations live in
the 6·n-dimensional tangent space, *homogenized* by the reference length L
(paper §III, footnote 4):

    δ = [δx̃_0, δθ_0, δx̃_1, δθ_1, …],   δx̃_i = δx_i / L,                  (T1)
    retract(s, δ):  x_i ← x_i + L δx̃_i,   q_i ← normalize(q(δθ_i) ⊗ q_i).  (T2)

Quaternions are only ever updated by the exponential map, so the Jacobians
contain no quaternion-norm null space. Both maps are compiled (`_kernels.retract_k`,
`_kernels.difference_k`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model import Mechanism, quat_to_matrix
from ._kernels import difference_k, retract_k

__all__ = ["State", "rest_state", "retract", "difference", "pose_of"]


@dataclass(frozen=True, eq=False)
class State:
    """Positions ``(n, 3)`` in metres and quaternions ``(n, 4)`` ``[w, x, y, z]``."""

    positions: np.ndarray
    quaternions: np.ndarray

    def rotations(self) -> np.ndarray:
        return quat_to_matrix(self.quaternions)

    def copy(self) -> "State":
        return State(self.positions.copy(), self.quaternions.copy())

    def as_vector(self) -> np.ndarray:
        """The 7n maximal-coordinate vector ``[x_0, q_0, x_1, q_1, …]``."""
        return np.concatenate([self.positions, self.quaternions], axis=1).ravel()


def rest_state(mech: Mechanism) -> State:
    """The rest pose: every body at the origin with the identity rotation."""
    n = mech.n_bodies
    q = np.zeros((n, 4))
    q[:, 0] = 1.0
    return State(np.zeros((n, 3)), q)


def pose_of(state: State) -> tuple[np.ndarray, np.ndarray]:
    """The state as the kernels take it: their ``pose`` (positions, quaternions), contiguous float arrays."""
    return np.ascontiguousarray(state.positions, dtype=float), np.ascontiguousarray(state.quaternions, dtype=float)


def retract(mech: Mechanism, state: State, delta: np.ndarray) -> State:
    """Apply a homogenized tangent step (T2); returns a new State."""
    P, Q = retract_k(pose_of(state), np.ascontiguousarray(delta, dtype=float).ravel(), mech.reference_length)
    return State(P, Q)


def difference(mech: Mechanism, s1: State, s0: State) -> np.ndarray:
    """The homogenized tangent vector δ with ``retract(s0, δ) == s1`` (6n,)."""
    return difference_k(pose_of(s1), pose_of(s0), mech.reference_length)
