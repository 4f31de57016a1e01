r"""Sensitivities of an assembled state to its targets (paper eq. 2).

With f = ½ CᵀC = 0 at an assembled state, ∂²f/∂s² = JᵀJ and ∂²f/∂a∂s = JᵀG, so the
implicit function theorem gives

    ds/da = −(JᵀJ)⁻¹ Jᵀ G_FK   (6n × n_m),   ds/db = −(JᵀJ)⁻¹ Jᵀ G_BK   (6n × n_b),   (K2)

J = ∂C/∂δ ``(m, 6n)`` at the state, G = ∂C/∂a or ∂C/∂b ``(m, n_targets)``. ds is in
homogenized tangent coordinates (state.py, T1) per SI unit of a or b.

On the backward solutions (motors passive), the motors follow the end effector as
da/db = (∂a/∂δ) ds/db ``(n_m, n_b)``, ∂a/∂δ the motor rows of J_FK (homogenized by a positive
weight each). A fold of the FK (a forward singularity: σ_min FK → 0) is where det(da/db) passes
through zero, so its sign (`fold_sign`) flips between two backward poses on either side of one:
a backward path that crosses a fold, which its own continuation does not see, shows it.   (FS1)
"""

from __future__ import annotations

import numpy as np

from ..model import Mechanism
from ..solvers import sensitivity_matrix
from .constraints import evaluate, layout, target_jacobian
from .state import State

__all__ = ["sensitivity", "ds_da", "ds_db", "fold_sign"]


def sensitivity(mech: Mechanism, state: State, kind: str = "fk") -> np.ndarray:
    """(K2): ds/da (``kind="fk"``) or ds/db (``"bk"``), shape ``(6n, n_targets)``."""
    lay = layout(mech, kind)
    _, J = evaluate(lay, state, None)
    G = target_jacobian(lay)
    return sensitivity_matrix(J, G)


def ds_da(mech: Mechanism, state: State) -> np.ndarray:
    """ds/da at an assembled state (eq. 2), ``(6n, n_motors)``."""
    return sensitivity(mech, state, "fk")


def ds_db(mech: Mechanism, state: State) -> np.ndarray:
    """ds/db at an assembled state, ``(6n, n_ee)``."""
    return sensitivity(mech, state, "bk")


def fold_sign(mech: Mechanism, state: State) -> int:
    """(FS1): the sign of det(da/db) at a backward pose, +1 or −1 (0 where it is singular or not finite)."""
    lay = layout(mech, "fk")
    _, J = evaluate(lay, state, None)
    with np.errstate(all="ignore"):
        d = float(np.linalg.det(J[lay.target_rows] @ ds_db(mech, state)))
    return int(np.sign(d)) if np.isfinite(d) else 0
