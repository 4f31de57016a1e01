r"""The reachability term of f_design (paper eq. 4, 6): the IK samples and the mean f_BK they leave.

    f_reach = 1/#t Σ_t f_BK(b^t, s_IK^t),   f_BK = ½‖C_BK(b^t, s)‖²                          (4)
    ∂f_BK/∂p |frozen = C_BKᵀ (J_BK ds/dp + ∂C_BK/∂p)                                         (§V)

One IK sample per target of the k^d grid (`linkopt.analysis.ik_sample`), warm-started from a
previous evaluation's motor values where given. It passes when every target is reached
(f_BK ≤ `REACH_TOL`); its violation is the number of targets out of reach, U of (O3), so that a
failing design that reaches more targets ranks first whatever its F. A check diagnoses each
unreached target (singularity-limited or out of reach, and the limit: `linkopt.analysis.reach`).
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from ...kinematics import (
    end_effector_values,
    evaluate,
    layout,
    limit_phrase,
    motor_values,
    solve_forward_path,
    within_joint_limits,
)
from ...model import (
    SINGULARITY_WORD,
    Mechanism,
    ee_values,
    finite_or_none,
    joint_hits,
    motor_values_named,
    number_text,
    point_text,
)
from ..objective import CheckContext, Column, EvaluationContext, FrozenDesign, Term, TermResult
from ..reach import ReachDiagnosis, ReachSummary, diagnose_reach
from ..samples import ik_sample
from ..warm import warm_ik_sample
from ..singularity import singularity_measure

__all__ = ["ReachabilityTerm", "limit_report", "backward_document"]


class ReachabilityTerm(Term):
    """f_BK at the IK samples (module docstring)."""

    name = "reachability"
    label = "reach"
    stage = "IK samples"
    violation = "unreached"

    def evaluate(self, ctx: EvaluationContext) -> TermResult:
        mech, th, warm = ctx.mech, ctx.thresholds, ctx.warm
        ik = []
        for i, bt in enumerate(ctx.targets):
            if ctx.starts is not None:
                ik.append(warm_ik_sample(mech, ctx.starts, i, bt, th))
                ctx.tell(i + 1)
                continue
            start_a = start_s = None
            if warm is not None and i < len(warm.ik):
                path = solve_forward_path(mech, warm.ik[i].a)
                if path.success and within_joint_limits(mech, path.x):
                    start_a, start_s = warm.ik[i].a, path.x
            ik.append(ik_sample(mech, bt, th, start_a=start_a, start_state=start_s))
            ctx.tell(i + 1)
        unreached = sum(not s.reached for s in ik)
        return TermResult(self.name, float(np.mean([s.f_bk for s in ik])), unreached == 0, ik, unreached)

    def partial_gradient(self, frozen: FrozenDesign, result: TermResult):
        T = len(result.samples)
        for s in result.samples:
            dsdp = frozen.state_sensitivity(s.state, s.a)
            Cb, Jb = evaluate(layout(frozen.mech, "bk"), s.state, s.target)
            yield (Cb @ (Jb @ dsdp + frozen.constraint_derivative("bk", s.state, s.target))) / T

    # -- optimization ----------------------------------------------------------------------------
    def worst_violation(self, n_targets: int) -> float:
        return n_targets

    def early_bound(self, ctx: EvaluationContext):
        """The first target's IK sample: f_BK/#t ≤ its share, 1 target out of reach if it misses."""
        warm = ctx.warm
        first = ik_sample(ctx.mech, ctx.targets[0], ctx.thresholds,
                          start_a=None if not warm else np.asarray(warm.ik[0].a))
        missed = not first.reached
        return first.f_bk / len(ctx.targets), int(missed), missed

    # -- words -----------------------------------------------------------------------------------
    def failure_words(self, record: Mapping[str, Any], n_targets: int | None) -> list[str]:
        u = int(record.get("unreached") or 0)
        if not u:
            return []
        return [f"{u}{f' of {n_targets}' if n_targets else ''} target{'s' if u != 1 else ''} out of reach"]

    def progress_words(self, info: Mapping[str, Any]) -> str:
        u, total = int(info.get(f"best_{self.violation}") or 0), info.get("targets")
        return f"{u}/{total} targets unreached, " if u > 0 and total else f"{u} targets unreached, " if u > 0 else ""

    # -- check -----------------------------------------------------------------------------------
    def detail(self, mech: Mechanism, ev) -> ReachSummary:
        return diagnose_reach(mech, ev)

    def sample_document(self, ctx: CheckContext, i: int) -> dict:
        mech, ik, diag = ctx.mech, ctx.ev.ik[i], ctx.details[self.name].diagnoses[i]
        res = np.asarray(ik.residual) * mech.ee_scales()
        return {
            "reached": bool(ik.reached), "reach": diag.reach, "limit": limit_report(mech, diag),
            "ik": {"motors": motor_values_named(mech, ik.a), "end_effector": ee_values(mech, ik.b),
                   "residual": float(np.linalg.norm(res)),
                   "residual_by_variable": ee_values(mech, ik.residual),
                   "f_bk": float(ik.f_bk), "f_sing": finite_or_none(ik.measure.f_sing),
                   "sigma_min_fk": float(ik.measure.sigma_min_fk), "sigma_min_bk": float(ik.measure.sigma_min_bk)},
        }

    def document(self, ctx: CheckContext) -> dict:
        reach = ctx.details[self.name]
        return {"reach": {"reached": reach.count("reached"), "singularity_limited": reach.count("singularity-limited"),
                          "out_of_reach": reach.count("out-of-reach"), "seconds": float(reach.seconds)}}

    def verdict(self, ctx: CheckContext) -> list[str]:
        """The sentences on unreached targets: singularity-limited ones, then out-of-reach ones grouped
        by what stopped them."""
        mech, ev, reach = ctx.mech, ctx.ev, ctx.details[self.name]
        out, n = [], len(ev.ik)
        am = ev.thresholds.alpha_minus
        lim = reach.of("singularity-limited")
        if lim:
            fs = [reach.diagnoses[i].f_sing for i in lim]
            within = sum(f <= am for f in fs)
            how = (f"reachable across f_sing above α− {am:.4g}: {min(fs):.4g} to {max(fs):.4g} at the target, "
                   f"{within} of them at most α− there, where only the path to them crosses α−" if within else
                   f"reachable only with f_sing above α− {am:.4g}: {min(fs):.4g} to {max(fs):.4g} at the target")
            out.append(f"{len(lim)} of {n} targets singularity-limited ({how}): "
                       + ", ".join(point_text(mech, ev.targets[i]) for i in lim))
        far = reach.of("out-of-reach")
        if far:
            groups: dict[str, list[int]] = {}
            for i in far:
                groups.setdefault(_limit_words(mech, reach.diagnoses[i]), []).append(i)
            out.append(f"{len(far)} of {n} targets out of reach: "
                       + "; ".join(f"stopped by {why} at " + ", ".join(point_text(mech, ev.targets[i]) for i in idx)
                                   for why, idx in groups.items()))
        return out

    def columns(self, mech: Mechanism, samples: list[dict]) -> list[Column]:
        reached = []
        for smp in samples:
            cell = ("yes", "good") if smp["reached"] else ("no", "bad")
            if smp.get("reach") == "singularity-limited":  # reachable, only with f_sing above α− (the verdict)
                cell = ("beyond α−", "warn")
            reached.append(cell)
        return [Column("reached", tuple(reached), right=False),
                Column("residual", tuple((number_text(s["ik"]["residual"], 3), None) for s in samples)),
                Column("f_sing IK", tuple((number_text(_inf(s["ik"]["f_sing"]), 4), None) for s in samples))]

    # -- certificate -----------------------------------------------------------------------------
    def reasons(self, result: TermResult) -> list[tuple[str, Any]]:
        return [("unreached", i) for i, s in enumerate(result.samples) if not s.reached]

    def reason_document(self, mech: Mechanism, targets: np.ndarray, reason: tuple[str, Any]) -> dict | None:
        what, detail = reason
        if what != "unreached":
            return None
        point = ee_values(mech, targets[int(detail)])
        text = "target (" + ", ".join(f"{k}={x:.4g}" for k, x in point.items()) + ") out of reach"
        return {"reason": "unreached", "target": point, "text": text}


def _motor_unit(mech: Mechanism, i: int) -> str:
    """Motor i's unit as written after a value: "°" for degrees, else " unit"."""
    u = mech.units.length if mech.motors[i].kind == "displacement" else mech.units.angle
    return "°" if u == "deg" else f" {u}"


def _inf(x):
    return math.inf if x is None else x


def limit_report(mech: Mechanism, diag: ReachDiagnosis) -> dict | None:
    """A sample's ``limit`` (None where reached; file units): ``kind`` (`analysis.LIMIT_KINDS`),
    ``motors`` at a range bound ({name, bound: lower/upper, value}), ``joints`` the passive joints at a
    limit ({name, limit: range/cone, angle, bound, value}), ``singularity`` (the nearer kind at ``pose``,
    a word), and ``pose``: the barrier-free IK's pose that meets the target (singularity-limited) or
    comes closest (out of reach)."""
    if diag.closest is None:
        return None
    c, ms = diag.closest, mech.motor_scales()
    bound = lambda h: {"name": h.name, "bound": h.side, "value": float(h.value * ms[h.index])}  # noqa: E731
    return {
        "kind": diag.limit, "motors": [bound(h) for h in diag.motors],
        "joints": joint_hits(mech, diag.joints),
        "singularity": SINGULARITY_WORD[diag.singularity] if diag.singularity else None,
        "pose": {"motors": motor_values_named(mech, c.a), "end_effector": ee_values(mech, c.b),
                 "residual": float(np.linalg.norm(np.asarray(c.residual) * mech.ee_scales())),
                 "f_bk": float(c.f_bk), "f_sing": finite_or_none(c.measure.f_sing),
                 "sigma_min_fk": float(c.measure.sigma_min_fk), "sigma_min_bk": float(c.measure.sigma_min_bk)},
    }


def _limit_words(mech: Mechanism, d: ReachDiagnosis) -> str:
    """What stopped an out-of-reach target, in words (the group key of the verdict)."""
    if d.limit in ("motor_range", "joint_limit"):
        ms = mech.motor_scales()
        hits = [f"{h.name} at its range bound {h.value * ms[h.index]:.4g}{_motor_unit(mech, h.index)}"
                for h in d.motors]
        hits += [limit_phrase(mech, h) for h in d.joints]
        return " and ".join(hits)
    if d.limit == "workspace_boundary" and d.singularity == "bk":
        return "the workspace boundary (a backward singularity: σ_min BK → 0)"
    if d.limit == "workspace_boundary":
        return "a forward singularity (the FK folds: σ_min FK → 0; the target lies beyond it on this assembly branch)"
    return ("a local minimum of the distance to it (f_BK stationary at a regular pose, no motor, joint limit or "
            "singularity there: no path from rest found)")


def backward_document(mech: Mechanism, judgement, state) -> dict:
    """A backward solve's pose that its motors do not give (`linkopt.analysis.judge_backward`, not ok), file
    units: ``{reason: singular | crossed, text, ...}``: the singular kind and σ_min, or where the pose's motors
    take the mechanism from rest and the check's verdict on the target (``limit`` as `limit_report`)."""
    sm = singularity_measure(mech, state)
    if judgement.singular is not None:
        word, sigma = SINGULARITY_WORD[judgement.singular], (sm.sigma_min_fk if judgement.singular == "fk"
                                                            else sm.sigma_min_bk)
        what = "the motors do not hold it there" if judgement.singular == "fk" else "the end effector cannot move on"
        return {"reason": "singular", "kind": word, "sigma_min": float(sigma),
                "text": f"the pose found is a {word} singularity (σ_min {judgement.singular.upper()} {sigma:.2g}, "
                        f"f_sing {sm.f_sing:.3g}): {what}"}
    gives = judgement.motors_pose
    out = {"reason": "crossed", "motors": motor_values_named(mech, motor_values(mech, state)),
           "motors_give": None if gives is None else ee_values(mech, end_effector_values(mech, gives))}
    give = ("cannot be followed from rest" if gives is None else
            f"take it from rest to {point_text(mech, end_effector_values(mech, gives))} instead")
    text = (f"the backward path from rest crossed a forward singularity (the FK folds there): the pose found lies on "
            f"another assembly branch, its motors ({', '.join(f'{k}={v:.4g}' for k, v in out['motors'].items())}) "
            f"{give}")
    d = judgement.diagnosis
    if d is not None and d.reach != "reached":
        out["limit"] = limit_report(mech, d)
        text += (f"; check calls the target {d.reach.replace('-', ' ')}" +
                 (f": stopped by {_limit_words(mech, d)}" if d.reach == "out-of-reach" else ""))
    out["text"] = text
    return out
