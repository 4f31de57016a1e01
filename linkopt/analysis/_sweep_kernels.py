r"""Compiled kernel of the dense check's two-way flood (`sweep.dense_check`): whether the FK continuation
step from one cell's BK state lands on its neighbour's, for many neighbour pairs in one call.

For cells j → k with BK states s_j, s_k, motors a_j, a_k (SI), J_j = ∂C_FK/∂s at s_j with σ_j = σ_min(J_j),
the FK target Jacobian G ``(m, n_m)`` and the homogenization w ``(n_m,)`` (`kinematics.homogenization`),
Δa = a_k − a_j and ℓ = ‖w ⊙ Δa‖∞, the step lands on s_k when (`sweep._fk_step_lands_on`, the rules
`CONTINUATION_RULES`: ℓ_max, β, Δ_s, κ)

    0 < ℓ ≤ min(ℓ_max, β σ_j),   δ = −(J_jᵀJ_j)⁻¹ J_jᵀ G Δa   (K1, by LU, `solvers.solve_k`),
    ‖δ‖∞ ≤ Δ_s,   ‖s_k ⊖ (s_j ⊕ δ)‖∞ ≤ ¼ κ ‖δ‖∞                                          (LO1)

(⊕, ⊖: `retract_k`, `difference_k`, homogenized by L). Where J_jᵀJ_j is singular for LU the answer is no.

Shapes: ``pos (N, n, 3)``, ``quat (N, n, 4)`` the cells' BK states, ``J (N, m, 6n)`` their J_FK, ``sig (N,)``,
``motors (N, n_m)``, ``pairs (P, 2)`` int64 rows ``[j, k]``; out ``(P,)`` bool. ``rules`` is
``(ℓ_max, β, Δ_s, κ)``.
"""

from __future__ import annotations

import numpy as np

from ..jit import njit
from ..kinematics import difference_k, retract_k
from ..solvers import solve_k

__all__ = ["lands_on_k"]


@njit(inline=True)
def _normal_equations(J, G, D):
    """(JᵀJ, Jᵀ(G D)) by loops (numba's ``@`` compiles seconds of BLAS wrappers into each kernel)."""
    m, c = J.shape
    GD = np.zeros(m)
    for r in range(m):
        for i in range(D.shape[0]):
            GD[r] += G[r, i] * D[i]
    A = np.zeros((c, c))
    b = np.zeros(c)
    for r in range(m):
        for i in range(c):
            x = J[r, i]
            if x != 0.0:  # J is 8–13 % filled
                b[i] += x * GD[r]
                for q in range(c):
                    A[i, q] += x * J[r, q]
    return A, b


@njit
def lands_on_k(pos, quat, J, sig, motors, pairs, G, w, L, rules):
    """(LO1) for each pair ``[j, k]`` of ``pairs`` (module docstring)."""
    max_step, beta, max_state_step, kappa = rules
    P, nm = pairs.shape[0], motors.shape[1]
    out = np.zeros(P, dtype=np.bool_)
    for p in range(P):
        j, k = pairs[p, 0], pairs[p, 1]
        D = np.empty(nm)
        total = 0.0
        for i in range(nm):
            D[i] = motors[k, i] - motors[j, i]
            total = max(total, abs(D[i] * w[i]))
        if total == 0.0 or total > min(max_step, beta * sig[j]):
            continue
        pred, ok = solve_k(*_normal_equations(J[j], G, D))
        if not ok:
            continue
        pn = 0.0
        for x in pred:
            pn = max(pn, abs(x))
        if not pn <= max_state_step:
            continue
        moved = retract_k((pos[j], quat[j]), -pred, L)
        corr = 0.0
        for x in difference_k((pos[k], quat[k]), moved, L):
            corr = max(corr, abs(x))
        out[p] = corr <= 0.25 * kappa * pn
    return out
