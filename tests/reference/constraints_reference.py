r"""The constraints in plain numpy: the cross-check of the compiled kernel (tests only; it was linkopt.kinematics.reference).

Evaluates the same C(v, s) and J = ∂C/∂δ as `constraints.evaluate` (B1, P4; equations in
`constraints`), vectorized over the base rows of a `Layout`'s packed arrays, written
independently of `_kernels.constraints_k`: rotation matrices by `spatial.quat_to_matrix`,
cross products by ``numpy.cross``, the angle rows' derivative by the quotient rule.
"""

from __future__ import annotations

import numpy as np

from linkopt.kinematics import Layout, State
from linkopt.model import quat_to_matrix

__all__ = ["evaluate_reference"]


def evaluate_reference(lay: Layout, state: State, targets: np.ndarray | None = None):
    """``(C (m,), J (m, 6n))`` like `constraints.evaluate`, in numpy."""
    ki, kf, ai, af, nd, L = lay.packed[:6]
    n = state.positions.shape[0]
    R = np.concatenate([quat_to_matrix(state.quaternions), np.eye(3)[None]])
    X = np.concatenate([state.positions, np.zeros((1, 3))])
    F, A, B, t = ki.T
    u, rA, rB, gamma, c, tau = kf[:, 0:3], kf[:, 3:6], kf[:, 6:9], kf[:, 9], kf[:, 10], kf[:, 11]
    tg = np.append(np.zeros(len(lay.target_rows)) if targets is None else np.asarray(targets, float), 0.0)
    f = np.einsum("kij,kj->ki", R[F], u)
    GA, GB = np.einsum("kij,kj->ki", R[A], rA), np.einsum("kij,kj->ki", R[B], rB)
    g = gamma[:, None] * (X[B] - X[A]) + GB - GA
    beta = np.sum(f * g, axis=1) - c - tau * tg[t]
    Jb = np.zeros((len(ki), 6 * (n + 1)))
    rows = np.arange(len(ki))
    for body, lin, rot in ((A, -(L * gamma)[:, None] * f, np.cross(f, GA + (F == A)[:, None] * g)),
                           (B, (L * gamma)[:, None] * f, np.cross(GB, f))):
        for i in range(3):
            Jb[rows, 6 * body + i] = lin[:, i]
            Jb[rows, 6 * body + 3 + i] = rot[:, i]
    Jb = Jb[:, : 6 * n]
    y, x1 = beta[ai[:, 0]], beta[ai[:, 1]]
    has2 = ai[:, 2] >= 0
    x2 = np.where(has2, beta[np.maximum(ai[:, 2], 0)], 0.0)
    x = np.where(has2, np.hypot(x1, x2), x1)
    ang = (af * np.arctan2(y, x) - tg[ai[:, 3]] + np.pi) % (2 * np.pi) - np.pi
    dx = np.where(has2[:, None], (x1[:, None] * Jb[ai[:, 1]] + x2[:, None] * Jb[np.maximum(ai[:, 2], 0)])
                  / np.where(x == 0, 1.0, x)[:, None], Jb[ai[:, 1]])
    Ja = (af / (x * x + y * y))[:, None] * (x[:, None] * Jb[ai[:, 0]] - y[:, None] * dx)
    return np.concatenate([beta[:nd], ang]), np.concatenate([Jb[:nd], Ja])
