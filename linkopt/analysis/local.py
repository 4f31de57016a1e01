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
    pose_of,
    retract,
)
from ..model import Mechanism
from ..solvers import reciprocal
from ._kernels import local_k
from .singularity import SingularityMeasure
from .thresholds import Thresholds

__all__ = ["LocalQuantities", "sigma_derivatives", "measure_with_gradient", "ee_residual", "adversarial_data"]


#: tangent step of the forward differences of J in (G1): truncation ~ h, rounding ~ 1e-16/h
_FD_STEP = 1e-7
_NONE = np.zeros((0, 0))
_E = np.zeros(0)
#: `_kernels.local_k`'s ``adv`` tuple when no adversarial objective is asked for (typed as a real one:
#: one compiled specialization)
NO_OBJECTIVE = (False, _E, _E, _E, _E, _E, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0, np.zeros(0, dtype=np.int64), _E)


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
                 Jb: np.ndarray | None = None, *, gradients: bool = False, objective: tuple = NO_OBJECTIVE):
        lay_f, lay_b = layout(mech, "fk"), layout(mech, "bk")
        self.mech, self.s, self.a = mech, s, np.asarray(a, dtype=float)
        self.v = homogenization(lay_f)
        self.Jf, self.Jb, self.dsda, self.dsdat, self._tf, self._tb, g, self.objective = local_k(
            lay_f.packed, lay_b.packed, pose_of(s), self.a, lay_f.G, _NONE if Jf is None else np.ascontiguousarray(Jf),
            _NONE if Jb is None else np.ascontiguousarray(Jb), self.v, gradients,
            objective)  # SI ds/da; σ's vectors; (G1) if asked (else on demand); eq. 5's (F, ∂F/∂ã, b) if asked
        self.sf, self.sb = float(self._tf[0]), float(self._tb[0])
        self.f = reciprocal(self.sf) + reciprocal(self.sb)
        self._g = g if (gradients or objective[0]) else None

    @property
    def measure(self) -> SingularityMeasure:
        return SingularityMeasure(self.f, self.sf, self.sb)

    def sigma_gradients(self) -> tuple[np.ndarray, np.ndarray]:
        """(∂σ_F/∂ã, ∂σ_B/∂ã), (G1): forward differences of both Jacobians along each ds/dã_i (computed by
        `_kernels.local_k` again, the Jacobians given, when they were not asked for at construction)."""
        if self._g is None:
            self._g = LocalQuantities(self.mech, self.s, self.a, self.Jf, self.Jb, gradients=True)._g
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


def adversarial_data(mech: Mechanism, th: Thresholds, weights, a_ik_tilde: np.ndarray) -> tuple:
    """`_kernels.local_k`'s ``adv`` tuple: F of eq. 5 and its gradient about ``a_ik_tilde`` (homogenized), with the
    `samples.AdversarialWeights` ``weights``, evaluated as `samples.adversarial_value` does."""
    lay_b, at, w, f64 = layout(mech, "bk"), th.alpha_t, weights, lambda x: np.ascontiguousarray(x, dtype=float)
    kb = np.log(w.m / w.M) / np.asarray(w.eps, dtype=float)  # as `thresholds.barrier` has it
    return (True, f64(a_ik_tilde), f64(w.rho), f64(w.lower), f64(w.upper), f64(kb), float(w.M), float(w.w1), float(w.w2),
            float(at), float(th.alpha_plus), float((th.alpha_plus - at) ** 2), 2.0,
            np.ascontiguousarray(lay_b.target_rows, dtype=np.int64), f64(lay_b.target_scale))
