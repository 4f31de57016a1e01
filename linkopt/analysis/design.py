r"""The design objective f_design (paper §IV-C, eq. 6) and its partial gradient (§V), as a sum of terms.

    f_design = 1/#t Σ_t [ f_BK(b^t, s_IK^t) + f_c(s_adv^t) ] + …                  (6)

is the sum of the registered terms that apply (`linkopt.analysis.objective`, O4): the paper's
*reachability* (the mean f_BK at the IK samples) and *singularity* (the mean culled f_sing at the
adversarial samples), and any term registered beyond them. A design passes when every term
passes: for the paper's two, every target is reached and no sample comes within α− of a singularity.

Partial gradient (§V): with every term's sample motor values frozen, f_design depends on the
design p through the FK states s(a; p) (`FrozenDesign`: ds/dp by the implicit function theorem,
∂C/∂p by central differences of the constraint functions of p ± h eᵢ, no extra FK solve); each
term adds its contributions (`Term.partial_gradient`). p is in the file's units.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..kinematics import rest_state
from ..model import Mechanism
from ..runconfig import RunConfig
from .grid import target_grid
from .objective import EvaluationContext, FrozenDesign, Term, TermResult, active_terms
from .singularity import f_sing
from .thresholds import Thresholds
from .warm import SampleStarts

__all__ = ["DesignEvaluation", "design_thresholds", "evaluate_design", "partial_gradient"]


@dataclass
class DesignEvaluation:
    """f_design (eq. 6) and each term's result (``terms``: name → `TermResult`, in evaluation order)."""

    f_design: float
    terms: dict[str, TermResult]
    thresholds: Thresholds
    targets: np.ndarray
    seconds: float = 0.0
    #: the `Term` objects of ``terms`` (in the same order)
    objective: tuple[Term, ...] = ()

    @property
    def passes(self) -> bool:
        """Every term passes."""
        return all(r.passes for r in self.terms.values())

    @property
    def parts(self) -> dict[str, float]:
        """Each term's share of f_design, by name."""
        return {name: r.value for name, r in self.terms.items()}

    @property
    def headroom(self) -> float:
        """The largest share of its allowance a term uses (`Term.usage`, < 1 when the design passes; 0 when
        no term has one): for the paper's terms, max f_sing / α− over the IK and adversarial samples."""
        uses = [u for term in self.objective if (u := term.usage(self.terms[term.name])) is not None]
        return max(uses, default=0.0)

    @property
    def ik(self) -> list:
        """The IK samples (eq. 4): the reachability term's."""
        return self.terms["reachability"].samples

    @property
    def adversarial(self) -> list:
        """The adversarial samples (eq. 5): the singularity term's."""
        return self.terms["singularity"].samples


def design_thresholds(mech: Mechanism, config: RunConfig, reference: Mechanism | None = None) -> Thresholds:
    """α−, α+ (Appendix A) for a design: the file's α− or ``alpha_factor`` × f_sing at rest.

    ``reference`` (default ``mech``) is the design whose rest pose sets α−, so that
    every candidate of an optimization is judged by the initial design's yardstick.
    """
    ref = mech if reference is None else reference
    sc = config.sampling
    am = ref.alpha_minus
    if am is None:
        am = float(sc.alpha_factor) * f_sing(ref, rest_state(ref))
    return Thresholds.from_alpha_minus(am, float(sc.alpha_plus_ratio))


def evaluate_design(
    mech: Mechanism,
    config: RunConfig,
    *,
    thresholds: Thresholds | None = None,
    warm: "DesignEvaluation | None" = None,
    per_dimension: int | None = None,
    progress: Callable[[int, int, str], None] | None = None,
    terms: tuple[Term, ...] | None = None,
    starts: SampleStarts | None = None,
) -> DesignEvaluation:
    """Every term's samples on the target grid, and f_design (eq. 6).

    ``warm``: a previous evaluation (of a nearby design) whose IK motor values seed this one's IK
    samples (their FK is continued from the rest pose). ``progress(done, total, stage)``: told after
    each sample (each term's stage). ``terms``: the objective (default: the registered terms that
    apply, `active_terms`). ``starts``: a nearby design's samples (its states too), from which each
    sample starts (projected, `linkopt.analysis.warm`; a perturbed copy's from its nominal's).
    """
    t0 = time.perf_counter()
    th = design_thresholds(mech, config) if thresholds is None else thresholds
    k = int(per_dimension or config.sampling.per_dimension)
    targets = target_grid(mech, k)
    objective = active_terms(mech, config) if terms is None else tuple(terms)
    total = sum(t.steps(len(targets)) for t in objective)
    results: dict[str, TermResult] = {}
    done = 0
    for term in objective:
        def tell(j, offset=done, stage=term.stage):
            if progress is not None:
                progress(offset + j, total, stage)

        ctx = EvaluationContext(mech, config, th, targets, k, warm, results, tell, starts)
        results[term.name] = term.evaluate(ctx)
        done += term.steps(len(targets))
    f = sum(r.value for r in results.values())
    return DesignEvaluation(f, results, th, targets, time.perf_counter() - t0, objective)


def partial_gradient(mech: Mechanism, ev: DesignEvaluation, h: float | None = None) -> np.ndarray:
    """∂f_design/∂p with every term's sample motor values frozen (§V), ``(n_params,)`` per file unit."""
    if len(mech.design) == 0:
        return np.zeros(0)
    frozen = FrozenDesign(mech, ev.thresholds, h)
    grad = np.zeros(frozen.n)
    for term in ev.objective:
        for contribution in term.partial_gradient(frozen, ev.terms[term.name]):
            grad += contribution
    return grad
