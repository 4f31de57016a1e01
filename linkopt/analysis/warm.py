r"""Warm starts of a perturbed copy's samples from its nominal design's (the certificate's copies, R1-R2).

A copy differs from its nominal design by a fraction of a millimetre, so each of the nominal's samples
(motors a, state s on the rest pose's assembly branch) is a few Newton steps from the copy's. The
nominal state is projected onto the copy at the same motors,

    s' = argmin_s ½‖C_FK'(a, s)‖²  from s  (Levenberg–Marquardt, eq. 1 of the copy),            (WS1)

accepted when it converges, stays within the joint limits and moves the state by at most Δ_s = 0.1
(homogenized, the continuation's own step bound within which a corrector keeps its branch, K1);
otherwise the copy's sample is started cold. An IK sample (eq. 4) starts from (a, s') and the
adversarial sample (eq. 5) from the nominal adversarial sample's projection, its regularizer still
about the copy's own IK sample. Cold and warm starts converge to the same samples up to the
solvers' tolerances; where a warm IK sample misses its target the cold start decides, so that a
copy never fails because of its warm start. The cold adversarial sample descends F (eq. 5) from
the copy's IK sample, so it ends at or below F there; a warm one is kept only if it does too,

    F(ã_warm) ≤ F(ã_IK)                                                                        (WS2)

(else, or where it cannot be evaluated, the cold start decides): a warm start that lands in
another basin than the IK sample's, away from a singularity the copy's IK sample sits next to
(the copy moved its IK sample onto the singularity, not the nominal's adversarial one), cannot
pass a copy that the cold start flags.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..kinematics import State, difference, solve_forward, within_joint_limits
from ..model import Mechanism
from .samples import AdversarialSample, AdversarialWeights, IKSample, adversarial_sample, adversarial_value, ik_sample
from .thresholds import Thresholds

__all__ = ["SampleStarts", "projected_state", "warm_ik_sample", "warm_adversarial_sample", "MAX_PROJECTION"]

#: the largest move (‖Δ‖∞, homogenized) of a projected state (WS1): the continuation's Δ_s
MAX_PROJECTION = 0.1


@dataclass(frozen=True)
class SampleStarts:
    """The nominal design's samples, per target in grid order: the IK samples' and the adversarial
    samples' (motors SI, state); picklable, sent once with the certificate's judge."""

    ik: tuple[tuple[np.ndarray, State], ...]
    adversarial: tuple[tuple[np.ndarray, State, np.ndarray | None], ...]  # and BFGS's last inverse Hessian

    @classmethod
    def of(cls, ev) -> "SampleStarts | None":
        """The starts of a `DesignEvaluation` (None if it has no IK or adversarial samples)."""
        terms = getattr(ev, "terms", {})
        if "reachability" not in terms or "singularity" not in terms:
            return None
        return cls(tuple((np.array(s.a), s.state) for s in ev.ik),
                   tuple((np.array(s.a), s.state, s.hess_inv) for s in ev.adversarial))

    @property
    def nbytes(self) -> int:
        """The memory its arrays take (bytes): what keeping many copies' starts costs."""
        def size(x):
            return 0 if x is None else (x.positions.nbytes + x.quaternions.nbytes if isinstance(x, State) else x.nbytes)
        return sum(size(x) for sample in (*self.ik, *self.adversarial) for x in sample)


def projected_state(mech: Mechanism, a: np.ndarray, s: State) -> State | None:
    """(WS1): ``s`` moved onto ``mech``'s FK at motors ``a``, or None (not converged, beyond a joint
    limit, or further than `MAX_PROJECTION`)."""
    res = solve_forward(mech, a, start=s)
    if not res.success or not within_joint_limits(mech, res.x):
        return None
    if float(np.abs(difference(mech, res.x, s)).max(initial=0.0)) > MAX_PROJECTION:
        return None
    return res.x


def warm_ik_sample(mech: Mechanism, starts: SampleStarts, i: int, target: np.ndarray, th: Thresholds) -> IKSample:
    """Target ``i``'s IK sample (eq. 4) from the nominal's, projected; cold where that fails or misses."""
    if i < len(starts.ik):
        a, s = starts.ik[i]
        s1 = projected_state(mech, a, s)
        if s1 is not None:
            sample = ik_sample(mech, target, th, start_a=a, start_state=s1)
            if sample.reached:
                return sample
    return ik_sample(mech, target, th)


def warm_adversarial_sample(mech: Mechanism, starts: SampleStarts, i: int, ik: IKSample, th: Thresholds,
                            weights: AdversarialWeights) -> AdversarialSample:
    """Target ``i``'s adversarial sample (eq. 5) from the nominal's, projected; from ``ik`` where that fails
    or ends above F at ``ik`` (WS2)."""
    if i < len(starts.adversarial):
        a, s, H = starts.adversarial[i]
        s1 = projected_state(mech, a, s)
        if s1 is not None:
            sample = adversarial_sample(mech, ik, th, weights, start=(a, s1, H))
            if sample.objective <= adversarial_value(mech, ik.state, ik.a, ik.a, th, weights, local=ik.local,
                                                     want_grad=False)[0]:
                return sample
    return adversarial_sample(mech, ik, th, weights)
