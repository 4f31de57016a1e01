r"""Local quantities at an assembled state: both Jacobians, σ_min's, ds/dã, and ∂σ/∂ã (G1).

    ∂σ/∂ã_i = uᵀ (∂J/∂ã_i) w,   ∂J/∂ã_i = D J(s)[ds/dã_i]                  (G1)

for a simple singular value σ of J (u ``(m,)``, w ``(6n,)`` its singular vectors), with
ds/dã ``(6n, n_m)`` by eq. 2 and ã = a · v the homogenized motors. This is what the models of
eq. 4' and 5 need for f = 1/σ_F + 1/σ_B (eq. 3): ∂f/∂ã = −σ_F⁻² ∂σ_F/∂ã − σ_B⁻² ∂σ_B/∂ã. The
directional derivative of each Jacobian along ds/dã_i is a forward difference of J along that
tangent direction, from the J already known at s (step 1e-7: relative error ~1e-7, checked
against finite differences of f through FK in the tests) — no extra FK solve.
"""

from __future__ import annotations

import numpy as np

from ..kinematics import (
    State,
    evaluate,
    homogenization,
    layout,
    retract,
    target_jacobian,
)
from ..model import Mechanism
from ..numerics import reciprocal, sensitivity_matrix
from ..solvers import min_singular_triplet, sigma_min
from .singularity import SingularityMeasure

__all__ = ["LocalQuantities", "sigma_derivatives", "measure_with_gradient", "ee_residual"]


#: tangent step of the forward differences of J in (G1): truncation ~ h, rounding ~ 1e-16/h
_FD_STEP = 1e-7


def sigma_derivatives(mech: Mechanism, s: State, D: np.ndarray, pairs) -> list[np.ndarray]:
    """(G1) along each column D_i (6n,) of D: ∂σ/∂t_i = uᵀ (J(retract(s, h D_i)) − J) w / h, a
    forward difference with h = _FD_STEP/‖D_i‖∞, for each ``(layout, J, u, w)`` in ``pairs``
    (J at s, u and w σ_min's singular vectors, None: a zero derivative); one retraction per column."""
    out = [np.zeros(D.shape[1]) for _ in pairs]
    for i in range(D.shape[1]):
        d = D[:, i]
        nd = float(np.abs(d).max())
        if nd == 0.0:
            continue
        h = _FD_STEP / nd
        sp = retract(mech, s, h * d)
        for g, (lay, J, u, w) in zip(out, pairs):
            if u is not None:
                g[i] = float(u @ ((evaluate(lay, sp, None)[1] - J) @ w)) / h
    return out


class LocalQuantities:
    """What the models need at one assembled state: both Jacobians, σ's, ds/dã, and ∂σ/∂ã on demand.

    ``Jf``, ``Jb``: ∂C_FK/∂s, ∂C_BK/∂s (computed unless given); ``v`` (n_m,): homogenization;
    ``dsda`` (6n, n_m): ds/da (SI, eq. 2), ``dsdat`` = ds/dã; ``sf``, ``sb``: σ_min of Jf, Jb;
    ``f``: f_sing (eq. 3).
    """

    def __init__(self, mech: Mechanism, s: State, a: np.ndarray, Jf: np.ndarray | None = None,
                 Jb: np.ndarray | None = None):
        lay_f, lay_b = layout(mech, "fk"), layout(mech, "bk")
        self.mech, self.s, self.a = mech, s, np.asarray(a, dtype=float)
        self.Jf = evaluate(lay_f, s, a)[1] if Jf is None else Jf
        self.Jb = evaluate(lay_b, s, None)[1] if Jb is None else Jb
        G = target_jacobian(lay_f)
        self.v = homogenization(lay_f)
        self.dsda = sensitivity_matrix(self.Jf, G)  # SI
        self.dsdat = self.dsda / self.v
        self.sf, self.sb = sigma_min(self.Jf), sigma_min(self.Jb)  # the singular vectors: on demand
        self.f = reciprocal(self.sf) + reciprocal(self.sb)
        self._g = None

    @property
    def measure(self) -> SingularityMeasure:
        return SingularityMeasure(self.f, self.sf, self.sb)

    def sigma_gradients(self) -> tuple[np.ndarray, np.ndarray]:
        """(∂σ_F/∂ã, ∂σ_B/∂ã), (G1): forward differences of both Jacobians along each ds/dã_i."""
        if self._g is None:
            mech = self.mech
            _, uf, wf = min_singular_triplet(self.Jf)
            _, ub, wb = min_singular_triplet(self.Jb)
            gf, gb = sigma_derivatives(mech, self.s, self.dsdat, [(layout(mech, "fk"), self.Jf, uf, wf),
                                                                    (layout(mech, "bk"), self.Jb, ub, wb)])
            self._g = (gf, gb)
        return self._g

    def f_gradient(self) -> np.ndarray:
        """∂f_sing/∂ã = −σ_F⁻² ∂σ_F/∂ã − σ_B⁻² ∂σ_B/∂ã."""
        gf, gb = self.sigma_gradients()
        return -(gf / self.sf**2 if self.sf > 0 else 0.0) - (gb / self.sb**2 if self.sb > 0 else 0.0)

    def ee_jacobian(self, lay_b) -> np.ndarray:
        """∂b/∂ã (SI per homogenized motor unit), from the BK rows that carry targets."""
        return (self.Jb[lay_b.target_rows] / (-lay_b.target_scale)[:, None]) @ self.dsdat


def measure_with_gradient(mech: Mechanism, state: State, a: np.ndarray, want_grad: bool = True, *,
                          Jf: np.ndarray | None = None, Jb: np.ndarray | None = None):
    """f_sing, its two σ_min and ∂f/∂ã; also ds/dã and the BK Jacobian (for reuse).

    ``Jf``/``Jb``: the FK/BK Jacobians at ``state`` if already known.
    Returns ``(SingularityMeasure, grad (n_m,) or None, ds_da_tilde (6n, n_m), J_BK)``.
    """
    loc = LocalQuantities(mech, state, a, Jf, Jb)
    return loc.measure, (loc.f_gradient() if want_grad else None), loc.dsdat, loc.Jb


def ee_residual(mech: Mechanism, state: State, target: np.ndarray) -> np.ndarray:
    """b(s) − b^t in SI (angles wrapped), read off the BK rows."""
    lay_b = layout(mech, "bk")
    C, _ = evaluate(lay_b, state, target, jac=False)
    return C[lay_b.target_rows] / (-lay_b.target_scale)

