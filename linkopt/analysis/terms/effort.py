r"""The effort term of f_design (issue 22): the motors hold the file's ``load`` everywhere in the target box
within their ``effort`` limits.

The measure m = −max_i |τ_i|/τ_max,i (`linkopt.analysis.efforts` (EF1): the static efforts by virtual
work through ds/da, N·m for a revolute motor, N for a prismatic one), its limit m* = −1 and its unit
ℓ = 1. Over the box (`linkopt.analysis.physical`):

    r_t = max(r(s_IK^t), r(s_W^t)),   v_t = max(0, r_t − 1)
    f_effort = 1/#t Σ_t v_t²,   V = Σ_t v_t   (ranking, after reach and clearance),   u = 1/(2 − max_t r_t)

s_W^t the pose near target t's IK sample with the largest smooth effort ratio (`worst_pose` (WP1)). It
passes when every r_t ≤ 1 (and, with ``--dense``, every reached cell). Near a *forward* singularity
(σ_min FK → 0) ds/da and so the efforts grow without bound; at a backward one they stay bounded (the
structure carries a load along the locked direction): a check says which one is near the worst pose
(`NEAR_FRACTION`). It applies to a design with a ``load`` and a motor with an ``effort`` limit.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from ...model import SINGULARITY_WORD, Mechanism, ee_values, number_text
from ..efforts import effort_limits, has_effort_limits
from ..objective import CheckContext, Column, TermResult
from ..physical import MeasureEvaluation
from ..singularity import singularity_measure
from ..worst_pose import EFFORT
from .box_measure import PhysicalTerm, where_text

__all__ = ["EffortTerm", "NEAR_FRACTION", "effort_unit"]

#: a pose is near a singularity when its f_sing is at least this fraction of α−
NEAR_FRACTION = 0.5


def effort_unit(mech: Mechanism, i: int) -> str:
    """Motor i's effort unit: N·m (revolute) or N (prismatic)."""
    return "N·m" if mech.motors[i].kind == "angle" else "N"


class EffortTerm(PhysicalTerm):
    """The motors' effort ratio over the box (module docstring)."""

    name = "effort"
    label = "effort"
    stage = "effort samples"
    violation = "effort_violation"
    pose = EFFORT

    def applies(self, mech: Mechanism, config) -> bool:
        return has_effort_limits(mech)

    def limit(self, mech: Mechanism) -> float:
        return -1.0

    def unit(self, mech: Mechanism) -> float:
        return 1.0

    def facts(self, mech: Mechanism, me: MeasureEvaluation) -> dict:
        w = me.worst()
        return {"effort_ratio": None if w is None else float(-w[1].value),
                "effort_motor": None if w is None else mech.motors[int(w[1].detail)].name}

    def detail(self, mech: Mechanism, ev) -> dict:
        """At the worst pose: the singularity measure and the nearer kind if f_sing ≥ `NEAR_FRACTION` α−."""
        w = ev.terms[self.name].measure.worst()
        if w is None:
            return {"near": None, "measure": None}
        sm = singularity_measure(mech, w[1].state)
        near = sm.kind if sm.f_sing >= NEAR_FRACTION * ev.thresholds.alpha_minus else None
        return {"near": near, "measure": sm}

    # -- words -----------------------------------------------------------------------------------
    def failure_words(self, record: Mapping[str, Any], n_targets: int | None) -> list[str]:
        if not record.get("effort_violation") or record.get("effort_motor") is None:
            return []
        return [f"{record['effort_motor']} needs {record['effort_ratio']:.3g} × its effort limit"]

    def progress_words(self, info: Mapping[str, Any]) -> str:
        v = float(info.get(f"best_{self.violation}") or 0.0)
        return f"effort over by {v:.3g}, " if v > 0 else ""

    # -- check -----------------------------------------------------------------------------------
    def _near_words(self, ctx: CheckContext) -> str:
        d = ctx.details.get(self.name) or {}
        sm, near = d.get("measure"), d.get("near")
        if near is None:
            return ""
        am = ctx.ev.thresholds.alpha_minus
        if near == "fk":
            return (f"; it is near a forward singularity (σ_min FK {sm.sigma_min_fk:.3g}, f_sing {sm.f_sing:.4g} "
                    f"against α− {am:.4g}), where the efforts grow without bound")
        return (f"; it is near a backward singularity (σ_min BK {sm.sigma_min_bk:.3g}, f_sing {sm.f_sing:.4g} "
                f"against α− {am:.4g}), where the efforts stay bounded: the motor is too weak for the load")

    def verdict(self, ctx: CheckContext) -> list[str]:
        mech, r, out = ctx.mech, ctx.result(self.name), []
        limits = effort_limits(mech)
        if not r.passes:
            me = r.measure
            i, s = me.worst()
            k, ratio = int(s.detail), -s.value
            n = int(np.count_nonzero(me.violations))
            near = "" if s.source == "ik" else f", near target {where_text(mech, ctx.ev.targets[i])}"
            out.append(f"{mech.motors[k].name} needs {ratio * limits[k]:.3g} {effort_unit(mech, k)} to hold the load "
                       f"at {where_text(mech, s.b)}{near}, {ratio:.3g} × its effort limit {limits[k]:.4g} "
                       f"{effort_unit(mech, k)} ({n} of {len(me.samples)} targets over)" + self._near_words(ctx))
        dm = ctx.dense_details.get(self.name)
        if dm is not None and dm.failing.any():
            c = dm.worst()
            k = int(dm.details[c])
            out.append(f"dense check ({ctx.dense.n}^{len(mech.end_effector)} cells): {int(dm.failing.sum())} cells "
                       f"where a motor needs more than its effort limit, the most {mech.motors[k].name} at "
                       f"{-dm.values[c]:.3g} × its limit at {where_text(mech, ctx.dense.sweep.end_effector[c])}")
        return out

    def sample_document(self, ctx: CheckContext, i: int) -> dict:
        mech, s = ctx.mech, ctx.result(self.name).samples[i]
        if s is None:
            return {"effort": None}
        return {"effort": {"ratio": float(-s.value), "motor": mech.motors[int(s.detail)].name,
                           "at": ee_values(mech, s.b), "source": s.source}}

    def document(self, ctx: CheckContext) -> dict:
        mech, me = ctx.mech, ctx.result(self.name).measure
        w = me.worst()
        doc: dict = {"passes": bool(me.passes), "limits": {m.name: m.effort for m in mech.motors}}
        if w is not None:
            i, s = w
            k = int(s.detail)
            near = (ctx.details.get(self.name) or {}).get("near")
            doc.update({"ratio": float(-s.value), "motor": mech.motors[k].name,
                        "effort": float(-s.value * effort_limits(mech)[k]), "unit": effort_unit(mech, k),
                        "at": ee_values(mech, s.b), "target": ee_values(mech, ctx.ev.targets[i]), "source": s.source,
                        "near_singularity": None if near is None else SINGULARITY_WORD[near]})
        dm = ctx.dense_details.get(self.name)
        if dm is not None:
            c = dm.worst()
            doc["dense"] = {"failing_cells": int(dm.failing.sum()),
                            "ratio": None if c is None else float(-dm.values[c]),
                            "motor": None if c is None else mech.motors[int(dm.details[c])].name,
                            "at": None if c is None else ee_values(mech, ctx.dense.sweep.end_effector[c])}
        return {"effort_check": doc}

    def columns(self, mech: Mechanism, samples: list[dict]) -> list[Column]:
        cells = []
        for smp in samples:
            e = smp.get("effort")
            cells.append(("-", None) if e is None else (number_text(e["ratio"], 3), "bad" if e["ratio"] > 1 else None))
        return [Column("effort ratio", tuple(cells))]

    # -- certificate -----------------------------------------------------------------------------
    def reasons(self, result: TermResult) -> list[tuple[str, Any]]:
        me = result.measure
        motors = [int(s.detail) for s, v in zip(me.samples, me.violations) if v > 0]
        return [("overloaded", k) for k in dict.fromkeys(motors)]

    def reason_document(self, mech: Mechanism, targets: np.ndarray, reason: tuple[str, Any]) -> dict | None:
        what, k = reason
        if what != "overloaded":
            return None
        m = mech.motors[int(k)]
        return {"reason": "overloaded", "motor": m.name,
                "text": f"{m.name} needs more than its effort limit {m.effort:.4g} {effort_unit(mech, int(k))}"}
