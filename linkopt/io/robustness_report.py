"""The fabrication-tolerance certificate as plain data, in the mechanism file's units (``check --json``'s
and ``optimize --json``'s ``robustness`` object)."""

from __future__ import annotations

import math

from ..analysis import Certificate, describe_certificate, target_grid, trials_to_show
from ..model import SINGULARITY_WORD, Mechanism

__all__ = ["robustness_report"]


def _reason(mech: Mechanism, targets, reason: tuple[str, object]) -> dict:
    what, detail = reason
    if what == "locked":
        return {"reason": "locked", "text": "locked: it cannot move with its motors free (a closed loop binds)"}
    if what == "unreached":
        b = targets[int(detail)] * mech.ee_scales()
        point = {v.name: float(x) for v, x in zip(mech.end_effector, b)}
        text = "target (" + ", ".join(f"{k}={x:.4g}" for k, x in point.items()) + ") out of reach"
        return {"reason": "unreached", "target": point, "text": text}
    if what == "singular":
        word = SINGULARITY_WORD[str(detail)]
        return {"reason": "singular", "kind": word, "text": f"within α− of a {word} singularity"}
    return {"reason": "failed", "message": str(detail), "text": str(detail)}


def _length(mech: Mechanism, x: float | None) -> float | None:
    return None if x is None else float(x / mech.units.length_scale)


def robustness_report(mech: Mechanism, cert: Certificate, config: dict, worst: int = 3) -> dict:
    """``check --json``'s ``robustness``: trials, passed, rate, interval, required, ok, the tolerance
    (position, axis), seed, margin (file units; None if not computed), the margin's levels tried,
    reasons [{reason, target | kind | message, text, copies}] most frequent first, the worst copies.
    ``margin_is_lower_bound``: every level tried held (the margin is at least that); ``summary``: one
    sentence (`describe_certificate`)."""
    targets = target_grid(mech, int(config["sampling"]["per_dimension"]))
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
