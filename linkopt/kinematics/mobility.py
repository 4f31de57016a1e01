r"""Mobility: how many free motions a mechanism has at a state with its motors free (and locked).

With J (m, 6n) a constraint Jacobian at the state (homogenized tangent, `constraints`), the free
motions are its null space: 6n − rank J, the rank counting the singular values at least
1e-9 · max(1, σ_max) (the loader's rank rule, `linkopt.io`'s check of a file). With the motors free
(C_FK without its motor rows), a mechanism needs exactly one free motion per motor; fewer and it is
*locked*: a closed loop binds (a planar loop whose axes are not parallel, a spherical loop whose
axes miss one centre), which is what a built copy of a rigid spherical linkage with its joints a
little off does (`linkopt.analysis.robustness`).
"""

from __future__ import annotations

import numpy as np

from ..model import Mechanism
from .constraints import evaluate, layout
from .state import State, rest_state

__all__ = ["free_motions", "mobility", "RANK_TOL"]

#: a singular value below RANK_TOL · max(1, σ_max) counts as zero
RANK_TOL = 1e-9


def free_motions(J: np.ndarray) -> int:
    """Columns − rank of ``J`` (the module's rank rule); all columns for no rows."""
    n = J.shape[1]
    if J.shape[0] == 0:
        return n
    sv = np.linalg.svd(J, compute_uv=False)
    return n - int(np.sum(sv >= RANK_TOL * max(1.0, float(sv[0]))))


def mobility(mech: Mechanism, state: State | None = None) -> int:
    """The free motions of ``mech`` at ``state`` (default: rest) with its motors free (DOF); −1 if the
    Jacobian is not finite or its SVD fails (nothing can be said)."""
    s = rest_state(mech) if state is None else state
    lay = layout(mech, "fk")
    with np.errstate(all="ignore"):
        J = evaluate(lay, s, None)[1]
    J = np.delete(J, lay.target_rows, axis=0)
    if not np.all(np.isfinite(J)):
        return -1
    try:
        return free_motions(J)
    except np.linalg.LinAlgError:
        return -1
