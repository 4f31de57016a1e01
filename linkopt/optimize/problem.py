r"""The design problem (paper §V): the objective of one particle, with warm starts and early rejection.

Objective over the design parameters p (file units, bounds from the file):

    F(p) = f_design(p) + μ · ½ ‖(p − p0) / w‖²,   w = bounds width,  μ = ``regularizer``   (O1)

with f_design of eq. 6 evaluated with the *initial* design's reference length
and α− (so every candidate is judged by one yardstick). Its partial gradient
(sample motor values frozen, §V) is

    ∇F = ∇_p f_design|frozen + μ (p − p0) / w².                                        (O2)

Ranking (what the PSO compares, Deb's rule with a violation, `linkopt.optimize.pso` (P3)):
a design's key is

    (fails?, U(p), F(p)),   U = the number of the k^d targets its IK samples do not reach    (O3)

compared lexicographically, so a passing design beats any failing one, and of two failing designs
the one that reaches more targets ranks first, whatever their F: reach is never bought with
singularity margin (the homogenized f_BK of an unreached target, ≈ its distance over L and k^d,
is tiny next to one sample near a singularity, so F alone would trade reach away). F, f_design
(eq. 6, as `check` reports it) and ∇F are unchanged; U is a separate integer of the result.

Shapes: p, p0, w and ∇F are (|p|,); a warm start holds one motor vector (n_motors,)
per target, in the order of `linkopt.analysis.target_grid`.

Warm starts and early rejection: a particle's IK motor values from its previous
evaluation seed the next one. Before the full sampling, the first target's IK
sample is solved; if its reachability term alone already puts F above the
particle's best *in the order (O3)*, the design cannot improve anything and the evaluation stops
there (its F is then a lower bound, flagged ``partial``, and its U the lower bound 1 or 0 from
that target). With the best's key (fails?, U_b, F_b): a design is surely worse when its bound
exceeds F_b and either the best passes, or the first target is out of reach and U_b ≤ 1 (the
design's U ≥ 1 ≥ U_b; equal U then compare by F ≥ bound > F_b). When U_b ≥ 2, a design that
misses the first target may still reach more, and is evaluated in full.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..analysis import (
    REACH_TOL,
    Thresholds,
    evaluate_design,
    ik_sample,
    partial_gradient,
    target_grid,
)
from ..model import SYSTEMS, Mechanism

__all__ = ["ParticleResult", "DesignProblem", "MotorStart", "WarmStart"]


@dataclass
class ParticleResult:
    """What a worker sends back for one particle (plain, small data)."""

    objective: float
    f_design: float
    reachability: float
    singularity: float
    passes: bool
    partial: bool
    gradient: list | None
    warm: list | None  # IK motor values per target (SI), for the next evaluation
    seconds: float
    message: str = ""
    unreached: int = 0  # U of (O3): targets out of reach (a lower bound when partial; all when it failed)
    singular: tuple = ()  # the kinds of singularity ("fk", "bk") its adversarial samples came within α− of
    edge: float = float("nan")  # (α− − max adversarial f_sing)/α− (`linkopt.analysis.DesignEvaluation.edge`)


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
    """F(p) of (O1) for one initial design; picklable, sent once to each worker."""

    mech: Mechanism
    config: dict
    thresholds: Thresholds

    @property
    def p0(self) -> np.ndarray:
        return self.mech.parameter_values

    @property
    def width(self) -> np.ndarray:
        return np.diff(self.mech.parameter_bounds, axis=1)[:, 0]

    @property
    def regularizer(self) -> float:
        return float(self.config["optimizer"]["regularizer"])

    @property
    def n_targets(self) -> int:
        """The targets of the k^d grid (k = sampling.per_dimension, d end-effector variables)."""
        return int(self.config["sampling"]["per_dimension"]) ** len(self.mech.end_effector)

    def penalty(self, p: np.ndarray) -> float:
        d = (np.asarray(p) - self.p0) / self.width
        return 0.5 * self.regularizer * float(d @ d)

    def evaluate(self, p, warm=None, want_gradient=False, cutoff=np.inf, cutoff_passes=False,
                 cutoff_unreached=0) -> ParticleResult:
        """F(p) (O1), U of (O3) and what the driver needs; ``cutoff``, ``cutoff_passes``,
        ``cutoff_unreached``: the particle's best F, whether it passes and its U, the key (O3)
        below which a design must come to matter (early rejection)."""
        return self._evaluated(p, warm, want_gradient, cutoff, cutoff_passes, cutoff_unreached)[0]

    def _evaluated(self, p, warm, want_gradient, cutoff, cutoff_passes, cutoff_unreached=0) \
            -> tuple[ParticleResult, object]:
        """`evaluate`'s result and the design's `DesignEvaluation` (None when rejected early or failed)."""
        t0 = time.perf_counter()
        p = np.asarray(p, dtype=float)
        try:
            mech = self.mech.with_parameters(p)
            pen = self.penalty(p)
            k = int(self.config["sampling"]["per_dimension"])
            if np.isfinite(cutoff):
                rejected = self._reject_early(mech, k, pen, warm, (cutoff, cutoff_passes, cutoff_unreached), t0)
                if rejected is not None:
                    return rejected, None
            w = None if not warm else WarmStart.from_motor_values(warm)
            ev = evaluate_design(mech, self.config, thresholds=self.thresholds, warm=w)
            F = ev.f_design + pen
            grad = None
            if want_gradient:
                g = partial_gradient(mech, ev) + self.regularizer * (p - self.p0) / self.width**2
                grad = [float(x) for x in g] if np.all(np.isfinite(g)) else None
            return ParticleResult(float(F), float(ev.f_design), float(ev.reachability), float(ev.singularity),
                                  bool(ev.passes), False, grad, [s.a.tolist() for s in ev.ik],
                                  time.perf_counter() - t0, unreached=int(np.count_nonzero(~ev.reached)),
                                  singular=tuple(k for k in SYSTEMS if ev.flagged(k)), edge=float(ev.edge)), ev
        except (ValueError, FloatingPointError, np.linalg.LinAlgError) as e:  # a degenerate design
            return ParticleResult(np.inf, np.inf, np.inf, np.inf, False, False, None, None,
                                  time.perf_counter() - t0, f"evaluation failed: {e}", unreached=self.n_targets), None

    def _reject_early(self, mech, k, pen, warm, best, t0) -> ParticleResult | None:
        """The partial result when the first target of the k^d grid alone makes the design worse
        than ``best`` = (F_b, passes_b, U_b) in the order (O3), else None."""
        cutoff, cutoff_passes, cutoff_unreached = best
        targets = target_grid(mech, k)
        first = ik_sample(mech, targets[0], self.thresholds, start_a=None if not warm else np.asarray(warm[0]))
        bound = first.f_bk / len(targets) + pen
        missed = bool(first.f_bk > REACH_TOL)
        # worse for sure: F ≥ bound > cutoff, and it cannot pass where the best did not, nor
        # reach more targets than a best that misses at most one
        if bound > cutoff and (cutoff_passes or (missed and int(cutoff_unreached) <= 1)):
            return ParticleResult(bound, bound - pen, bound - pen, 0.0, False, True, None, warm,
                                  time.perf_counter() - t0, "rejected early: the first target alone is worse",
                                  unreached=int(missed))
        return None
