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
      joint limit:         (passive joints have no limits yet: never reported)
      workspace boundary:  f_sing(s(a_D)) > α+, a singular configuration of the chain: the
                           nearer kind by σ_min (backward: σ_min BK → 0, the end effector
                           cannot move on; forward: the FK folds, the continuation stops)
      local minimum:       none of these (f_BK stationary at a regular pose inside the range).

Only unreached targets are diagnosed; a diagnosis costs about one IK sample.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from ..kinematics import evaluate, layout
from ..model import Mechanism, System
from .design import REACH_TOL, DesignEvaluation
from .samples import IKSample, ik_sample
from .thresholds import Thresholds

__all__ = ["Reach", "LimitKind", "BoundHit", "ReachDiagnosis", "ReachSummary", "diagnose_target", "diagnose_reach",
           "REACH_WORDS", "LIMIT_KINDS", "DIAGNOSIS_ITERATIONS"]

#: what a check says of a target
Reach = Literal["reached", "singularity-limited", "out-of-reach"]
REACH_WORDS: tuple[Reach, ...] = ("reached", "singularity-limited", "out-of-reach")
#: what stopped a target; "joint_limit" is reserved for passive joint limits (not in the format yet)
LimitKind = Literal["singularity", "motor_range", "joint_limit", "workspace_boundary", "local_minimum"]
LIMIT_KINDS: tuple[LimitKind, ...] = ("singularity", "motor_range", "joint_limit", "workspace_boundary",
                                      "local_minimum")
#: the trust region's iteration budget of (D1)
DIAGNOSIS_ITERATIONS = 60
_AT_BOUND = 1e-9  # |ã − bound| below this (homogenized units) is at the bound


@dataclass(frozen=True)
class BoundHit:
    """A motor (later: a joint) at a bound of its range at the closest pose, pushed outward (D2).

    ``index`` in the mechanism's motors; ``side`` "lower"/"upper"; ``value`` the bound (SI)."""

    name: str
    index: int
    side: Literal["lower", "upper"]
    value: float


@dataclass
class ReachDiagnosis:
    """One target's verdict. ``reach``; ``limit`` (None where reached); ``closest`` the barrier-free
    IK sample (D1) (None where reached: the IK sample is the pose); ``motors`` the motors at a bound
    there (D2); ``joints`` the joints at a limit (always empty until passive joints have limits);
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


def _motors_at_bounds(mech: Mechanism, s: IKSample) -> tuple[BoundHit, ...]:
    """(D2) at the closest pose: the motors at a bound whose f_BK gradient points outward."""
    loc = s.local
    lo, hi = mech.motor_bounds()
    v = loc.v
    C = evaluate(layout(mech, "bk"), s.state, s.target, jac=False)[0]
    g = (loc.Jb @ loc.dsdat).T @ C  # ∂f_BK/∂ã
    out = []
    for i, m in enumerate(mech.motors):
        at = s.a[i] * v[i]
        if np.isfinite(lo[i]) and at - lo[i] * v[i] <= _AT_BOUND and g[i] > 0:
            out.append(BoundHit(m.name, i, "lower", float(lo[i])))
        elif np.isfinite(hi[i]) and hi[i] * v[i] - at <= _AT_BOUND and g[i] < 0:
            out.append(BoundHit(m.name, i, "upper", float(hi[i])))
    return tuple(out)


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
    motors = _motors_at_bounds(mech, d)
    if motors:
        limit: LimitKind = "motor_range"
    elif d.measure.f_sing > th.alpha_plus:
        limit = "workspace_boundary"
    else:
        limit = "local_minimum"
    return ReachDiagnosis("out-of-reach", limit, d, motors=motors, singularity=kind,
                          seconds=time.perf_counter() - t0)


def diagnose_reach(mech: Mechanism, ev: DesignEvaluation, *, max_iter: int = DIAGNOSIS_ITERATIONS) -> ReachSummary:
    """`diagnose_target` for every target of an evaluation (only unreached ones cost anything)."""
    t0 = time.perf_counter()
    out = [diagnose_target(mech, ik, ev.thresholds, max_iter=max_iter) for ik in ev.ik]
    return ReachSummary(out, time.perf_counter() - t0)
