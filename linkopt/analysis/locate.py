r"""Locating a singularity from a sample (beyond the paper), eq. (L1).

    Δṽ = −σ g / ‖g‖²,   g = ∂σ/∂ṽ = uᵀ DJ[ds/dṽ] w   (G1 with ds/dṽ of eq. 2)      (L1)

Newton steps that drive σ = σ_min of the flagged Jacobian J ``(m, 6n)`` to zero (u, w its
singular vectors; ṽ ``(k,)`` the walked coordinates, homogenized; ‖Δṽ‖∞ ≤ 0.05, end-effector
steps kept in the target box). An adversarial sample settles where f_sing ≈ α_t (ψ's minimum),
some way off the singular set; to say where the singularity itself is, the walk goes along the
other system's coordinates, where that Jacobian's singular set is a regular hypersurface
(σ ∝ distance): an ``"fk"`` (forward) singularity, J_FK, is followed in end-effector space by
BK; a ``"bk"`` (backward) one, J_BK, in motor space by FK (`linkopt.model.kinds`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kinematics import Continuation, State, evaluate, layout, measure, motor_values
from ..model import SYSTEMS, Mechanism, System
from ..solvers import min_singular_triplet, sensitivity_matrix
from .local import sigma_derivatives

__all__ = ["SingularPoint", "locate_singularity"]


@dataclass
class SingularPoint:
    """Where a singularity was located from a sample (`locate_singularity`)."""

    kind: System  # "fk": forward (σ_min of J_FK → 0); "bk": backward (J_BK)
    a: np.ndarray  # motors (SI)
    b: np.ndarray  # end effector (SI)
    state: State
    sigma: float  # σ_min of the flagged Jacobian there
    sigma_start: float
    success: bool  # σ fell below ``rtol`` × its start value
    nit: int
    message: str


def locate_singularity(mech: Mechanism, state: State, kind: System, *, lower: np.ndarray | None = None,
                       upper: np.ndarray | None = None, rtol: float = 1e-6, max_iter: int = 40,
                       max_step: float = 0.05) -> SingularPoint:
    """Newton steps (L1) from an assembled ``state`` to the nearest point where the
    ``kind`` system's Jacobian is singular ("fk": forward, "bk": backward). ``lower``/``upper``:
    a box (SI) for the walked coordinates (the target box for a forward singularity)."""
    if kind not in SYSTEMS:
        raise ValueError(f"kind must be 'fk' (forward) or 'bk' (backward), not {kind!r}")
    sing_lay = layout(mech, kind)
    walk = "bk" if kind == "fk" else "fk"
    # the walked coordinates' box: the target box (or none) for end-effector values, motor ranges for motors
    lo_b, hi_b = mech.motor_bounds() if kind == "bk" else (lower, upper)
    cont = Continuation(mech, walk, measure(layout(mech, walk), state), state)
    v = cont.v

    def sigma_and_grad(s, dsdv):
        _, J = evaluate(sing_lay, s, None)
        sig, u, w = min_singular_triplet(J)
        if u is None:
            return 0.0, np.zeros(dsdv.shape[1])
        (g,) = sigma_derivatives(mech, s, dsdv / v, [(sing_lay, J, u, w)])  # per homogenized unit
        return sig, g

    sig, g = sigma_and_grad(cont.s, cont.dsdv)
    sig0, nit, message = sig, 0, "iteration limit reached"
    while nit < max_iter:
        if sig <= rtol * sig0:
            message = "σ_min fell below its tolerance"
            break
        gg = float(g @ g)
        if gg == 0.0:
            message = "σ_min is stationary"
            break
        step = -sig * g / gg  # homogenized
        big = float(np.abs(step).max())
        if big > max_step:
            step *= max_step / big
        accepted = False
        for _ in range(12):
            x = cont.x + step / v
            if lo_b is not None:
                x = np.clip(x, lo_b, hi_b)
            if np.array_equal(x, cont.x):
                break
            sol = cont.solve(x)
            if sol is not None:
                s_new, J_new = sol
                dsdv = sensitivity_matrix(J_new, cont.G)
                sig_new, g_new = sigma_and_grad(s_new, dsdv)
                if sig_new < sig:
                    cont.accept(x, s_new, J_new, dsdv=dsdv)
                    sig, g, accepted = sig_new, g_new, True
                    break
            step *= 0.5
        nit += 1
        if not accepted:
            message = "no step decreases σ_min (the box's edge, or a minimum of σ_min above 0)"
            break
    s = cont.s
    return SingularPoint(kind, motor_values(mech, s), measure(layout(mech, "bk"), s), s, float(sig),
                         float(sig0), bool(sig <= rtol * sig0), nit, message)

