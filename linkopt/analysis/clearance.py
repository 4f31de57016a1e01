r"""The clearance of a design's solid parts at a pose (issue 22), and its smooth version.

With the checked pairs p = 1 … P of `linkopt.model.geometry` (capsules of two bodies that do not
touch by construction), the clearance at a state s is

    c(s) = min_p c_p(s),   c_p = d_p − r_p1 − r_p2                                        (CL3)

d_p the distance of the pair's segments at s (`_kernels` (CL1)): the smallest gap between
the surfaces of the parts of two bodies (negative: they overlap by that much). Where it must be
differentiated (the adversarial search, the design gradient), the soft minimum

    c_τ(s) = c(s) − τ log Σ_p exp(−(c_p(s) − c(s))/τ),   τ = `SOFT_FRACTION` · L          (CL4)
    ∂c_τ/∂δ = Σ_p w_p ∂c_p/∂δ,   w_p = exp(−(c_p − c)/τ) / Σ_q exp(−(c_q − c)/τ)

(c − τ log P ≤ c_τ ≤ c, smooth wherever each c_p is) with ∂c_p/∂δ of (CL2) in the homogenized
tangent δ (6n,). Lengths are SI (m); L is the reference length.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..kinematics import State, pose_of
from ..model import Mechanism
from ._physical_measure_kernels import clearances_k
from .physical_kernels import physical_kernels

__all__ = ["Clearance", "clearance", "SOFT_FRACTION", "has_clearance"]

#: the soft minimum's length τ (CL4) as a fraction of the reference length
SOFT_FRACTION = 0.01


@dataclass(frozen=True)
class Clearance:
    """The clearance (CL3) at a state: ``value`` (m; inf without a checked pair), the two bodies of
    the closest pair (model indices; None without a pair), its closest points (2, 3) (m), the soft
    minimum ``soft`` (CL4) and its gradient ``gradient`` ∂c_τ/∂δ (6n,) when asked for."""

    value: float
    bodies: tuple[int, int] | None
    points: np.ndarray | None
    soft: float
    gradient: np.ndarray | None = None


def has_clearance(mech: Mechanism) -> bool:
    """Whether the design has solid parts with at least one pair to check."""
    cs = mech.capsule_set()
    return cs is not None and len(cs.pairs) > 0


def clearance(mech: Mechanism, state: State, gradient: bool = False) -> Clearance:
    """(CL3) and (CL4) at ``state``; ``gradient``: also ∂c_τ/∂δ."""
    cs = mech.capsule_set()
    if cs is None or len(cs.pairs) == 0:
        return Clearance(math.inf, None, None, math.inf, np.zeros(mech.n_state) if gradient else None)
    physical_kernels(mech)
    c, pts, G = clearances_k((cs.body, cs.p0, cs.p1, cs.radius), cs.pairs, pose_of(state),
                             float(mech.reference_length), bool(gradient))
    i = int(np.argmin(c))
    tau = SOFT_FRACTION * mech.reference_length
    e = np.exp(-(c - c[i]) / tau)
    total = float(e.sum())
    soft = float(c[i] - tau * math.log(total))
    grad = (e / total) @ G if gradient else None
    A, B = (int(x) for x in cs.body_pairs[i])
    return Clearance(float(c[i]), (A, B), pts[i].copy(), soft, grad)
