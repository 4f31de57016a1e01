r"""The design problem (paper §V): the objective of one particle, with warm starts and early rejection.

Objective over the design parameters p (file units, bounds from the file):

    F(p) = f_design(p) + μ · ½ ‖(p − p0) / w‖²,   w = bounds width,  μ = ``regularizer``   (O1)

with f_design of eq. 6 evaluated with the *initial* design's reference length
and α− (so every candidate is judged by one yardstick). Its partial gradient
(sample motor values frozen, §V) is

    ∇F = ∇_p f_design|frozen + μ (p − p0) / w².                                        (O2)

Ranking (what the PSO compares, Deb's rule with a violation, `linkopt.optimize.pso` (PS3)):
a design's key is

    (fails?, V(p), F(p)),   V = the violations of the terms that rank (`Term.violation`), in term order (O3)

compared lexicographically: the paper's terms make V = (U,), U the number of the k^d targets its IK
samples do not reach. So a passing design beats any failing one, and of two failing designs the one
that reaches more targets ranks first, whatever their F: reach is never bought with singularity
margin (the homogenized f_BK of an unreached target, ≈ its distance over L and k^d, is tiny next to
one sample near a singularity, so F alone would trade reach away). A term registered after
reachability ranks after it: reach first, then its own violation, then F. F, f_design (eq. 6, as
`check` reports it) and ∇F are unchanged; V is separate data of the result.

Shapes: p, p0, w and ∇F are (|p|,); a warm start holds one motor vector (n_motors,)
per target, in the order of `linkopt.analysis.target_grid`.

Warm starts and early rejection: a particle's IK motor values from its previous
evaluation seed the next one. Before the full sampling, the terms that can bound a design from a
first sample do so (`Term.early_bound`: the reachability term solves the first target's IK sample,
a lower bound f_BK/#t of its share, and U ≥ 1 if it misses); if that already puts the design behind
the particle's best *in the order (O3)*, it cannot improve anything and the evaluation stops there
(its F is then a lower bound, flagged ``partial``, its V the lower bounds). With the best's key
(fails?, V_b, F_b): a design is surely worse when its bound exceeds F_b and either the best passes,
or the design fails for sure and its lower bounds V_lo ≥ V_b lexicographically (componentwise lower
bounds are lexicographic ones; equal V then compare by F ≥ bound > F_b): for V = (U,), the first
target out of reach and U_b ≤ 1. When U_b ≥ 2, a design that misses the first target may still
reach more, and is evaluated in full.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..analysis import (
    EvaluationContext,
    Term,
    Thresholds,
    active_terms,
    evaluate_design,
    partial_gradient,
    target_grid,
)
from ..model import Mechanism
from ..runconfig import RunConfig
from .summary import design_record

__all__ = ["ParticleResult", "DesignProblem", "MotorStart", "WarmStart"]


@dataclass
class ParticleResult:
    """What a worker sends back for one particle (plain, small data).

    ``parts``: each term's share of f_design (by name); ``violation``: the ranking terms' violations
    (U of (O3) first: the targets out of reach; a lower bound when partial, the worst when it failed),
    in term order; ``facts``: what the terms keep of the design (plain data, `TermResult.facts`)."""

    objective: float
    f_design: float
    passes: bool
    partial: bool
    gradient: list | None
    warm: list | None  # IK motor values per target (SI), for the next evaluation
    seconds: float
    message: str = ""
    parts: dict = field(default_factory=dict)
    violation: tuple = ()
    facts: dict = field(default_factory=dict)


@dataclass(frozen=True)
class MotorStart:
    """One target's starting motor values ``a`` (SI, shape (n_motors,))."""

    a: np.ndarray


@dataclass(frozen=True)
class WarmStart:
    """What `evaluate_design` reads of its ``warm`` argument: ``ik[i].a``, the motor values
    that reached target i in a previous evaluation (of a nearby design)."""

    ik: list[MotorStart]

    @classmethod
    def from_motor_values(cls, warm: list) -> WarmStart:
        """From a `ParticleResult.warm` list (one motor-value list per target)."""
        return cls([MotorStart(np.asarray(a)) for a in warm])


@dataclass
class DesignProblem:
    """F(p) of (O1) for one initial design; picklable, sent once to each worker (with its terms, so a
    worker evaluates exactly the objective its parent does)."""

    mech: Mechanism
    config: RunConfig
    thresholds: Thresholds
    terms: tuple[Term, ...] = ()

    def __post_init__(self) -> None:
        if not self.terms:
            self.terms = active_terms(self.mech, self.config)

    @property
    def p0(self) -> np.ndarray:
        return self.mech.parameter_values

    @property
    def width(self) -> np.ndarray:
        return np.diff(self.mech.parameter_bounds, axis=1)[:, 0]

    @property
    def regularizer(self) -> float:
        return float(self.config.optimizer.regularizer)

    @property
    def n_targets(self) -> int:
        """The targets of the k^d grid (k = sampling.per_dimension, d end-effector variables)."""
        return int(self.config.sampling.per_dimension) ** len(self.mech.end_effector)

    @property
    def ranking(self) -> tuple[Term, ...]:
        """The terms whose violations rank failing designs (O3), in order."""
        return tuple(t for t in self.terms if t.violation)

    def penalty(self, p: np.ndarray) -> float:
        d = (np.asarray(p) - self.p0) / self.width
        return 0.5 * self.regularizer * float(d @ d)

    def record(self, r: ParticleResult) -> dict:
        """``r`` as a flat record (`design_record`)."""
        return design_record(self.terms, r)

    def evaluate(self, p, warm=None, want_gradient=False, cutoff=np.inf, cutoff_passes=False,
                 cutoff_violation=()) -> ParticleResult:
        """F(p) (O1), the violations of (O3) and what the driver needs; ``cutoff``, ``cutoff_passes``,
        ``cutoff_violation``: the particle's best F, whether it passes and its violations, the key (O3)
        below which a design must come to matter (early rejection)."""
        return self._evaluated(p, warm, want_gradient, cutoff, cutoff_passes, cutoff_violation)[0]

    def _evaluated(self, p, warm, want_gradient, cutoff, cutoff_passes, cutoff_violation=()) \
            -> tuple[ParticleResult, object]:
        """`evaluate`'s result and the design's `DesignEvaluation` (None when rejected early or failed)."""
        t0 = time.perf_counter()
        p = np.asarray(p, dtype=float)
        try:
            mech = self.mech.with_parameters(p)
            pen = self.penalty(p)
            w = None if not warm else WarmStart.from_motor_values(warm)
            if np.isfinite(cutoff):
                rejected = self._reject_early(mech, pen, w, warm, (cutoff, cutoff_passes, cutoff_violation), t0)
                if rejected is not None:
                    return rejected, None
            ev = evaluate_design(mech, self.config, thresholds=self.thresholds, warm=w, terms=self.terms)
            F = ev.f_design + pen
            grad = None
            if want_gradient:
                g = partial_gradient(mech, ev) + self.regularizer * (p - self.p0) / self.width**2
                grad = [float(x) for x in g] if np.all(np.isfinite(g)) else None
            results = [ev.terms[t.name] for t in self.terms]
            return ParticleResult(float(F), float(ev.f_design), bool(ev.passes), False, grad,
                                  [s.a.tolist() for s in ev.ik], time.perf_counter() - t0,
                                  parts={r.name: float(r.value) for r in results},
                                  violation=tuple(ev.terms[t.name].violation for t in self.ranking),
                                  facts={k: v for r in results for k, v in r.facts.items()}), ev
        except (ValueError, FloatingPointError, np.linalg.LinAlgError) as e:  # a degenerate design
            return ParticleResult(np.inf, np.inf, False, False, None, None, time.perf_counter() - t0,
                                  f"evaluation failed: {e}", parts={t.name: math.inf for t in self.terms},
                                  violation=tuple(t.worst_violation(self.n_targets) for t in self.ranking)), None

    def _reject_early(self, mech, pen, w, warm, best, t0) -> ParticleResult | None:
        """The partial result when a first sample alone (the terms' `Term.early_bound`) makes the design
        worse than ``best`` = (F_b, passes_b, violations_b) in the order (O3), else None."""
        cutoff, cutoff_passes, cutoff_violation = best
        k = int(self.config.sampling.per_dimension)
        ctx = EvaluationContext(mech, self.config, self.thresholds, target_grid(mech, k), k, w, {}, lambda j: None)
        bounds = {t.name: t.early_bound(ctx) for t in self.terms}
        if all(b is None for b in bounds.values()):
            return None
        low = sum(b[0] for b in bounds.values() if b is not None)
        bound = low + pen
        fails = any(b[2] for b in bounds.values() if b is not None)
        violation = tuple(bounds[t.name][1] if bounds[t.name] is not None else 0 for t in self.ranking)
        # worse for sure: F ≥ bound > cutoff, and it cannot pass where the best did not, nor rank above
        # the best's violations (componentwise lower bounds are lexicographic ones)
        if bound > cutoff and (cutoff_passes or (fails and violation >= tuple(cutoff_violation))):
            parts = {t.name: (bounds[t.name][0] if bounds[t.name] is not None else 0.0) for t in self.terms}
            return ParticleResult(bound, bound - pen, False, True, None, warm, time.perf_counter() - t0,
                                  "rejected early: the first target alone is worse", parts=parts,
                                  violation=violation)
        return None
