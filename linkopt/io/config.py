"""The run configuration: defaults and merging (format spec, "Run configuration").

Precedence, low to high: these defaults (mirrored by ``configs/default.yaml``),
a configuration file, the mechanism file's ``config:`` block, command-line flags.
Values are plain Python data; validation and YAML live in `linkopt.io`.
"""

from __future__ import annotations

import copy
from typing import Any, Mapping

__all__ = ["DEFAULT_CONFIG", "merge_config"]

DEFAULT_CONFIG: dict[str, Any] = {
    "sampling": {
        "per_dimension": 3,
        "alpha_factor": 2.0,
        "alpha_plus_ratio": 1.4286,
        "r1_weight": 1.0,
        "r2_weight": 1.0,
        "barrier": {"m": 0.1, "M": 5.0, "epsilon": 0.03},
    },
    "optimizer": {
        "particles": 20,
        "iterations": 100,
        "inertia": [0.9, 0.4],
        "inertia_iterations": 100,
        "c1": 2.0,
        "c2": 2.0,
        "learning_rate": 1.0,
        "gradient_probability": 0.5,
        "regularizer": 1.0,
        "seed": 0,
        "workers": 0,
        # linkopt's own additions (optional keys):
        "patience": 5,  # stop once the best design passes and has not improved for this many iterations
        "tolerance": 1e-3,  # ... improved: the best F fell by more than this fraction (or the best now passes)
        "gradient_step": 0.05,  # cap on a partial-gradient step, as a fraction of each parameter's bounds
    },
}


def merge_config(base: Mapping[str, Any], override: Mapping[str, Any] | None) -> dict[str, Any]:
    """A deep copy of ``base`` with ``override``'s leaves replacing its own."""
    out = copy.deepcopy(dict(base))
    for k, v in (override or {}).items():
        if isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = merge_config(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out
