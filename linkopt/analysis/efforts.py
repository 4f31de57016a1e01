r"""The static motor efforts that hold a load at a pose (issue 22), by virtual work.

With the motors a (n_m,) and the sensitivity ds/da of eq. 2 (6n × n_m, homogenized tangent per SI
motor unit, `linkopt.kinematics.ds_da`), a force F (N) at a point of body B with local (= rest)
coordinates r, or a torque T (N·m) on B, is held by the motor efforts

    τ = −(∂p/∂a)ᵀ F,   ∂p/∂a = L D_x − [R_B r]× D_θ           (force at p = x_B + R_B r)    (EF1)
    τ = −(∂ω_B/∂a)ᵀ T,  ∂ω_B/∂a = D_θ                          (torque on B)

(virtual work: τᵀ δa + Fᵀ δp = 0 for every motion the joints allow), D_x, D_θ the rows of ds/da
of B's position (÷ L) and rotation; τ_i in N·m for a revolute motor (per rad) and N for a
prismatic one (per m). A load on the ground needs no effort.

Where the motors lose control of the mechanism — a *forward* singularity, σ_min(∂C_FK/∂s) → 0 —
ds/da grows without bound (eq. 2: JᵀJ becomes singular) and so do the efforts: a load pushing
along the motion the locked motors no longer hold needs an unbounded effort. At a *backward*
singularity (the workspace boundary, σ_min(∂C_BK/∂s) → 0) ds/da stays finite, and a load along the
locked direction is carried by the structure (the five-bar's outstretched leg needs no torque to
hold a pull along it).

Ratios r_i = τ_i / τ_max,i for the motors with an ``effort`` limit; the pose passes when
max |r_i| ≤ 1. Smooth maximum for the adversarial search (`SOFT_RATIO`):

    R_τ = τ_s log Σ_i (exp(r_i/τ_s) + exp(−r_i/τ_s))  ≥ max_i |r_i|                       (EF2)

and its gradient in the homogenized motors ã by forward differences of τ(s) along each column of
ds/dã (step 10⁻⁷/‖·‖∞, as (G1) of `local`): no extra FK solve.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..kinematics import State, ds_da, homogenization, layout, pose_of
from ..model import GROUND, Mechanism
from ._physical_measure_kernels import effort_jacobian_k, efforts_k
from .physical_kernels import physical_kernels

__all__ = ["Efforts", "motor_efforts", "efforts_at", "has_effort_limits", "SOFT_RATIO", "effort_limits"]

#: the smooth maximum's width τ_s (EF2), in effort ratios
SOFT_RATIO = 0.02


@dataclass(frozen=True)
class Efforts:
    """The efforts (EF1) at a pose: ``values`` (n_m,) SI; ``ratios`` (n_m,) τ_i/τ_max,i (0 where a
    motor is unlimited); the motor with the largest |ratio| (``worst``) and that ratio; the smooth
    maximum ``soft`` (EF2) and its gradient in ã when asked for."""

    values: np.ndarray
    ratios: np.ndarray
    worst: int
    ratio: float
    soft: float
    gradient: np.ndarray | None = None


def effort_limits(mech: Mechanism) -> np.ndarray:
    """Each motor's effort limit (SI), inf where it has none ``(n_motors,)`` (cached on the model)."""
    return mech.derived("effort_limits", lambda: np.array([m.effort if m.effort is not None else math.inf
                                                          for m in mech.motors]))


def _inverse_limits(mech: Mechanism) -> np.ndarray:
    """1/τ_max per motor, 0 where unlimited (cached)."""
    return mech.derived("inverse_effort_limits", lambda: 1.0 / effort_limits(mech))


def has_effort_limits(mech: Mechanism) -> bool:
    """Whether the design has a load and a motor with an effort limit."""
    return mech.load is not None and any(m.effort is not None for m in mech.motors)


def _load_args(mech: Mechanism):
    """(body, torque?, vector, local point) of the load for the kernels (`_kernels`; cached)."""
    def build():
        load = mech.load
        r = np.zeros(3) if load.kind == "torque" else np.array(load.point(mech), dtype=float)
        return int(load.body), load.kind == "torque", np.array(load.vector, dtype=float), r
    return mech.derived("load_args", build)


def motor_efforts(mech: Mechanism, state: State, dsda: np.ndarray | None = None) -> np.ndarray:
    """τ of (EF1) at ``state`` ``(n_motors,)`` SI; ``dsda``: ds/da there if known (else computed).
    Zero without a load."""
    load = mech.load
    if load is None or load.body == GROUND:
        return np.zeros(mech.n_motors)
    D = ds_da(mech, state) if dsda is None else dsda
    physical_kernels(mech)
    return efforts_k(pose_of(state), np.ascontiguousarray(D), _load_args(mech), float(mech.reference_length))


def _soft(ratios: np.ndarray) -> tuple[float, np.ndarray]:
    """(EF2) and ∂R_τ/∂r (plain floats: a handful of motors, called per iterate of the search)."""
    z = [float(x) / SOFT_RATIO for x in ratios]
    top = max(max(z), -min(z))
    up, down = [math.exp(x - top) for x in z], [math.exp(-x - top) for x in z]
    total = math.fsum(up) + math.fsum(down)
    return SOFT_RATIO * (top + math.log(total)), np.array([(u - d) / total for u, d in zip(up, down)])


def efforts_at(mech: Mechanism, state: State, dsda: np.ndarray | None = None, *, gradient: bool = False,
               dsdat: np.ndarray | None = None) -> Efforts:
    """The efforts, their ratios and (EF2) at an assembled ``state``; ``dsda``: ds/da there if known (and
    ``dsdat`` ds/dã); ``gradient``: ∂R_τ/∂ã too."""
    lay = layout(mech, "fk")
    D = ds_da(mech, state) if dsda is None else dsda
    tau = motor_efforts(mech, state, D)
    inv = _inverse_limits(mech)
    ratios = tau * inv
    n = len(ratios)
    worst = int(np.argmax(np.abs(ratios))) if n else 0
    soft, dr = _soft(ratios) if n else (0.0, np.zeros(0))
    grad = None
    if gradient:
        grad = np.zeros(n)
        if mech.load is not None and mech.load.body != GROUND and n:
            Dt = np.ascontiguousarray(D / homogenization(lay) if dsdat is None else dsdat)
            physical_kernels(mech)
            dtau = effort_jacobian_k(lay.packed, pose_of(state), lay.G, Dt, _load_args(mech), tau, lay.no_targets)
            grad = (inv[:, None] * dtau).T @ dr
    return Efforts(tau, ratios, worst, float(abs(ratios[worst])) if n else 0.0, soft, grad)
