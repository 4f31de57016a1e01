"""The run configuration: typed, validated, immutable (format spec, "Run configuration").

`RunConfig` holds what the sampling (`sampling`), the optimizer (`optimizer`) and the tolerance
certificate and robust objective (`robustness`) read, as frozen dataclasses with their defaults
(mirrored by ``configs/default.yaml``) and, per number, the range it must lie in (`CONFIG_RANGES`:
what the algorithms can use, e.g. ``per_dimension`` ≥ 2, ``alpha_plus_ratio`` > 1 so that α+ > α−,
``gradient_probability`` in [0, 1]; a list's range holds for each item; ``barrier.m`` < ``barrier.M``).
``terms`` holds the settings of objective terms registered beyond the paper's two
(`linkopt.analysis.terms`), by term name: each term reads and checks its own block.

Reading files is `linkopt.io`'s business (YAML, file:line errors, precedence: defaults, a
configuration file, the mechanism's ``config:`` block, flags; `linkopt.io.resolve_config` builds a
`RunConfig`); here a mapping is checked (`RunConfig.from_mapping`: `ParameterError` naming the key,
e.g. ``sampling.per_dimension``) and turned back into plain data (`RunConfig.as_dict`, what
checkpoints and run folders record).
"""

from __future__ import annotations

import copy
from dataclasses import MISSING, dataclass, field, fields, is_dataclass
from typing import Any, Mapping

from .errors import ParameterError

__all__ = ["Barrier", "Sampling", "Optimizer", "Robustness", "RunConfig", "CONFIG_RANGES", "VALID_RANGES", "barrier_ordered",
           "in_range", "range_text", "merge_mappings"]


def _num(lo, hi=None, *, lo_in=True, hi_in=True, cap=False):
    """Field metadata: the valid range (low, low included, high, high included; None: unbounded). ``cap``:
    the high end is a sanity cap of a file's value (a flag may go beyond it, bounded by the time and
    memory estimates of `linkopt.analysis.estimate`), not a limit of what the algorithms can use."""
    return {"range": (lo, lo_in, hi, hi_in), "cap": cap}


@dataclass(frozen=True)
class Barrier:
    """The box barriers of eq. 9-10 (`linkopt.analysis.thresholds.barrier`): from M at a range's end to m
    at ε (a fraction of the range) inside it."""

    m: float = field(default=0.1, metadata=_num(0, 1e6, lo_in=False, cap=True))
    M: float = field(default=5.0, metadata=_num(0, 1e6, lo_in=False, cap=True))
    epsilon: float = field(default=0.03, metadata=_num(0, 1, lo_in=False))


@dataclass(frozen=True)
class Sampling:
    """The IK and adversarial samples (eq. 4-5) and the thresholds (appendix A)."""

    per_dimension: int = field(default=3, metadata=_num(2, 1000, cap=True))
    alpha_factor: float = field(default=2.0, metadata=_num(0, 1e6, lo_in=False, cap=True))
    alpha_plus_ratio: float = field(default=1.4286, metadata=_num(1, 1e6, lo_in=False, cap=True))
    r1_weight: float = field(default=1.0, metadata=_num(0, 1e6, cap=True))
    r2_weight: float = field(default=1.0, metadata=_num(0, 1e6, cap=True))
    barrier: Barrier = field(default_factory=Barrier)


@dataclass(frozen=True)
class Optimizer:
    """The PSO of §V (`linkopt.optimize`); ``patience``, ``tolerance``, ``gradient_step``, ``init_spread``
    are linkopt's own (stop once the best passes and its F has not fallen by more than ``tolerance``
    for ``patience`` iterations; the cap of a gradient step and the swarm's start, as fractions of each
    parameter's bounds)."""

    particles: int = field(default=20, metadata=_num(2, 100_000, cap=True))
    iterations: int = field(default=100, metadata=_num(1, 1_000_000, cap=True))
    inertia: tuple[float, float] = field(default=(0.9, 0.4), metadata=_num(0, 1))
    inertia_iterations: int = field(default=100, metadata=_num(0, 1_000_000, cap=True))
    c1: float = field(default=2.0, metadata=_num(0, 10, cap=True))
    c2: float = field(default=2.0, metadata=_num(0, 10, cap=True))
    learning_rate: float = field(default=1.0, metadata=_num(0, 10, lo_in=False, cap=True))
    gradient_probability: float = field(default=0.5, metadata=_num(0, 1))
    regularizer: float = field(default=1.0, metadata=_num(0, 1e6, cap=True))
    seed: int = field(default=0, metadata=_num(0, None))
    workers: int = field(default=0, metadata=_num(0, 4096, cap=True))
    patience: int = field(default=5, metadata=_num(0, 1_000_000, cap=True))
    tolerance: float = field(default=1e-3, metadata=_num(0, 1, hi_in=False))
    gradient_step: float = field(default=0.05, metadata=_num(0, 1, lo_in=False))
    init_spread: float = field(default=0.1, metadata=_num(0, 1))


@dataclass(frozen=True)
class Robustness:
    """The fabrication-tolerance certificate (``check --tolerance``, optimize) and the robust objective's copies."""

    trials: int = field(default=200, metadata=_num(1, 1_000_000, cap=True))
    required: float = field(default=0.95, metadata=_num(0, 1, lo_in=False))
    seed: int = field(default=0, metadata=_num(0, None))
    margin_steps: int = field(default=3, metadata=_num(0, 30, cap=True))
    copies: int = field(default=4, metadata=_num(0, 1000, cap=True))
    inflate: float = field(default=1.5, metadata=_num(0, 100, lo_in=False, cap=True))


@dataclass(frozen=True)
class RunConfig:
    """A whole run configuration (module docstring). ``terms``: {term name: its settings}, read by the
    term (`linkopt.analysis.terms`); absent: the term's defaults (or the term is off, as it says)."""

    sampling: Sampling = field(default_factory=Sampling)
    optimizer: Optimizer = field(default_factory=Optimizer)
    robustness: Robustness = field(default_factory=Robustness)
    terms: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for path, value, meta in _leaves(self):
            _check_value(path, value, meta)
        if not barrier_ordered(self.sampling.barrier.m, self.sampling.barrier.M):
            raise ParameterError("sampling.barrier", _BARRIER_ORDER.format(m=self.sampling.barrier.m,
                                                                            M=self.sampling.barrier.M))

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any] | None) -> RunConfig:
        """The defaults with ``data``'s keys (a nested mapping, partial) in their place; `ParameterError`
        naming the key for an unknown key, a value of the wrong type or out of its range."""
        return _build(cls, data or {}, "")

    def merged(self, data: Mapping[str, Any] | None) -> RunConfig:
        """This configuration with ``data``'s keys (a nested mapping, partial) in their place."""
        return RunConfig.from_mapping(merge_mappings(self.as_dict(), data))

    def as_dict(self) -> dict[str, Any]:
        """Plain nested data (lists for tuples): what a checkpoint or a run folder records."""
        return _plain(self)

    def term_settings(self, name: str) -> Mapping[str, Any]:
        """The settings given for term ``name`` (empty if none)."""
        return self.terms.get(name, {})


#: the range of every numeric key a file may give, by its dotted path (module docstring)
CONFIG_RANGES: dict[str, tuple] = {}
#: the same without the sanity caps: what `RunConfig` itself requires
VALID_RANGES: dict[str, tuple] = {}

_BARRIER_ORDER = ("expected m < M (the barrier falls from M at a range's end to m inside it), got m = {m:g}, "
                  "M = {M:g}")


def barrier_ordered(m: float, M: float) -> bool:
    """The barrier falls from M at a range's end to m inside it: m < M."""
    return m < M


def in_range(key: str, x, ranges: Mapping[str, tuple] = CONFIG_RANGES) -> bool:
    """Whether ``x`` lies in the range of the dotted ``key`` (True for a key without one)."""
    if key not in ranges:
        return True
    lo, lo_in, hi, hi_in = ranges[key]
    return (x >= lo if lo_in else x > lo) and (hi is None or (x <= hi if hi_in else x < hi))


def range_text(key: str, what: str, ranges: Mapping[str, tuple] = CONFIG_RANGES) -> str:
    """``a whole number ≥ 0``, ``a whole number from 2 to 1000``, ``a number in (0, 1]``."""
    if key not in ranges:
        return f"{what} ≥ 0" if what == "a whole number" else what
    lo, lo_in, hi, hi_in = (_show(x) if isinstance(x, (int, float)) and not isinstance(x, bool) else x
                            for x in ranges[key])
    if what == "a whole number":
        return f"{what} ≥ {lo}" if hi is None else f"{what} from {lo} to {hi}"
    if hi is None:
        return f"{what} {'≥' if lo_in else '>'} {lo}"
    return f"{what} in {'[' if lo_in else '('}{lo}, {hi}{']' if hi_in else ')'}"


def merge_mappings(base: Mapping[str, Any], override: Mapping[str, Any] | None) -> dict[str, Any]:
    """A deep copy of ``base`` with ``override``'s leaves replacing its own."""
    out = copy.deepcopy(dict(base))
    for k, v in (override or {}).items():
        if isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = merge_mappings(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def _show(x) -> str:
    return str(x) if isinstance(x, int) else f"{x:g}"


def _leaves(obj, prefix: str = ""):
    """(dotted path, value, field metadata) of every leaf field of a config dataclass."""
    for f in fields(obj):
        v = getattr(obj, f.name)
        if is_dataclass(v):
            yield from _leaves(v, f"{prefix}{f.name}.")
        elif f.name != "terms":
            yield f"{prefix}{f.name}", v, f.metadata


def _kind(value) -> str:
    """What a field's default says its values must be: "list", "int", "number"."""
    if isinstance(value, tuple):
        return "list"
    return "int" if isinstance(value, int) and not isinstance(value, bool) else "number"


def _check_value(path: str, value, meta) -> None:
    items = value if isinstance(value, tuple) else (value,)
    for x in items:
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            raise ParameterError(path, f"expected a number, got {x!r}")
        if not in_range(path, x, VALID_RANGES):
            what = "a whole number" if isinstance(x, int) else "a number"
            raise ParameterError(path, f"expected {range_text(path, what, VALID_RANGES)}, got {_show(x)}")


def _build(cls, data: Mapping[str, Any], prefix: str):
    if not isinstance(data, Mapping):
        raise ParameterError(prefix.rstrip(".") or "config", f"expected a mapping, got {data!r}")
    known = {f.name: f for f in fields(cls)}
    unknown = [k for k in data if k not in known]
    if unknown:
        raise ParameterError(f"{prefix}{unknown[0]}", f"unknown key; expected one of: {', '.join(known)}")
    values = {}
    for name, value in data.items():
        f, path = known[name], f"{prefix}{name}"
        default = f.default if f.default_factory is MISSING else f.default_factory()
        if name == "terms" and cls is RunConfig:
            values[name] = _terms(value)
        elif is_dataclass(default):
            values[name] = _build(type(default), value, path + ".")
        else:
            values[name] = _coerce(path, default, value)
    return cls(**values)


def _terms(value) -> dict:
    if not isinstance(value, Mapping) or not all(isinstance(v, Mapping) for v in value.values()):
        raise ParameterError("terms", "expected a mapping of term names to mappings of settings")
    return {str(k): dict(v) for k, v in value.items()}


def _coerce(path: str, default, value):
    """``value`` as the type of ``default`` (tuples from lists, floats from integers)."""
    kind = _kind(default)
    if kind == "list":
        if not isinstance(value, (list, tuple)) or len(value) != len(default):
            raise ParameterError(path, f"expected a list of {len(default)} numbers, got {value!r}")
        return tuple(_coerce(path, default[0], x) for x in value)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(path, f"expected a number, got {value!r}")
    if kind == "int":
        if not isinstance(value, int):
            raise ParameterError(path, f"expected {range_text(path, 'a whole number')}, got {value!r}")
        return int(value)
    return float(value)


def _plain(obj):
    if is_dataclass(obj):
        return {f.name: _plain(getattr(obj, f.name)) for f in fields(obj)}
    if isinstance(obj, tuple):
        return [_plain(x) for x in obj]
    if isinstance(obj, Mapping):
        return {k: _plain(v) for k, v in obj.items()}
    return obj


def _ranges(cls, prefix: str = "") -> None:
    for f in fields(cls):
        default = f.default if f.default_factory is MISSING else f.default_factory()
        if is_dataclass(default):
            _ranges(type(default), f"{prefix}{f.name}.")
        elif "range" in f.metadata:
            lo, lo_in, hi, hi_in = CONFIG_RANGES[f"{prefix}{f.name}"] = f.metadata["range"]
            VALID_RANGES[f"{prefix}{f.name}"] = (lo, lo_in, None, hi_in) if f.metadata["cap"] else (lo, lo_in, hi, hi_in)


_ranges(RunConfig)
