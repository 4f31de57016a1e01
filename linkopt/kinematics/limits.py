r"""Joint limits of passive joints: their readings at a state and the margins to their bounds.

A limit (`linkopt.model.JointLimit`) bounds one reading q of a joint: an angle or a slide of
the joint's relative motion R_Aᵀ R_B (the readings of the motors and of the end-effector joint
angles, constraints (P3)/(P4)), or the tilt τ = π/2 − e of a spherical joint's third axis
(`linkopt.model.joints` (C1)). The readings are the rows of a third `Layout` (kind
``"limits"``: no joint rows, one target row per limit, evaluated at zero targets by the same
compiled kernel), so that ``measure`` returns q (SI). The margin of limit k, homogenized
(w = 1 for angles, 1/L for lengths, as the targets of `homogenization`),

    range [lo, hi]:   m_k = w · min(q − lo, hi − q)          cone c:   m_k = c − τ          (M1)

is negative where the limit is violated. ∂q/∂δ is the Layout's Jacobian (cone: −∂e/∂δ).
A mechanism with no limits has an empty vector and costs nothing (no Layout is built).
`limits_crossed` names the limits a state violates (`LimitHit`), `limit_phrase` says one in the
file's units ("joint elbow_l at its limit -45°").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model import Mechanism
from .constraints import evaluate, homogenization, layout, measure
from .state import State

__all__ = ["joint_limit_values", "joint_limit_margins", "joint_limit_jacobian", "within_joint_limits",
           "LimitHit", "limits_crossed", "limit_phrase", "LIMIT_TOL", "LIMIT_NEAR"]

#: a margin above −LIMIT_TOL (homogenized) is inside its limit (the solver's round-off)
LIMIT_TOL = 1e-10
#: a margin (homogenized) at most this is at its limit (a sampler stops short of a wall by the
#: trust radius it shrank to: a failed solve quarters it)
LIMIT_NEAR = 1e-3


def _bounds(mech: Mechanism) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per limit ``(lower, upper, is_cone)``, SI (cone: −∞ and the half-angle, bounds of the tilt),
    derived once per model."""
    def build():
        lims = [lim for _, lim in mech.joint_limits]
        return (np.array([-np.inf if lim.kind == "cone" else lim.lower for lim in lims]),
                np.array([lim.upper for lim in lims]),
                np.array([lim.kind == "cone" for lim in lims], dtype=bool))
    return mech.derived("limit_bounds", build)


def _readings(mech: Mechanism, state: State) -> tuple[np.ndarray, np.ndarray]:
    """``(q, m)``: the readings and their margins (M1) at ``state``, one measure of the limits' Layout."""
    lo, hi, cone = _bounds(mech)
    lay = layout(mech, "limits")
    q = measure(lay, state)
    q = np.where(cone, 0.5 * np.pi - q, q)
    return q, homogenization(lay) * np.minimum(q - lo, hi - q)


def joint_limit_values(mech: Mechanism, state: State) -> np.ndarray:
    """q of every limit of ``mech.joint_limits`` at ``state`` (SI; a cone's tilt τ), ``(n_limits,)``."""
    return _readings(mech, state)[0] if mech.joint_limits else np.zeros(0)


def joint_limit_margins(mech: Mechanism, state: State) -> np.ndarray:
    """(M1) for every limit at ``state``, homogenized, ``(n_limits,)``; negative: violated."""
    return _readings(mech, state)[1] if mech.joint_limits else np.zeros(0)


def joint_limit_jacobian(mech: Mechanism, state: State) -> tuple[np.ndarray, np.ndarray]:
    """``(m, ∂m/∂δ)``: the margins (M1) and their derivatives ``(n_limits, 6n)`` by the
    homogenized state tangent (the side of each range nearer its bound)."""
    if not mech.joint_limits:
        return np.zeros(0), np.zeros((0, mech.n_state))
    lo, hi, cone = _bounds(mech)
    q, m = _readings(mech, state)
    _, J = evaluate(layout(mech, "limits"), state, None)
    dq = np.where(cone[:, None], -J, J)  # ∂(w q)/∂δ: the rows are w q (a cone's row is e = π/2 − τ)
    side = np.where(q - lo <= hi - q, 1.0, -1.0)
    return m, side[:, None] * dq


def within_joint_limits(mech: Mechanism, state: State, tol: float = LIMIT_TOL) -> bool:
    """Whether every limit holds at ``state`` (True at once where the mechanism has none)."""
    if not mech.joint_limits:
        return True
    return bool(np.all(joint_limit_margins(mech, state) >= -tol))


@dataclass(frozen=True)
class LimitHit:
    """A passive joint's limit crossed at a state. ``name`` and ``index`` the joint's (in
    ``mech.joints``); ``side`` "lower"/"upper" (a cone: "upper"); ``value`` the bound (SI);
    ``limit`` "range"/"cone"; ``angle`` the reading limited; ``is_length``; ``reading`` q there (SI)."""

    name: str
    index: int
    side: str
    value: float
    limit: str = "range"
    angle: int = 0
    is_length: bool = False
    reading: float = 0.0


def limits_crossed(mech: Mechanism, state: State, tol: float = LIMIT_TOL) -> tuple[LimitHit, ...]:
    """The limits of ``mech.joint_limits`` violated at ``state`` (margin (M1) below −``tol``), in
    file order; empty where every limit holds (at once where the mechanism has none)."""
    if not mech.joint_limits:
        return ()
    q, m = _readings(mech, state)
    out = []
    for k, (ji, lim) in enumerate(mech.joint_limits):
        if m[k] < -tol:
            upper = lim.kind == "cone" or q[k] > lim.upper
            out.append(LimitHit(mech.joints[ji].name, ji, "upper" if upper else "lower",
                                float(lim.upper if upper else lim.lower), lim.kind, lim.angle, lim.is_length,
                                float(q[k])))
    return tuple(out)


def limit_phrase(mech: Mechanism, hit) -> str:
    """"joint elbow_l at its limit -45°" (file units): a `LimitHit`, or anything with its fields
    ``name``, ``index``, ``value``, ``limit``, ``angle``, ``is_length``."""
    u = mech.units.length if hit.is_length else mech.units.angle
    v = hit.value / (mech.units.length_scale if hit.is_length else mech.units.angle_scale)
    unit = "°" if u == "deg" else f" {u}"
    if hit.limit == "cone":
        return f"joint {hit.name} at its cone {v:.4g}{unit}"
    which = "" if mech.joints[hit.index].spec.n_angles == 1 else f" (angle {hit.angle})"
    return f"joint {hit.name}{which} at its limit {v:.4g}{unit}"
