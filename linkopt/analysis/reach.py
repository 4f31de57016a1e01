r"""Why a target was not reached: singularity-limited or out of reach, and which limit stopped it.

The IK sample (eq. 4) minimizes f_BK + f_c(f_sing) over the motor box; f_c switches on at α−,
so a sample can stop short of a target that a pose meets with f_sing above α−. For each target
whose IK sample did not reach it (f_BK > REACH_TOL) the diagnosis solves the same IK problem
without the barrier, from the IK sample's state, motor bounds kept:

    a_D = argmin_{a ∈ [a_min, a_max]}  f_BK(b^t, s(a)),   f_BK = ½‖C_BK(b^t, s)‖²        (D1)

(`ik_sample` with ``barrier=False``: the same trust region and FK continuation, no wall short of
a fold of the FK). Then

* f_BK(a_D) ≤ REACH_TOL: *singularity-limited*, a pose meets the target, with f_sing(s(a_D))
  (above α−, or at most α− where only the path to it crosses f_sing > α−);
* otherwise *out of reach* on the rest pose's assembly branch; the limit at the closest pose
  a_D is, in this order,

      motor range:         a_D,i at a bound of motor i with ∂f_BK/∂ã_i pushing outward      (D2)
                           (g = (J_BK ds/dã)ᵀ C_BK; lower bound: g_i > 0, upper: g_i < 0)
      joint limit:         a limit of a passive joint with margin m_k ≤ LIMIT_NEAR at a_D   (D3)
                           (`linkopt.kinematics.joint_limit_margins` (M1)) that the descent −g
                           would cross: (∂m_k/∂δ · ds/dã) · g > 0 (where m_k has no slope,
                           a cone at its apex τ = 0: a small step down −g, measured, lowers it)
      workspace boundary:  f_sing(s(a_D)) > α+, a singular configuration of the chain: the
                           nearer kind by σ_min (backward: σ_min BK → 0, the end effector
                           cannot move on; forward: the FK folds, the continuation stops)
      local minimum:       none of these (f_BK stationary at a regular pose inside the range).

Only unreached targets are diagnosed; a diagnosis costs about one IK sample.

A backward solve (end effector → pose, `kinematics.solve_backward_path`) continues C_BK from
rest with the motors passive: it does not see the forward system, and goes through a fold of the
FK (a type II singularity, σ_min FK → 0) without a word, to a pose on another assembly branch, or
stops on one. `judge_backward` says whether the pose it found is one the motors give (the check's
meaning of reached), in this order:

      singular:     J_FK or J_BK at the pose loses rank (`kinematics.free_motions`, the loader's
                    rank rule): the motors (or the end effector) do not hold it there;
      reached:      the FK continued from rest to the pose's motors ends where f_BK(b^t) ≤ REACH_TOL;
      not reached:  the motors drive the mechanism from rest elsewhere (the mirror pose beyond a
                    fold) or cannot; the target then gets the check's own verdict (`ik_sample` from
                    rest, `diagnose_target`): out of reach, and what stopped it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from ..kinematics import (
    LIMIT_NEAR,
    State,
    evaluate,
    free_motions,
    joint_limit_jacobian,
    joint_limit_margins,
    joint_limit_values,
    layout,
    motor_values,
    retract,
    solve_forward_path,
)
from ..model import Mechanism, System
from .samples import REACH_TOL, IKSample, ik_sample
from .thresholds import Thresholds

__all__ = ["Reach", "LimitKind", "BoundHit", "ReachDiagnosis", "ReachSummary", "diagnose_target", "diagnose_reach",
           "REACH_WORDS", "LIMIT_KINDS", "DIAGNOSIS_ITERATIONS", "BackwardJudgement", "judge_backward"]

#: what a check says of a target
Reach = Literal["reached", "singularity-limited", "out-of-reach"]
REACH_WORDS: tuple[Reach, ...] = ("reached", "singularity-limited", "out-of-reach")
#: what stopped a target
LimitKind = Literal["singularity", "motor_range", "joint_limit", "workspace_boundary", "local_minimum"]
LIMIT_KINDS: tuple[LimitKind, ...] = ("singularity", "motor_range", "joint_limit", "workspace_boundary",
                                      "local_minimum")
#: the trust region's iteration budget of (D1)
DIAGNOSIS_ITERATIONS = 60
_AT_BOUND = 1e-9  # |ã − bound| below this (homogenized units) is at the bound


@dataclass(frozen=True)
class BoundHit:
    """A motor (D2) or a passive joint (D3) at a bound of its range at the closest pose, pushed outward.

    ``index`` in the mechanism's motors (a motor) or joints (a joint); ``side`` "lower"/"upper"
    (a cone: "upper"); ``value`` the bound (SI); joints: ``limit`` "range"/"cone", ``angle`` the
    reading limited, ``is_length`` whether it is a length."""

    name: str
    index: int
    side: Literal["lower", "upper"]
    value: float
    limit: str = "range"
    angle: int = 0
    is_length: bool = False


@dataclass
class ReachDiagnosis:
    """One target's verdict. ``reach``; ``limit`` (None where reached); ``closest`` the barrier-free
    IK sample (D1) (None where reached: the IK sample is the pose); ``motors`` the motors at a bound
    there (D2); ``joints`` the passive joints at a limit there (D3);
    ``singularity`` the nearer kind at the closest pose ("fk"/"bk"); ``seconds`` the diagnosis's time."""

    reach: Reach
    limit: LimitKind | None = None
    closest: IKSample | None = field(default=None, repr=False)
    motors: tuple[BoundHit, ...] = ()
    joints: tuple[BoundHit, ...] = ()
    singularity: System | None = None
    seconds: float = 0.0

    @property
    def f_sing(self) -> float | None:
        """f_sing at the pose that meets the target (singularity-limited) or comes closest (out of reach)."""
        return None if self.closest is None else float(self.closest.measure.f_sing)


@dataclass
class ReachSummary:
    """The diagnoses of an evaluation's targets, in grid order, and their total time."""

    diagnoses: list[ReachDiagnosis]
    seconds: float

    def count(self, reach: Reach) -> int:
        return sum(d.reach == reach for d in self.diagnoses)

    def of(self, reach: Reach) -> list[int]:
        """Indices (grid order) of the targets with this verdict."""
        return [i for i, d in enumerate(self.diagnoses) if d.reach == reach]


def _f_bk_gradient(mech: Mechanism, s: IKSample) -> np.ndarray:
    """∂f_BK/∂ã at the closest pose, g = (J_BK ds/dã)ᵀ C_BK."""
    loc = s.local
    C = evaluate(layout(mech, "bk"), s.state, s.target, jac=False)[0]
    return (loc.Jb @ loc.dsdat).T @ C


def _motors_at_bounds(mech: Mechanism, s: IKSample, g: np.ndarray) -> tuple[BoundHit, ...]:
    """(D2) at the closest pose: the motors at a bound whose f_BK gradient points outward."""
    loc = s.local
    lo, hi = mech.motor_bounds()
    v = loc.v
    out = []
    for i, m in enumerate(mech.motors):
        at = s.a[i] * v[i]
        if np.isfinite(lo[i]) and at - lo[i] * v[i] <= _AT_BOUND and g[i] > 0:
            out.append(BoundHit(m.name, i, "lower", float(lo[i])))
        elif np.isfinite(hi[i]) and hi[i] * v[i] - at <= _AT_BOUND and g[i] < 0:
            out.append(BoundHit(m.name, i, "upper", float(hi[i])))
    return tuple(out)


def _joints_at_limits(mech: Mechanism, s: IKSample, g: np.ndarray) -> tuple[BoundHit, ...]:
    """(D3) at the closest pose: the passive joints at a limit that descending f_BK would cross."""
    if not mech.joint_limits:
        return ()
    m, dm = joint_limit_jacobian(mech, s.state)
    q = joint_limit_values(mech, s.state)
    dmda = dm @ s.local.dsdat
    push = dmda @ g  # > 0: the descent −g lowers the margin
    apex = _apex_push(mech, s, g, m) if np.any(np.linalg.norm(dmda, axis=1) < _FLAT) else None
    out = []
    for k, (ji, lim) in enumerate(mech.joint_limits):
        flat = np.linalg.norm(dmda[k]) < _FLAT  # no first-order reading (a cone at zero tilt, its apex)
        if m[k] <= LIMIT_NEAR and (push[k] > 0 if not flat else apex[k] > 0):
            upper = lim.kind == "cone" or lim.upper - q[k] <= q[k] - lim.lower
            out.append(BoundHit(mech.joints[ji].name, ji, "upper" if upper else "lower",
                                float(lim.upper if upper else lim.lower), lim.kind, lim.angle, lim.is_length))
    return tuple(out)


_FLAT = 1e-9  # ‖∂m_k/∂ã‖ below this: the margin has no first-order slope there
_PROBE = 1e-6  # the descent's probe step where it has none (homogenized)


def _apex_push(mech: Mechanism, s: IKSample, g: np.ndarray, m: np.ndarray) -> np.ndarray:
    """How much a small step down −g lowers each margin, measured (for a margin without a slope: a cone's
    tilt τ ≥ 0 at τ = 0 grows whichever way the axis tilts, so a cone narrower than `LIMIT_NEAR` holds
    every pose near rest, and the first-order test of (D3) sees nothing)."""
    norm = float(np.linalg.norm(g))
    if not norm > 0:
        return np.zeros_like(m)
    step = retract(mech, s.state, s.local.dsdat @ (-_PROBE * g / norm))
    return m - joint_limit_margins(mech, step)


def diagnose_target(mech: Mechanism, ik: IKSample, th: Thresholds, *,
                    max_iter: int = DIAGNOSIS_ITERATIONS) -> ReachDiagnosis:
    """The verdict on one IK sample's target (module docstring): "reached" at once if it is
    (f_BK ≤ REACH_TOL), else (D1) from the sample's state and the limit at its end."""
    if ik.f_bk <= REACH_TOL:
        return ReachDiagnosis("reached")
    t0 = time.perf_counter()
    d = ik_sample(mech, ik.target, th, start_a=ik.a, start_state=ik.state, max_iter=max_iter, barrier=False)
    kind = d.measure.kind
    if d.f_bk <= REACH_TOL:
        return ReachDiagnosis("singularity-limited", "singularity", d, singularity=kind,
                              seconds=time.perf_counter() - t0)
    g = _f_bk_gradient(mech, d)
    motors = _motors_at_bounds(mech, d, g)
    joints = _joints_at_limits(mech, d, g)
    if motors:
        limit: LimitKind = "motor_range"
    elif joints:
        limit = "joint_limit"
    elif d.measure.f_sing > th.alpha_plus:
        limit = "workspace_boundary"
    else:
        limit = "local_minimum"
    return ReachDiagnosis("out-of-reach", limit, d, motors=motors, joints=joints, singularity=kind,
                          seconds=time.perf_counter() - t0)


def diagnose_reach(mech: Mechanism, ev, *, max_iter: int = DIAGNOSIS_ITERATIONS) -> ReachSummary:
    """`diagnose_target` for every target of an evaluation (only unreached ones cost anything)."""
    t0 = time.perf_counter()
    out = [diagnose_target(mech, ik, ev.thresholds, max_iter=max_iter) for ik in ev.ik]
    return ReachSummary(out, time.perf_counter() - t0)


@dataclass
class BackwardJudgement:
    """`judge_backward`'s verdict on a backward solve's pose. ``ok``: the motors give it from rest;
    ``singular``: "fk"/"bk" where that Jacobian loses rank at the pose (else None); ``motors_pose``: where
    the pose's motors take the mechanism from rest by FK (None if that path stops short); ``diagnosis``:
    the check's verdict on the target where the motors do not reach it (else None)."""

    ok: bool
    singular: System | None = None
    motors_pose: State | None = None
    diagnosis: ReachDiagnosis | None = None


def judge_backward(mech: Mechanism, target: np.ndarray, state: State, th: Thresholds) -> BackwardJudgement:
    """Whether the pose ``state`` a backward solve found for ``target`` (SI) is one the motors reach from
    rest (module docstring: singular, reached, not reached with the check's diagnosis)."""
    for kind in ("fk", "bk"):
        _, J = evaluate(layout(mech, kind), state, None)
        if not np.all(np.isfinite(J)) or free_motions(J) > 0:
            return BackwardJudgement(False, singular=kind)
    fk = solve_forward_path(mech, motor_values(mech, state), limits=True)
    pose = fk.x if fk.success else None
    if pose is not None:
        C = evaluate(layout(mech, "bk"), pose, np.asarray(target, dtype=float), jac=False)[0]
        if 0.5 * float(C @ C) <= REACH_TOL:
            return BackwardJudgement(True, motors_pose=pose)
    d = diagnose_target(mech, ik_sample(mech, np.asarray(target, dtype=float), th), th)
    return BackwardJudgement(False, motors_pose=pose, diagnosis=d)
