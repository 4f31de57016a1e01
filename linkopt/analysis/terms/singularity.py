r"""The singularity term of f_design (paper eq. 5, 6): adversarial samples and the mean culled f_sing.

    f_sing-term = 1/#t Σ_t f_c(f_sing(s_adv^t))                                               (6)
    ∂f_c/∂p |frozen = f_c'(f) ∂f/∂p,  ∂f/∂p = −Σ σ⁻² uᵀ (dJ/dp) v,  dJ/dp = ∂J/∂p + DJ[ds/dp]   (G1')

One adversarial sample per IK sample (`linkopt.analysis.adversarial_sample`, eq. 5, started from
it: the term needs the reachability term's samples), with the regularizer scales of
`AdversarialWeights` from the spread of the IK samples. dJ/dp is a central difference of the
Jacobians of the designs p ± h eᵢ at the tangent-moved states s ⊕ ±h ds/dpᵢ. It passes when no
sample comes within α− of a singularity (a culled f_sing > 0); it ranks failing designs by F
only. Its margin (RB2) is h = max f_sing / α− over the IK and adversarial samples; a design that
passes by less than `EDGE_FRACTION` of α− sits on the edge of failing. A check locates the
singular point nearest the worst flagged sample of each kind (`linkopt.analysis.locate`, (L1)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from ...kinematics import evaluate, layout, retract
from ...model import SINGULARITY_WORD, SYSTEMS, Mechanism, System
from ...runconfig import RunConfig
from ...model import ee_values, finite_or_none, motor_values_named, number_text, point_text
from ..grid import motor_space_scale
from ..locate import SingularPoint, locate_singularity
from ..objective import CheckContext, Column, EvaluationContext, FrozenDesign, Term, TermResult
from ..samples import AdversarialSample, AdversarialWeights, IKSample, adversarial_sample
from ..thresholds import Thresholds
from ..warm import warm_adversarial_sample

__all__ = ["SingularityTerm", "SingularityResult", "EDGE_FRACTION", "TIE_RTOL", "flagged", "worst_flagged", "locate_singularities",
           "max_f_sing", "edge", "edge_warning", "adversarial_weights"]

#: a design that passes with its worst f_sing within this fraction of α− sits on the edge of failing:
#: a copy built with the smallest error may not pass
EDGE_FRACTION = 0.05
#: relative difference of f_sing below which two flagged samples tie (`worst_flagged`)
TIE_RTOL = 1e-9


@dataclass
class SingularityResult(TermResult):
    """The term's result, with the largest f_sing of the IK and adversarial samples and α−."""

    max_f_sing: float = 0.0
    alpha_minus: float = 1.0


class SingularityTerm(Term):
    """The culled f_sing at the adversarial samples (module docstring)."""

    name = "singularity"
    label = "singular"
    stage = "adversarial samples"
    needs = ("reachability",)

    def evaluate(self, ctx: EvaluationContext) -> TermResult:
        mech, th = ctx.mech, ctx.thresholds
        ik = ctx.results["reachability"].samples
        weights = adversarial_weights(mech, ctx.config, ik, ctx.per_dimension)
        adv = []
        for i, s in enumerate(ik):
            adv.append(adversarial_sample(mech, s, th, weights) if ctx.starts is None
                       else warm_adversarial_sample(mech, ctx.starts, i, s, th, weights))
            ctx.tell(len(adv))
        kinds = [k for k in SYSTEMS if any(a.f_sing_culled > 0 and a.measure.kind == k for a in adv)]
        worst = max((float(s.measure.f_sing) for s in [*ik, *adv]), default=0.0)
        am = th.alpha_minus
        facts = {"singular": kinds, "edge": float((am - worst) / am if am > 0 else 0.0)}
        value = float(np.mean([s.f_sing_culled for s in adv]))
        return SingularityResult(self.name, value, not kinds, adv, facts=facts, max_f_sing=worst, alpha_minus=am)

    def partial_gradient(self, frozen: FrozenDesign, result: TermResult):
        T = len(result.samples)
        th = frozen.thresholds
        for s in result.samples:
            dsdp = frozen.state_sensitivity(s.state, s.a)
            f_val, df = _fsing_design_derivative(frozen, s.state, s.a, dsdp)
            yield float(th.dculled(f_val)) * df / T

    # -- optimization ----------------------------------------------------------------------------
    def usage(self, result: TermResult) -> float | None:
        """h of (RB2): max f_sing / α− over the IK and adversarial samples (inf if not finite)."""
        h = result.max_f_sing / result.alpha_minus
        return float(h) if math.isfinite(h) else math.inf

    def failure_words(self, record: Mapping[str, Any], n_targets: int | None) -> list[str]:
        return [SINGULARITY_WORD.get(k, k) + " singularity in the box" for k in record.get("singular") or ()]

    def design_warnings(self, mech: Mechanism, record: Mapping[str, Any], thresholds: Thresholds) -> list[str]:
        e = float(record.get("edge", math.nan))
        if record.get("passes") and mech.tolerance is None and e < EDGE_FRACTION:
            return [edge_warning(mech, e, thresholds.alpha_minus)]
        return []

    # -- check -----------------------------------------------------------------------------------
    def detail(self, mech: Mechanism, ev) -> list[SingularPoint]:
        return locate_singularities(mech, ev)

    def sample_document(self, ctx: CheckContext, i: int) -> dict:
        mech, adv = ctx.mech, ctx.ev.adversarial[i]
        return {"adversarial": {"motors": motor_values_named(mech, adv.a), "end_effector": ee_values(mech, adv.b),
                                "f_sing": finite_or_none(adv.measure.f_sing),
                                "f_sing_culled": finite_or_none(adv.f_sing_culled),
                                "sigma_min_fk": float(adv.measure.sigma_min_fk),
                                "sigma_min_bk": float(adv.measure.sigma_min_bk),
                                "kind": SINGULARITY_WORD[adv.measure.kind]}}

    def document(self, ctx: CheckContext) -> dict:
        mech = ctx.mech
        e = min(edge(ctx.ev), _dense_edge(ctx.dense))
        return {"singular_points": [{"kind": SINGULARITY_WORD[p.kind], "end_effector": ee_values(mech, p.b),
                                     "motors": motor_values_named(mech, p.a), "sigma_min": float(p.sigma),
                                     "located": bool(p.success)} for p in ctx.details[self.name]],
                "edge": float(e) if np.isfinite(e) else None}

    def warnings(self, ctx: CheckContext) -> list[str]:
        e = min(edge(ctx.ev), _dense_edge(ctx.dense))
        if ctx.passes and ctx.mech.tolerance is None and e < EDGE_FRACTION:
            return [edge_warning(ctx.mech, e, ctx.ev.thresholds.alpha_minus)]
        return []

    def verdict(self, ctx: CheckContext) -> list[str]:
        mech, ev, located = ctx.mech, ctx.ev, ctx.details[self.name]
        out = []
        for kind in SYSTEMS:
            worst = worst_flagged(ev, kind)
            if worst is None:
                continue
            n, small = len(flagged(ev, kind)), kind.upper()
            out.append(
                f"{n} adversarial sample{'s' if n > 1 else ''} within α− of a {SINGULARITY_WORD[kind]} singularity "
                f"(σ_min {small} small), the nearest at {point_text(mech, worst.b)} "
                f"(f_sing {worst.measure.f_sing:.4g} > α− {ev.thresholds.alpha_minus:.4g}; "
                f"σ_min FK {worst.measure.sigma_min_fk:.3g}, σ_min BK {worst.measure.sigma_min_bk:.3g})"
                + "".join(f"; {'singular' if p.success else 'σ_min ' + small + ' smallest'} at {point_text(mech, p.b)} "
                          f"(σ_min {small} {p.sigma:.2g})" for p in located if p.kind == kind))
        return out

    def columns(self, mech: Mechanism, samples: list[dict]) -> list[Column]:
        names = [v.name for v in mech.end_effector]
        culled = []
        for smp in samples:
            adv = smp["adversarial"]
            c = adv["f_sing_culled"]
            culled.append((number_text(c if c is not None else math.inf, 3) + f" ({adv['kind']})", "bad")
                          if (c is None or c > 0) else ("0", None))
        return [Column("adversarial at", tuple((", ".join(f"{s['adversarial']['end_effector'][n]:.4g}" for n in names),
                                                None) for s in samples)),
                Column("f_sing adv", tuple((number_text(_inf(s["adversarial"]["f_sing"]), 4), None) for s in samples)),
                Column("culled", tuple(culled))]

    # -- certificate -----------------------------------------------------------------------------
    def reasons(self, result: TermResult) -> list[tuple[str, Any]]:
        return [("singular", k) for k in result.facts["singular"]]

    def reason_document(self, mech: Mechanism, targets: np.ndarray, reason: tuple[str, Any]) -> dict | None:
        what, detail = reason
        if what != "singular":
            return None
        word = SINGULARITY_WORD[str(detail)]
        return {"reason": "singular", "kind": word, "text": f"within α− of a {word} singularity"}


def _inf(x):
    return math.inf if x is None else x


def adversarial_weights(mech: Mechanism, config: RunConfig, ik: list[IKSample], k: int) -> AdversarialWeights:
    """The regularizer scales of eq. 5 (`linkopt.analysis.samples`): ρ the spread of the IK samples
    per motor over k − 1 (at least 1° or 0.01 L), ε the barrier's fraction of each target range."""
    sc = config.sampling
    v = motor_space_scale(mech)
    A = np.array([s.a * v for s in ik]).reshape(len(ik), -1)
    spread = A.max(axis=0) - A.min(axis=0) if len(ik) else np.zeros(mech.n_motors)
    floor = np.array([np.radians(1.0) if m.kind == "angle" else 0.01 for m in mech.motors])
    rho = np.maximum(spread / max(1, k - 1), floor)
    lo, hi = mech.target_lower, mech.target_upper
    bar = sc.barrier
    return AdversarialWeights(
        w1=float(sc.r1_weight), w2=float(sc.r2_weight), rho=rho, eps=float(bar.epsilon) * (hi - lo),
        m=float(bar.m), M=float(bar.M), lower=lo, upper=hi,
    )


def flagged(ev, kind: System) -> list[AdversarialSample]:
    """The adversarial samples within α− of a singularity, nearer to one of ``kind`` ("fk": forward,
    "bk": backward), in sample order."""
    return [a for a in ev.adversarial if a.f_sing_culled > 0 and a.measure.kind == kind]


def worst_flagged(ev, kind: System) -> AdversarialSample | None:
    """The flagged adversarial sample of ``kind`` with the largest f_sing, None if none is flagged
    (`flagged`). Values within `TIE_RTOL` of the largest count as equal and the first in grid order is
    taken: mirror-symmetric samples (a symmetric neck's ±roll corners) tie to ~1e-11, and rounding
    alone must not decide which one the verdict names."""
    out = flagged(ev, kind)
    if not out:
        return None
    top = max(a.measure.f_sing for a in out)
    return next(a for a in out if a.measure.f_sing >= top - TIE_RTOL * abs(top))


def locate_singularities(mech: Mechanism, ev) -> list[SingularPoint]:
    """For each kind of singularity an evaluation flagged ("fk", then "bk"), the singular point
    nearest its worst adversarial sample (`locate_singularity`; forward ones kept in the target box)."""
    out = []
    for kind in SYSTEMS:
        worst = worst_flagged(ev, kind)
        if worst is not None:
            out.append(locate_singularity(mech, worst.state, kind, lower=mech.target_lower,
                                          upper=mech.target_upper))
    return out


def max_f_sing(ev) -> float:
    """The largest f_sing of the IK and adversarial samples (inf where one is singular; 0 with none)."""
    return ev.terms["singularity"].max_f_sing


def edge(ev) -> float:
    """How far the samples stay from α−, as a fraction of α−: (α− − max f_sing)/α− (negative beyond it)."""
    return ev.terms["singularity"].facts["edge"]


def _dense_edge(dense) -> float:
    """(α− − max f_sing)/α− over a dense sweep's reached cells (inf without a sweep)."""
    if dense is None or not np.isfinite(dense.max_f_sing) or dense.alpha_minus <= 0:
        return np.inf
    return (dense.alpha_minus - dense.max_f_sing) / dense.alpha_minus


def edge_warning(mech: Mechanism, e: float, alpha_minus: float) -> str:
    """Why a design that passes by less than `EDGE_FRACTION` of α−, with no tolerance to judge it by,
    may not work once built, and what to do."""
    worst = (1 - e) * alpha_minus
    return (f"it passes by {100 * e:.1f} % of α− only (worst f_sing {worst:.4g} against α− {alpha_minus:.4g}): "
            f"a copy built with small errors may fail; add a fabrication tolerance to the file, e.g. "
            f"tolerance: {{position: 0.25}} (in {mech.units.length}), to certify it (check --tolerance) and to "
            "optimize for a design that survives being built")


def _fsing_design_derivative(frozen: FrozenDesign, s, a, dsdp):
    """f_sing at s and its total derivative in p (frozen motors), (G1') with dJ/dp by differences."""
    mech, hs, plus, minus = frozen.mech, frozen.hs, frozen.plus, frozen.minus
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
