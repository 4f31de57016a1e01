r"""Adversarial samples of a pose measure (issue 22): the worst pose near each IK sample, as eq. 5
looks for the nearest singularity.

For a measure g(s) that is worse when smaller — the clearance's soft minimum c_τ (`clearance` (CL4)),
or −log R_τ of the efforts' smooth maximum ratio (`efforts` (EF2)) — the sample solves, from an IK
sample a_IK with the FK state s(a) continued along the way (`samples.FKContinuation`, walls near a
forward singularity and at joint limits):

    min_ã  g(s(ã)) / ĝ + w1 ½ Σ_i ((ã_i − ã_IK,i)/ρ_i)² + (w2/M) Σ_k β(b_k(s))                  (WP1)

with the regularizers R1, R2 of eq. 5 (ρ the grid spacing mapped to motor i, β the box barriers of
eq. 10; `samples` docstring) and the measure's scale ĝ: L · max_i ρ_i for the clearance (the length
a body of the mechanism's size sweeps over one grid spacing), 1 for −log R_τ (one grid spacing away
is worth a factor e^½ in effort). Gradient: ∂g/∂ã = ∂g/∂δ · ds/dã (eq. 2) for the clearance, by the
forward differences of (EF2) for the efforts; projected BFGS with a step cap (`solvers.minimize_bfgs`).

The sample is the worst pose *inside the target box* among the IK sample and the accepted iterates,
by the exact measure (the clearance c of (CL3), the largest |τ_i|/τ_max,i): a pose just outside the
box, where R2 lets the search stray, is not held against the design (an IK sample that reached its
target counts as inside: its target is in the box, its residual may put it a hair outside a corner). ``inside`` is False when none
of them lies in the box (an IK sample that missed a target outside it and a search that never came
in): the target's reach then fails the design anyway.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..kinematics import State, evaluate, homogenization, layout, measure
from ..model import Mechanism
from ..solvers import minimize_bfgs, sensitivity_k
from .clearance import clearance
from .efforts import efforts_at
from .samples import AdversarialWeights, FKContinuation, IKSample
from .thresholds import Thresholds

__all__ = ["PoseValue", "PoseSensitivity", "pose_sensitivity", "PoseMeasure", "MAX_ITER", "MAX_STEP", "WorstPose", "worst_pose", "CLEARANCE", "EFFORT", "in_box"]

#: relative slack of the target box's bounds for a pose to count as inside it
_BOX_SLACK = 1e-9
#: BFGS iterations of one sample of (WP1), and its step cap in grid spacings (‖Δz‖∞): a quarter of a spacing
#: per step, two steps: the budget that found every violation a dense grid found on 120 random designs
#: near the shipped examples, at a quarter of an f_design evaluation of the five-bar for both measures
MAX_ITER = 2
MAX_STEP = 0.25


@dataclass(frozen=True)
class PoseValue:
    """A measure at a pose: ``value`` the exact one (worse when smaller: clearance m, or −ratio),
    ``smooth`` g of (WP1) and its gradient in ã (None if not asked), ``detail`` what is worst there
    (the pair of bodies, or the motor index)."""

    value: float
    smooth: float
    gradient: np.ndarray | None
    detail: object


@dataclass(frozen=True)
class PoseSensitivity:
    """What (WP1) needs at an assembled state: motors ``a`` (SI), the FK Jacobian ``J``, ds/da (SI,
    eq. 2) and ds/dã = ds/da / v (`linkopt.kinematics.homogenization`)."""

    a: np.ndarray
    J: np.ndarray
    dsda: np.ndarray
    dsdat: np.ndarray


def pose_sensitivity(mech: Mechanism, a: np.ndarray, state: State, J: np.ndarray | None = None) -> PoseSensitivity:
    """`PoseSensitivity` at an assembled state (J computed unless given)."""
    lay = layout(mech, "fk")
    J = evaluate(lay, state, a)[1] if J is None else J
    dsda = sensitivity_k(J, lay.G)
    return PoseSensitivity(np.asarray(a, dtype=float), J, dsda, dsda / homogenization(lay))


@dataclass(frozen=True)
class PoseMeasure:
    """A pose measure for (WP1): ``at(mech, state, sensitivity, grad)`` → `PoseValue`;
    ``scale(mech, ρ)`` → ĝ."""

    name: str
    at: Callable[[Mechanism, State, PoseSensitivity, bool], PoseValue]
    scale: Callable[[Mechanism, np.ndarray], float]


def _clearance_at(mech: Mechanism, state: State, ps: PoseSensitivity, grad: bool) -> PoseValue:
    c = clearance(mech, state, gradient=grad)
    return PoseValue(c.value, c.soft, None if not grad else c.gradient @ ps.dsdat, c.bodies)


def _effort_at(mech: Mechanism, state: State, ps: PoseSensitivity, grad: bool) -> PoseValue:
    e = efforts_at(mech, state, ps.dsda, gradient=grad, dsdat=ps.dsdat)
    soft = max(e.soft, 1e-300)
    return PoseValue(-e.ratio, -math.log(soft), None if not grad else -e.gradient / soft, e.worst)


#: the clearance of (CL3): smaller is worse
CLEARANCE = PoseMeasure("clearance", _clearance_at, lambda mech, rho: float(mech.reference_length * np.max(rho)))
#: the efforts' largest ratio |τ_i|/τ_max,i, as −ratio (smaller is worse)
EFFORT = PoseMeasure("effort", _effort_at, lambda mech, rho: 1.0)


@dataclass
class WorstPose:
    """One adversarial sample of (WP1): the worst pose in the box found from an IK sample."""

    a: np.ndarray
    state: State
    b: np.ndarray
    value: PoseValue
    inside: bool
    nit: int = 0
    nfev: int = 0
    #: the measure at the IK sample it started from, and whether that lies in the box
    start: PoseValue | None = None
    start_inside: bool = False


def _box_bounds(mech: Mechanism) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The target box's bounds widened by `_BOX_SLACK` of its size, as tuples (cached: `in_box` runs per iterate)."""
    def build():
        lo, hi = mech.target_lower, mech.target_upper
        slack = _BOX_SLACK * (hi - lo)
        return tuple(float(x) for x in lo - slack), tuple(float(x) for x in hi + slack)
    return mech.derived("box_bounds_slack", build)


def in_box(mech: Mechanism, b: np.ndarray) -> bool:
    """Whether end-effector values ``b`` (SI) lie in the target box (within `_BOX_SLACK` of its size)."""
    lo, hi = _box_bounds(mech)
    return all(low <= float(x) <= high for x, low, high in zip(b, lo, hi))


def worst_pose(mech: Mechanism, ik: IKSample, th: Thresholds, weights: AdversarialWeights, pm: PoseMeasure, *,
               max_iter: int = MAX_ITER, max_step: float = MAX_STEP) -> WorstPose:
    """Solve (WP1) for measure ``pm`` from an IK sample (module docstring), in the scaled motors
    z = (ã − ã_IK)/ρ, where R1 is ½ w1 ‖z‖² (BFGS's first step is then the regularized one); the
    step capped at ``max_step`` grid spacings."""
    lo, hi = mech.motor_bounds()
    loc = ik.local  # the IK sample's local quantities hold J and ds/da there already
    ps0 = (pose_sensitivity(mech, ik.a, ik.state) if loc is None else
           PoseSensitivity(np.asarray(ik.a, dtype=float), loc.Jf, loc.dsda, loc.dsdat))
    fk = FKContinuation(mech, ik.a, ik.state, ps0.J, th=th)
    if loc is not None:  # its ds/da and σ_min too, which the first continuation step needs
        fk.accept(ik.a, ik.state, loc.Jf, dsdv=loc.dsda, sigma=float(loc.sf))
    lay_b = layout(mech, "bk")
    v, rho = fk.v, weights.rho
    x_ik = ik.a * v
    scale = pm.scale(mech, rho)
    w1, w2 = weights.w1, weights.w2 / weights.M
    # R2's barriers (eq. 9-10, `thresholds.barrier`): their value and gradient from one pair of exponentials
    k_bar = np.log(weights.m / weights.M) / np.asarray(weights.eps, dtype=float)
    lower, upper, M_bar = weights.lower, weights.upper, weights.M
    b0 = measure(lay_b, ik.state) if ik.b is None else np.asarray(ik.b, dtype=float)
    # a reached target lies in the box, whatever the IK residual puts its pose just outside a corner
    pv0 = pm.at(mech, ik.state, ps0, True)  # the start's value, and its gradient for BFGS's first call
    best = start = WorstPose(ik.a, ik.state, b0, pv0, ik.reached or in_box(mech, b0))
    rows, per_si = lay_b.target_rows, -lay_b.target_scale
    cache: dict[bytes, tuple] = {}

    def fun(z):
        a = (x_ik + rho * z) / v
        if np.array_equal(a, fk.a):
            at_ik = np.array_equal(fk.a, ik.a)
            s, ps = fk.s, (ps0 if at_ik else pose_sensitivity(mech, a, fk.s, fk.J))
            pv = pv0 if at_ik else pm.at(mech, s, ps, True)
        else:
            sol = fk.solve(a)
            if sol is None:
                return math.inf, None
            s, ps = sol[0], pose_sensitivity(mech, a, sol[0], sol[1])
            pv = pm.at(mech, s, ps, True)
        C, Jb = evaluate(lay_b, s, None)
        b = C[rows] / per_si
        e_lo, e_hi = M_bar * np.exp(k_bar * (b - lower)), M_bar * np.exp(k_bar * (upper - b))
        F = pv.smooth / scale + w1 * 0.5 * float(z @ z) + w2 * float(np.sum(e_lo + e_hi))
        if not (math.isfinite(F) and np.all(np.isfinite(pv.gradient))):
            return math.inf, None
        db = (Jb[rows] / per_si[:, None]) @ ps.dsdat
        g = rho * (pv.gradient / scale + w2 * ((k_bar * (e_lo - e_hi)) @ db)) + w1 * z
        cache[z.tobytes()] = (a, s, ps, b, pv)
        return F, g

    def accept(z):
        nonlocal best
        a, s, ps, b, pv = cache[z.tobytes()]
        fk.accept(a, s, ps.J, dsdv=ps.dsda)
        cache.clear()
        if in_box(mech, b) and (not best.inside or pv.value < best.value.value):
            best = WorstPose(a, s, b, pv, True)

    res = minimize_bfgs(fun, np.zeros(len(x_ik)), lower=(lo * v - x_ik) / rho, upper=(hi * v - x_ik) / rho,
                        max_step=max_step, max_iter=max_iter, ftol=1e-4, gtol=1e-4, on_accept=accept)
    best.nit, best.nfev = res.nit, fk.solves
    best.start, best.start_inside = start.value, start.inside
    return best
