r"""A physical measure over the target box (issue 22): the clearance of the solid parts or the motors'
effort ratio, judged like f_sing (paper §IV): at the IK samples, then at adversarial samples that look
for the worst pose near each (`worst_pose` (WP1)), per target the worse of the two.

With the measure's exact value m (worse when smaller: the clearance c (m), or −max_i |τ_i|/τ_max,i) and
its limit m* (clearance.min, or −1), target t's value and violation are

    m_t = min(m(s_IK^t), m(s_W^t)),   v_t = max(0, m* − m_t)                                    (PM1)

(a sample outside the target box does not count). The design passes when every v_t = 0. The term of
f_design and its margin once feasible:

    f_m = 1/#t Σ_t (v_t/ℓ)²,     u = ℓ / (ℓ + min_t m_t − m*)   (≤ 1 when it passes)             (PM2)

with ℓ the measure's unit: max(clearance.min, 0.01 L) for the clearance, 1 for the ratio. The partial
gradient with the sample motors frozen (§V), for the state s(a; p) of a frozen motor vector a:

    ∂f_m/∂p = −2/#t Σ_t (v_t/ℓ²) dm_t/dp,   dm/dp_i ≈ (m(p + h e_i, s ⊕ h D_i) − m(p − h e_i, s ⊖ h D_i)) / 2h   (PM3)

D = ds/dp = −(JᵀJ)⁻¹ Jᵀ ∂C_FK/∂p (IFT, as in `design`), the designs p ± h e_i evaluated at the state
moved along D (what the capsules and the load's point do with the design, and how the state follows).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..kinematics import State, evaluate, layout, retract
from ..model import Mechanism
from ..numerics import sensitivity_matrix
from .clearance import has_clearance
from .efforts import has_effort_limits
from .samples import AdversarialWeights, IKSample
from .thresholds import Thresholds
from .worst_pose import CLEARANCE, EFFORT, PoseMeasure, WorstPose, in_box, pose_sensitivity, worst_pose

__all__ = ["MeasureSample", "MeasureEvaluation", "evaluate_measure", "measure_limit", "measure_unit",
           "measure_gradient", "physical_measures"]


def physical_measures(mech: Mechanism) -> tuple[PoseMeasure, ...]:
    """The measures a design is judged by: the clearance where it has parts to check, the efforts
    where it has a load and an effort limit."""
    return tuple(pm for pm, on in ((CLEARANCE, has_clearance(mech)), (EFFORT, has_effort_limits(mech))) if on)


def measure_limit(mech: Mechanism, pm: PoseMeasure) -> float:
    """m* of (PM1): clearance.min (m), or −1 (an effort ratio of 1)."""
    return float(mech.geometry.clearance_min) if pm is CLEARANCE else -1.0


def measure_unit(mech: Mechanism, pm: PoseMeasure) -> float:
    """ℓ of (PM2)."""
    if pm is CLEARANCE:
        return max(float(mech.geometry.clearance_min), 0.01 * mech.reference_length)
    return 1.0


@dataclass
class MeasureSample:
    """Target t's worse pose (PM1): its motors, state, end effector, value, what is worst there (bodies,
    motor), and whether it came from the IK sample or the adversarial one."""

    a: np.ndarray
    state: State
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
        """Σ_t v_t / ℓ: how much the design violates the limit, for ranking (0 when it passes)."""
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
    """The worse of the IK sample (if in the box) and its adversarial one (if it found a pose in it)."""
    best = None
    if in_box(mech, ik.b):
        pv = pm.at(mech, ik.state, pose_sensitivity(mech, ik.a, ik.state, None if ik.local is None else ik.local.Jf),
                   False)
        best = MeasureSample(ik.a, ik.state, ik.b, pv.value, pv.detail, "ik")
    if adv.inside and (best is None or adv.value.value < best.value):
        best = MeasureSample(adv.a, adv.state, adv.b, adv.value.value, adv.value.detail, "adversarial")
    return best


def evaluate_measure(mech: Mechanism, pm: PoseMeasure, ik: list[IKSample], th: Thresholds,
                     weights: AdversarialWeights) -> MeasureEvaluation:
    """(PM1) over the IK samples of an evaluation: an adversarial sample from each (`worst_pose`)."""
    adv = [worst_pose(mech, s, th, weights, pm) for s in ik]
    return MeasureEvaluation(pm.name, [_sample(s, pm, mech, a) for s, a in zip(ik, adv)], adv,
                             measure_limit(mech, pm), measure_unit(mech, pm))


def _value_at(mech: Mechanism, pm: PoseMeasure, a: np.ndarray, s: State) -> float:
    return pm.at(mech, s, pose_sensitivity(mech, a, s), False).value


def measure_gradient(mech: Mechanism, pm: PoseMeasure, ev: MeasureEvaluation, plus: list[Mechanism],
                     minus: list[Mechanism], hs: np.ndarray) -> np.ndarray:
    """∂f_m/∂p of (PM3) with the samples' motors frozen; ``plus``/``minus`` the designs p ± h_i e_i."""
    n_p = len(hs)
    grad = np.zeros(n_p)
    T = len(ev.samples)
    lay = layout(mech, "fk")
    for s, v in zip(ev.samples, ev.violations):
        if s is None or v == 0.0:
            continue
        J = evaluate(lay, s.state, s.a)[1]
        dC = np.stack([(evaluate(layout(plus[i], "fk"), s.state, s.a, jac=False)[0]
                        - evaluate(layout(minus[i], "fk"), s.state, s.a, jac=False)[0]) / (2 * hs[i])
                       for i in range(n_p)], axis=1)
        D = sensitivity_matrix(J, dC)
        dm = np.array([(_value_at(plus[i], pm, s.a, retract(mech, s.state, hs[i] * D[:, i]))
                        - _value_at(minus[i], pm, s.a, retract(mech, s.state, -hs[i] * D[:, i]))) / (2 * hs[i])
                       for i in range(n_p)])
        grad += -2.0 * v / ev.unit ** 2 * dm / T
    return grad
