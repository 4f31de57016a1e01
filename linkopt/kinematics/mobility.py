r"""Mobility: the free motions of a mechanism at a state, with its motors free (and locked).

With J (m, 6n) a constraint Jacobian at the state (homogenized tangent, `constraints`), the free
motions are its null space: 6n − rank J, the rank counting the singular values at least
``RANK_TOL`` · max(1, σ_max) (the loader's rank rule, `linkopt.io`'s check of a file)

    free motions = { v : J v = 0 },  rank J = #{σ_i ≥ 10⁻⁹ · max(1, σ_1)}                 (M2)

With the motors free (C_FK without its motor rows), a mechanism needs exactly one free motion per
motor; fewer and it is *locked*: a closed loop binds (a planar loop whose axes are not parallel, a
spherical loop whose axes miss one centre, `linkopt.model.faulty_loop_axis`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model import Mechanism
from .constraints import evaluate, layout
from .state import State, rest_state

__all__ = ["RANK_TOL", "null_space", "free_motions", "Mobility", "mobility", "is_locked"]

#: a singular value below RANK_TOL · max(1, σ_max) counts as zero (M2)
RANK_TOL = 1e-9


def null_space(J: np.ndarray, tol: float = RANK_TOL) -> np.ndarray:
    """The free motions of ``J`` as orthonormal rows ``(k, n)`` (M2); every direction for no rows.
    Raises `numpy.linalg.LinAlgError` where the SVD does not converge."""
    n = J.shape[1]
    if J.shape[0] == 0:
        return np.eye(n)
    sv, V = np.linalg.svd(J)[1:]
    sv_full = np.zeros(n)
    sv_full[: len(sv)] = sv
    free = int(np.sum(sv_full < tol * max(1.0, float(sv_full[0]))))
    return V[n - free:]


def free_motions(J: np.ndarray) -> int:
    """Columns − rank of ``J`` (M2); all columns for no rows."""
    n = J.shape[1]
    if J.shape[0] == 0:
        return n
    sv = np.linalg.svd(J, compute_uv=False)
    return n - int(np.sum(sv >= RANK_TOL * max(1.0, float(sv[0]))))


@dataclass(frozen=True)
class Mobility:
    """The free motions at a state: ``free`` with the motors free (the joints' rows only), ``locked``
    with them locked (C_FK), each an orthonormal basis ``(k, 6n)`` of tangent vectors (``[δx/L, δθ]``
    per body), (M2)."""

    free: np.ndarray
    locked: np.ndarray

    @property
    def dof(self) -> int:
        """Degrees of freedom with the motors free (DOF = 6n − rank of the joints' rows)."""
        return int(self.free.shape[0])

    @property
    def uncontrolled(self) -> int:
        """Free motions left with the motors locked: motions no motor controls."""
        return int(self.locked.shape[0])


def mobility(mech: Mechanism, state: State | None = None) -> Mobility:
    """The free motions of ``mech`` at ``state`` (default: rest) with its motors free and locked.
    Raises `numpy.linalg.LinAlgError` where the Jacobian is not finite or its SVD fails."""
    s = rest_state(mech) if state is None else state
    lay = layout(mech, "fk")
    with np.errstate(all="ignore"):
        J = evaluate(lay, s, None)[1]
    if not np.all(np.isfinite(J)):
        raise np.linalg.LinAlgError("the constraint Jacobian is not finite")
    return Mobility(null_space(np.delete(J, lay.target_rows, axis=0)), null_space(J))


def is_locked(mech: Mechanism) -> bool:
    """Fewer free motions at rest than motors (a closed loop binds); False where nothing can be said
    (the Jacobian is not finite or its SVD fails)."""
    try:
        return mobility(mech).dof < mech.n_motors
    except np.linalg.LinAlgError:
        return False
