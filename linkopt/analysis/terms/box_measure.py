r"""What the physical terms of f_design share (issue 22): a measure over the box (`linkopt.analysis.physical`,
(PM1)-(PM3)) as a `Term`: its samples (IK, then adversarial ones near each, `linkopt.analysis.worst_pose`),
value f_m, ranking violation V_m, margin u and partial gradient with frozen samples, and the measure at
every cell of a check's dense sweep. A subclass (one module: `clearance`, `effort`) names its measure, limit
and unit, and says what a check and a summary say about it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...model import Mechanism, point_text
from ..objective import CheckContext, EvaluationContext, FrozenDesign, Term, TermResult
from ..physical import MeasureEvaluation, evaluate_measure, measure_gradient
from ..worst_pose import PoseMeasure, pose_sensitivity
from .singularity import adversarial_weights

__all__ = ["PhysicalResult", "PhysicalTerm", "DenseMeasure", "where_text"]


def where_text(mech: Mechanism, b) -> str:
    """``x=-30, y=50``: a pose's end-effector values, the solver's rounding (below 1e-9 of the box) shown as 0."""
    b = np.asarray(b, dtype=float)
    span = mech.target_upper - mech.target_lower
    return point_text(mech, np.where(np.abs(b) < 1e-9 * span, 0.0, b))[1:-1]


@dataclass
class PhysicalResult(TermResult):
    """A physical term's result: the measure over the box (``measure``; ``samples`` are its per-target samples)."""

    measure: MeasureEvaluation | None = None


@dataclass
class DenseMeasure:
    """The measure at every cell of a check's dense sweep (NaN where the cell was not reached), what is worst
    at each (pair, motor), and the limit."""

    values: np.ndarray
    details: list
    limit: float

    @property
    def failing(self) -> np.ndarray:
        return np.nan_to_num(self.values, nan=np.inf) < self.limit

    def worst(self) -> int | None:
        """The cell of the worst value (None: no cell reached)."""
        v = np.nan_to_num(self.values, nan=np.inf)
        return int(np.argmin(v)) if np.isfinite(v).any() else None


class PhysicalTerm(Term):
    """What the clearance and effort terms share (module docstring): a subclass names its measure (``pose``, a
    `PoseMeasure`), its limit and unit (`limit`, `unit`), its facts, words, sentences and documents."""

    needs = ("reachability",)
    pose: PoseMeasure

    def limit(self, mech: Mechanism) -> float:
        raise NotImplementedError

    def unit(self, mech: Mechanism) -> float:
        raise NotImplementedError

    def facts(self, mech: Mechanism, me: MeasureEvaluation) -> dict:
        """Plain data a summary keeps of the measure (`TermResult.facts`)."""
        return {}

    def evaluate(self, ctx: EvaluationContext) -> TermResult:
        mech = ctx.mech
        ik = ctx.results["reachability"].samples
        weights = adversarial_weights(mech, ctx.config, ik, ctx.per_dimension)
        me = evaluate_measure(mech, self.pose, ik, ctx.thresholds, weights, self.limit(mech), self.unit(mech),
                              ctx.tell)
        return PhysicalResult(self.name, me.value, me.passes, me.samples, me.violation,
                              facts=self.facts(mech, me), measure=me)

    def partial_gradient(self, frozen: FrozenDesign, result: TermResult):
        return measure_gradient(frozen, self.pose, result.measure)

    def worst_violation(self, n_targets: int) -> float:
        return math.inf

    def usage(self, result: TermResult) -> float | None:
        return float(result.measure.margin)

    # -- check: the dense sweep ------------------------------------------------------------------
    def dense_detail(self, mech: Mechanism, ev, dense) -> DenseMeasure:
        sw = dense.sweep
        values = np.full(len(sw.reached), np.nan)
        details: list = [None] * len(sw.reached)
        for i, (ok, s) in enumerate(zip(sw.reached, sw.states)):
            if ok and s is not None:
                pv = self.pose.at(mech, s, pose_sensitivity(mech, sw.motors[i], s), False)
                values[i], details[i] = pv.value, pv.detail
        return DenseMeasure(values, details, self.limit(mech))

    def dense_passes(self, ctx: CheckContext) -> bool:
        dm = ctx.dense_details.get(self.name)
        return dm is None or not dm.failing.any()
