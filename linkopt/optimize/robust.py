r"""The robust design problem: F(p) of a design that must still work once it is built.

For a file with a ``tolerance:`` block (and ``robustness.copies`` K > 0), every particle is judged
on its nominal design and on K perturbed copies of it, copy k built from the fixed random numbers
of `linkopt.analysis.copy_directions` (stream `ROBUST_STREAM`, not the certificate's) at
``inflate`` × the file's tolerance (R1, R2 of `linkopt.analysis.robustness`): common random
numbers, so F stays a deterministic function of p for the PSO. Each copy is judged by the
certificate's engine (`linkopt.analysis.CopyJudge`): its samples start from the nominal design's,
projected onto the copy (`linkopt.analysis.warm`), a copy that cannot move or whose evaluation
fails has f_design = ∞. With pen(p) the regularizer of (O1):

    stage 0, the nominal design fails:     F = f_design(p) + pen(p)       (≥ 0; (O1) unchanged)   (RB0)
    stage 1, a copy fails:                 F = −1 + q/(1 + q) ∈ [−1, 0),  q = 1/K Σ_k f_design(p; k) + pen(p)   (RB1)
    stage 2, all pass (feasible):          F = 1/(K+1) Σ_{d ∈ nominal, copies} h_d + pen(p)                  (RB2)

with h_d the largest share of its allowance a term of f_design uses on design d (`Term.usage`, < 1
when d passes): for the paper's terms, max over d's IK and adversarial samples of f_sing / α−, the
share of α− that the nearest singularity uses. The margin. Stages never overlap (RB0 ≥ 2 > RB1 ≥ 1
> ... and stage 2 is feasible, which beats any infeasible design, Deb's rule), so a design that
reaches every target is never traded for one that does not, nor a robust one for a fragile one;
among feasible designs the margin h outweighs closeness to p0 (pen is ½μ‖Δp/w‖², small
next to h ≤ 1), instead of the regularizer alone pulling the design back to the edge of failure.

Ranking: the key (fails?, U, F) of `linkopt.optimize.problem` (O3), U the nominal design's
unreached targets: U ≥ 1 only in stage 0, so among stage-0 designs the one that reaches more
targets ranks first whatever its F, and stages 1 and 2 (U = 0) rank above any design that misses
a target, as above.

Early rejection works in stage 0 as in `DesignProblem`; a particle whose best is in stage 1
or 2 rejects a design whose first target is out of reach (it is in stage 0). A particle whose best is
feasible (stage 2, F_b) stops judging a design's copies as soon as the design is surely worse (the
copies' cut, in copy order): at its first failing copy (stage 1 is infeasible), or once the copies
judged so far bound F from below above F_b, every h being a share ≥ 0 (`Term.usage`):

    F ≥ (h_nominal + Σ_{k ≤ j} h_k) / (K + 1) + pen(p)   after copy j                    (RB3)

The design could not have become the particle's best, nor the swarm's, so the run is the same, value
for value, as with every copy judged (its warm start is its nominal design's either way); its F is
then the bound, flagged ``partial``. The gradient is
the nominal one in stage 0 (RB0 is (O1)); stages 1 and 2 take PSO steps. Until a design reaches
every target, the run is the plain one of (O1), value for value.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ..analysis import CopyJudge, DesignEvaluation
from ..model import Mechanism
from ..runconfig import RunConfig
from .problem import DesignProblem, ParticleResult

__all__ = ["RobustProblem", "design_problem", "nominal_passes", "ROBUST_STREAM"]

#: the random stream of the optimizer's copies (the certificate's is 0)
ROBUST_STREAM = 1
_STAGE1 = -1.0
_SLACK = 1e-9  # (RB3)'s bound must beat the best by more than rounding (h is a share, of order 1)


@dataclass
class RobustProblem(DesignProblem):
    """F(p) of (RB0)-(RB2) for one initial design with a tolerance; picklable like `DesignProblem`."""

    copies: int = 4
    inflate: float = 1.5
    seed: int = 0

    def evaluate(self, p, warm=None, want_gradient=False, cutoff=np.inf, cutoff_passes=False,
                 cutoff_violation=()) -> ParticleResult:
        """F(p) of (RB0)-(RB2) and the violations of (O3); ``cutoff``, ``cutoff_passes``, ``cutoff_violation``:
        the particle's best, as in `DesignProblem`."""
        t0 = time.perf_counter()
        if cutoff_passes or cutoff < 0:  # the best reaches every target: a design whose first target fails is worse
            r, nominal = self._evaluated(p, warm, want_gradient, 0.0, False, ())
        else:
            r, nominal = self._evaluated(p, warm, want_gradient, cutoff, False, cutoff_violation)
        if r.partial or not r.passes:
            return r
        mech = self.mech.with_parameters(np.asarray(p, dtype=float))
        pen = self.penalty(p)
        # (RB3): the copies' h may sum to this before the design is surely worse than the particle's best
        limit = (cutoff - pen) * (self.copies + 1) - nominal.headroom if cutoff_passes else None
        verdicts = self._copies(mech, nominal, limit)
        r.gradient = None
        if len(verdicts) < self.copies:  # cut short: surely worse than the particle's (feasible) best
            h = [nominal.headroom] + [v.usage for v in verdicts if v.passes]
            r.objective = float(sum(h)) / (self.copies + 1) + pen
            r.passes, r.partial = False, True
            r.message = f"rejected after {len(verdicts)} of {self.copies} copies: surely worse than the particle's best"
            r.seconds = time.perf_counter() - t0
            return r
        if all(v.passes for v in verdicts):
            h = [nominal.headroom] + [v.usage for v in verdicts]  # (RB2)'s h
            r.objective = float(np.mean(h)) + pen
            r.message = f"all {len(verdicts)} copies pass; margin h {r.objective - pen:.4g}"
        else:
            q = float(np.mean([v.f_design for v in verdicts])) + pen
            r.objective = _STAGE1 + (q / (1.0 + q) if math.isfinite(q) else 1.0 - 1e-12)
            r.passes = False
            r.message = f"{sum(v.passes for v in verdicts)} of {len(verdicts)} copies pass"
        r.seconds = time.perf_counter() - t0
        return r

    def _copies(self, mech: Mechanism, nominal: DesignEvaluation, limit: float | None = None) -> list:
        """The K copies' verdicts (`CopyJudge.evaluate`'s), judged by the certificate's engine (`linkopt.analysis.CopyJudge`: their
        samples warm-started from the nominal design's; a copy whose evaluation failed, f_design = ∞); ``limit``
        (None: none): stop after the first failing copy, or once the copies' h sum above it (RB3)."""
        tol = mech.tolerance
        judge = CopyJudge(mech, self.config, self.thresholds, self.inflate * tol.axis, self.seed, ROBUST_STREAM,
                          terms=self.terms, nominal=nominal)
        verdicts, used = [], 0.0
        for k in range(self.copies):
            if limit is not None and used > limit + _SLACK:
                break
            v = judge.evaluate(k, self.inflate * tol.position)
            verdicts.append(v)
            used += v.usage if v.passes else math.inf
        return verdicts


def design_problem(mech: Mechanism, config: RunConfig, thresholds) -> DesignProblem:
    """The problem of (O1), or the robust one of (RB0)-(RB2) for a design with a tolerance and
    ``robustness.copies`` > 0."""
    rc = config.robustness
    if mech.tolerance is None or int(rc.copies) == 0:
        return DesignProblem(mech, config, thresholds)
    return RobustProblem(mech, config, thresholds, copies=int(rc.copies), inflate=float(rc.inflate),
                         seed=int(rc.seed))


def nominal_passes(objective: float, passes: bool, config: RunConfig) -> bool:
    """Whether a best design of objective F and feasibility ``passes`` reaches every target free of
    singularities (its nominal design passes): for the robust problem, stage 1 or 2 (F < 0 or feasible)."""
    if passes:
        return True
    return int(config.robustness.copies) > 0 and objective < 0
