"""Values in a mechanism file's units, for the documents and sentences the terms and reports write
(SI inside: × `Mechanism.ee_scales` / `motor_scales` out)."""

from __future__ import annotations

import numpy as np

from .mechanism import Mechanism

__all__ = ["ee_values", "motor_values_named", "point_text", "finite_or_none", "number_text", "joint_hits"]


def _named(names, values) -> dict[str, float]:
    return {n: float(v) for n, v in zip(names, values)}


def ee_values(mech: Mechanism, b) -> dict[str, float]:
    """End-effector values ``b`` (SI) by name, in file units."""
    return _named([v.name for v in mech.end_effector], np.asarray(b) * mech.ee_scales())


def motor_values_named(mech: Mechanism, a) -> dict[str, float]:
    """Motor values ``a`` (SI) by name, in file units."""
    return _named([m.name for m in mech.motors], np.asarray(a) * mech.motor_scales())


def point_text(mech: Mechanism, b) -> str:
    """``(x=-30, y=50)``: end-effector values ``b`` (SI) in file units."""
    return "(" + ", ".join(f"{k}={v:.4g}" for k, v in ee_values(mech, b).items()) + ")"


def finite_or_none(x: float) -> float | None:
    """``x`` as a JSON number, None where it is not finite."""
    return float(x) if np.isfinite(x) else None


def number_text(x: float | None, digits: int = 6) -> str:
    """A number for a table: ``-`` for None, ``inf`` where not finite, else ``digits`` significant figures."""
    if x is None:
        return "-"
    if not np.isfinite(x):
        return "inf"
    return f"{x:.{digits}g}"


def joint_hits(mech: Mechanism, hits) -> list[dict]:
    """Passive joints at a limit (an `analysis.BoundHit` or a `kinematics.LimitHit` each), file units:
    ``[{name, limit: range/cone, angle, bound: lower/upper, value}]``."""
    return [{"name": h.name, "limit": h.limit, "angle": h.angle, "bound": h.side,
             "value": float(h.value * (1 / (mech.units.length_scale if h.is_length else mech.units.angle_scale)))}
            for h in hits]
