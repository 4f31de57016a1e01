r"""Sensitivities of an assembled state to its targets (paper eq. 2).

With f = ½ CᵀC = 0 at an assembled state, ∂²f/∂s² = JᵀJ and ∂²f/∂a∂s = JᵀG, so the
implicit function theorem gives

    ds/da = −(JᵀJ)⁻¹ Jᵀ G_FK   (6n × n_m),   ds/db = −(JᵀJ)⁻¹ Jᵀ G_BK   (6n × n_b),   (K2)

J = ∂C/∂δ ``(m, 6n)`` at the state, G = ∂C/∂a or ∂C/∂b ``(m, n_targets)``. ds is in
homogenized tangent coordinates (state.py, T1) per SI unit of a or b.
"""

from __future__ import annotations

import numpy as np

from ..model import Mechanism
from ..solvers import sensitivity_matrix
from .constraints import evaluate, layout, target_jacobian
from .state import State

__all__ = ["sensitivity", "ds_da", "ds_db"]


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
