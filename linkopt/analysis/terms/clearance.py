r"""The clearance term of f_design (issue 22): solid parts of different bodies stay ``clearance.min`` apart
over the target box.

The measure m is the clearance c of (CL3) (`linkopt.analysis.clearance`: the smallest surface distance
between the capsules of two bodies, minus nothing else; negative where they overlap), its limit m* =
``clearance.min`` and its unit ℓ = max(clearance.min, 0.01 L). Over the box (`linkopt.analysis.physical`):

    c_t = min(c(s_IK^t), c(s_W^t)),   v_t = max(0, clearance.min − c_t)
    f_clearance = 1/#t Σ_t (v_t/ℓ)²,   V = Σ_t v_t/ℓ   (ranking, after reach),   u = ℓ/(ℓ + min_t c_t − m*)

s_W^t the pose near target t's IK sample with the smallest smooth clearance (`worst_pose` (WP1)). It
passes when every c_t ≥ clearance.min (and, in a check with ``--dense``, every reached cell does). It
applies to a design whose file has a ``geometry`` with at least one pair of parts to check.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from ...model import Mechanism, ee_values, number_text
from ..clearance import has_clearance
from ..objective import CheckContext, Column, TermResult
from ..physical import MeasureEvaluation
from ..worst_pose import CLEARANCE
from .box_measure import PhysicalTerm, where_text

__all__ = ["ClearanceTerm", "gap_words"]


def gap_words(a: str, b: str, gap: float, unit: str) -> str:
    """``crank_l and ground come within 0.8 mm of each other`` (or ``overlap by 12 mm``), ``gap`` in ``unit``."""
    if gap < 0:
        return f"{a} and {b} overlap by {-gap:.3g} {unit}"
    return f"{a} and {b} come within {gap:.3g} {unit} of each other"


class ClearanceTerm(PhysicalTerm):
    """The clearance of the solid parts over the box (module docstring)."""

    name = "clearance"
    label = "clear"
    stage = "clearance samples"
    violation = "clearance_violation"
    pose = CLEARANCE

    def applies(self, mech: Mechanism, config) -> bool:
        return has_clearance(mech)

    def limit(self, mech: Mechanism) -> float:
        return float(mech.geometry.clearance_min)

    def unit(self, mech: Mechanism) -> float:
        return max(float(mech.geometry.clearance_min), 0.01 * mech.reference_length)

    def facts(self, mech: Mechanism, me: MeasureEvaluation) -> dict:
        w, ls = me.worst(), mech.units.length_scale
        return {"clearance_smallest": None if w is None else float(w[1].value / ls),
                "clearance_bodies": None if w is None else [mech.body_name(b) for b in w[1].detail],
                "clearance_limit": float(me.limit / ls), "clearance_unit": mech.units.length}

    # -- words -----------------------------------------------------------------------------------
    def failure_words(self, record: Mapping[str, Any], n_targets: int | None) -> list[str]:
        if not record.get("clearance_violation") or record.get("clearance_bodies") is None:
            return []
        a, b = record["clearance_bodies"]
        unit = record.get("clearance_unit", "")
        return [f"{gap_words(a, b, record['clearance_smallest'], unit)} (clearance.min "
                f"{record['clearance_limit']:.4g} {unit})"]

    def progress_words(self, info: Mapping[str, Any]) -> str:
        v = float(info.get(f"best_{self.violation}") or 0.0)
        return f"clearance violated {v:.3g}, " if v > 0 else ""

    # -- check -----------------------------------------------------------------------------------
    def _worst_sentence(self, ctx: CheckContext, r: TermResult) -> str:
        mech, me = ctx.mech, r.measure
        i, s = me.worst()
        ls, unit = mech.units.length_scale, mech.units.length
        a, b = (mech.body_name(k) for k in s.detail)
        n = int(np.count_nonzero(me.violations))
        near = "" if s.source == "ik" else f", near target {where_text(mech, ctx.ev.targets[i])}"
        return (f"{gap_words(a, b, s.value / ls, unit)} at {where_text(mech, s.b)}{near}; clearance.min is "
                f"{me.limit / ls:.4g} {unit} ({n} of {len(me.samples)} targets too close)")

    def verdict(self, ctx: CheckContext) -> list[str]:
        r, out = ctx.result(self.name), []
        if not r.passes:
            out.append(self._worst_sentence(ctx, r))
        dm = ctx.dense_details.get(self.name)
        if dm is not None and dm.failing.any():
            mech, k = ctx.mech, dm.worst()
            ls, unit = mech.units.length_scale, mech.units.length
            a, b = (mech.body_name(x) for x in dm.details[k])
            out.append(f"dense check ({ctx.dense.n}^{len(mech.end_effector)} cells): {int(dm.failing.sum())} cells "
                       f"closer than clearance.min {dm.limit / ls:.4g} {unit}, the closest where "
                       f"{gap_words(a, b, dm.values[k] / ls, unit)} at {where_text(mech, ctx.dense.sweep.end_effector[k])}")
        return out

    def sample_document(self, ctx: CheckContext, i: int) -> dict:
        mech, s = ctx.mech, ctx.result(self.name).samples[i]
        if s is None:
            return {"clearance": None}
        return {"clearance": {"min": float(s.value / mech.units.length_scale),
                              "bodies": [mech.body_name(b) for b in s.detail], "at": ee_values(mech, s.b),
                              "source": s.source}}

    def document(self, ctx: CheckContext) -> dict:
        mech, me = ctx.mech, ctx.result(self.name).measure
        ls, w = mech.units.length_scale, me.worst()
        doc: dict = {"limit": float(me.limit / ls), "passes": bool(me.passes)}
        if w is not None:
            i, s = w
            doc.update({"min": float(s.value / ls), "bodies": [mech.body_name(b) for b in s.detail],
                        "at": ee_values(mech, s.b), "target": ee_values(mech, ctx.ev.targets[i]), "source": s.source})
        dm = ctx.dense_details.get(self.name)
        if dm is not None:
            k = dm.worst()
            doc["dense"] = {"failing_cells": int(dm.failing.sum()),
                            "min": None if k is None else float(dm.values[k] / ls),
                            "bodies": None if k is None else [mech.body_name(b) for b in dm.details[k]],
                            "at": None if k is None else ee_values(mech, ctx.dense.sweep.end_effector[k])}
        return {"clearance_check": doc}

    def columns(self, mech: Mechanism, samples: list[dict]) -> list[Column]:
        limit = mech.geometry.clearance_min / mech.units.length_scale
        cells = []
        for smp in samples:
            c = smp.get("clearance")
            cells.append(("-", None) if c is None else
                         (number_text(c["min"], 3), "bad" if c["min"] < limit else None))
        return [Column("clearance", tuple(cells))]

    # -- certificate -----------------------------------------------------------------------------
    def reasons(self, result: TermResult) -> list[tuple[str, Any]]:
        me = result.measure
        pairs = [tuple(int(x) for x in s.detail) for s, v in zip(me.samples, me.violations) if v > 0]
        return [("collision", p) for p in dict.fromkeys(pairs)]

    def reason_document(self, mech: Mechanism, targets: np.ndarray, reason: tuple[str, Any]) -> dict | None:
        what, pair = reason
        if what != "collision":
            return None
        a, b = (mech.body_name(x) for x in pair)
        return {"reason": "collision", "bodies": [a, b],
                "text": f"{a} and {b} closer than clearance.min "
                        f"{mech.geometry.clearance_min / mech.units.length_scale:.4g} {mech.units.length}"}
