r"""The design objective f_design (paper §IV-C, eq. 6) and its partial gradient (§V).

    f_design = 1/#t Σ_t [ f_BK(b^t, s_IK^t) + f_c(s_adv^t) ]                  (6)

split into *reachability* (the mean f_BK at the IK samples) and *singularity*
(the mean culled f_sing at the adversarial samples). A design passes when both
are zero: every target is reached and no sample comes within α− of a singularity.

Partial gradient (§V): with the sample motor values a_IK^t, a_adv^t frozen,
f_design depends on the design p through the FK states s(a; p):

    ds/dp = −(JᵀJ)⁻¹ Jᵀ ∂C_FK/∂p                           (IFT, as eq. 2)
    ∂f_BK/∂p = C_BKᵀ (J_BK ds/dp + ∂C_BK/∂p)
    ∂f/∂p = −Σ σ⁻² uᵀ (dJ/dp) v,  dJ/dp = ∂J/∂p + DJ[ds/dp]     (G1)

∂C/∂p and dJ/dp are central differences of the *constraint functions* of the
designs p ± h e_i at the same (or tangent-moved) state — no extra FK solve.
p is in the file's units.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable, Literal

import numpy as np

from ..kinematics import (
    State,
    evaluate,
    layout,
    rest_state,
    retract,
    solve_forward_path,
    within_joint_limits,
)
from ..model import SYSTEMS, Mechanism, System
from ..numerics import sensitivity_matrix
from .grid import motor_space_scale, target_grid
from .locate import SingularPoint, locate_singularity
from .samples import (
    AdversarialSample,
    AdversarialWeights,
    IKSample,
    adversarial_sample,
    ik_sample,
)
from .singularity import f_sing
from .thresholds import Thresholds

__all__ = ["DesignEvaluation", "design_thresholds", "evaluate_design", "partial_gradient", "REACH_TOL",
           "worst_flagged", "TIE_RTOL", "locate_singularities", "Term", "EDGE_FRACTION"]

#: an IK sample reaches its target when f_BK = ½‖C_BK‖² ≤ REACH_TOL (‖C‖ ≈ 1.4e-5 L)
REACH_TOL = 1e-10

#: a design that passes with its worst adversarial f_sing within this fraction of α− sits on the edge of
#: failing: a copy built with the smallest error may not pass (`DesignEvaluation.edge`)
EDGE_FRACTION = 0.05


@dataclass
class DesignEvaluation:
    """f_design (eq. 6), its two parts and every sample."""

    f_design: float
    reachability: float
    singularity: float
    thresholds: Thresholds
    targets: np.ndarray
    ik: list[IKSample]
    adversarial: list[AdversarialSample]
    seconds: float = 0.0

    @property
    def reached(self) -> np.ndarray:
        return np.array([s.f_bk <= REACH_TOL for s in self.ik])

    @property
    def singular(self) -> np.ndarray:
        """Adversarial samples that came within α− of a singularity."""
        return np.array([s.f_sing_culled > 0 for s in self.adversarial])

    @property
    def passes(self) -> bool:
        """Every target reached and no adversarial sample beyond α−."""
        return bool(self.reached.all() and not self.singular.any())

    @property
    def max_f_sing(self) -> float:
        """The largest f_sing of the IK and adversarial samples (inf where one is singular; 0 with none)."""
        return max((float(s.measure.f_sing) for s in [*self.ik, *self.adversarial]), default=0.0)

    @property
    def edge(self) -> float:
        """How far the samples stay from α−, as a fraction of α−: (α− − max f_sing)/α− (negative beyond it).
        A design that passes by less than `EDGE_FRACTION` sits on the edge of failing."""
        am = self.thresholds.alpha_minus
        return (am - self.max_f_sing) / am if am > 0 else 0.0

    def flagged(self, kind: System) -> list[AdversarialSample]:
        """The adversarial samples within α− of a singularity, nearer to one of ``kind``
        ("fk": forward, "bk": backward), in sample order."""
        return [a for a in self.adversarial if a.f_sing_culled > 0 and a.measure.kind == kind]


def design_thresholds(mech: Mechanism, config: dict, reference: Mechanism | None = None) -> Thresholds:
    """α−, α+ (Appendix A) for a design: the file's α− or ``alpha_factor`` × f_sing at rest.

    ``reference`` (default ``mech``) is the design whose rest pose sets α−, so that
    every candidate of an optimization is judged by the initial design's yardstick.
    """
    ref = mech if reference is None else reference
    sc = config["sampling"]
    am = ref.alpha_minus
    if am is None:
        am = float(sc["alpha_factor"]) * f_sing(ref, rest_state(ref))
    return Thresholds.from_alpha_minus(am, float(sc["alpha_plus_ratio"]))


def _weights(mech: Mechanism, config: dict, ik: list[IKSample], k: int) -> AdversarialWeights:
    sc = config["sampling"]
    v = motor_space_scale(mech)
    A = np.array([s.a * v for s in ik]).reshape(len(ik), -1)
    spread = A.max(axis=0) - A.min(axis=0) if len(ik) else np.zeros(mech.n_motors)
    floor = np.array([np.radians(1.0) if m.kind == "angle" else 0.01 for m in mech.motors])
    rho = np.maximum(spread / max(1, k - 1), floor)
    lo, hi = mech.target_lower, mech.target_upper
    bar = sc["barrier"]
    return AdversarialWeights(
        w1=float(sc["r1_weight"]), w2=float(sc["r2_weight"]), rho=rho, eps=float(bar["epsilon"]) * (hi - lo),
        m=float(bar["m"]), M=float(bar["M"]), lower=lo, upper=hi,
    )


def evaluate_design(
    mech: Mechanism,
    config: dict,
    *,
    thresholds: Thresholds | None = None,
    warm: "DesignEvaluation | None" = None,
    per_dimension: int | None = None,
    progress: Callable[[int, int, str], None] | None = None,
) -> DesignEvaluation:
    """IK and adversarial samples on the target grid, and f_design (eq. 6).

    ``warm``: a previous evaluation (of a nearby design) whose IK motor values
    seed this one's IK samples (their FK is continued from the rest pose).
    ``progress(done, total, stage)``: told after each sample (2 per target).
    """
    t0 = time.perf_counter()
    th = design_thresholds(mech, config) if thresholds is None else thresholds
    k = int(per_dimension or config["sampling"]["per_dimension"])
    targets = target_grid(mech, k)
    ik = []
    for i, bt in enumerate(targets):
        start_a = start_s = None
        if warm is not None and i < len(warm.ik):
            path = solve_forward_path(mech, warm.ik[i].a)
            if path.success and within_joint_limits(mech, path.x):
                start_a, start_s = warm.ik[i].a, path.x
        ik.append(ik_sample(mech, bt, th, start_a=start_a, start_state=start_s))
        if progress is not None:
            progress(i + 1, 2 * len(targets), "IK samples")
    weights = _weights(mech, config, ik, k)
    adv = []
    for s in ik:
        adv.append(adversarial_sample(mech, s, th, weights))
        if progress is not None:
            progress(len(targets) + len(adv), 2 * len(targets), "adversarial samples")
    reach = float(np.mean([s.f_bk for s in ik]))
    sing = float(np.mean([s.f_sing_culled for s in adv]))
    return DesignEvaluation(reach + sing, reach, sing, th, targets, ik, adv, time.perf_counter() - t0)


def worst_flagged(ev: DesignEvaluation, kind: System) -> AdversarialSample | None:
    """The flagged adversarial sample of ``kind`` with the largest f_sing, None if none is flagged
    (`DesignEvaluation.flagged`). Values within `TIE_RTOL` of the largest count as equal and the
    first in grid order is taken: mirror-symmetric samples (a symmetric neck's ±roll corners) tie
    to ~1e-11, and rounding alone must not decide which one the verdict names."""
    flagged = ev.flagged(kind)
    if not flagged:
        return None
    top = max(a.measure.f_sing for a in flagged)
    return next(a for a in flagged if a.measure.f_sing >= top - TIE_RTOL * abs(top))


#: relative difference of f_sing below which two flagged samples tie (`worst_flagged`)
TIE_RTOL = 1e-9


def locate_singularities(mech: Mechanism, ev: DesignEvaluation) -> list[SingularPoint]:
    """For each kind of singularity an evaluation flagged ("fk", then "bk"), the singular point
    nearest its worst adversarial sample (`locate_singularity`; forward ones kept in the target box)."""
    out = []
    for kind in SYSTEMS:
        worst = worst_flagged(ev, kind)
        if worst is not None:
            out.append(locate_singularity(mech, worst.state, kind, lower=mech.target_lower,
                                          upper=mech.target_upper))
    return out


# --------------------------------------------------------------------------- partial gradient
#: the two kinds of term of eq. 6: f_BK at an IK sample, culled f_sing at an adversarial one
Term = Literal["reach", "singularity"]


def _frozen_terms(ev: DesignEvaluation) -> list[tuple[Term, np.ndarray, State, np.ndarray | None]]:
    """Per sample: (term, a, state, target) for the terms of eq. 6 with frozen motors."""
    out: list[tuple[Term, np.ndarray, State, np.ndarray | None]] = []
    for s in ev.ik:
        out.append(("reach", s.a, s.state, s.target))
    for s in ev.adversarial:
        out.append(("singularity", s.a, s.state, None))
    return out


def partial_gradient(mech: Mechanism, ev: DesignEvaluation, h: float | None = None) -> np.ndarray:
    """∂f_design/∂p with the sample motor values frozen (§V), ``(n_params,)`` per file unit."""
    n_p = len(mech.design)
    if n_p == 0:
        return np.zeros(0)
    th = ev.thresholds
    p0 = mech.parameter_values
    width = np.diff(mech.parameter_bounds, axis=1)[:, 0]
    hs = (1e-6 * width) if h is None else np.full(n_p, h)
    plus = [mech.with_parameters(p0 + hs[i] * np.eye(n_p)[i]) for i in range(n_p)]
    minus = [mech.with_parameters(p0 - hs[i] * np.eye(n_p)[i]) for i in range(n_p)]
    lay_f, lay_b = layout(mech, "fk"), layout(mech, "bk")
    grad = np.zeros(n_p)
    T = len(ev.ik)
    for term, a, s, target in _frozen_terms(ev):
        Cf, Jf = evaluate(lay_f, s, a)
        # ∂C_FK/∂p by central differences of the constraint function at the same state
        dCf = np.stack([(evaluate(layout(plus[i], "fk"), s, a, jac=False)[0]
                         - evaluate(layout(minus[i], "fk"), s, a, jac=False)[0]) / (2 * hs[i])
                        for i in range(n_p)], axis=1)
        dsdp = sensitivity_matrix(Jf, dCf)
        if term == "reach":
            Cb, Jb = evaluate(lay_b, s, target)
            dCb = np.stack([(evaluate(layout(plus[i], "bk"), s, target, jac=False)[0]
                             - evaluate(layout(minus[i], "bk"), s, target, jac=False)[0]) / (2 * hs[i])
                            for i in range(n_p)], axis=1)
            grad += (Cb @ (Jb @ dsdp + dCb)) / T
        else:
            f_val, df = _fsing_design_derivative(mech, plus, minus, hs, s, a, dsdp)
            grad += float(th.dculled(f_val)) * df / T
    return grad


def _fsing_design_derivative(mech, plus, minus, hs, s: State, a, dsdp):
    """f_sing at s and its total derivative in p (frozen motors), (G1) with dJ/dp by differences."""
    out_f = 0.0
    df = np.zeros(len(hs))
    for kind in SYSTEMS:
        tgt = a if kind == "fk" else None
        _, J = evaluate(layout(mech, kind), s, tgt)
        U, S, Vt = np.linalg.svd(J, full_matrices=False)
        sigma, u, v = float(S[-1]), U[:, -1], Vt[-1]
        out_f += 1.0 / sigma if sigma > 0 else np.inf
        for i in range(len(hs)):
            d = dsdp[:, i] * hs[i]
            Jp = evaluate(layout(plus[i], kind), retract(mech, s, d), tgt)[1]
            Jm = evaluate(layout(minus[i], kind), retract(mech, s, -d), tgt)[1]
            dsig = float(u @ ((Jp - Jm) @ v)) / (2 * hs[i])
            df[i] += -dsig / sigma**2 if sigma > 0 else 0.0
    return out_f, df
