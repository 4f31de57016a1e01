"""The run configuration: defaults and merging (format spec, "Run configuration").

Precedence, low to high: these defaults (mirrored by ``configs/default.yaml``),
a configuration file, the mechanism file's ``config:`` block, command-line flags.
Values are plain Python data; `load_config` reads and checks a file against
the defaults' shape (every key known, every value of the default's type).
"""

from __future__ import annotations

import copy
import os
from pathlib import Path
from typing import Any, Mapping

from ..errors import MechanismError
from ..model import Mechanism
from .checks import Context, expect_keys, expect_mapping, expect_number, expect_vector
from .messages import describe
from .yaml_source import read_yaml

__all__ = ["DEFAULT_CONFIG", "merge_config", "check_config", "load_config", "resolve_config"]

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


def check_config(ctx: Context, d, template=DEFAULT_CONFIG) -> dict:
    d = expect_mapping(ctx, d, "a configuration mapping")
    expect_keys(ctx, d, list(template))
    out = {}
    for k, v in d.items():
        c = ctx.child(d, k)
        t = template[k]
        if isinstance(t, dict):
            out[k] = check_config(c, v, t)
        elif isinstance(t, list):
            out[k] = list(expect_vector(c, v, len(t), f"a list of {len(t)} numbers"))
        elif isinstance(t, bool):
            if not isinstance(v, bool):
                raise c.error(f"expected true or false, got {describe(v)}")
            out[k] = v
        elif isinstance(t, int):
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise c.error(f"expected a whole number ≥ 0, got {describe(v)}")
            out[k] = v
        else:
            out[k] = expect_number(c, v)
    return out


def load_config(path: str | os.PathLike | None) -> dict:
    """A run configuration file merged over the defaults (None: the defaults)."""
    if path is None:
        return merge_config(DEFAULT_CONFIG, None)
    file = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as e:
        raise MechanismError(f"cannot read the configuration: {e.strerror or e}", file=file) from None
    except UnicodeDecodeError as e:
        raise MechanismError(f"cannot read the configuration: not UTF-8 text ({e.reason})", file=file) from None
    doc = read_yaml(text, file)
    if doc is None:
        doc = {}
    return merge_config(DEFAULT_CONFIG, check_config(Context(file, "", 1), doc))


def resolve_config(mech: Mechanism, config_path=None, overrides: dict | None = None) -> dict:
    """Defaults ← config file ← the mechanism's ``config:`` ← ``overrides``."""
    cfg = load_config(config_path)
    cfg = merge_config(cfg, mech.config)
    return merge_config(cfg, overrides)
