"""The run configuration: defaults and merging (format spec, "Run configuration").

Precedence, low to high: these defaults (mirrored by ``configs/default.yaml``),
a configuration file, the mechanism file's ``config:`` block, command-line flags.
Values are plain Python data; `load_config` reads and checks a file against
the defaults' shape (every key known, every value of the default's type) and
each numeric key against its range (`CONFIG_RANGES`: what the sampling and the
optimizer can use, e.g. ``per_dimension`` ≥ 2 like ``--samples``, ``alpha_plus_ratio``
> 1 so that α+ > α−, ``gradient_probability`` in [0, 1]; a list's range holds for
each item); ``barrier.m`` must be below ``barrier.M`` where one mapping gives either.
"""

from __future__ import annotations

import copy
import os
from typing import Any, Mapping

from ..errors import MechanismError
from ..model import Mechanism
from .checks import Context, expect_keys, expect_mapping, expect_number, expect_vector
from .examples import examples_dir, shipped_config
from .messages import describe
from .yaml_source import key_line, read_text_file, read_yaml

__all__ = ["DEFAULT_CONFIG", "CONFIG_RANGES", "merge_config", "check_config", "load_config", "resolve_config",
           "config_origin", "config_error"]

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
        "init_spread": 0.1,  # the swarm starts within ± this fraction of each parameter's bounds around the design
    },
    # the certificate of a file's fabrication tolerance (check --tolerance, optimize), linkopt's own
    "robustness": {
        "trials": 200,  # perturbed copies judged by the certificate
        "required": 0.95,  # the pass rate it needs
        "seed": 0,  # the copies' random directions
        "margin_steps": 3,  # bisection steps of the tolerance margin (0: no margin)
        "copies": 4,  # optimize: perturbed copies in the robust objective (0: the nominal design only)
        "inflate": 1.5,  # optimize: those copies are off by up to inflate x the file's tolerance
    },
}


#: the valid range of every numeric key: (low, low included, high, high included); None: unbounded
CONFIG_RANGES: dict[str, tuple[float, bool, float | None, bool]] = {
    "sampling.per_dimension": (2, True, 1000, True),
    "sampling.alpha_factor": (0, False, 1e6, True),
    "sampling.alpha_plus_ratio": (1, False, 1e6, True),
    "sampling.r1_weight": (0, True, 1e6, True),
    "sampling.r2_weight": (0, True, 1e6, True),
    "sampling.barrier.m": (0, False, 1e6, True),
    "sampling.barrier.M": (0, False, 1e6, True),
    "sampling.barrier.epsilon": (0, False, 1, True),
    "optimizer.particles": (2, True, 100_000, True),
    "optimizer.iterations": (1, True, 1_000_000, True),
    "optimizer.inertia": (0, True, 1, True),
    "optimizer.inertia_iterations": (0, True, 1_000_000, True),
    "optimizer.c1": (0, True, 10, True),
    "optimizer.c2": (0, True, 10, True),
    "optimizer.learning_rate": (0, False, 10, True),
    "optimizer.gradient_probability": (0, True, 1, True),
    "optimizer.regularizer": (0, True, 1e6, True),
    "optimizer.seed": (0, True, None, True),
    "optimizer.workers": (0, True, 4096, True),
    "optimizer.patience": (0, True, 1_000_000, True),
    "optimizer.tolerance": (0, True, 1, False),
    "optimizer.gradient_step": (0, False, 1, True),
    "optimizer.init_spread": (0, True, 1, True),
    "robustness.trials": (1, True, 1_000_000, True),
    "robustness.required": (0, False, 1, True),
    "robustness.seed": (0, True, None, True),
    "robustness.margin_steps": (0, True, 30, True),
    "robustness.copies": (0, True, 1000, True),
    "robustness.inflate": (0, False, 100, True),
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


def check_config(ctx: Context, d, template=DEFAULT_CONFIG, _key: str = "") -> dict:
    d = expect_mapping(ctx, d, "a configuration mapping")
    expect_keys(ctx, d, list(template))
    out = {}
    for k, v in d.items():
        c = ctx.child(d, k)
        t, key = template[k], f"{_key}{k}"
        if isinstance(t, dict):
            out[k] = check_config(c, v, t, key + ".")
        elif isinstance(t, list):
            out[k] = list(expect_vector(c, v, len(t), f"a list of {len(t)} numbers"))
            for i, x in enumerate(out[k]):
                _check_range(c.child(v, i), key, x, "a number", v[i])
        elif isinstance(t, bool):
            if not isinstance(v, bool):
                raise c.error(f"expected true or false, got {describe(v)}")
            out[k] = v
        elif isinstance(t, int):
            if isinstance(v, bool) or not isinstance(v, int):
                raise c.error(f"expected {_range_text(key, 'a whole number')}, got {describe(v)}")
            out[k] = _check_range(c, key, v, "a whole number")
        else:
            out[k] = _check_range(c, key, expect_number(c, v), "a number", v)
    if _key == "sampling.barrier.":
        _check_barrier(ctx, d, out, template)
    return out


def _range_text(key: str, what: str) -> str:
    """``a whole number ≥ 0``, ``a whole number from 2 to 1000``, ``a number in (0, 1]``."""
    if key not in CONFIG_RANGES:
        return f"{what} ≥ 0" if what == "a whole number" else what
    lo, lo_in, hi, hi_in = (_num(x) if isinstance(x, (int, float)) and not isinstance(x, bool) else x
                            for x in CONFIG_RANGES[key])
    if what == "a whole number":
        return f"{what} ≥ {lo}" if hi is None else f"{what} from {lo} to {hi}"
    if hi is None:
        return f"{what} {'≥' if lo_in else '>'} {lo}"
    return f"{what} in {'[' if lo_in else '('}{lo}, {hi}{']' if hi_in else ')'}"


def _num(x) -> str:
    return str(x) if isinstance(x, int) else f"{x:g}"


def _check_range(c: Context, key: str, x, what: str, given=None):
    """``x`` if it lies in the range of ``key`` (`CONFIG_RANGES`), else one error naming the range."""
    if key in CONFIG_RANGES:
        lo, lo_in, hi, hi_in = CONFIG_RANGES[key]
        ok = (x >= lo if lo_in else x > lo) and (hi is None or (x <= hi if hi_in else x < hi))
        if not ok:
            raise c.error(f"expected {_range_text(key, what)}, got {describe(x if given is None else given)}")
    elif what == "a whole number" and x < 0:
        raise c.error(f"expected a whole number ≥ 0, got {describe(x)}")
    return x


def _check_barrier(ctx: Context, d: dict, out: dict, template: dict) -> None:
    """The barrier falls from M at a range's end to m at ε inside: m < M."""
    m, M = out.get("m", template["m"]), out.get("M", template["M"])
    if "m" in out or "M" in out:
        if not m < M:
            raise ctx.child(d, "m" if "m" in out else "M").error(
                f"expected m < M (the barrier falls from M at a range's end to m inside it), got m = {m:g}, M = {M:g}")


def load_config(path: str | os.PathLike | None) -> dict:
    """A run configuration file merged over the defaults (None: the defaults).

    A bare name (``five_bar_quick`` or ``five_bar_quick.yaml``) that is not an existing file is the
    shipped configuration of that name (`linkopt.io.shipped_config`)."""
    if path is None:
        return merge_config(DEFAULT_CONFIG, None)
    path = shipped_config(path) or path
    file = str(path)
    try:
        text = read_text_file(path, "the configuration")
    except OSError as e:
        raise MechanismError(f"cannot read the configuration: {e.strerror or e}{_not_shipped(path)}",
                             file=file) from None
    except UnicodeDecodeError as e:
        raise MechanismError(f"cannot read the configuration: not UTF-8 text ({e.reason})", file=file) from None
    doc = read_yaml(text, file)
    if doc is None:
        doc = {}
    return merge_config(DEFAULT_CONFIG, check_config(Context(file, "", 1), doc))


def _not_shipped(path) -> str:
    """For a bare name that is no file: that it is no shipped configuration either, and which are."""
    text = os.fspath(path)
    if "/" in text or os.sep in text or os.path.exists(text) or len(os.fsencode(text)) > 255:
        return ""
    names = ", ".join(p.stem for p in sorted(examples_dir("configs").glob("*.yaml")))
    return f"; nor is {text!r} a shipped configuration (shipped: {names}; linkopt examples lists them)"


def resolve_config(mech: Mechanism, config_path=None, overrides: dict | None = None) -> dict:
    """Defaults ← config file ← the mechanism's ``config:`` ← ``overrides``."""
    cfg = merge_config(load_config(config_path), mech.config)
    bar = cfg["sampling"]["barrier"]
    if not bar["m"] < bar["M"]:  # each file was checked alone; together they may still disagree
        raise MechanismError(
            f"expected m < M (the barrier falls from M at a range's end to m inside it), got m = {bar['m']:g}, "
            f"M = {bar['M']:g} from the configuration file and the mechanism's config block together",
            file=mech.source if config_path is None else str(config_path), path="sampling.barrier")
    return merge_config(cfg, overrides)


def _sets(d, keys: list[str]) -> bool:
    for k in keys:
        if not isinstance(d, Mapping) or k not in d:
            return False
        d = d[k]
    return True


def config_origin(mech: Mechanism, config_path, key: str) -> tuple[str, int | None] | None:
    """Where the resolved configuration's ``key`` (``"robustness.trials"``) was set: (file, line) of the
    mechanism file's ``config:`` block, else of the configuration file (a shipped name resolved), else
    None (the default). The file is read again for the line: only on the way to an error."""
    keys = key.split(".")
    if _sets(mech.config, keys):
        return mech.source, key_line(mech.source, ["config", *keys])
    if config_path is not None:
        path = shipped_config(config_path) or config_path
        line = key_line(path, keys)
        if line is not None:
            return str(config_path), line
    return None


def config_error(mech: Mechanism, config_path, key: str, message: str) -> MechanismError:
    """A `MechanismError` about the configuration value ``key``, at the file and line that set it (the
    mechanism file, without a line, for a default)."""
    where = config_origin(mech, config_path, key)
    file, line = where if where is not None else (mech.source, None)
    return MechanismError(message, file=file, path=key if where is None or not where[0] == mech.source
                          else f"config.{key}", line=line)
