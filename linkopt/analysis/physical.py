r"""A physical measure over the target box (issue 22), what the terms of f_design made of it read (the
clearance of the solid parts, `linkopt.analysis.terms.clearance`, and the motors' effort ratio under the
load, `linkopt.analysis.terms.effort`; their shared machinery `linkopt.analysis.terms.box_measure`), judged like f_sing (paper §IV): at the IK samples, then at adversarial
samples that look for the worst pose near each (`worst_pose` (WP1)), per target the worse of the two.

With the measure's exact value m (worse when smaller: the clearance c (m), or −max_i |τ_i|/τ_max,i) and
its limit m* (clearance.min, or −1), target t's value and violation are

    m_t = min(m(s_IK^t), m(s_W^t)),   v_t = max(0, m* − m_t)                                    (PM1)

(a sample outside the target box does not count). The design passes when every v_t = 0. The term of
f_design, its ranking violation and its margin once feasible (`Term.usage`, the robust stage (RB2)):

    f_m = 1/#t Σ_t (v_t/ℓ)²,   V_m = Σ_t v_t/ℓ,   u = ℓ / (ℓ + min_t m_t − m*)  (< 1 when it passes)   (PM2)

with ℓ the measure's unit: max(clearance.min, 0.01 L) for the clearance, 1 for the ratio. The partial
gradient with the sample motors frozen (§V), for the state s(a; p) of a frozen motor vector a:

    ∂f_m/∂p = −2/#t Σ_t (v_t/ℓ²) dm_t/dp,   dm/dp_i ≈ (m(p + h e_i, s ⊕ h D_i) − m(p − h e_i, s ⊖ h D_i)) / 2h   (PM3)

D = ds/dp at frozen motors (`FrozenDesign.state_sensitivity`, IFT as eq. 2), the designs p ± h e_i
evaluated at the state moved along D (what the capsules and the load's point do with the design, and how
the state follows). A check's dense sweep (``--dense``) evaluates m at every reached cell too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..kinematics import retract
from ..model import Mechanism
from .objective import FrozenDesign
from .samples import AdversarialWeights, IKSample
from .thresholds import Thresholds
from .worst_pose import PoseMeasure, WorstPose, pose_sensitivity, worst_pose

__all__ = ["MeasureSample", "MeasureEvaluation", "evaluate_measure", "measure_gradient"]


@dataclass
class MeasureSample:
    """Target t's worse pose (PM1): its motors, state, end effector, value, what is worst there (bodies,
    motor), and whether it came from the IK sample or the adversarial one."""

    a: np.ndarray
    state: Any
    b: np.ndarray
    value: float
    detail: object
    source: str  # "ik" | "adversarial"


@dataclass
class MeasureEvaluation:
    """One measure over the box: per target its worse sample (None: no pose of the target in the box),
    the adversarial samples, the limit and unit; the term, violation and margin of (PM1)-(PM2)."""

    name: str
    samples: list[MeasureSample | None]
    adversarial: list[WorstPose]
    limit: float
    unit: float

    @property
    def violations(self) -> np.ndarray:
        return np.array([0.0 if s is None else max(0.0, self.limit - s.value) for s in self.samples])

    @property
    def value(self) -> float:
        """f_m of (PM2)."""
        v = self.violations / self.unit
        return float(np.mean(v * v)) if len(v) else 0.0

    @property
    def violation(self) -> float:
        """V_m of (PM2): how much the design violates the limit, for ranking (0 when it passes)."""
        return float(self.violations.sum() / self.unit)

    @property
    def passes(self) -> bool:
        return bool(np.all(self.violations == 0.0))

    def worst(self) -> tuple[int, MeasureSample] | None:
        """(target index, sample) of the worst value over the box; values within 1e-9 of the unit of it
        tie and the first in grid order is taken (mirror-symmetric samples tie to rounding, which alone
        must not decide which pair or motor a verdict names)."""
        pairs = [(i, s) for i, s in enumerate(self.samples) if s is not None]
        if not pairs:
            return None
        top = min(s.value for _, s in pairs)
        return next((i, s) for i, s in pairs if s.value <= top + 1e-9 * self.unit)

    @property
    def margin(self) -> float:
        """u of (PM2): the share of the allowed room the worst pose uses (1 at the limit, ∞ beyond it)."""
        w = self.worst()
        if w is None:
            return 0.0
        room = w[1].value - self.limit
        return self.unit / (self.unit + room) if room > -self.unit else math.inf


def _sample(ik: IKSample, pm: PoseMeasure, mech: Mechanism, adv: WorstPose) -> MeasureSample | None:
    """The worse of the IK sample (if it counts as in the box: `worst_pose`) and its adversarial one (if it found a
    pose in the box)."""
    best = None
    if adv.start_inside:  # the IK sample's value, computed where the search started
        best = MeasureSample(ik.a, ik.state, ik.b, adv.start.value, adv.start.detail, "ik")
    if adv.inside and (best is None or adv.value.value < best.value):
        best = MeasureSample(adv.a, adv.state, adv.b, adv.value.value, adv.value.detail, "adversarial")
    return best


def evaluate_measure(mech: Mechanism, pm: PoseMeasure, ik: list[IKSample], th: Thresholds,
                     weights: AdversarialWeights, limit: float, unit: float, tell=None) -> MeasureEvaluation:
    """(PM1) over the IK samples of an evaluation: an adversarial sample from each (`worst_pose`);
    ``tell(k)``: k samples done."""
    adv = []
    for s in ik:
        adv.append(worst_pose(mech, s, th, weights, pm))
        if tell is not None:
            tell(len(adv))
    return MeasureEvaluation(pm.name, [_sample(s, pm, mech, a) for s, a in zip(ik, adv)], adv, limit, unit)


def _value_at(mech: Mechanism, pm: PoseMeasure, a: np.ndarray, s) -> float:
    return pm.at(mech, s, pose_sensitivity(mech, a, s), False).value


def measure_gradient(frozen: FrozenDesign, pm: PoseMeasure, ev: MeasureEvaluation):
    """∂f_m/∂p of (PM3) with the samples' motors frozen, one contribution ``(n_params,)`` per violating target."""
    T = len(ev.samples)
    mech, hs = frozen.mech, frozen.hs
    for s, v in zip(ev.samples, ev.violations):
        if s is None or v == 0.0:
            continue
        D = frozen.state_sensitivity(s.state, s.a)
        dm = np.array([(_value_at(frozen.plus[i], pm, s.a, retract(mech, s.state, hs[i] * D[:, i]))
                        - _value_at(frozen.minus[i], pm, s.a, retract(mech, s.state, -hs[i] * D[:, i]))) / (2 * hs[i])
                       for i in range(frozen.n)])
        yield -2.0 * v / ev.unit ** 2 * dm / T
