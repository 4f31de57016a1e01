"""The fabrication-tolerance certificate as plain data, in the mechanism file's units (``check --json``'s
and ``optimize --json``'s ``robustness`` object)."""

from __future__ import annotations

import math

from ..analysis import TERMS, Certificate, describe_certificate, target_grid, trials_to_show
from ..model import Mechanism
from ..runconfig import RunConfig

__all__ = ["robustness_report"]


def _reason(mech: Mechanism, targets, reason: tuple[str, object]) -> dict:
    """One reason's JSON: a locked copy's, the term's that owns it (`Term.reason_document`), else a failed
    evaluation."""
    if reason[0] == "locked":
        return {"reason": "locked", "text": "locked: it cannot move with its motors free (a closed loop binds)"}
    for term in TERMS.values():
        doc = term.reason_document(mech, targets, reason)
        if doc is not None:
            return doc
    return {"reason": "failed", "message": str(reason[1]), "text": str(reason[1])}


def _length(mech: Mechanism, x: float | None) -> float | None:
    return None if x is None else float(x / mech.units.length_scale)


def robustness_report(mech: Mechanism, cert: Certificate, config: RunConfig, worst: int = 3) -> dict:
    """``check --json``'s ``robustness``: trials, passed, rate, interval, required, ok, the tolerance
    (position, axis), seed, margin (file units; None if not computed), the margin's levels tried,
    reasons [{reason, target | kind | message, text, copies}] most frequent first, the worst copies.
    ``margin_is_lower_bound``: every level tried held (the margin is at least that); ``summary``: one
    sentence (`describe_certificate`)."""
    targets = target_grid(mech, int(config.sampling.per_dimension))
    reasons = sorted(cert.reasons.items(), key=lambda kv: (-kv[1], str(kv[0])))
    lo, hi = cert.interval
    return {
        "trials": cert.trials, "passed": cert.passed, "rate": cert.rate, "interval": [lo, hi],
        "required": cert.required, "ok": cert.ok, "seed": cert.seed,
        # the fewest copies that could show the required rate at 95 % confidence, all of them passing
        "trials_to_show_required": trials_to_show(cert.required),
        "position": _length(mech, cert.position), "axis": float(cert.axis / mech.units.angle_scale),
        "margin": _length(mech, cert.margin),
        # no level failed: the margin is only a lower bound (the bisection never bracketed it)
        "margin_is_lower_bound": cert.margin_is_lower_bound,
        "margin_levels": [{"position": _length(mech, d), "holds": h} for d, h in cert.levels],
        "locked": cert.locked, "rigid_loop": cert.rigid_loop or None,
        "summary": describe_certificate(cert, mech),
        "reasons": [{**_reason(mech, targets, r), "copies": n} for r, n in reasons],
        "worst": [{"copy": v.index, "f_design": v.f_design if math.isfinite(v.f_design) else None,
                   "reasons": [_reason(mech, targets, r)["text"] for r in v.reasons]} for v in cert.worst(worst)],
    }
