"""Plain-data reports of results, in the mechanism file's units (spec, "JSON").

No printing here: the CLI renders these dictionaries as tables or JSON.
"""

from __future__ import annotations

import numpy as np

from .constraints import end_effector_values, motor_values
from .model import Mechanism
from .singularity import singularity_measure
from .state import State

__all__ = ["pose_report", "named", "parse_assignments"]


def named(names, values) -> dict[str, float]:
    return {n: float(v) for n, v in zip(names, values)}


def pose_report(mech: Mechanism, state: State) -> dict:
    """Motors, end effector, f_sing, both σ_min and body poses of a state (file units)."""
    sm = singularity_measure(mech, state)
    ls = mech.units.length_scale
    a = motor_values(mech, state) * mech.motor_scales()
    b = end_effector_values(mech, state) * mech.ee_scales()
    return {
        "motors": named([m.name for m in mech.motors], a),
        "end_effector": named([v.name for v in mech.end_effector], b),
        "f_sing": float(sm.f_sing),
        "sigma_min_fk": float(sm.sigma_min_fk),
        "sigma_min_bk": float(sm.sigma_min_bk),
        "bodies": {
            name: {
                "position": [float(x) for x in state.positions[i] / ls],
                "quaternion": [float(x) for x in state.quaternions[i]],
            }
            for i, name in enumerate(mech.bodies)
        },
    }


def parse_assignments(text: str, names: list[str], what: str) -> dict[str, float]:
    """``"a=1,b=2"`` → {a: 1.0, b: 2.0}; raises ValueError with a pointed message."""
    out: dict[str, float] = {}
    for part in filter(None, (p.strip() for p in text.split(","))):
        if "=" not in part:
            raise ValueError(f"expected NAME=VALUE in {what}, got {part!r}")
        k, v = (x.strip() for x in part.split("=", 1))
        if k not in names:
            raise ValueError(f"unknown {what[:-1] if what.endswith('s') else what} {k!r}; expected one of: {', '.join(names)}")
        if k in out:
            raise ValueError(f"{k!r} is given twice")
        try:
            out[k] = float(v)
        except ValueError:
            raise ValueError(f"expected a number for {k!r}, got {v!r}") from None
        if not np.isfinite(out[k]):
            raise ValueError(f"expected a finite number for {k!r}, got {v!r}")
    return out
